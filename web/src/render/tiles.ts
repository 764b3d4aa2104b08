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
