// Broken, hung and runaway workers: replaced from the pool's factory, their work handed on, every
// wait bounded by a deadline. Fake timers drive both the fakes' answers and the deadlines.
import { afterEach, beforeEach, describe, expect, it, vi } from "vitest";
import { FakeTracerWorker, type Fault, TRAP_TEXT } from "./fakeWorker";
import { RenderPool } from "./pool";
import { isTrap, type ToWorker, trapText, treeSizeProblem } from "./protocol";
import { makeTiles, type Tile } from "./tiles";
import { DEFAULT_DEADLINES, SLOT_DEATH_LIMIT, type TileRunHandlers, WorkerPool } from "./workerPool";

const { load: LOAD_MS, tile: TILE_MS, request: REQUEST_MS, grace: GRACE_MS } = DEFAULT_DEADLINES;

beforeEach(() => {
  vi.useFakeTimers();
});
afterEach(() => {
  vi.useRealTimers();
});

/** Lets the fakes answer everything they can (their answers are 0 ms timers): 30 ms of fake time. */
async function settle(): Promise<void> {
  for (let i = 0; i < 30; i++) await vi.advanceTimersByTimeAsync(1);
}

type FaultPlan = (worker: number, msg: ToWorker) => Fault | null;

/** A factory of fakes; `plan` decides, per worker made (0, 1, …) and message, how it fails. */
function factory(size: number, plan: FaultPlan = () => null, opts: { startError?: string } = {}) {
  const made: FakeTracerWorker[] = [];
  return {
    made,
    source: {
      size,
      make: () => {
        const n = made.length;
        const w = new FakeTracerWorker({ fault: (msg) => plan(n, msg), ...opts });
        made.push(w);
        return w;
      },
    },
  };
}

const isTile = (msg: ToWorker, index?: number) =>
  msg.type === "tile" && (index === undefined || msg.tile.index === index);

function recorder() {
  const log = {
    tiles: [] as number[],
    rects: [] as Tile[],
    progress: [] as [number, number][],
    errors: [] as string[],
    done: 0,
  };
  const handlers: TileRunHandlers<"tile"> = {
    tile: (r) => {
      log.tiles.push(r.tile.index);
      log.rects.push(r.tile);
    },
    progress: (done, total) => log.progress.push([done, total]),
    done: () => {
      log.done += 1;
    },
    error: (e) => log.errors.push(e),
  };
  return { log, handlers };
}

/** Pixels of a width × height image no tile covered, and pixels covered more than once. */
function coverage(rects: Tile[], width: number, height: number) {
  const n = new Uint8Array(width * height);
  for (const t of rects)
    for (let y = t.y; y < t.y + t.h; y++)
      for (let x = t.x; x < t.x + t.w; x++) n[y * width + x] = (n[y * width + x] ?? 0) + 1;
  return { missing: n.filter((c) => c === 0).length, twice: n.filter((c) => c > 1).length };
}

const job = (tiles: Tile[]) => ({ sceneId: 1, options: "{}", camera: null, tiles });
const sorted = (xs: number[]) => [...xs].sort((a, b) => a - b);

async function loadedPool(f: ReturnType<typeof factory>) {
  const pool = new WorkerPool(f.source, { name: "test pool", startError: "no start" });
  const p = pool.load(1, "{}");
  await settle();
  await p;
  return pool;
}

describe("a broken worker is replaced and its tiles handed on", () => {
  for (const fault of ["trap", "crash"] as const) {
    it(`on a ${fault}: the fresh worker reloads the scene, takes tiles, and the frame completes`, async () => {
      const f = factory(2, (n, msg) => (n === 0 && isTile(msg) ? fault : null));
      const pool = await loadedPool(f);
      const lane = pool.lane("tile", { depth: 2 });
      const r = recorder();
      const tiles = makeTiles(64, 64, 16);
      lane.start(job(tiles), r.handlers);
      await settle();
      expect(r.log.errors).toEqual([]);
      expect(r.log.done).toBe(1);
      expect(sorted(r.log.tiles)).toEqual(tiles.map((t) => t.index));
      expect(f.made.length).toBe(3);
      expect(f.made[0]?.terminated).toBe(true);
      const fresh = f.made[2] as FakeTracerWorker;
      expect(fresh.posted[0]).toMatchObject({ type: "load", sceneId: 1 });
      expect(fresh.sent("tile").length).toBeGreaterThan(0);
      expect(pool.slots.map((s) => s.restarts)).toEqual([1, 0]);
      expect(pool.slots.map((s) => s.loadedScene)).toEqual([1, 1]);
    });
  }

  it("on a deadline: a tile running past it is handed to a fresh worker, not before", async () => {
    const f = factory(2, (n, msg) => (n === 0 && isTile(msg, 0) ? "hang" : null));
    const pool = await loadedPool(f);
    const lane = pool.lane("tile");
    const r = recorder();
    lane.start(job(makeTiles(64, 64, 16)), r.handlers);
    await vi.advanceTimersByTimeAsync(TILE_MS - 10);
    // Worker 1 did everything else meanwhile; tile 0 is still out.
    expect(r.log.tiles.length).toBe(15);
    expect(f.made.length).toBe(2);
    await vi.advanceTimersByTimeAsync(20);
    expect(f.made.length).toBe(3);
    await settle();
    expect(r.log.done).toBe(1);
    // retried as its four quarters (SPLIT_ON_OVERRUN), which cover exactly its pixels
    expect(r.log.tiles).not.toContain(0);
    expect(sorted(r.log.tiles)).toEqual([...Array.from({ length: 15 }, (_, i) => i + 1), 16, 17, 18, 19]);
    expect(coverage(r.log.rects, 64, 64)).toEqual({ missing: 0, twice: 0 });
    expect(r.log.progress.at(-1)).toEqual([19, 19]);
    expect(r.log.errors).toEqual([]);
  });

  it("a costly tile's quarters get the whole deadline each; the frame completes", async () => {
    // Tile 0 takes 1.5 deadlines whole; each quarter takes a quarter of that (the fake's "slow").
    const first = makeTiles(64, 64, 16)[0] as Tile;
    const f = factory(2, (_n, msg) =>
      msg.type === "tile"
        ? { delayMs: (1.5 * TILE_MS * msg.tile.w * msg.tile.h) / (first.w * first.h) }
        : null,
    );
    const pool = await loadedPool(f);
    const lane = pool.lane("tile");
    const r = recorder();
    lane.start(job([first]), r.handlers);
    await vi.advanceTimersByTimeAsync(TILE_MS + 10);
    expect(f.made.length).toBe(3); // the whole tile overran once
    await vi.advanceTimersByTimeAsync(2 * TILE_MS);
    await settle();
    expect(r.log.errors).toEqual([]);
    expect(r.log.done).toBe(1);
    expect(r.log.rects.map((t) => `${t.x},${t.y} ${t.w}×${t.h}`).sort()).toEqual(
      ["0,0 8×8", "0,8 8×8", "8,0 8×8", "8,8 8×8"]
        .map((q) => q.replace(/^(\d+),(\d+)/, (_m, x, y) => `${first.x + Number(x)},${first.y + Number(y)}`))
        .sort(),
    );
    expect(f.made.length).toBe(3);
  });

  it("a tile that stops two workers in a row fails the run with a clear message", async () => {
    // Every tile holding tile 3's first pixel hangs: tile 3, then the quarter that holds it.
    const t3 = makeTiles(64, 64, 16)[3] as Tile;
    const holds = (t: Tile) => t.x <= t3.x && t3.x < t.x + t.w && t.y <= t3.y && t3.y < t.y + t.h;
    const f = factory(2, (_n, msg) => (msg.type === "tile" && holds(msg.tile) ? "hang" : null));
    const pool = await loadedPool(f);
    const lane = pool.lane("tile");
    const r = recorder();
    lane.start(job(makeTiles(64, 64, 16)), r.handlers);
    await vi.advanceTimersByTimeAsync(TILE_MS + 10);
    expect(r.log.errors).toEqual([]); // retried as its quarters on a fresh worker
    await vi.advanceTimersByTimeAsync(TILE_MS + 10);
    expect(r.log.errors).toEqual([]); // the quarter that hangs, retried once more
    await vi.advanceTimersByTimeAsync(TILE_MS + 10);
    expect(r.log.errors.length).toBe(1);
    expect(r.log.errors[0]).toBe(
      `the tile at ${t3.x},${t3.y} (8×8 pixels) stopped 2 tracer workers in a row (last: it did not answer within ${TILE_MS / 1000} s (it ran that long, or stopped without a word)), so the render was stopped. The scene may be too costly at these settings: try a lower max_depth, a higher min_contribution, or a lower render.max_rays_per_pixel in the scene (each pixel's ray budget).`,
    );
    expect(r.log.done).toBe(0);
    expect(f.made.length).toBe(5);
    // Nothing more happens: the run is over and the fresh workers are idle.
    await vi.advanceTimersByTimeAsync(10 * TILE_MS);
    expect(f.made.length).toBe(5);
    expect(r.log.errors.length).toBe(1);
    // The pool still works.
    const again = recorder();
    lane.start(job(makeTiles(32, 16, 16)), again.handlers);
    await settle();
    expect(again.log.done).toBe(1);
  });

  it("requests and loads queued behind the message that broke the worker reach the fresh one", async () => {
    const f = factory(1, (n, msg) => (n === 0 && isTile(msg) ? "trap" : null));
    const pool = await loadedPool(f);
    const lane = pool.lane("tile");
    const r = recorder();
    lane.start(job(makeTiles(16, 16, 16)), r.handlers);
    const tree = pool.request(0, "trace", { sceneId: 1, options: "{}", x: 2, y: 3 }, (t) => t.tree);
    await settle();
    await expect(tree).resolves.toBe('{"x":2,"y":3}');
    expect(r.log.done).toBe(1);
    expect((f.made[1] as FakeTracerWorker).posted.map((m) => m.type)).toEqual(["load", "trace", "tile"]);
    expect(pool.slots[0]?.requests).toBe(0);
  });

  it("a request a worker dies on rejects with the reason; the next one is answered", async () => {
    const f = factory(1, (n, msg) => (n === 0 && msg.type === "trace" ? "trap" : null));
    const pool = await loadedPool(f);
    const tree = pool.request(0, "trace", { sceneId: 1, options: "{}", x: 0, y: 0 }, (t) => t.tree);
    const failed = expect(tree).rejects.toThrow(`${TRAP_TEXT}, so its worker was replaced`);
    await settle();
    await failed;
    const info = pool.request(0, "info", { sceneId: 1, camera: null }, (t) => t.info);
    await settle();
    await expect(info).resolves.toBe('{"camera":null}');
  });

  it("a request that overruns its deadline rejects after it", async () => {
    const f = factory(1, (n, msg) => (n === 0 && msg.type === "trace" ? "hang" : null));
    const pool = await loadedPool(f);
    let outcome = "";
    pool
      .request(0, "trace", { sceneId: 1, options: "{}", x: 0, y: 0 }, (t) => t.tree)
      .catch((e: Error) => {
        outcome = e.message;
      });
    await vi.advanceTimersByTimeAsync(REQUEST_MS - 10);
    expect(outcome).toBe("");
    await vi.advanceTimersByTimeAsync(20);
    expect(outcome).toBe(
      `it did not answer within ${REQUEST_MS / 1000} s (it ran that long, or stopped without a word), so its worker was replaced`,
    );
  });
});

describe("loads are bounded", () => {
  it("a load that hangs in one worker rejects after its deadline, and the next load works", async () => {
    const f = factory(2, (n, msg) => (n === 1 && msg.type === "load" && msg.sceneId === 2 ? "hang" : null));
    const pool = await loadedPool(f);
    let outcome = "";
    pool.load(2, "{}").then(
      () => {
        outcome = "loaded";
      },
      (e: Error) => {
        outcome = e.message;
      },
    );
    await vi.advanceTimersByTimeAsync(LOAD_MS - 10);
    expect(outcome).toBe("");
    await vi.advanceTimersByTimeAsync(20);
    expect(outcome).toBe(
      `The scene could not be loaded: it did not answer within ${LOAD_MS / 1000} s (it ran that long, or stopped without a word), so its worker was replaced.`,
    );
    const next = pool.load(3, "{}");
    await settle();
    await expect(next).resolves.toBe('{"scene":3}');
    // The fresh worker first took the scene its predecessor had, then the next one.
    expect((f.made[2] as FakeTracerWorker).sent("load").map((m) => m.sceneId)).toEqual([1, 3]);
    expect(pool.hasScene(3)).toBe(true);
  });

  it("a worker that cannot start is retried, then the pool gives up with its text", async () => {
    const f = factory(1, () => null, { startError: "could not start the wasm tracer: no wasm" });
    const pool = new WorkerPool(f.source, { name: "test pool", startError: "no start" });
    const load = pool.load(1, "{}");
    const failed = expect(load).rejects.toThrow(
      `a tracer worker failed ${SLOT_DEATH_LIMIT} times in a row (could not start the wasm tracer: no wasm)`,
    );
    await settle();
    await settle();
    await settle();
    await failed;
    expect(f.made.length).toBe(SLOT_DEATH_LIMIT);
    expect(pool.terminated).toBe(true);
    await expect(pool.load(2, "{}")).rejects.toThrow("failed 3 times in a row");
  });
});

describe("cancelled and abandoned work does not block what comes next", () => {
  it("a cancelled tile still running after the grace period gets its worker replaced, silently", async () => {
    const f = factory(2, (n, msg) => (n < 2 && msg.type === "tile" && msg.generation === 1 ? "hang" : null));
    const pool = await loadedPool(f);
    const t0 = Date.now();
    const lane = pool.lane("tile", { depth: 2 });
    const runaway = recorder();
    lane.start(job(makeTiles(64, 64, 16)), runaway.handlers);
    await vi.advanceTimersByTimeAsync(5_000);
    expect(runaway.log.tiles).toEqual([]);
    const next = recorder();
    lane.start(job(makeTiles(32, 32, 16)), next.handlers);
    await vi.advanceTimersByTimeAsync(GRACE_MS - 10);
    expect(f.made.length).toBe(2);
    expect(next.log.tiles).toEqual([]); // the new frame waits behind the runaway tiles…
    await vi.advanceTimersByTimeAsync(20);
    expect(f.made.length).toBe(4); // …until the grace is over
    await settle();
    expect(next.log.done).toBe(1);
    expect(sorted(next.log.tiles)).toEqual([0, 1, 2, 3]);
    expect([runaway.log.errors, next.log.errors]).toEqual([[], []]);
    // Well short of the tile deadline.
    expect(Date.now() - t0).toBeLessThan(TILE_MS);
  });

  it("a cancelled tile that finishes within the grace period keeps its worker", async () => {
    const f = factory(1);
    const pool = await loadedPool(f);
    const w = f.made[0] as FakeTracerWorker;
    const lane = pool.lane("tile");
    const a = recorder();
    lane.start(job(makeTiles(16, 16, 16)), a.handlers);
    lane.cancel();
    await vi.advanceTimersByTimeAsync(10 * GRACE_MS);
    expect(f.made.length).toBe(1);
    expect(w.terminated).toBe(false);
    expect(a.log).toMatchObject({ tiles: [], errors: [], done: 0 });
  });

  it("an abandoned request rejects at once; its worker is replaced after the grace period", async () => {
    const f = factory(1, (n, msg) => (n === 0 && msg.type === "trace" ? "hang" : null));
    const pool = await loadedPool(f);
    const tree = pool.request(0, "trace", { sceneId: 1, options: "{}", x: 0, y: 0 }, (t) => t.tree);
    const rejected = expect(tree).rejects.toThrow("cancelled");
    await vi.advanceTimersByTimeAsync(3_000);
    pool.abandonRequests("cancelled");
    await rejected;
    const next = pool.load(2, "{}");
    await vi.advanceTimersByTimeAsync(GRACE_MS + 10);
    await expect(next).resolves.toBe('{"scene":2}');
    expect(f.made.length).toBe(2);
    expect(pool.slots[0]?.requests).toBe(0);
  });

  it("RenderPool.cancel() abandons traces in flight (the next scene loads after the grace)", async () => {
    const f = factory(1, (n, msg) => (n === 0 && msg.type === "trace" ? "hang" : null));
    const inspector = new RenderPool(f.source);
    const first = inspector.load(1, "{}");
    await settle();
    await first;
    const tree = inspector.trace(1, "{}", 4, 5);
    const rejected = expect(tree).rejects.toThrow("cancelled");
    inspector.cancel();
    await rejected;
    const next = inspector.load(2, "{}");
    await vi.advanceTimersByTimeAsync(GRACE_MS + 10);
    await expect(next).resolves.toBe('{"scene":2}');
    expect(inspector.restarts).toBe(1);
    await expect(
      (async () => {
        const t = inspector.trace(2, "{}", 1, 1);
        await settle();
        return t;
      })(),
    ).resolves.toBe('{"x":1,"y":1}');
  });
});

describe("isTrap", () => {
  it("tells wasm traps and broken bindings from the core's errors", () => {
    expect(isTrap('{"errors":[],"warnings":[]}')).toBe(false);
    expect(isTrap(new Error("scene 2 is not loaded in this worker"))).toBe(false);
    expect(isTrap(new WebAssembly.RuntimeError("unreachable"))).toBe(true);
    expect(isTrap(new RangeError("Maximum call stack size exceeded"))).toBe(true);
    expect(
      isTrap(new Error("recursive use of an object detected which would lead to unsafe aliasing in rust")),
    ).toBe(true);
    expect(trapText(new WebAssembly.RuntimeError("unreachable"))).toBe(
      "the wasm tracer trapped (RuntimeError: unreachable)",
    );
  });
});

describe("treeSizeProblem", () => {
  it("lets a tree up to the limit through and says how large one past it is", () => {
    const node = '{"kind":"primary","children":[]}';
    expect(treeSizeProblem(node, node.length)).toBeNull();
    const tree = `[${Array.from({ length: 3_000 }, () => node).join(",")}]`;
    expect(treeSizeProblem(tree, 50_000)).toBe(
      "this pixel's ray tree is too large to show (3,000 rays, 0.1 MB of JSON; the page shows up to 0.1 MB): " +
        "lower max_depth or raise min_contribution",
    );
  });
});
