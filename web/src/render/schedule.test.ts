import { describe, expect, it } from "vitest";
import { RenderPool, type RenderStats } from "./pool";
import type { FromWorker, ToWorker, WorkerLike } from "./protocol";
import { balancedTiles, coarsePass, simulateMakespan, splitTile } from "./schedule";
import { chooseBuild, simdPreference, workerName } from "./simd";
import { makeTiles, type Tile } from "./tiles";

function coverage(tiles: Tile[], w: number, h: number): Uint8Array {
  const cover = new Uint8Array(w * h);
  for (const t of tiles)
    for (let y = t.y; y < t.y + t.h; y++)
      for (let x = t.x; x < t.x + t.w; x++) cover[y * w + x] = (cover[y * w + x] ?? 0) + 1;
  return cover;
}

describe("balancedTiles", () => {
  it("covers every pixel exactly once, with indices in order", () => {
    for (const [w, h, n] of [
      [512, 512, 2],
      [512, 512, 1],
      [640, 360, 8],
      [100, 37, 2],
      [1, 1, 2],
      [65, 129, 3],
    ] as [number, number, number][]) {
      const tiles = balancedTiles(w, h, { workers: n });
      expect(coverage(tiles, w, h).every((c) => c === 1)).toBe(true);
      expect(tiles.map((t) => t.index)).toEqual(tiles.map((_, i) => i));
      for (const t of tiles) expect(t.w > 0 && t.h > 0).toBe(true);
    }
  });

  it("hands out tiles in decreasing size: big first, at most 16×16 at the end", () => {
    const tiles = balancedTiles(512, 512, { workers: 2 });
    const sides = tiles.map((t) => Math.max(t.w, t.h));
    expect(sides[0]).toBe(64);
    for (let i = 1; i < sides.length; i++) expect(sides[i]).toBeLessThanOrEqual(sides[i - 1] ?? 0);
    expect(sides.slice(-8).every((s) => s <= 16)).toBe(true);
    // fewer messages than the uniform 32×32 plan, and than the guided plan down to 8×8
    expect(tiles.length).toBeLessThan(makeTiles(512, 512, 32).length);
    expect(tiles.length).toBeLessThan(
      balancedTiles(512, 512, { workers: 2, minSize: 8, perWorker: 4 }).length,
    );
  });

  it("starts at the centre", () => {
    const t = balancedTiles(512, 512, { workers: 2 })[0];
    expect(t && t.x <= 256 && t.x + t.w >= 256 && t.y <= 256 && t.y + t.h >= 256).toBe(true);
  });

  it("keeps two workers busy to the end of a frame (seeded random costly blobs)", () => {
    let seed = 7;
    const rnd = () => {
      seed = (seed * 1103515245 + 12345) % 2147483648;
      return seed / 2147483648;
    };
    const worst = {
      balanced: 0,
      balancedWithOverhead: 0,
      balancedWithSmallOverhead: 0,
      fineTailWithOverhead: 0,
      uniform64: 0,
      uniform32WithOverhead: 0,
    };
    for (let trial = 0; trial < 6; trial++) {
      // three objects 5–45× as costly per pixel as the background (glass, mirrors)
      const blobs = Array.from({ length: 3 }, () => [
        rnd() * 512,
        rnd() * 512,
        40 + rnd() * 120,
        5 + rnd() * 40,
      ]);
      const perPixel = (x: number, y: number) =>
        blobs.reduce(
          (c, [bx = 0, by = 0, r = 0, k = 0]) => c + ((x - bx) ** 2 + (y - by) ** 2 < r * r ? k : 0),
          1,
        );
      const cost = (t: Tile) => {
        let c = 0;
        for (let y = t.y; y < t.y + t.h; y++) for (let x = t.x; x < t.x + t.w; x++) c += perPixel(x, y);
        return c;
      };
      const ideal = cost({ index: 0, x: 0, y: 0, w: 512, h: 512 }) / 2;
      // A tile's page-thread cost, ≈ 0.2 ms against a worker's 20–150 ms frame (schedule.ts).
      const overhead = ideal / 500;
      const ratio = (tiles: Tile[], ov: number) => simulateMakespan(tiles, 2, cost, ov).makespan / ideal;
      const plan = balancedTiles(512, 512, { workers: 2 });
      const fineTail = balancedTiles(512, 512, { workers: 2, minSize: 8, perWorker: 4 });
      worst.balanced = Math.max(worst.balanced, ratio(plan, 0));
      worst.balancedWithOverhead = Math.max(worst.balancedWithOverhead, ratio(plan, overhead));
      // …and with messages nearly free (a fast machine), the plan still balances to within 1 %.
      worst.balancedWithSmallOverhead = Math.max(worst.balancedWithSmallOverhead, ratio(plan, ideal / 10000));
      worst.fineTailWithOverhead = Math.max(worst.fineTailWithOverhead, ratio(fineTail, overhead));
      worst.uniform64 = Math.max(worst.uniform64, ratio(makeTiles(512, 512, 64), 0));
      worst.uniform32WithOverhead = Math.max(
        worst.uniform32WithOverhead,
        ratio(makeTiles(512, 512, 32), overhead),
      );
    }
    expect(worst.balanced).toBeLessThan(1.001);
    expect(worst.balancedWithOverhead).toBeLessThan(1.1);
    expect(worst.balancedWithSmallOverhead).toBeLessThan(1.01);
    expect(worst.uniform64).toBeGreaterThan(1.02); // big tiles alone leave a worker idle at the end
    expect(worst.balancedWithOverhead).toBeLessThan(worst.uniform32WithOverhead); // the 32×32 plan
    expect(worst.balancedWithOverhead).toBeLessThan(worst.fineTailWithOverhead); // down to 8×8
  });

  it("splits a tile into row-major sub-tiles", () => {
    expect(splitTile({ x: 10, y: 20, w: 12, h: 5 }, 8)).toEqual([
      { x: 10, y: 20, w: 8, h: 5 },
      { x: 18, y: 20, w: 4, h: 5 },
    ]);
  });
});

describe("simulateMakespan", () => {
  it("hands each tile to the first free worker", () => {
    const tiles = [5, 1, 1, 1].map((w, index) => ({ index, x: 0, y: 0, w, h: 1 }));
    const r = simulateMakespan(tiles, 2, (t) => t.w);
    expect(r.makespan).toBe(5);
    expect(r.busy).toEqual([5, 3]);
  });
});

describe("coarsePass", () => {
  it("is a quarter of the size per axis, and absent for tiny images", () => {
    expect(coarsePass(512, 512)).toEqual({ width: 128, height: 128, scaleX: 4, scaleY: 4 });
    expect(coarsePass(8, 8)).toBeNull();
  });
});

describe("wasm build choice", () => {
  it("reads ?simd= and carries it in the worker name", () => {
    expect(simdPreference("?simd=0")).toBe("plain");
    expect(simdPreference("?lesson=x&simd=1")).toBe("simd");
    expect(simdPreference("?lesson=x")).toBe("auto");
    expect(workerName("raytree", "auto")).toBe("raytree");
    expect(chooseBuild(workerName("raytree", "plain"), () => true)).toBe("plain");
    expect(chooseBuild(workerName("raytree", "simd"), () => false)).toBe("simd");
    expect(chooseBuild("raytree", () => true)).toBe("simd");
    expect(chooseBuild("raytree", () => false)).toBe("plain");
  });
});

describe("RenderPool with two tiles in flight per worker", () => {
  class Fake implements WorkerLike {
    posted: ToWorker[] = [];
    onmessage: ((ev: MessageEvent<FromWorker>) => void) | null = null;
    onerror: ((ev: ErrorEvent) => void) | null = null;
    postMessage(m: ToWorker): void {
      this.posted.push(m);
    }
    terminate(): void {}
    /** Finishes the oldest posted tile (a worker renders in order). */
    finish(): void {
      const m = this.posted.shift();
      if (m?.type !== "tile") throw new Error("no tile");
      const rgba = new ArrayBuffer(m.tile.w * m.tile.h * 4);
      const msg: FromWorker = {
        type: "tile",
        generation: m.generation,
        tile: m.tile,
        rgba,
        counts: [1, 0, 0, 0],
        ms: 1,
      };
      this.onmessage?.({ data: msg } as MessageEvent<FromWorker>);
    }
  }

  it("keeps a second tile queued in every worker, spreads the first tiles, and finishes", () => {
    const w = [new Fake(), new Fake()];
    const pool = new RenderPool(w, () => 0, { inFlight: 2 });
    const done: RenderStats[] = [];
    const painted: number[] = [];
    const tiles = makeTiles(64, 16, 16); // 4 tiles
    pool.render(
      { sceneId: 1, options: "{}", camera: null, tiles },
      { tile: (t) => painted.push(t.index), progress() {}, done: (s) => done.push(s), error() {} },
    );
    const idx = (f: Fake) => f.posted.map((m) => (m.type === "tile" ? m.tile.index : -1));
    expect([idx(w[0] as Fake), idx(w[1] as Fake)]).toEqual([
      [tiles[0]?.index, tiles[2]?.index],
      [tiles[1]?.index, tiles[3]?.index],
    ]);
    w[1]?.finish();
    w[1]?.finish();
    w[0]?.finish();
    expect(done.length).toBe(0);
    w[0]?.finish();
    expect(done.length).toBe(1);
    expect(done[0]).toMatchObject({ rays: 4, tiles: 4 });
    expect(painted.sort()).toEqual([0, 1, 2, 3]);
  });

  it("drops both queued tiles of a cancelled render and then serves the new one", () => {
    const f = new Fake();
    const pool = new RenderPool([f], () => 0, { inFlight: 2 });
    const painted: string[] = [];
    const l = (tag: string) => ({
      tile: (t: Tile) => painted.push(`${tag}${t.index}`),
      progress() {},
      done() {},
      error() {},
    });
    pool.render({ sceneId: 1, options: "{}", camera: null, tiles: makeTiles(48, 16, 16) }, l("a"));
    pool.render({ sceneId: 1, options: "{}", camera: null, tiles: makeTiles(16, 16, 16) }, l("b"));
    expect(f.posted.length).toBe(2); // the worker still holds the two old tiles
    f.finish();
    expect(f.posted.length).toBe(2); // one old left, the new one queued behind it
    f.finish();
    f.finish();
    expect(painted).toEqual(["b0"]);
  });
});
