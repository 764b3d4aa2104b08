// The one mechanism behind every pool of tracer workers: the image's RenderPool, the click and
// inspection tracer (a RenderPool of one worker) and the labs' LabPool. One slot per worker; a scene
// loaded into every worker by its scene id; tile lanes, each a TileScheduler whose generation cancels
// a run (tiles of an older generation are dropped when they come back); request/response calls by
// request id; and one place where a broken worker's error reaches everything waiting on the pool.
//
// Workers answer messages in order, one reply each (protocol.ts), so a reply is matched to what was
// posted by its ids alone. Error texts from workers are the core's, passed on untouched.
import type { FromWorker, ToWorker, WorkerLike } from "./protocol";
import { type Tile, TileScheduler } from "./tiles";

/** The tile messages a lane posts: an image tile, or an epsilon-lab mask tile. */
export type TileKind = "tile" | "mask-tile";
interface TileReplies {
  tile: Extract<FromWorker, { type: "tile" }>;
  "mask-tile": Extract<FromWorker, { type: "mask-tile" }>;
}
/** A worker's result for a tile message of kind K. */
export type TileReply<K extends TileKind> = TileReplies[K];
type TileFailure = Extract<FromWorker, { type: "tile-error" | "mask-error" }>;

/** The request/response messages; each is answered by a reply of the same type or a request-error. */
export type RequestType = "trace" | "info" | "sweep-render";
export type RequestReply<T extends RequestType = RequestType> = Extract<FromWorker, { type: T }>;
/** The fields of a request message besides its type and the request id the pool adds. */
export type RequestFields<T extends RequestType> = Omit<Extract<ToWorker, { type: T }>, "type" | "requestId">;

/** What the pool knows about one worker (read-only to the pool's users). */
export interface Slot {
  readonly index: number;
  /** Requests posted to this worker and not answered yet. */
  readonly requests: number;
  /** The scene id this worker last reported loaded; -1 before its first. */
  readonly loadedScene: number;
  /** The wasm build the worker reported when it started; undefined until then. */
  readonly build?: "simd" | "plain";
}

interface SlotRecord extends Slot {
  readonly worker: WorkerLike;
  /**
   * Tile messages posted to this worker and not answered yet, oldest first. A cancelled run's tiles
   * stay here until they come back: the worker renders them anyway, so they still occupy it.
   */
  readonly inFlight: { lane: TileLane<TileKind>; generation: number; tile: Tile }[];
  /** Loads posted to this worker and not answered yet, oldest first (the order it answers them). */
  readonly loads: Load[];
  requests: number;
  loadedScene: number;
  build?: "simd" | "plain";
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

interface Pending {
  slot: SlotRecord;
  type: RequestType;
  resolve(reply: FromWorker): void;
  reject(e: Error): void;
}

/** What a lane needs of its pool. */
interface LaneHost {
  readonly slots: readonly SlotRecord[];
  post(slot: SlotRecord, msg: ToWorker): void;
}

/** One run of a lane: its tiles, and the fields every one of its tile messages carries. */
export interface TileJob {
  sceneId: number;
  options: string;
  /** A camera JSON, or null for the scene's own camera. */
  camera: string | null;
  tiles: Tile[];
}

export interface TileRunHandlers<K extends TileKind> {
  /** A tile of this run came back from worker `slot` (never a stale or repeated one). */
  tile(reply: TileReply<K>, slot: number): void;
  /** Tiles back / tiles in the run: once when the run starts, then after every tile(). */
  progress?(done: number, total: number): void;
  /** Every tile is back. The run is over before this is called, so done() may start the next one. */
  done(): void;
  /** A tile failed or a worker broke; the run is cancelled before this is called. */
  error(message: string): void;
}

export interface LaneOptions {
  /**
   * Tiles of this lane one worker may hold at once (default 1). With 2, a worker has its next tile
   * when it finishes one, so it never idles while its result travels to the page and back; a
   * cancelled run then wastes up to that many tiles per worker.
   */
  depth?: number;
  /** Whether a worker may take this lane's next tile now, besides having room; default always. */
  accepts?(slot: Slot): boolean;
}

/**
 * A queue of tile messages of one kind, handed out over the pool's workers: one run at a time, a new
 * run (or cancel) bumping the generation so that the old run's tiles are dropped when they return.
 * Made by WorkerPool.lane.
 */
export class TileLane<K extends TileKind> {
  private readonly scheduler = new TileScheduler();
  private run: { job: TileJob; handlers: TileRunHandlers<K> } | null = null;
  private readonly depth: number;
  private readonly accepts: (slot: Slot) => boolean;

  constructor(
    private readonly host: LaneHost,
    readonly kind: K,
    opts: LaneOptions,
  ) {
    this.depth = Math.max(1, Math.floor(opts.depth ?? 1));
    this.accepts = opts.accepts ?? (() => true);
  }

  /** The current run's generation (the last one started or cancelled). */
  get generation(): number {
    return this.scheduler.generation;
  }

  /** True while a run has tiles out or queued. */
  get active(): boolean {
    return this.run !== null;
  }

  /** Starts a run, cancelling the one in flight; returns its generation. */
  start(job: TileJob, handlers: TileRunHandlers<K>): number {
    const generation = this.scheduler.start(job.tiles);
    const run = { job, handlers };
    this.run = run;
    handlers.progress?.(0, job.tiles.length);
    if (this.run !== run) return generation;
    if (job.tiles.length === 0) {
      this.run = null;
      handlers.done();
      return generation;
    }
    this.dispatch();
    return generation;
  }

  /** Cancels the run in flight: no more of its tiles are posted, and none of its callbacks run. */
  cancel(): void {
    this.scheduler.cancel();
    this.run = null;
  }

  /** Tiles of this lane (of any generation) that worker `slot` holds. */
  held(slot: Slot): number {
    const record = this.host.slots[slot.index];
    return record ? record.inFlight.filter((e) => e.lane === this).length : 0;
  }

  /**
   * Posts tiles until every accepting worker holds `depth`: one each first, then two each, … (so the
   * first tiles spread over all). Also called by the pool whenever a worker may have room again.
   */
  dispatch(): void {
    const run = this.run;
    if (!run) return;
    const { sceneId, options, camera } = run.job;
    for (let level = 1; level <= this.depth; level++) {
      for (const slot of this.host.slots) {
        if (this.held(slot) >= level || !this.accepts(slot)) continue;
        const a = this.scheduler.next();
        if (!a) return;
        slot.inFlight.push({ lane: this as TileLane<TileKind>, ...a });
        // "tile" and "mask-tile" messages have the same fields.
        const msg = { type: this.kind, generation: a.generation, sceneId, options, camera, tile: a.tile };
        this.host.post(slot, msg as ToWorker);
      }
    }
  }

  /** A worker's answer to one of this lane's tile messages (the pool routes it here by kind). */
  receive(slot: SlotRecord, msg: TileReply<K> | TileFailure): void {
    const at = slot.inFlight.findIndex(
      (e) => e.lane === this && e.generation === msg.generation && e.tile.index === msg.tile.index,
    );
    if (at < 0) return;
    slot.inFlight.splice(at, 1);
    const run = this.run;
    if (!run) return;
    if (msg.type === "tile-error" || msg.type === "mask-error") {
      // Any failed tile of this lane ends the current run, even one left from an older run, so that
      // no error is silently dropped.
      this.cancel();
      run.handlers.error(msg.error);
      return;
    }
    if (!this.scheduler.complete(msg.generation, msg.tile.index)) return;
    run.handlers.tile(msg as TileReply<K>, slot.index);
    if (this.run !== run) return;
    const p = this.scheduler.progress;
    run.handlers.progress?.(p.done, p.total);
    if (this.run !== run || !this.scheduler.finished) return;
    this.run = null;
    run.handlers.done();
  }

  /** A worker broke (called by the pool): the run in flight, if any, ends with `message`. */
  fail(message: string): void {
    const run = this.run;
    if (!run) return;
    this.cancel();
    run.handlers.error(message);
  }
}

export interface WorkerPoolOptions {
  /** Names the pool in the error thrown for an empty worker list. */
  name: string;
  /** The error reported when a worker fails to start and its error event has no message. */
  startError: string;
}

export class WorkerPool {
  private readonly records: SlotRecord[];
  private readonly lanes = new Map<TileKind, TileLane<TileKind>>();
  private readonly pending = new Map<number, Pending>();
  private nextRequest = 1;
  private latestLoad: Load | null = null;
  /** Set by terminate(): nothing is posted any more, and new calls reject with this text. */
  private deadReason: string | null = null;

  constructor(workers: WorkerLike[], opts: WorkerPoolOptions) {
    if (workers.length === 0) throw new Error(`${opts.name} needs at least one worker`);
    this.records = workers.map((worker, index) => ({
      index,
      worker,
      inFlight: [],
      loads: [],
      requests: 0,
      loadedScene: -1,
    }));
    for (const slot of this.records) {
      slot.worker.onmessage = (ev) => this.onMessage(slot, ev.data);
      slot.worker.onerror = (ev) => this.fail(ev.message || opts.startError);
    }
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
    const host: LaneHost = { slots: this.records, post: (slot, msg) => this.post(slot, msg) };
    const lane = new TileLane(host, kind, opts);
    this.lanes.set(kind, lane as TileLane<TileKind>);
    return lane;
  }

  /**
   * Loads a scene into every worker. Resolves with its scene_info JSON when every worker has it;
   * rejects with the first worker's error text. Precondition: a scene id names one scene text, so a
   * call for the scene that is already the latest load in flight shares that load.
   */
  load(sceneId: number, sceneJson: string): Promise<string> {
    if (this.deadReason !== null) return Promise.reject(new Error(this.deadReason));
    const latest = this.latestLoad;
    if (latest && !latest.settled && latest.sceneId === sceneId) return latest.promise;
    let resolve: (info: string) => void = () => {};
    let reject: (e: Error) => void = () => {};
    const promise = new Promise<string>((res, rej) => {
      resolve = res;
      reject = rej;
    });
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
    for (const slot of this.records) {
      slot.loads.push(load);
      this.post(slot, { type: "load", sceneId, sceneJson });
    }
    return promise;
  }

  /** True when every worker has scene `sceneId` loaded and no other load is on its way to it. */
  hasScene(sceneId: number): boolean {
    return this.records.every((s) => s.loads.length === 0 && s.loadedScene === sceneId);
  }

  /**
   * Posts a `type` request to worker `slot`; resolves with `read` of its reply, or rejects with the
   * worker's error text.
   */
  request<T extends RequestType, V>(
    slot: number,
    type: T,
    fields: RequestFields<T>,
    read: (reply: RequestReply<T>) => V,
  ): Promise<V> {
    if (this.deadReason !== null) return Promise.reject(new Error(this.deadReason));
    const record = this.records[slot];
    if (!record) return Promise.reject(new Error(`there is no worker ${slot}`));
    const requestId = this.nextRequest++;
    return new Promise<V>((resolve, reject) => {
      record.requests += 1;
      this.pending.set(requestId, {
        slot: record,
        type,
        resolve: (reply) => resolve(read(reply as RequestReply<T>)),
        reject,
      });
      this.post(record, { ...fields, type, requestId } as unknown as ToWorker);
    });
  }

  /**
   * A worker broke (or failed to start): every lane's run, load and request waiting on the pool
   * ends with `message`.
   */
  fail(message: string): void {
    for (const lane of this.lanes.values()) lane.fail(message);
    for (const slot of this.records) {
      for (const load of slot.loads.splice(0)) this.settleLoad(load, new Error(message));
    }
    this.rejectPending(message);
  }

  /**
   * Stops every worker. Runs are cancelled without callbacks and requests reject with `reason`;
   * loads in flight stay unsettled (whoever terminates a pool has stopped waiting on it).
   */
  terminate(reason: string): void {
    for (const lane of this.lanes.values()) lane.cancel();
    this.deadReason = reason;
    for (const slot of this.records) slot.worker.terminate();
    this.rejectPending(reason);
  }

  private rejectPending(message: string): void {
    for (const [id, p] of this.pending) {
      this.pending.delete(id);
      p.slot.requests -= 1;
      p.reject(new Error(message));
    }
  }

  private post(slot: SlotRecord, msg: ToWorker): void {
    if (this.deadReason === null) slot.worker.postMessage(msg);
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

  private onMessage(slot: SlotRecord, msg: FromWorker): void {
    switch (msg.type) {
      case "ready":
        slot.build = msg.build;
        return;
      case "loaded":
      case "load-error": {
        // A failed load leaves the worker's previous scene in place.
        if (msg.type === "loaded") slot.loadedScene = msg.sceneId;
        const load = slot.loads[0];
        if (!load || load.sceneId !== msg.sceneId) return;
        slot.loads.shift();
        this.settleLoad(load, msg.type === "loaded" ? msg.info : new Error(msg.error));
        return;
      }
      case "tile":
      case "tile-error":
        this.lanes.get("tile")?.receive(slot, msg);
        this.dispatch();
        return;
      case "mask-tile":
      case "mask-error":
        this.lanes.get("mask-tile")?.receive(slot, msg);
        this.dispatch();
        return;
      case "trace":
      case "info":
      case "sweep-render":
      case "request-error": {
        const p = this.pending.get(msg.requestId);
        if (!p) return;
        this.pending.delete(msg.requestId);
        p.slot.requests -= 1;
        if (msg.type === "request-error") p.reject(new Error(msg.error));
        else if (msg.type !== p.type) p.reject(new Error(`a ${p.type} request got a ${msg.type} reply`));
        else p.resolve(msg);
        // A worker without requests may take tiles again (LabPool keeps mask tiles off busy ones).
        this.dispatch();
        return;
      }
      case "fatal":
        this.fail(msg.error);
        return;
    }
  }
}
