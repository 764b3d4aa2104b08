// Tile scheduling for progressive rendering: a queue of tiles, handed out one at a time per worker,
// with a generation counter so that results of a cancelled render are recognised and dropped.

export interface Tile {
  index: number;
  x: number;
  y: number;
  w: number;
  h: number;
}

/**
 * Splits a width × height image into tiles of at most size × size, ordered from the centre outwards
 * (the interesting part of a scene shows first). Every pixel is covered exactly once.
 */
export function makeTiles(width: number, height: number, size: number): Tile[] {
  if (!(width >= 1 && height >= 1 && size >= 1)) return [];
  const tiles: Omit<Tile, "index">[] = [];
  for (let y = 0; y < height; y += size) {
    for (let x = 0; x < width; x += size) {
      tiles.push({ x, y, w: Math.min(size, width - x), h: Math.min(size, height - y) });
    }
  }
  const cx = width / 2;
  const cy = height / 2;
  const d2 = (t: Omit<Tile, "index">) => (t.x + t.w / 2 - cx) ** 2 + (t.y + t.h / 2 - cy) ** 2;
  // Stable sort by distance to the centre; ties keep row-major order.
  const order = tiles.map((t, i) => ({ t, i, d: d2(t) })).sort((a, b) => a.d - b.d || a.i - b.i);
  return order.map(({ t }, index) => ({ index, ...t }));
}

export interface Assignment {
  generation: number;
  tile: Tile;
}

/** The queue of one render at a time; starting a new render or cancelling bumps the generation. */
export class TileScheduler {
  private gen = 0;
  private queue: Tile[] = [];
  private total = 0;
  private done = 0;
  private inFlight = new Set<number>();

  get generation(): number {
    return this.gen;
  }

  /** Starts a new render (cancelling any in flight) and returns its generation. */
  start(tiles: Tile[]): number {
    this.gen += 1;
    this.queue = tiles.slice();
    this.total = tiles.length;
    this.done = 0;
    this.inFlight.clear();
    return this.gen;
  }

  /** Cancels the render in flight: nothing more is handed out and its outstanding results are stale. */
  cancel(): void {
    this.gen += 1;
    this.queue = [];
    this.total = 0;
    this.done = 0;
    this.inFlight.clear();
  }

  /** The next tile to render, or null when the queue is empty. */
  next(): Assignment | null {
    const tile = this.queue.shift();
    if (!tile) return null;
    this.inFlight.add(tile.index);
    return { generation: this.gen, tile };
  }

  /**
   * Records a finished tile. Returns true when it belongs to the current render (use it), false when
   * it is stale (drop it): from a cancelled generation, or never handed out, or already completed.
   */
  complete(generation: number, tileIndex: number): boolean {
    if (generation !== this.gen) return false;
    if (!this.inFlight.delete(tileIndex)) return false;
    this.done += 1;
    return true;
  }

  /** Puts a handed-out tile back at the front of the queue (its worker failed). */
  requeue(generation: number, tile: Tile): void {
    if (generation !== this.gen || !this.inFlight.delete(tile.index)) return;
    this.queue.unshift(tile);
  }

  /**
   * Replaces a handed-out tile by `parts` (which must cover exactly its pixels), queued at the front
   * in their order with fresh indices; the render's total grows to match. Returns the parts as
   * queued, or null when the tile is not in flight in the current render (nothing changes then).
   */
  split(generation: number, tile: Tile, parts: readonly Omit<Tile, "index">[]): Tile[] | null {
    if (generation !== this.gen || !this.inFlight.delete(tile.index)) return null;
    let next = this.total;
    for (const t of this.queue) next = Math.max(next, t.index + 1);
    for (const i of this.inFlight) next = Math.max(next, i + 1);
    const tiles = parts.map((p, k) => ({ ...p, index: next + k }));
    this.queue.unshift(...tiles);
    this.total += tiles.length - 1;
    return tiles;
  }

  get progress(): { done: number; total: number } {
    return { done: this.done, total: this.total };
  }

  /** True when the current render has all its tiles back. */
  get finished(): boolean {
    return this.total > 0 && this.done === this.total;
  }

  get pending(): number {
    return this.queue.length;
  }
}

/**
 * The quarters of a tile (halves rounded up first; a side of 1 is not halved), row-major; they
 * cover exactly its pixels. A tile of one pixel is returned whole.
 */
export function quarters(t: Omit<Tile, "index">): Omit<Tile, "index">[] {
  const w0 = Math.ceil(t.w / 2);
  const h0 = Math.ceil(t.h / 2);
  const cols =
    t.w > 1
      ? [
          { x: t.x, w: w0 },
          { x: t.x + w0, w: t.w - w0 },
        ]
      : [{ x: t.x, w: t.w }];
  const rows =
    t.h > 1
      ? [
          { y: t.y, h: h0 },
          { y: t.y + h0, h: t.h - h0 },
        ]
      : [{ y: t.y, h: t.h }];
  return rows.flatMap((r) => cols.map((c) => ({ x: c.x, y: r.y, w: c.w, h: r.h })));
}
