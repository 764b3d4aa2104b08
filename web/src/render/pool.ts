// The image's pool of tracer workers (also the click and inspection tracer, as a pool of one):
// renders tiles on a WorkerPool lane and answers request/response calls (trace a pixel, scene
// info). The main thread only posts messages and paints returned tiles. A worker that overruns a
// deadline or breaks is replaced by a fresh one from the factory (workerPool.ts).
import type { Tile } from "./tiles";
import { type Deadlines, type TileLane, WorkerPool, type WorkerSource } from "./workerPool";

export interface RenderJob {
  sceneId: number;
  options: string;
  camera: string | null;
  tiles: Tile[];
}

export interface RenderStats {
  generation: number;
  ms: number;
  rays: number;
  counts: [number, number, number, number];
  tiles: number;
  workers: number;
  /** Per worker, the milliseconds it spent tracing this frame's tiles (its own clock). */
  busyMs: number[];
  /** The wasm build the workers run: "simd", "plain", "mixed" or "unknown" (not reported yet). */
  build: string;
}

export interface RenderListener {
  tile(tile: Tile, rgba: Uint8ClampedArray): void;
  progress(done: number, total: number): void;
  done(stats: RenderStats): void;
  error(message: string): void;
}

/** A statistics render's listener (the whole-image views, views/). */
export interface StatsListener {
  /** `words`: STATS_WORDS words per pixel of the tile (views/stats.ts). */
  tile(tile: Tile, words: Uint32Array): void;
  progress(done: number, total: number): void;
  done(total: { ms: number; counts: [number, number, number, number] }): void;
  error(message: string): void;
}

export class RenderPool {
  private readonly workers: WorkerPool;
  private readonly lane: TileLane<"tile">;
  /** Statistics tiles for the whole-image views: one at a time per worker, after the image's. */
  private readonly statsLane: TileLane<"stats-tile">;
  private statsListener: StatsListener | null = null;
  private readonly now: () => number;

  /**
   * `inFlight`: tiles each worker may hold at once (default 1). With 2, a worker already has its
   * next tile when it finishes one, so it never idles while its result travels to the page and the
   * page answers (which matters when the page's thread is slow to run, e.g. on a busy 2-core
   * machine); a cancelled render then wastes up to that many tiles per worker.
   * `workers`: a factory (size and make), so broken workers can be replaced; a fixed array cannot.
   * `deadlines`: overrides of the pool's DEFAULT_DEADLINES, ms.
   */
  constructor(
    workers: WorkerSource,
    now: () => number = () => performance.now(),
    opts: { inFlight?: number; deadlines?: Partial<Deadlines> } = {},
  ) {
    this.workers = new WorkerPool(workers, {
      name: "RenderPool",
      startError: "worker failed to start",
      deadlines: opts.deadlines,
    });
    this.lane = this.workers.lane("tile", { depth: opts.inFlight ?? 1 });
    this.statsLane = this.workers.lane("stats-tile");
    this.now = now;
  }

  get size(): number {
    return this.workers.size;
  }

  get generation(): number {
    return this.lane.generation;
  }

  /** The wasm build the workers reported: "simd", "plain", "mixed" or "unknown". */
  get build(): string {
    return this.workers.build;
  }

  /** Workers replaced so far (they overran a deadline, trapped or were stuck on a cancelled tile). */
  get restarts(): number {
    return this.workers.restarts;
  }

  /** Loads a scene into every worker. Resolves with scene_info JSON, rejects with the core's error text. */
  load(sceneId: number, sceneJson: string): Promise<string> {
    return this.workers.load(sceneId, sceneJson);
  }

  /** Starts a render, cancelling the one in flight (its tiles are dropped when they come back). */
  render(job: RenderJob, listener: RenderListener): number {
    const startedAt = this.now();
    const counts: [number, number, number, number] = [0, 0, 0, 0];
    const busyMs = this.workers.slots.map(() => 0);
    return this.lane.start(job, {
      tile: (reply, slot) => {
        for (let k = 0; k < 4; k++) counts[k] = (counts[k] ?? 0) + (reply.counts[k] ?? 0);
        busyMs[slot] = (busyMs[slot] ?? 0) + reply.ms;
        listener.tile(reply.tile, new Uint8ClampedArray(reply.rgba));
      },
      progress: (done, total) => listener.progress(done, total),
      done: () =>
        listener.done({
          generation: this.lane.generation,
          ms: this.now() - startedAt,
          rays: counts[0] + counts[1] + counts[2] + counts[3],
          counts: [...counts],
          tiles: job.tiles.length,
          workers: this.workers.size,
          busyMs: [...busyMs],
          build: this.workers.build,
        }),
      error: (message) => listener.error(message),
    });
  }

  /**
   * Starts a statistics render of `job`'s tiles. The one in flight is cancelled and its listener
   * told so (error "cancelled"), so whoever waits on it never waits forever.
   */
  renderStats(job: RenderJob, listener: StatsListener): number {
    this.cancelStats();
    this.statsListener = listener;
    const startedAt = this.now();
    const counts: [number, number, number, number] = [0, 0, 0, 0];
    const finish = () => {
      if (this.statsListener === listener) this.statsListener = null;
    };
    return this.statsLane.start(job, {
      tile: (reply) => {
        for (let k = 0; k < 4; k++) counts[k] = (counts[k] ?? 0) + (reply.counts[k] ?? 0);
        listener.tile(reply.tile, new Uint32Array(reply.words));
      },
      progress: (done, total) => listener.progress(done, total),
      done: () => {
        finish();
        listener.done({ ms: this.now() - startedAt, counts: [...counts] });
      },
      error: (message) => {
        finish();
        listener.error(message);
      },
    });
  }

  /** Cancels the statistics render in flight (its tiles are dropped; its listener gets "cancelled"). */
  cancelStats(): void {
    this.statsLane.cancel();
    const l = this.statsListener;
    this.statsListener = null;
    l?.error("cancelled");
  }

  /**
   * Cancels the render in flight (nothing more is painted from it) and abandons the traces and info
   * requests in flight (they reject with "cancelled"). What is still running after the grace period
   * has its worker replaced, so the next scene or frame does not wait for it.
   */
  cancel(): void {
    this.lane.cancel();
    this.cancelStats();
    this.workers.abandonRequests("cancelled");
  }

  /** The ray tree JSON of pixel (x, y), traced by worker 0. */
  trace(sceneId: number, options: string, x: number, y: number): Promise<string> {
    return this.workers.request(0, "trace", { sceneId, options, x, y }, (r) => r.tree);
  }

  /** scene_info() JSON with `camera` set (null: the scene's own camera), from worker 0. */
  info(sceneId: number, camera: string | null): Promise<string> {
    return this.workers.request(0, "info", { sceneId, camera }, (r) => r.info);
  }

  terminate(): void {
    this.workers.terminate("worker pool terminated");
  }
}
