// Tile plans that keep every worker busy to the end of a frame, and the coarse first pass.
//
// balancedTiles hands out tiles in decreasing size (guided self-scheduling): big tiles first (few
// messages, little per-tile overhead), then, as the pixels left shrink, smaller and smaller tiles, so
// the last tile any worker takes is small and no worker waits long for another at the end. Tiles
// are still ordered from the centre outwards (the interesting part shows first).
//
// A tile is not free: Chromium's page thread spends ≈ 0.2 ms on each (its reply's message and
// handler, painting, the next tile's postMessage and deadline timer: a CPU profile of the bench
// page, docs/performance-notes.md), and both workers wait on that one thread. On a 400×300 lesson
// whose frame traces in ≈ 13 ms per worker, the old tail (down to 8×8 tiles, 104 tiles a frame)
// cost more than the tracing; stopping at 16×16 and shrinking later (perWorker 2: 56 tiles) made
// those frames 1.2–1.6× faster and the 512² classroom's 1.03× (bench page, 6 alternating rounds).
import { makeTiles, type Tile } from "./tiles";

export interface BalanceOptions {
  /** Workers that share the frame. */
  workers: number;
  /** The largest tile side (the first tiles); default 64. */
  maxSize?: number;
  /** The smallest tile side (the last tiles); default 16. */
  minSize?: number;
  /** Keep at least this many tiles of the current size per worker in the pixels left; default 2. */
  perWorker?: number;
}

/** Splits a tile into sub-tiles of at most size × size, row-major (indices are set later). */
export function splitTile(t: Omit<Tile, "index">, size: number): Omit<Tile, "index">[] {
  const out: Omit<Tile, "index">[] = [];
  for (let y = t.y; y < t.y + t.h; y += size) {
    for (let x = t.x; x < t.x + t.w; x += size) {
      out.push({ x, y, w: Math.min(size, t.x + t.w - x), h: Math.min(size, t.y + t.h - y) });
    }
  }
  return out;
}

/**
 * Tiles covering a width × height image exactly once, centre-out, in non-increasing nominal size:
 * a tile of side s is used while the pixels left after it are at least workers × perWorker × s².
 */
export function balancedTiles(width: number, height: number, opts: BalanceOptions): Tile[] {
  const maxSize = Math.max(1, Math.floor(opts.maxSize ?? 64));
  const minSize = Math.max(1, Math.min(maxSize, Math.floor(opts.minSize ?? 16)));
  const workers = Math.max(1, Math.floor(opts.workers));
  const perWorker = Math.max(1, opts.perWorker ?? 2);
  const base = makeTiles(width, height, maxSize);
  let remaining = width * height;
  let size = maxSize;
  const out: Omit<Tile, "index">[] = [];
  const emit = (t: Omit<Tile, "index">): void => {
    // Shrink the side while the pixels left would not give every worker perWorker tiles of it.
    while (size > minSize && remaining < workers * perWorker * size * size)
      size = Math.max(minSize, size >> 1);
    if (Math.max(t.w, t.h) <= size) {
      out.push(t);
      remaining -= t.w * t.h;
    } else for (const sub of splitTile(t, size)) emit(sub);
  };
  for (const t of base) emit({ x: t.x, y: t.y, w: t.w, h: t.h });
  return out.map((t, index) => ({ index, ...t }));
}

/**
 * The makespan of handing `tiles` in order to `workers` workers, each taking the next tile as soon
 * as it is free (what RenderPool does), with `cost(tile)` time per tile and `overhead` per tile
 * (the message round trip). Used by the tests to compare plans.
 */
export function simulateMakespan(
  tiles: Tile[],
  workers: number,
  cost: (t: Tile) => number,
  overhead = 0,
): { makespan: number; busy: number[] } {
  const free = Array.from({ length: Math.max(1, workers) }, () => 0);
  const busy = free.map(() => 0);
  for (const t of tiles) {
    let w = 0;
    for (let i = 1; i < free.length; i++) if ((free[i] ?? 0) < (free[w] ?? 0)) w = i;
    const c = cost(t);
    free[w] = (free[w] ?? 0) + c + overhead;
    busy[w] = (busy[w] ?? 0) + c;
  }
  return { makespan: Math.max(...free), busy };
}

export interface CoarsePass {
  width: number;
  height: number;
  /** The full image's pixels per coarse pixel (per axis). */
  scaleX: number;
  scaleY: number;
}

/**
 * The coarse first pass of a width × height frame: the same camera at 1/factor of the size (at
 * least 1 pixel), or null when the image is too small for a coarse pass to help.
 */
export function coarsePass(width: number, height: number, factor = 4): CoarsePass | null {
  if (!(factor > 1) || width < 4 * factor || height < 4 * factor) return null;
  const w = Math.max(1, Math.round(width / factor));
  const h = Math.max(1, Math.round(height / factor));
  return { width: w, height: h, scaleX: width / w, scaleY: height / h };
}
