// Workers for the labs (epsilon lab highlight, speed-vs-error sweep), apart from the main render
// pool so neither waits for, nor cancels, the image or the inspector. Mask tiles come from a
// TileScheduler (cancelled by generation, like renders); sweep renders are request/response.
import type { FromWorker, ToWorker, WorkerLike } from "./protocol";
import { type Tile, TileScheduler } from "./tiles";

export interface MaskListener {
  tile(tile: Tile, rgba: Uint8ClampedArray<ArrayBuffer>, count: number): void;
  done(total: { count: number; ms: number }): void;
  error(message: string): void;
}

export interface SweepResult {
  rgba: Uint8Array;
  counts: [number, number, number, number];
  times: number[];
}

interface Slot {
  worker: WorkerLike;
  busy: { generation: number; tile: Tile } | null;
  /** A sweep request in flight on this worker. */
  request: number | null;
  /** A band of renderSplit in flight on this worker. */
  split?: {
    generation: number;
    done(r: { rgba: ArrayBuffer; counts: number[]; ms: number } | { error: string }): void;
  } | null;
}

export class LabPool {
  private readonly slots: Slot[];
  private readonly scheduler = new TileScheduler();
  private mask: { sceneId: number; options: string; camera: string | null; listener: MaskListener } | null =
    null;
  private maskCount = 0;
  private maskStart = 0;
  private loaded = -1;
  private loading: Promise<void> | null = null;
  private loadingId = -1;
  private readonly loads = new Map<number, { left: number; resolve(): void; reject(e: Error): void }>();
  private readonly pending = new Map<
    number,
    { slot: Slot; resolve(r: SweepResult): void; reject(e: Error): void }
  >();
  private nextRequest = 1;
  private dead = false;
  private splitReject: ((e: Error) => void) | null = null;

  constructor(workers: WorkerLike[]) {
    if (workers.length === 0) throw new Error("LabPool needs at least one worker");
    this.slots = workers.map((worker) => ({ worker, busy: null, request: null }));
    this.slots.forEach((slot) => {
      slot.worker.onmessage = (ev) => this.onMessage(slot, ev.data);
      slot.worker.onerror = (ev) => this.fail(ev.message || "a lab worker failed to start");
    });
  }

  get size(): number {
    return this.slots.length;
  }

  /** Loads the scene into every worker once per scene id (later calls with the same id share it). */
  ensureScene(sceneId: number, sceneJson: string): Promise<void> {
    if (this.loaded === sceneId) return Promise.resolve();
    if (this.loading && this.loadingId === sceneId) return this.loading;
    this.loadingId = sceneId;
    this.loading = new Promise<void>((resolve, reject) => {
      this.loads.set(sceneId, {
        left: this.slots.length,
        resolve: () => {
          this.loaded = sceneId;
          resolve();
        },
        reject,
      });
      for (const s of this.slots) this.post(s, { type: "load", sceneId, sceneJson });
    });
    return this.loading;
  }

  /** Starts a mask render of `tiles` (cancelling the one in flight). */
  renderMask(
    job: { sceneId: number; options: string; camera: string | null; tiles: Tile[] },
    listener: MaskListener,
  ): void {
    this.scheduler.start(job.tiles);
    this.mask = { sceneId: job.sceneId, options: job.options, camera: job.camera, listener };
    this.maskCount = 0;
    this.maskStart = performance.now();
    if (job.tiles.length === 0) {
      this.mask = null;
      listener.done({ count: 0, ms: 0 });
      return;
    }
    this.dispatch();
  }

  cancelMask(): void {
    this.scheduler.cancel();
    this.mask = null;
  }

  /** Renders the whole image once per run with `options` at `camera` on a free worker. */
  sweepRender(sceneId: number, options: string, camera: string, runs: number): Promise<SweepResult> {
    const slot = this.slots.find((s) => s.request === null && s.busy === null) ?? this.slots[0];
    if (!slot || this.dead) return Promise.reject(new Error("the lab workers are gone"));
    const requestId = this.nextRequest++;
    slot.request = requestId;
    return new Promise((resolve, reject) => {
      this.pending.set(requestId, { slot, resolve, reject });
      this.post(slot, { type: "sweep-render", requestId, sceneId, options, camera, runs });
    });
  }

  /**
   * Renders a whole image in row bands spread over every worker (the sweep's reference, which is
   * the slowest render by far). Resolves with the assembled RGBA, the summed counts and the summed
   * per-band times (the work of one worker, comparable with sweepRender's times).
   */
  renderSplit(
    sceneId: number,
    options: string,
    camera: string,
    width: number,
    height: number,
  ): Promise<{ rgba: Uint8Array; counts: [number, number, number, number]; ms: number }> {
    const bands = Math.min(height, this.slots.length * 4);
    const tiles: Tile[] = [];
    for (let i = 0; i < bands; i++) {
      const y0 = Math.floor((i * height) / bands);
      const y1 = Math.floor(((i + 1) * height) / bands);
      if (y1 > y0) tiles.push({ index: i, x: 0, y: y0, w: width, h: y1 - y0 });
    }
    const rgba = new Uint8Array(width * height * 4);
    const counts: [number, number, number, number] = [0, 0, 0, 0];
    let ms = 0;
    const generation = -this.nextRequest++;
    return new Promise((resolve, reject) => {
      let left = tiles.length;
      const queue = tiles.slice();
      const feed = (slot: Slot) => {
        const t = queue.shift();
        if (!t) return;
        slot.split = {
          generation,
          done: (r) => {
            slot.split = null;
            if ("error" in r) {
              queue.length = 0;
              reject(new Error(r.error));
              return;
            }
            rgba.set(new Uint8Array(r.rgba), t.y * width * 4);
            for (let k = 0; k < 4; k++) counts[k] = (counts[k] ?? 0) + (r.counts[k] ?? 0);
            ms += r.ms;
            left -= 1;
            if (left === 0) resolve({ rgba, counts, ms });
            else feed(slot);
          },
        };
        this.post(slot, { type: "tile", generation, sceneId, options, camera, tile: t });
      };
      this.splitReject = reject;
      for (const slot of this.slots) feed(slot);
    });
  }

  /** How many workers are free for a sweep render. */
  get freeForSweep(): number {
    return this.slots.filter((s) => s.request === null && s.busy === null).length;
  }

  terminate(): void {
    this.dead = true;
    this.cancelMask();
    for (const s of this.slots) s.worker.terminate();
    for (const p of this.pending.values()) p.reject(new Error("cancelled"));
    this.pending.clear();
    this.splitReject?.(new Error("cancelled"));
    this.splitReject = null;
  }

  private post(slot: Slot, msg: ToWorker, transfer: Transferable[] = []): void {
    if (!this.dead) slot.worker.postMessage(msg, transfer);
  }

  private dispatch(): void {
    const m = this.mask;
    if (!m) return;
    for (const slot of this.slots) {
      if (slot.busy || slot.request !== null) continue;
      const a = this.scheduler.next();
      if (!a) break;
      slot.busy = a;
      this.post(slot, {
        type: "mask-tile",
        generation: a.generation,
        sceneId: m.sceneId,
        options: m.options,
        camera: m.camera,
        tile: a.tile,
      });
    }
  }

  private onMessage(slot: Slot, msg: FromWorker): void {
    switch (msg.type) {
      case "loaded":
      case "load-error": {
        const l = this.loads.get(msg.sceneId);
        if (!l) return;
        if (msg.type === "load-error") {
          this.loads.delete(msg.sceneId);
          if (this.loadingId === msg.sceneId) this.loading = null;
          l.reject(new Error(msg.error));
          return;
        }
        l.left -= 1;
        if (l.left === 0) {
          this.loads.delete(msg.sceneId);
          l.resolve();
        }
        return;
      }
      case "mask-tile":
      case "mask-error": {
        const busy = slot.busy;
        slot.busy = null;
        const m = this.mask;
        if (m && busy && busy.generation === msg.generation && busy.tile.index === msg.tile.index) {
          if (msg.type === "mask-error") {
            this.cancelMask();
            m.listener.error(msg.error);
            return;
          }
          if (this.scheduler.complete(msg.generation, msg.tile.index)) {
            this.maskCount += msg.count;
            m.listener.tile(msg.tile, new Uint8ClampedArray(msg.rgba), msg.count);
            if (this.scheduler.finished) {
              this.mask = null;
              m.listener.done({ count: this.maskCount, ms: performance.now() - this.maskStart });
            }
          }
        }
        this.dispatch();
        return;
      }
      case "sweep-render":
      case "request-error": {
        const p = this.pending.get(msg.requestId);
        if (!p) return;
        this.pending.delete(msg.requestId);
        p.slot.request = null;
        if (msg.type === "sweep-render")
          p.resolve({ rgba: new Uint8Array(msg.rgba), counts: msg.counts, times: msg.times });
        else p.reject(new Error(msg.error));
        this.dispatch();
        return;
      }
      case "tile":
      case "tile-error": {
        const sp = slot.split;
        if (!sp || sp.generation !== msg.generation) return;
        if (msg.type === "tile") sp.done({ rgba: msg.rgba, counts: msg.counts, ms: msg.ms });
        else sp.done({ error: msg.error });
        return;
      }
      case "fatal":
        this.fail(msg.error);
        return;
      default:
        return;
    }
  }

  private fail(message: string): void {
    const m = this.mask;
    this.cancelMask();
    m?.listener.error(message);
    for (const [id, l] of this.loads) {
      l.reject(new Error(message));
      this.loads.delete(id);
    }
    this.loading = null;
    for (const [id, p] of this.pending) {
      p.reject(new Error(message));
      this.pending.delete(id);
    }
    this.splitReject?.(new Error(message));
    this.splitReject = null;
  }
}
