// A lane of tile messages over a pool's worker slots (WorkerPool.lane makes them): one run at a
// time, its tiles handed out so that every worker holds up to `depth`, a new run or a cancel bumping
// the generation so that an older run's tiles are dropped when they return, and what happens to a
// tile whose worker died of it (retried, split, or the run failed). The pool owns the workers, their
// deadlines and their replacement; a lane only sees the slots' queues and posts through its host.
import type { FromWorker, ToWorker } from "./protocol";
import { quarters, type Tile, TileScheduler } from "./tiles";

/** The tile messages a lane posts: an image tile, an epsilon-lab mask tile, a statistics tile. */
export type TileKind = "tile" | "mask-tile" | "stats-tile";
interface TileReplies {
  tile: Extract<FromWorker, { type: "tile" }>;
  "mask-tile": Extract<FromWorker, { type: "mask-tile" }>;
  "stats-tile": Extract<FromWorker, { type: "stats-tile" }>;
}
/** A worker's result for a tile message of kind K. */
export type TileReply<K extends TileKind> = TileReplies[K];
/** A worker's failure reply to a tile message of any kind. */
export type TileFailure = Extract<FromWorker, { type: "tile-error" | "mask-error" | "stats-error" }>;

/** A tile that stops this many workers (traps or overruns) fails its run instead of being retried. */
export const TILE_KILL_LIMIT = 2;
/**
 * A tile that overruns its deadline is retried as its four quarters (each with the whole deadline)
 * instead of whole, once: a costly but finite tile then finishes on a machine a few times slower
 * than the one the deadline was set on (a phone, a loaded laptop). A quarter that overruns counts
 * as a kill, so a tile that hangs still fails its run after three overruns.
 */
export const SPLIT_ON_OVERRUN = true;

/** What the pool knows about one worker (read-only to the pool's users). */
export interface Slot {
  readonly index: number;
  /** Requests posted to this worker and not answered yet. */
  readonly requests: number;
  /** The scene id this worker last reported loaded; -1 before its first. */
  readonly loadedScene: number;
  /** The wasm build the worker reported when it started; undefined until then. */
  readonly build?: "simd" | "plain";
  /** How many times this slot's worker has been replaced. */
  readonly restarts: number;
}

/** A tile message of a lane, as the pool keeps it with the message it posted. */
export interface TileEntry {
  kind: "tile";
  lane: TileLane<TileKind>;
  generation: number;
  tile: Tile;
}

/** A worker as a lane sees it: its slot, and the jobs of the messages it holds (oldest first). */
export interface LaneSlot extends Slot {
  readonly queue: readonly { readonly job: { readonly kind: string; readonly lane?: unknown } }[];
}

/** What a lane needs of its pool. */
export interface LaneHost {
  readonly slots: readonly LaneSlot[];
  readonly tileDeadline: number;
  post(slot: LaneSlot, msg: ToWorker, job: TileEntry, budget: number): void;
  /** Some posted messages are no longer wanted: their workers get the grace period. */
  staled(): void;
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
  /** A tile failed or stopped two workers; the run is cancelled before this is called. */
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
  /** The deadline of one of this lane's tiles, ms; default the pool's `tile` deadline. */
  deadlineMs?: number;
}

const tileText = (t: Tile) => `the tile at ${t.x},${t.y} (${t.w}×${t.h} pixels)`;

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
  private readonly deadlineMs: number;
  /** Workers each tile of the current run has stopped, by tile index. */
  private readonly kills = new Map<number, number>();
  /** Indices of the current run's tiles that are quarters of an overrun tile (not split again). */
  private readonly splitParts = new Set<number>();

  constructor(
    private readonly host: LaneHost,
    readonly kind: K,
    opts: LaneOptions,
  ) {
    this.depth = Math.max(1, Math.floor(opts.depth ?? 1));
    this.accepts = opts.accepts ?? (() => true);
    this.deadlineMs = opts.deadlineMs ?? host.tileDeadline;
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
    this.kills.clear();
    this.splitParts.clear();
    const run = { job, handlers };
    this.run = run;
    this.host.staled();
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

  /**
   * Cancels the run in flight: no more of its tiles are posted, and none of its callbacks run. Its
   * tiles still running get the pool's grace period, then their workers are replaced.
   */
  cancel(): void {
    this.scheduler.cancel();
    this.kills.clear();
    this.splitParts.clear();
    this.run = null;
    this.host.staled();
  }

  /** Tiles of this lane (of any generation) that worker `slot` holds. */
  held(slot: Slot): number {
    const record = this.host.slots[slot.index];
    if (!record) return 0;
    let n = 0;
    for (const p of record.queue) if (p.job.kind === "tile" && p.job.lane === this) n++;
    return n;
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
        // "tile", "mask-tile" and "stats-tile" messages have the same fields.
        const msg = { type: this.kind, generation: a.generation, sceneId, options, camera, tile: a.tile };
        const job: TileEntry = { kind: "tile", lane: this as TileLane<TileKind>, ...a };
        this.host.post(slot, msg as ToWorker, job, this.deadlineMs);
      }
    }
  }

  /** Whether a posted tile belongs to a cancelled or replaced run. */
  isStale(job: TileEntry): boolean {
    return job.generation !== this.scheduler.generation;
  }

  /** Worker `slot`'s answer to one of this lane's tile messages (the pool routes it here by kind). */
  receive(slot: number, job: TileEntry, msg: TileReply<K> | TileFailure): void {
    const run = this.run;
    if (!run) return;
    if (msg.type === "tile-error" || msg.type === "mask-error" || msg.type === "stats-error") {
      // Any failed tile of this lane ends the current run, even one left from an older run, so that
      // no error is silently dropped.
      this.cancel();
      run.handlers.error(msg.error);
      return;
    }
    if (!this.scheduler.complete(job.generation, job.tile.index)) return;
    run.handlers.tile(msg as TileReply<K>, slot);
    if (this.run !== run) return;
    const p = this.scheduler.progress;
    run.handlers.progress?.(p.done, p.total);
    if (this.run !== run || !this.scheduler.finished) return;
    this.run = null;
    run.handlers.done();
  }

  /** The worker holding this tile was replaced, not because of it: the tile is handed out again. */
  requeue(job: TileEntry): void {
    if (this.run) this.scheduler.requeue(job.generation, job.tile);
  }

  /**
   * The worker running this tile died of it (`reason`: it overran, trapped or crashed): handed out
   * again — as its quarters when it `overran` and is not itself a quarter (SPLIT_ON_OVERRUN) —,
   * unless it has now stopped TILE_KILL_LIMIT workers, which fails the run.
   */
  killed(job: TileEntry, reason: string, overran = false): void {
    const run = this.run;
    if (!run || this.isStale(job)) return;
    const t = job.tile;
    if (overran && SPLIT_ON_OVERRUN && !this.splitParts.has(t.index) && t.w * t.h > 1) {
      const parts = this.scheduler.split(job.generation, t, quarters(t));
      if (parts) {
        for (const p of parts) this.splitParts.add(p.index);
        const p = this.scheduler.progress;
        run.handlers.progress?.(p.done, p.total);
        return;
      }
    }
    const kills = (this.kills.get(job.tile.index) ?? 0) + 1;
    this.kills.set(job.tile.index, kills);
    if (kills < TILE_KILL_LIMIT) {
      this.scheduler.requeue(job.generation, job.tile);
      return;
    }
    this.fail(
      `${tileText(job.tile)} stopped ${kills} tracer workers in a row (last: ${reason}), so the render was ` +
        "stopped. The scene may be too costly at these settings: try a lower max_depth, a higher min_contribution, " +
        "or a lower render.max_rays_per_pixel in the scene (each pixel's ray budget).",
    );
  }

  /** A worker broke (called by the pool): the run in flight, if any, ends with `message`. */
  fail(message: string): void {
    const run = this.run;
    if (!run) return;
    this.cancel();
    run.handlers.error(message);
  }
}
