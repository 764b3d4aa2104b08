// One statistics render of the whole image through the image's workers (RenderPool's stats lane),
// assembled into a StatsImage. A newer render (or cancel) drops the older one's tiles.

import type { RenderPool } from "../render/pool";
import { balancedTiles } from "../render/schedule";
import { StatsImage } from "./stats";

export interface StatsRun {
  sceneId: number;
  options: string;
  width: number;
  height: number;
}

/** Renders `run` on `pool`; resolves with the assembled image, rejects with the core's error text. */
export function renderStats(
  pool: RenderPool,
  run: StatsRun,
  progress: (done: number, total: number) => void = () => {},
): Promise<StatsImage> {
  const image = new StatsImage(run.width, run.height);
  return new Promise((resolve, reject) => {
    pool.renderStats(
      {
        sceneId: run.sceneId,
        options: run.options,
        camera: null,
        tiles: balancedTiles(run.width, run.height, { workers: pool.size }),
      },
      {
        tile: (t, words) => image.setTile(t, words),
        progress,
        done: (total) => {
          image.counts = total.counts;
          resolve(image);
        },
        error: (m) => reject(new Error(m)),
      },
    );
  });
}

/** The key of a statistics render: equal keys, equal images. */
export const runKey = (r: StatsRun) => `${r.sceneId}|${r.width}x${r.height}|${r.options}`;

/**
 * The statistics renders the views ask for, one at a time on the pool's stats lane (a new render on
 * the lane would cancel the one in flight), the last few kept by key: switching between maps, or
 * A/B back to a setting seen before, renders nothing again.
 */
export class StatsService {
  private readonly cache = new Map<string, Promise<StatsImage>>();
  private chain: Promise<unknown> = Promise.resolve();
  private epoch = 0;

  constructor(
    private readonly pool: RenderPool,
    private readonly keep = 4,
  ) {}

  /** The statistics of `run` (cached, or queued behind the renders asked for before it). */
  get(run: StatsRun, progress?: (done: number, total: number) => void): Promise<StatsImage> {
    const key = runKey(run);
    const hit = this.cache.get(key);
    if (hit) return hit;
    const epoch = this.epoch;
    const p = this.chain.then(() => {
      if (epoch !== this.epoch) throw new Error("cancelled");
      return renderStats(this.pool, run, progress);
    });
    this.chain = p.catch(() => undefined);
    this.cache.set(key, p);
    p.catch(() => this.cache.delete(key));
    while (this.cache.size > this.keep) {
      const oldest = this.cache.keys().next().value;
      if (oldest === undefined) break;
      this.cache.delete(oldest);
    }
    return p;
  }

  /** A new scene: forgets every render and drops the queued ones (they reject with "cancelled"). */
  reset(): void {
    this.epoch++;
    this.cache.clear();
  }
}
