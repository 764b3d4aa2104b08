// A pool of tracer workers rendering tiles from a TileScheduler, plus request/response calls
// (trace a pixel, scene info). The main thread only posts messages and paints returned tiles.
import type { FromWorker, ToWorker, WorkerLike } from "./protocol";
import { type Tile, TileScheduler } from "./tiles";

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

interface Slot {
  worker: WorkerLike;
  /** Tiles posted to this worker and not back yet, oldest first (the worker renders in order). */
  inFlight: { generation: number; tile: Tile }[];
  loadedScene: number;
  build?: "simd" | "plain";
}

interface Pending {
  resolve(value: string): void;
  reject(error: Error): void;
}

export class RenderPool {
  private readonly slots: Slot[];
  private readonly scheduler = new TileScheduler();
  private job: RenderJob | null = null;
  private listener: RenderListener | null = null;
  private startedAt = 0;
  private counts: [number, number, number, number] = [0, 0, 0, 0];
  private busyMs: number[] = [];
  private readonly pending = new Map<number, Pending>();
  private readonly loads = new Map<
    number,
    { waiting: Set<number>; resolve: (info: string) => void; reject: (e: Error) => void; info: string }
  >();
  private nextRequest = 1;
  private readonly now: () => number;
  private readonly depth: number;

  /**
   * `inFlight`: tiles each worker may hold at once (default 1). With 2, a worker already has its
   * next tile when it finishes one, so it never idles while its result travels to the page and the
   * page answers (which matters when the page's thread is slow to run, e.g. on a busy 2-core
   * machine); a cancelled render then wastes up to that many tiles per worker.
   */
  constructor(
    workers: WorkerLike[],
    now: () => number = () => performance.now(),
    opts: { inFlight?: number } = {},
  ) {
    if (workers.length === 0) throw new Error("RenderPool needs at least one worker");
    this.now = now;
    this.depth = Math.max(1, Math.floor(opts.inFlight ?? 1));
    this.slots = workers.map((worker) => ({ worker, inFlight: [], loadedScene: -1 }));
    this.slots.forEach((slot, i) => {
      slot.worker.onmessage = (ev) => this.onMessage(i, ev.data);
      slot.worker.onerror = (ev) => this.onWorkerError(i, ev.message || "worker failed to start");
    });
  }

  get size(): number {
    return this.slots.length;
  }

  get generation(): number {
    return this.scheduler.generation;
  }

  /** The wasm build the workers reported: "simd", "plain", "mixed" or "unknown". */
  get build(): string {
    const builds = new Set(this.slots.map((s) => s.build ?? "unknown"));
    return builds.size === 1 ? ([...builds][0] ?? "unknown") : "mixed";
  }

  /** Loads a scene into every worker. Resolves with scene_info JSON, rejects with the core's error text. */
  load(sceneId: number, sceneJson: string): Promise<string> {
    return new Promise((resolve, reject) => {
      const waiting = new Set(this.slots.map((_, i) => i));
      this.loads.set(sceneId, { waiting, resolve, reject, info: "" });
      for (const slot of this.slots) this.post(slot, { type: "load", sceneId, sceneJson });
    });
  }

  /** Starts a render, cancelling the one in flight (its tiles are dropped when they come back). */
  render(job: RenderJob, listener: RenderListener): number {
    const generation = this.scheduler.start(job.tiles);
    this.job = job;
    this.listener = listener;
    this.startedAt = this.now();
    this.counts = [0, 0, 0, 0];
    this.busyMs = this.slots.map(() => 0);
    listener.progress(0, job.tiles.length);
    if (job.tiles.length === 0) {
      this.finish();
      return generation;
    }
    this.dispatch();
    return generation;
  }

  /** Cancels the render in flight; nothing more is painted from it. */
  cancel(): void {
    this.scheduler.cancel();
    this.job = null;
    this.listener = null;
  }

  /** The ray tree JSON of pixel (x, y), traced by worker 0. */
  trace(sceneId: number, options: string, x: number, y: number): Promise<string> {
    return this.request((requestId) => ({ type: "trace", requestId, sceneId, options, x, y }));
  }

  /** scene_info() JSON with `camera` set (null: the scene's own camera), from worker 0. */
  info(sceneId: number, camera: string | null): Promise<string> {
    return this.request((requestId) => ({ type: "info", requestId, sceneId, camera }));
  }

  terminate(): void {
    this.cancel();
    for (const slot of this.slots) slot.worker.terminate();
    for (const p of this.pending.values()) p.reject(new Error("worker pool terminated"));
    this.pending.clear();
  }

  private request(make: (requestId: number) => ToWorker): Promise<string> {
    const requestId = this.nextRequest++;
    return new Promise((resolve, reject) => {
      this.pending.set(requestId, { resolve, reject });
      const slot = this.slots[0];
      if (slot) this.post(slot, make(requestId));
    });
  }

  private post(slot: Slot, msg: ToWorker): void {
    slot.worker.postMessage(msg);
  }

  private dispatch(): void {
    const job = this.job;
    if (!job) return;
    // Fill every worker to one tile first, then to two, … (so the first tiles spread over all).
    for (let level = 1; level <= this.depth; level++) this.fill(job, level);
  }

  private fill(job: RenderJob, level: number): void {
    for (const slot of this.slots) {
      if (slot.inFlight.length >= level) continue;
      const a = this.scheduler.next();
      if (!a) return;
      slot.inFlight.push(a);
      this.post(slot, {
        type: "tile",
        generation: a.generation,
        sceneId: job.sceneId,
        options: job.options,
        camera: job.camera,
        tile: a.tile,
      });
    }
  }

  private finish(): void {
    const listener = this.listener;
    const job = this.job;
    if (!listener || !job) return;
    const counts = this.counts;
    // Cleared before the callback, so a listener may start the next render from done().
    this.job = null;
    this.listener = null;
    listener.done({
      generation: this.scheduler.generation,
      ms: this.now() - this.startedAt,
      rays: counts[0] + counts[1] + counts[2] + counts[3],
      counts: [...counts],
      tiles: job.tiles.length,
      workers: this.slots.length,
      busyMs: [...this.busyMs],
      build: this.build,
    });
  }

  private onMessage(index: number, msg: FromWorker): void {
    const slot = this.slots[index];
    if (!slot) return;
    switch (msg.type) {
      case "ready":
        slot.build = msg.build;
        return;
      case "loaded":
      case "load-error": {
        const load = this.loads.get(msg.sceneId);
        if (!load) return;
        if (msg.type === "load-error") {
          this.loads.delete(msg.sceneId);
          load.reject(new Error(msg.error));
          return;
        }
        slot.loadedScene = msg.sceneId;
        load.info = msg.info;
        load.waiting.delete(index);
        if (load.waiting.size === 0) {
          this.loads.delete(msg.sceneId);
          load.resolve(load.info);
        }
        return;
      }
      case "tile":
      case "tile-error": {
        const at = slot.inFlight.findIndex(
          (a) => a.generation === msg.generation && a.tile.index === msg.tile.index,
        );
        const busy = at >= 0 ? slot.inFlight.splice(at, 1)[0] : undefined;
        if (busy) {
          if (msg.type === "tile-error") {
            const listener = this.listener;
            this.cancel();
            listener?.error(msg.error);
            return;
          }
          if (this.scheduler.complete(msg.generation, msg.tile.index)) {
            this.counts = [
              this.counts[0] + msg.counts[0],
              this.counts[1] + msg.counts[1],
              this.counts[2] + msg.counts[2],
              this.counts[3] + msg.counts[3],
            ];
            this.busyMs[index] = (this.busyMs[index] ?? 0) + msg.ms;
            const listener = this.listener;
            listener?.tile(msg.tile, new Uint8ClampedArray(msg.rgba));
            const p = this.scheduler.progress;
            listener?.progress(p.done, p.total);
            if (this.scheduler.finished) this.finish();
          }
        }
        this.dispatch();
        return;
      }
      case "trace":
      case "info": {
        const p = this.pending.get(msg.requestId);
        if (!p) return;
        this.pending.delete(msg.requestId);
        p.resolve(msg.type === "trace" ? msg.tree : msg.info);
        return;
      }
      case "request-error": {
        const p = this.pending.get(msg.requestId);
        if (!p) return;
        this.pending.delete(msg.requestId);
        p.reject(new Error(msg.error));
        return;
      }
      case "fatal":
        this.onWorkerError(index, msg.error);
        return;
    }
  }

  private onWorkerError(_index: number, message: string): void {
    const listener = this.listener;
    this.cancel();
    listener?.error(message);
    for (const [id, load] of this.loads) {
      load.reject(new Error(message));
      this.loads.delete(id);
    }
    for (const [id, p] of this.pending) {
      p.reject(new Error(message));
      this.pending.delete(id);
    }
  }
}
