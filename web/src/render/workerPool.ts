// The one mechanism behind every pool of tracer workers: the image's RenderPool, the click and
// inspection tracer (a RenderPool of one worker) and the labs' LabPool. One slot per worker; a scene
// loaded into every worker by its scene id; tile lanes, each a TileScheduler whose generation cancels
// a run (tiles of an older generation are dropped when they come back); request/response calls by
// request id (requests.ts); and one place where a broken worker is stopped and replaced.
//
// Workers answer messages in order, one reply each (protocol.ts), so each slot keeps the messages it
// posted in order and the oldest one is the one its worker is running. That message has a deadline:
// a worker that overruns it, traps in wasm ("fatal") or raises an error event is terminated and a
// fresh worker from the pool's factory takes the slot. The fresh worker loads the old one's scene
// first, gets back the loads and requests that were queued behind, and the lanes hand its tiles out
// again. Only the message that was running is blamed: a load or request fails with the reason, a
// tile that overran is retried as its quarters, and a tile fails its run when it stops a second
// worker. A cancelled tile or an abandoned request that is still running after a grace period gets
// its worker replaced too, since wasm cannot be interrupted and everything posted later would wait
// behind it.
//
// The lanes themselves are in tileLane.ts. Error texts from workers are the core's, passed on
// untouched.
import { deferred } from "../lib/deferred";
import type { FromWorker, ToWorker, WorkerLike } from "./protocol";
import { type Pending, type RequestFields, type RequestReply, Requests, type RequestType } from "./requests";
import {
  type LaneHost,
  type LaneOptions,
  type Slot,
  type TileEntry,
  type TileFailure,
  type TileKind,
  TileLane,
  type TileReply,
} from "./tileLane";

export type { RequestFields, RequestReply, RequestType } from "./requests";
export type { LaneOptions, Slot, TileJob, TileKind, TileReply, TileRunHandlers } from "./tileLane";
export { SPLIT_ON_OVERRUN, TILE_KILL_LIMIT, TileLane } from "./tileLane";

/**
 * Milliseconds a worker may spend on one message, counted from when it starts on it (when the
 * message before it was answered), before it is terminated and replaced.
 */
export interface Deadlines {
  /** A scene load; for a fresh worker this includes starting the wasm module. */
  load: number;
  /** One tile (a lane may set its own, LaneOptions.deadlineMs). */
  tile: number;
  /** One request (request() may set its own). */
  request: number;
  /**
   * How long a cancelled tile or an abandoned request may go on running (from the cancel, or from
   * when it starts if later) before its worker is replaced.
   */
  grace: number;
}

/** The defaults (docs/reliability.md): far above what any lesson needs, short enough to recover. */
export const DEFAULT_DEADLINES: Readonly<Deadlines> = {
  load: 30_000,
  tile: 20_000,
  request: 20_000,
  grace: 1_000,
};

/**
 * A slot whose workers die this many times in a row without answering anything gives up, and the
 * pool with it: a worker that cannot start (no wasm, a blocked script) would fail forever.
 */
export const SLOT_DEATH_LIMIT = 3;

/** Makes the pool's workers: `size` of them at the start, and a fresh one for each replacement. */
export interface WorkerFactory {
  size: number;
  make(): WorkerLike;
}

/**
 * The pool's workers: a factory, or a fixed array. A pool of a fixed array cannot replace a worker,
 * so the first broken worker fails everything waiting and stops the pool.
 */
export type WorkerSource = WorkerFactory | WorkerLike[];

interface LoadJob {
  kind: "load";
  sceneId: number;
  /** The caller's load, or null for the load that restores a fresh worker's scene. */
  load: Load | null;
}
interface RequestJob {
  kind: "request";
  requestId: number;
  pending: Pending;
}
type Job = LoadJob | TileEntry | RequestJob;

/** A message posted to a worker and not answered yet. */
interface Posted {
  job: Job;
  msg: ToWorker;
  /** Its deadline, ms from when the worker starts on it. */
  budget: number;
  /** When the worker started on it (clock ms); set when it becomes the oldest of its slot. */
  startedAt: number;
  /** When it was cancelled or abandoned (clock ms); null while it is still wanted. */
  staleAt: number | null;
}

interface SlotRecord extends Slot {
  worker: WorkerLike;
  /**
   * Messages posted to this worker and not answered yet, oldest first: the first is the one it is
   * running. A cancelled run's tiles stay here until they come back: the worker renders them anyway.
   */
  readonly queue: Posted[];
  requests: number;
  loadedScene: number;
  build?: "simd" | "plain";
  restarts: number;
  /** The worker has said something (ready, or a reply): it started. */
  alive: boolean;
  /** Workers of this slot that died in a row without answering anything in between. */
  deaths: number;
  /** The deadline timer of the oldest message. */
  timer: ReturnType<typeof setTimeout> | undefined;
}

interface Load {
  sceneId: number;
  promise: Promise<string>;
  /** Workers that have not answered yet. */
  waiting: number;
  /** scene_info JSON from the last worker that answered. */
  info: string;
  settled: boolean;
  resolve(info: string): void;
  reject(e: Error): void;
}

const seconds = (ms: number) => `${Math.round(ms / 100) / 10} s`;
export interface WorkerPoolOptions {
  /** Names the pool in the error thrown for an empty worker list. */
  name: string;
  /** The error reported when a worker fails to start and its error event has no message. */
  startError: string;
  /** Overrides of DEFAULT_DEADLINES, ms. */
  deadlines?: Partial<Deadlines>;
  /** The clock the deadlines are measured with, ms (tests pass a fake one). */
  clock?: () => number;
}

export class WorkerPool {
  private readonly records: SlotRecord[];
  private readonly make: (() => WorkerLike) | null;
  private readonly lanes = new Map<TileKind, TileLane<TileKind>>();
  private readonly requests = new Requests();
  private readonly deadlines: Deadlines;
  private readonly clock: () => number;
  private readonly startError: string;
  /**
   * The text of every scene a worker holds or is loading (by scene id), so a fresh worker can load
   * what the worker it replaces had.
   */
  private readonly sceneTexts = new Map<number, string>();
  private latestLoad: Load | null = null;
  /** Set by terminate() or when the pool gives up: nothing is posted any more, new calls reject. */
  private deadReason: string | null = null;

  constructor(source: WorkerSource, opts: WorkerPoolOptions) {
    const workers = Array.isArray(source) ? source : Array.from({ length: source.size }, () => source.make());
    if (workers.length === 0) throw new Error(`${opts.name} needs at least one worker`);
    this.make = Array.isArray(source) ? null : () => source.make();
    this.deadlines = { ...DEFAULT_DEADLINES, ...opts.deadlines };
    this.clock = opts.clock ?? (() => performance.now());
    this.startError = opts.startError;
    this.records = workers.map((worker, index) => ({
      index,
      worker,
      queue: [],
      requests: 0,
      loadedScene: -1,
      restarts: 0,
      alive: false,
      deaths: 0,
      timer: undefined,
    }));
    for (const slot of this.records) this.attach(slot);
  }

  get size(): number {
    return this.records.length;
  }

  get slots(): readonly Slot[] {
    return this.records;
  }

  get terminated(): boolean {
    return this.deadReason !== null;
  }

  /** Workers replaced so far, over all slots. */
  get restarts(): number {
    return this.records.reduce((n, s) => n + s.restarts, 0);
  }

  /** The wasm build the workers reported: "simd", "plain", "mixed" or "unknown". */
  get build(): string {
    const builds = new Set(this.records.map((s) => s.build ?? "unknown"));
    return builds.size === 1 ? ([...builds][0] ?? "unknown") : "mixed";
  }

  /**
   * A lane for tile messages of `kind`. At most one lane per kind: a reply names only its kind,
   * generation and tile, so two lanes of one kind could not tell their tiles apart.
   */
  lane<K extends TileKind>(kind: K, opts: LaneOptions = {}): TileLane<K> {
    if (this.lanes.has(kind)) throw new Error(`this pool has a ${kind} lane already`);
    const host: LaneHost = {
      slots: this.records,
      tileDeadline: this.deadlines.tile,
      post: (slot, msg, job, budget) => {
        const record = this.records[slot.index];
        if (record) this.post(record, msg, job, budget);
      },
      staled: () => this.staled(),
    };
    const lane = new TileLane(host, kind, opts);
    this.lanes.set(kind, lane as TileLane<TileKind>);
    return lane;
  }

  /**
   * Loads a scene into every worker. Resolves with its scene_info JSON when every worker has it;
   * rejects with the first worker's error text, or when a worker overran the load deadline or died
   * loading it. Precondition: a scene id names one scene text, so a call for the scene that is
   * already the latest load in flight shares that load.
   */
  load(sceneId: number, sceneJson: string): Promise<string> {
    if (this.deadReason !== null) return Promise.reject(new Error(this.deadReason));
    const latest = this.latestLoad;
    if (latest && !latest.settled && latest.sceneId === sceneId) return latest.promise;
    const { promise, resolve, reject } = deferred<string>();
    const load: Load = {
      sceneId,
      promise,
      waiting: this.records.length,
      info: "",
      settled: false,
      resolve,
      reject,
    };
    this.latestLoad = load;
    this.sceneTexts.set(sceneId, sceneJson);
    for (const slot of this.records) {
      this.post(
        slot,
        { type: "load", sceneId, sceneJson },
        { kind: "load", sceneId, load },
        this.deadlines.load,
      );
    }
    return promise;
  }

  /** True when every worker has scene `sceneId` loaded and no other load is on its way to it. */
  hasScene(sceneId: number): boolean {
    return this.records.every(
      (s) => s.loadedScene === sceneId && !s.queue.some((p) => p.job.kind === "load"),
    );
  }

  /**
   * Posts a `type` request to worker `slot`; resolves with `read` of its reply, or rejects with the
   * worker's error text, or when the worker overran `deadlineMs` (default the pool's request
   * deadline) or died on it.
   */
  request<T extends RequestType, V>(
    slot: number,
    type: T,
    fields: RequestFields<T>,
    read: (reply: RequestReply<T>) => V,
    deadlineMs = this.deadlines.request,
  ): Promise<V> {
    if (this.deadReason !== null) return Promise.reject(new Error(this.deadReason));
    const record = this.records[slot];
    if (!record) return Promise.reject(new Error(`there is no worker ${slot}`));
    const { requestId, pending, promise } = this.requests.open(record, type, read);
    const msg = { ...fields, type, requestId } as unknown as ToWorker;
    this.post(record, msg, { kind: "request", requestId, pending }, deadlineMs);
    return promise;
  }

  /**
   * Stops waiting for every request in flight: each rejects with `reason` now. One still running
   * after the grace period gets its worker replaced (so what is posted next does not wait for it).
   */
  abandonRequests(reason: string): void {
    if (this.requests.abandonAll(reason)) this.staled();
  }

  /**
   * Stops every worker. Runs are cancelled without callbacks and requests reject with `reason`;
   * loads in flight stay unsettled (whoever terminates a pool has stopped waiting on it).
   */
  terminate(reason: string): void {
    if (this.deadReason !== null) return;
    this.deadReason = reason;
    for (const lane of this.lanes.values()) lane.cancel();
    for (const slot of this.records) this.retire(slot);
    this.requests.abandonAll(reason);
  }

  private attach(slot: SlotRecord): void {
    const worker = slot.worker;
    // Events of a worker that was replaced are ignored (a real one sends none after terminate()).
    worker.onmessage = (ev) => {
      if (slot.worker === worker) this.onMessage(slot, ev.data);
    };
    worker.onerror = (ev) => {
      if (slot.worker === worker) this.broken(slot, ev.message || this.startError);
    };
  }

  /** Stops a slot's worker for good: no timer, no events, nothing queued. */
  private retire(slot: SlotRecord): void {
    clearTimeout(slot.timer);
    slot.timer = undefined;
    slot.worker.onmessage = null;
    slot.worker.onerror = null;
    slot.worker.terminate();
    slot.queue.length = 0;
  }

  private post(slot: SlotRecord, msg: ToWorker, job: Job, budget: number): void {
    if (this.deadReason !== null) return;
    slot.queue.push({ job, msg, budget, startedAt: 0, staleAt: null });
    if (slot.queue.length === 1) this.begin(slot);
    slot.worker.postMessage(msg);
  }

  /** The oldest message of `slot` is the one its worker works on from now: its deadline runs. */
  private begin(slot: SlotRecord): void {
    const head = slot.queue[0];
    if (head) head.startedAt = this.clock();
    this.arm(slot);
  }

  private isStale(p: Posted): boolean {
    const job = p.job;
    if (job.kind === "tile") return job.lane.isStale(job);
    if (job.kind === "request") return job.pending.abandoned;
    return false;
  }

  /** When the worker running `p` is replaced, clock ms. */
  private deadlineOf(p: Posted): number {
    const at = p.startedAt + p.budget;
    if (p.staleAt === null) return at;
    return Math.min(at, Math.max(p.startedAt, p.staleAt) + this.deadlines.grace);
  }

  private arm(slot: SlotRecord): void {
    clearTimeout(slot.timer);
    slot.timer = undefined;
    const head = slot.queue[0];
    if (!head || this.deadReason !== null) return;
    const wait = Math.max(0, this.deadlineOf(head) - this.clock());
    slot.timer = setTimeout(() => this.expired(slot, head), wait);
  }

  /** Marks what was just cancelled or abandoned, and moves its workers' deadlines in to the grace. */
  private staled(): void {
    if (this.deadReason !== null) return;
    const now = this.clock();
    for (const slot of this.records) {
      let changed = false;
      for (const p of slot.queue) {
        if (p.staleAt === null && this.isStale(p)) {
          p.staleAt = now;
          changed = true;
        }
      }
      if (changed) this.arm(slot);
    }
  }

  private expired(slot: SlotRecord, head: Posted): void {
    slot.timer = undefined;
    if (slot.queue[0] !== head || this.deadReason !== null) return;
    if (head.staleAt !== null) {
      // A cancelled tile or abandoned request past its grace: nobody is at fault, nobody is told.
      // Without a factory there is no fresh worker to take over, so it is left to finish.
      if (this.make) this.replace(slot, null, "", false);
      return;
    }
    this.replace(
      slot,
      head,
      `it did not answer within ${seconds(head.budget)} (it ran that long, or stopped without a word)`,
      true,
      true,
    );
  }

  /** A worker trapped, or raised an error event: the message it was running is at fault. */
  private broken(slot: SlotRecord, reason: string): void {
    if (this.deadReason !== null) return;
    // One that never started is not blamed on its first message (that is re-posted to the next).
    this.replace(slot, slot.alive ? (slot.queue[0] ?? null) : null, reason, true);
  }

  /**
   * Terminates the worker of `slot` and starts a fresh one from the factory. `culprit`: the message
   * the old worker died of (`reason` says how), or null when it was only abandoned or never started.
   */
  private replace(
    slot: SlotRecord,
    culprit: Posted | null,
    reason: string,
    death: boolean,
    overran = false,
  ): void {
    const deaths = death ? slot.deaths + 1 : slot.deaths;
    if (!this.make) {
      this.giveUp(reason || this.startError);
      return;
    }
    if (deaths >= SLOT_DEATH_LIMIT) {
      this.giveUp(`a tracer worker failed ${deaths} times in a row (${reason || this.startError})`);
      return;
    }
    let fresh: WorkerLike;
    try {
      fresh = this.make();
    } catch (e) {
      this.giveUp(`could not start a tracer worker: ${(e as Error).message ?? String(e)}`);
      return;
    }
    const queue = slot.queue.splice(0);
    const hadScene = slot.loadedScene;
    this.retire(slot);
    slot.deaths = deaths;
    slot.restarts += 1;
    slot.alive = false;
    slot.loadedScene = -1;
    slot.build = undefined;
    slot.worker = fresh;
    this.attach(slot);

    // The fresh worker gets, in their order, the loads and requests queued behind, after the old
    // worker's scene when something before the first load needs it (or nothing loads another).
    const again = queue.filter(
      (p) =>
        (p.job.kind === "load" && !(p === culprit && p.job.load)) ||
        (p.job.kind === "request" && p !== culprit && !p.job.pending.abandoned),
    );
    const text = this.sceneTexts.get(hadScene);
    if (again[0]?.job.kind !== "load" && hadScene >= 0 && text !== undefined) {
      const msg: ToWorker = { type: "load", sceneId: hadScene, sceneJson: text };
      this.post(slot, msg, { kind: "load", sceneId: hadScene, load: null }, this.deadlines.load);
    }
    for (const p of again) this.post(slot, p.msg, p.job, p.budget);
    for (const p of queue) {
      if (p.job.kind === "tile" && p !== culprit) p.job.lane.requeue(p.job);
    }

    const job = culprit?.job;
    if (job?.kind === "load" && job.load) {
      this.settleLoad(
        job.load,
        new Error(`The scene could not be loaded: ${reason}, so its worker was replaced.`),
      );
    } else if (job?.kind === "tile") {
      job.lane.killed(job, reason, overran);
    } else if (job?.kind === "request") {
      this.requests.fail(job.requestId, job.pending, reason);
    }
    this.pruneTexts();
    this.dispatch();
  }

  /** No fresh worker helps: everything waiting fails with `reason` and the pool stops. */
  private giveUp(reason: string): void {
    for (const lane of this.lanes.values()) lane.fail(reason);
    for (const slot of this.records) {
      for (const p of slot.queue)
        if (p.job.kind === "load" && p.job.load) this.settleLoad(p.job.load, new Error(reason));
    }
    this.terminate(reason);
  }

  /** Forgets scene texts no worker holds or is loading. */
  private pruneTexts(): void {
    const used = new Set<number>();
    for (const slot of this.records) {
      used.add(slot.loadedScene);
      for (const p of slot.queue) if (p.job.kind === "load") used.add(p.job.sceneId);
    }
    for (const id of this.sceneTexts.keys()) if (!used.has(id)) this.sceneTexts.delete(id);
  }

  private dispatch(): void {
    for (const lane of this.lanes.values()) lane.dispatch();
  }

  private settleLoad(load: Load, outcome: Error | string): void {
    if (load.settled) return;
    if (outcome instanceof Error) {
      load.settled = true;
      load.reject(outcome);
      return;
    }
    load.info = outcome;
    load.waiting -= 1;
    if (load.waiting > 0) return;
    load.settled = true;
    load.resolve(load.info);
  }

  /** Takes the posted message `match` finds off the slot's queue; its successor starts now. */
  private take(slot: SlotRecord, match: (job: Job) => boolean): Posted | null {
    const at = slot.queue.findIndex((p) => match(p.job));
    if (at < 0) return null;
    const [p] = slot.queue.splice(at, 1);
    if (at === 0) this.begin(slot);
    return p ?? null;
  }

  private onMessage(slot: SlotRecord, msg: FromWorker): void {
    if (msg.type === "fatal") {
      this.broken(slot, msg.error);
      return;
    }
    slot.alive = true;
    if (msg.type === "ready") {
      slot.build = msg.build;
      return;
    }
    slot.deaths = 0;
    switch (msg.type) {
      case "loaded":
      case "load-error": {
        const p = this.take(slot, (j) => j.kind === "load" && j.sceneId === msg.sceneId);
        // A failed load leaves the worker's previous scene in place.
        if (msg.type === "loaded") slot.loadedScene = msg.sceneId;
        if (p?.job.kind === "load" && p.job.load)
          this.settleLoad(p.job.load, msg.type === "loaded" ? msg.info : new Error(msg.error));
        this.pruneTexts();
        // A slot that was replaced during a run gets its tiles once it has the scene.
        this.dispatch();
        return;
      }
      case "tile":
      case "tile-error":
      case "mask-tile":
      case "mask-error":
      case "stats-tile":
      case "stats-error": {
        const kind: TileKind =
          msg.type === "tile" || msg.type === "tile-error"
            ? "tile"
            : msg.type === "mask-tile" || msg.type === "mask-error"
              ? "mask-tile"
              : "stats-tile";
        const lane = this.lanes.get(kind);
        const p = this.take(
          slot,
          (j) =>
            j.kind === "tile" &&
            j.lane === lane &&
            j.generation === msg.generation &&
            j.tile.index === msg.tile.index,
        );
        if (lane && p?.job.kind === "tile")
          lane.receive(slot.index, p.job, msg as TileReply<TileKind> | TileFailure);
        this.dispatch();
        return;
      }
      case "trace":
      case "info":
      case "sweep-render":
      case "request-error": {
        const p = this.take(slot, (j) => j.kind === "request" && j.requestId === msg.requestId);
        this.requests.answer(msg, p?.job.kind === "request" ? p.job.pending : null);
        // A worker without requests may take tiles again (LabPool keeps mask tiles off busy ones).
        this.dispatch();
        return;
      }
    }
  }
}
