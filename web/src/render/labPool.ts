// Workers for the labs (epsilon lab highlight, speed-vs-error sweep), apart from the image's pool so
// neither waits for, nor cancels, the image or the inspector. Built on a WorkerPool: mask tiles on
// one lane (cancelled by generation, like renders), the sweep's reference in row bands on another,
// and sweep renders as request/response calls. Broken or overrunning workers are replaced
// (workerPool.ts); the sweep's work items get longer deadlines than the image's tiles.
import type { Tile } from "./tiles";
import { type Deadlines, type Slot, type TileLane, WorkerPool, type WorkerSource } from "./workerPool";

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

/**
 * Deadlines of the sweep's work, ms: a band of the reference (max_depth 32, no cutoff) and one run
 * of a sweep render (the whole reduced image), both far heavier than an image tile.
 */
export const SWEEP_BAND_DEADLINE = 60_000;
export const SWEEP_RUN_DEADLINE = 30_000;

export class LabPool {
  private readonly workers: WorkerPool;
  /** Mask tiles go only to workers without a sweep render, one at a time. */
  private readonly mask: TileLane<"mask-tile">;
  /** The bands of renderSplit, one per worker at a time. */
  private readonly split: TileLane<"tile">;
  private readonly now: () => number;
  private splitReject: ((e: Error) => void) | null = null;

  /** `workers`: a factory (size and make), so broken workers can be replaced; a fixed array cannot. */
  constructor(
    workers: WorkerSource,
    now: () => number = () => performance.now(),
    deadlines: Partial<Deadlines> = {},
  ) {
    this.workers = new WorkerPool(workers, {
      name: "LabPool",
      startError: "a lab worker failed to start",
      deadlines,
    });
    this.mask = this.workers.lane("mask-tile", { accepts: (slot) => slot.requests === 0 });
    this.split = this.workers.lane("tile", { deadlineMs: SWEEP_BAND_DEADLINE });
    this.now = now;
  }

  get size(): number {
    return this.workers.size;
  }

  /** Loads the scene into every worker once per scene id (later calls with the same id share it). */
  ensureScene(sceneId: number, sceneJson: string): Promise<void> {
    if (this.workers.hasScene(sceneId)) return Promise.resolve();
    return this.workers.load(sceneId, sceneJson).then(() => undefined);
  }

  /** Starts a mask render of `tiles` (cancelling the one in flight). */
  renderMask(
    job: { sceneId: number; options: string; camera: string | null; tiles: Tile[] },
    listener: MaskListener,
  ): void {
    const start = this.now();
    let count = 0;
    this.mask.start(job, {
      tile: (reply) => {
        count += reply.count;
        listener.tile(reply.tile, new Uint8ClampedArray(reply.rgba), reply.count);
      },
      done: () => listener.done({ count, ms: job.tiles.length === 0 ? 0 : this.now() - start }),
      error: (message) => listener.error(message),
    });
  }

  cancelMask(): void {
    this.mask.cancel();
  }

  /** Renders the whole image once per run with `options` at `camera` on a free worker. */
  sweepRender(sceneId: number, options: string, camera: string, runs: number): Promise<SweepResult> {
    if (this.workers.terminated) return Promise.reject(new Error("the lab workers are gone"));
    const slot = this.workers.slots.find((s) => this.isFree(s))?.index ?? 0;
    return this.workers.request(
      slot,
      "sweep-render",
      { sceneId, options, camera, runs },
      (r) => ({ rgba: new Uint8Array(r.rgba), counts: r.counts, times: r.times }),
      SWEEP_RUN_DEADLINE * Math.max(1, runs),
    );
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
    const bands = Math.min(height, this.workers.size * 4);
    const tiles: Tile[] = [];
    for (let i = 0; i < bands; i++) {
      const y0 = Math.floor((i * height) / bands);
      const y1 = Math.floor(((i + 1) * height) / bands);
      if (y1 > y0) tiles.push({ index: i, x: 0, y: y0, w: width, h: y1 - y0 });
    }
    const rgba = new Uint8Array(width * height * 4);
    const counts: [number, number, number, number] = [0, 0, 0, 0];
    let ms = 0;
    return new Promise((resolve, reject) => {
      this.splitReject = reject;
      this.split.start(
        { sceneId, options, camera, tiles },
        {
          tile: (reply) => {
            rgba.set(new Uint8Array(reply.rgba), reply.tile.y * width * 4);
            for (let k = 0; k < 4; k++) counts[k] = (counts[k] ?? 0) + (reply.counts[k] ?? 0);
            ms += reply.ms;
          },
          done: () => resolve({ rgba, counts, ms }),
          error: (message) => reject(new Error(message)),
        },
      );
    });
  }

  /** How many workers are free for a sweep render. */
  get freeForSweep(): number {
    return this.workers.slots.filter((s) => this.isFree(s)).length;
  }

  terminate(): void {
    this.workers.terminate("cancelled");
    this.splitReject?.(new Error("cancelled"));
    this.splitReject = null;
  }

  /** A worker is free for a sweep render when it has neither a request nor a mask tile. */
  private isFree(slot: Slot): boolean {
    return slot.requests === 0 && this.mask.held(slot) === 0;
  }
}
