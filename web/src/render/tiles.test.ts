import { describe, expect, it } from "vitest";
import { RenderPool, type RenderStats } from "./pool";
import type { FromWorker, ToWorker, WorkerLike } from "./protocol";
import { makeTiles, quarters, TileScheduler } from "./tiles";

describe("makeTiles", () => {
  it("covers every pixel exactly once, for sizes that do and do not divide the image", () => {
    for (const [w, h, s] of [
      [64, 64, 16],
      [100, 37, 16],
      [1, 1, 32],
      [33, 65, 32],
    ] as [number, number, number][]) {
      const cover = new Uint8Array(w * h);
      const tiles = makeTiles(w, h, s);
      for (const t of tiles) {
        expect(t.w).toBeGreaterThan(0);
        expect(t.w).toBeLessThanOrEqual(s);
        expect(t.h).toBeLessThanOrEqual(s);
        for (let y = t.y; y < t.y + t.h; y++)
          for (let x = t.x; x < t.x + t.w; x++) cover[y * w + x] = (cover[y * w + x] ?? 0) + 1;
      }
      expect(cover.every((c) => c === 1)).toBe(true);
      expect(tiles.map((t) => t.index)).toEqual(tiles.map((_, i) => i));
      expect(tiles.length).toBe(Math.ceil(w / s) * Math.ceil(h / s));
    }
  });

  it("starts at the centre and ends at a corner", () => {
    const tiles = makeTiles(64, 64, 16);
    const first = tiles[0];
    const last = tiles[tiles.length - 1];
    expect(first && first.x >= 16 && first.x < 48 && first.y >= 16 && first.y < 48).toBe(true);
    expect(last && (last.x === 0 || last.x === 48) && (last.y === 0 || last.y === 48)).toBe(true);
  });

  it("returns nothing for an empty image", () => {
    expect(makeTiles(0, 10, 8)).toEqual([]);
  });
});

describe("TileScheduler", () => {
  it("hands out each tile once and finishes when all are back", () => {
    const s = new TileScheduler();
    const tiles = makeTiles(32, 32, 16);
    const g = s.start(tiles);
    const got = [];
    for (let a = s.next(); a; a = s.next()) got.push(a);
    expect(got.map((a) => a.tile.index).sort()).toEqual([0, 1, 2, 3]);
    expect(got.every((a) => a.generation === g)).toBe(true);
    expect(s.finished).toBe(false);
    for (const a of got) expect(s.complete(a.generation, a.tile.index)).toBe(true);
    expect(s.finished).toBe(true);
    expect(s.progress).toEqual({ done: 4, total: 4 });
    // a duplicate result is not counted twice
    expect(s.complete(g, 0)).toBe(false);
  });

  it("drops the results of a cancelled or superseded generation", () => {
    const s = new TileScheduler();
    const g1 = s.start(makeTiles(32, 32, 16));
    const a = s.next();
    expect(a).not.toBeNull();
    const g2 = s.start(makeTiles(16, 16, 16));
    expect(g2).toBeGreaterThan(g1);
    expect(s.complete(g1, a?.tile.index ?? -1)).toBe(false);
    expect(s.progress).toEqual({ done: 0, total: 1 });
    s.cancel();
    expect(s.next()).toBeNull();
    expect(s.complete(g2, 0)).toBe(false);
  });

  it("requeues a tile whose worker failed", () => {
    const s = new TileScheduler();
    const g = s.start(makeTiles(16, 16, 8));
    const a = s.next();
    if (!a) throw new Error("no tile");
    s.requeue(g, a.tile);
    expect(s.next()?.tile.index).toBe(a.tile.index);
  });
});

class FakeWorker implements WorkerLike {
  posted: ToWorker[] = [];
  onmessage: ((ev: MessageEvent<FromWorker>) => void) | null = null;
  onerror: ((ev: ErrorEvent) => void) | null = null;
  terminated = false;
  postMessage(message: ToWorker): void {
    this.posted.push(message);
  }
  terminate(): void {
    this.terminated = true;
  }
  reply(msg: FromWorker): void {
    this.onmessage?.({ data: msg } as MessageEvent<FromWorker>);
  }
  /** Answers the oldest unanswered tile request. */
  finishTile(counts: [number, number, number, number] = [1, 0, 0, 0]): boolean {
    const i = this.posted.findIndex((m) => m.type === "tile");
    if (i < 0) return false;
    const m = this.posted.splice(i, 1)[0];
    if (m?.type !== "tile") return false;
    const rgba = new ArrayBuffer(m.tile.w * m.tile.h * 4);
    new Uint8Array(rgba).fill(m.generation);
    this.reply({ type: "tile", generation: m.generation, tile: m.tile, rgba, counts, ms: 1 });
    return true;
  }
}

function listener() {
  const log = {
    tiles: [] as { index: number; first: number }[],
    progress: [] as [number, number][],
    done: [] as RenderStats[],
    errors: [] as string[],
  };
  return {
    log,
    l: {
      tile: (t: { index: number }, rgba: Uint8ClampedArray) =>
        log.tiles.push({ index: t.index, first: rgba[0] ?? -1 }),
      progress: (d: number, t: number) => log.progress.push([d, t]),
      done: (s: RenderStats) => log.done.push(s),
      error: (e: string) => log.errors.push(e),
    },
  };
}

describe("RenderPool", () => {
  it("keeps every worker busy with one tile at a time and reports rays when done", () => {
    const workers = [new FakeWorker(), new FakeWorker()];
    let clock = 0;
    const pool = new RenderPool(workers, () => clock);
    const { log, l } = listener();
    pool.render({ sceneId: 1, options: "{}", camera: null, tiles: makeTiles(48, 16, 16) }, l);
    expect(workers.map((w) => w.posted.length)).toEqual([1, 1]);
    clock = 10;
    expect(workers[0]?.finishTile([16, 2, 1, 3])).toBe(true);
    expect(workers[0]?.posted.length).toBe(1); // got the third tile
    expect(workers[1]?.posted.length).toBe(1);
    workers[1]?.finishTile([16, 0, 0, 0]);
    expect(workers[1]?.posted.length).toBe(0); // queue empty
    clock = 25;
    workers[0]?.finishTile([16, 0, 0, 0]);
    expect(log.tiles.length).toBe(3);
    expect(log.done.length).toBe(1);
    expect(log.done[0]).toMatchObject({
      ms: 25,
      rays: 54,
      counts: [48, 2, 1, 3],
      tiles: 3,
      workers: 2,
      busyMs: [2, 1],
    });
    expect(log.progress.at(-1)).toEqual([3, 3]);
  });

  it("drops stale tiles after a new render starts, and reuses the freed worker", () => {
    const w = new FakeWorker();
    const pool = new RenderPool([w]);
    const a = listener();
    const g1 = pool.render(
      { sceneId: 1, options: '{"max_depth":5}', camera: null, tiles: makeTiles(32, 16, 16) },
      a.l,
    );
    const b = listener();
    const g2 = pool.render(
      { sceneId: 1, options: '{"max_depth":0}', camera: null, tiles: makeTiles(16, 16, 16) },
      b.l,
    );
    expect(g2).toBeGreaterThan(g1);
    // The worker is still busy with the old tile: nothing new was posted yet.
    expect(w.posted.length).toBe(1);
    w.finishTile(); // the stale one comes back
    expect(a.log.tiles.length).toBe(0);
    expect(b.log.tiles.length).toBe(0);
    const next = w.posted[0];
    expect(next?.type === "tile" && next.generation).toBe(g2);
    expect(next?.type === "tile" && next.options).toBe('{"max_depth":0}');
    w.finishTile();
    expect(b.log.tiles).toEqual([{ index: 0, first: g2 % 256 }]);
    expect(b.log.done.length).toBe(1);
    expect(a.log.done.length).toBe(0);
  });

  it("cancel() stops painting and stops handing out tiles", () => {
    const w = new FakeWorker();
    const pool = new RenderPool([w]);
    const a = listener();
    pool.render({ sceneId: 1, options: "{}", camera: null, tiles: makeTiles(64, 64, 16) }, a.l);
    pool.cancel();
    w.finishTile();
    expect(a.log.tiles.length).toBe(0);
    expect(w.posted.length).toBe(0);
  });

  it("reports a tile error and stops the render", () => {
    const w = new FakeWorker();
    const pool = new RenderPool([w]);
    const a = listener();
    pool.render({ sceneId: 1, options: "{}", camera: null, tiles: makeTiles(32, 32, 16) }, a.l);
    const m = w.posted.shift();
    if (m?.type !== "tile") throw new Error("expected a tile");
    w.reply({ type: "tile-error", generation: m.generation, tile: m.tile, error: "bad option" });
    expect(a.log.errors).toEqual(["bad option"]);
    expect(w.posted.length).toBe(0);
  });

  it("answers trace requests by id and loads into every worker", async () => {
    const workers = [new FakeWorker(), new FakeWorker()];
    const pool = new RenderPool(workers);
    const loading = pool.load(7, "{}");
    workers[0]?.reply({ type: "loaded", sceneId: 7, info: "I", warnings: "[]" });
    let settled = false;
    loading.then(() => {
      settled = true;
    });
    await Promise.resolve();
    expect(settled).toBe(false);
    workers[1]?.reply({ type: "loaded", sceneId: 7, info: "I", warnings: "[]" });
    await expect(loading).resolves.toBe("I");
    const t1 = pool.trace(7, "{}", 3, 4);
    const t2 = pool.trace(7, "{}", 5, 6);
    const reqs = workers[0]?.posted.filter((m) => m.type === "trace") ?? [];
    expect(reqs.length).toBe(2);
    const [r1, r2] = reqs;
    if (r1?.type !== "trace" || r2?.type !== "trace") throw new Error("expected trace requests");
    workers[0]?.reply({ type: "trace", requestId: r2.requestId, tree: "B" });
    workers[0]?.reply({ type: "request-error", requestId: r1.requestId, error: "out of range" });
    await expect(t2).resolves.toBe("B");
    await expect(t1).rejects.toThrow("out of range");
  });

  it("rejects a load with the core's error text", async () => {
    const w = new FakeWorker();
    const pool = new RenderPool([w]);
    const p = pool.load(1, "nope");
    w.reply({ type: "load-error", sceneId: 1, error: '{"ok":false}' });
    await expect(p).rejects.toThrow('{"ok":false}');
  });
});

describe("splitting a tile (a tile that overran is retried as its quarters)", () => {
  it("quarters cover exactly the tile's pixels, odd sizes and thin tiles included", () => {
    for (const t of [
      { x: 0, y: 0, w: 64, h: 64 },
      { x: 5, y: 7, w: 13, h: 9 },
      { x: 3, y: 2, w: 1, h: 5 },
      { x: 0, y: 0, w: 1, h: 1 },
    ]) {
      const qs = quarters(t);
      const seen = new Map<string, number>();
      for (const q of qs)
        for (let y = q.y; y < q.y + q.h; y++)
          for (let x = q.x; x < q.x + q.w; x++) seen.set(`${x},${y}`, (seen.get(`${x},${y}`) ?? 0) + 1);
      expect(seen.size).toBe(t.w * t.h);
      expect([...seen.values()].every((n) => n === 1)).toBe(true);
      for (const q of qs) {
        expect(q.x >= t.x && q.y >= t.y && q.x + q.w <= t.x + t.w && q.y + q.h <= t.y + t.h).toBe(true);
      }
    }
    expect(quarters({ x: 0, y: 0, w: 1, h: 1 })).toHaveLength(1);
    expect(quarters({ x: 0, y: 0, w: 1, h: 4 })).toHaveLength(2);
  });

  it("the scheduler hands the parts out first, with fresh indices, and counts them in the total", () => {
    const s = new TileScheduler();
    const tiles = makeTiles(32, 32, 16);
    const gen = s.start(tiles);
    const a = s.next();
    if (!a) throw new Error("no tile");
    const parts = s.split(gen, a.tile, quarters(a.tile));
    expect(parts?.map((p) => p.index)).toEqual([4, 5, 6, 7]);
    expect(s.progress).toEqual({ done: 0, total: 7 });
    expect(s.next()?.tile.index).toBe(4);
    // a tile not in flight (or of another render) is not split
    expect(s.split(gen, a.tile, quarters(a.tile))).toBeNull();
    expect(s.split(gen + 1, tiles[1] as never, quarters(tiles[1] as never))).toBeNull();
    let done = 0;
    if (s.complete(gen, 4)) done++;
    for (let b = s.next(); b; b = s.next()) if (s.complete(gen, b.tile.index)) done++;
    expect(done).toBe(7);
    expect(s.finished).toBe(true);
  });
});
