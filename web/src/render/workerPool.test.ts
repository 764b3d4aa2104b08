import { describe, expect, it } from "vitest";
import { drain, FakeTracerWorker, OPTIONS_ERROR, SCENE_ERROR } from "./fakeWorker";
import { RenderPool, type RenderStats } from "./pool";
import { failureFor, type ToWorker } from "./protocol";
import { balancedTiles } from "./schedule";
import { makeTiles, type Tile } from "./tiles";
import { type TileRunHandlers, WorkerPool } from "./workerPool";

const fakes = (n: number, opts: ConstructorParameters<typeof FakeTracerWorker>[0] = {}) =>
  Array.from({ length: n }, () => new FakeTracerWorker(opts));
const poolOf = (workers: FakeTracerWorker[]) =>
  new WorkerPool(workers, { name: "test pool", startError: "no start" });
const job = (tiles: Tile[], options = "{}") => ({ sceneId: 1, options, camera: null, tiles });

/** Handlers that log every callback, and a promise of the run's end. */
function recorder() {
  const log = {
    tiles: [] as { index: number; slot: number }[],
    progress: [] as [number, number][],
    errors: [] as string[],
  };
  let finish: (outcome: string) => void = () => {};
  const ended = new Promise<string>((resolve) => {
    finish = resolve;
  });
  const handlers: TileRunHandlers<"tile"> = {
    tile: (r, slot) => log.tiles.push({ index: r.tile.index, slot }),
    progress: (d, t) => log.progress.push([d, t]),
    done: () => finish("done"),
    error: (e) => {
      log.errors.push(e);
      finish("error");
    },
  };
  return { log, handlers, ended };
}

async function loaded(
  workers: FakeTracerWorker[],
  pool: { load(id: number, json: string): Promise<unknown> },
) {
  const p = pool.load(1, "{}");
  await drain(workers);
  await p;
}

describe("WorkerPool tile lanes", () => {
  it("spreads tiles over every worker, none holding more than its depth, each tile reported once", async () => {
    const w = fakes(3);
    const pool = poolOf(w);
    await loaded(w, pool);
    const lane = pool.lane("tile", { depth: 2 });
    const tiles = makeTiles(80, 48, 16); // 15 tiles
    const r = recorder();
    lane.start(job(tiles), r.handlers);
    // One tile each first, then a second each.
    expect(w.map((f) => f.sent("tile").map((m) => m.tile.index))).toEqual([
      [0, 3],
      [1, 4],
      [2, 5],
    ]);
    expect(await r.ended).toBe("done");
    expect(r.log.tiles.map((t) => t.index).sort((a, b) => a - b)).toEqual(tiles.map((t) => t.index));
    for (const [i, f] of w.entries()) {
      expect(f.maxTilesHeld).toBe(2);
      // Each result is attributed to the worker that rendered it.
      const mine = new Set(f.sent("tile").map((m) => m.tile.index));
      expect(r.log.tiles.filter((t) => t.slot === i).every((t) => mine.has(t.index))).toBe(true);
    }
    expect(r.log.progress[0]).toEqual([0, 15]);
    expect(r.log.progress.at(-1)).toEqual([15, 15]);
    expect(lane.active).toBe(false);
  });

  it("keeps tiles off workers the lane does not accept", async () => {
    const w = fakes(3);
    const pool = poolOf(w);
    await loaded(w, pool);
    const lane = pool.lane("tile", { accepts: (slot) => slot.index !== 1 });
    const r = recorder();
    lane.start(job(makeTiles(64, 64, 16)), r.handlers);
    expect(await r.ended).toBe("done");
    expect(w.map((f) => f.sent("tile").length)).toEqual([expect.any(Number), 0, expect.any(Number)]);
    expect(r.log.tiles.length).toBe(16);
  });

  it("drops a cancelled run's tiles, which still occupy their worker until they are back", () => {
    const [f] = fakes(1, { manual: true }) as [FakeTracerWorker];
    const pool = poolOf([f]);
    pool.load(1, "{}");
    f.answer();
    const lane = pool.lane("tile", { depth: 2 });
    const a = recorder();
    const g1 = lane.start(job(makeTiles(64, 16, 16)), a.handlers);
    expect(f.tilesHeld()).toBe(2);
    const b = recorder();
    const g2 = lane.start(job(makeTiles(32, 16, 16)), b.handlers);
    expect(g2).toBeGreaterThan(g1);
    expect(f.tilesHeld()).toBe(2); // nothing posted over the depth
    f.answer(); // a stale tile comes back: dropped, and its room goes to the new run
    expect(a.log.tiles).toEqual([]);
    expect(f.queue.map((m) => m.type === "tile" && m.generation)).toEqual([g1, g2]);
    f.answer();
    f.answer();
    f.answer();
    expect(b.log.tiles.map((t) => t.index)).toEqual([0, 1]);
    expect(a.log.tiles).toEqual([]);
    expect(a.log.progress).toEqual([[0, 4]]);
    lane.cancel();
    expect(f.answer()).toBe(false);
  });

  it("cancel() stops handing out tiles and silences the run", () => {
    const [f] = fakes(1, { manual: true }) as [FakeTracerWorker];
    const pool = poolOf([f]);
    pool.load(1, "{}");
    f.answer();
    const lane = pool.lane("tile");
    const r = recorder();
    lane.start(job(makeTiles(64, 64, 16)), r.handlers);
    lane.cancel();
    f.answer();
    expect(f.queue.length).toBe(0);
    expect(r.log.tiles).toEqual([]);
    expect(r.log.errors).toEqual([]);
  });

  it("ends the run on a failed tile with the worker's error text, untouched", async () => {
    const w = fakes(2);
    const pool = poolOf(w);
    await loaded(w, pool);
    const lane = pool.lane("tile");
    const r = recorder();
    lane.start(job(makeTiles(64, 64, 16), '{"bad":1}'), r.handlers);
    expect(await r.ended).toBe("error");
    expect(r.log.errors).toEqual([OPTIONS_ERROR]);
    await drain(w);
    expect(r.log.errors.length).toBe(1); // the other worker's failure is not reported again
    expect(w.map((f) => f.sent("tile").length)).toEqual([1, 1]);
  });

  it("reports an empty run as progress 0 of 0 and done, and lets done() start the next run", () => {
    const pool = poolOf(fakes(1, { manual: true }));
    const lane = pool.lane("tile");
    const calls: string[] = [];
    lane.start(job([]), {
      tile() {},
      progress: (d, t) => calls.push(`progress ${d}/${t}`),
      done: () => {
        calls.push("done");
        expect(lane.active).toBe(false);
        lane.start(job([]), { tile() {}, done: () => calls.push("second done"), error() {} });
      },
      error() {},
    });
    expect(calls).toEqual(["progress 0/0", "done", "second done"]);
  });

  it("has one lane per message kind", () => {
    const pool = poolOf(fakes(1));
    pool.lane("tile");
    pool.lane("mask-tile");
    expect(() => pool.lane("tile")).toThrow("lane already");
  });
});

describe("WorkerPool scene loading", () => {
  it("resolves when every worker has the scene, with its scene_info", async () => {
    const w = fakes(2, { manual: true });
    const pool = poolOf(w);
    let info: string | null = null;
    pool.load(3, "{}").then((i) => {
      info = i;
    });
    w[0]?.answer();
    await Promise.resolve();
    expect(info).toBeNull();
    expect(pool.hasScene(3)).toBe(false);
    w[1]?.answer();
    await Promise.resolve();
    expect(info).toBe('{"scene":3}');
    expect(pool.hasScene(3)).toBe(true);
    expect(pool.slots.map((s) => s.loadedScene)).toEqual([3, 3]);
    // A load on its way replaces the scene before any later message: scene 3 is no longer there.
    pool.load(4, "{}");
    expect(pool.hasScene(3)).toBe(false);
  });

  it("rejects with the worker's error text, untouched; the workers keep their scene", async () => {
    const w = fakes(2);
    const pool = poolOf(w);
    await pool.load(1, "{}");
    const bad = pool.load(2, '{"bad":true}');
    await expect(bad).rejects.toThrow(SCENE_ERROR);
    await bad.catch((e: Error) => expect(e.message).toBe(SCENE_ERROR));
    await drain(w);
    expect(pool.hasScene(1)).toBe(true);
  });

  it("shares a load of the latest scene id in flight, and loads an older id again", async () => {
    const w = fakes(2);
    const pool = poolOf(w);
    const a = pool.load(1, "{}");
    expect(pool.load(1, "{}")).toBe(a);
    expect(w.map((f) => f.sent("load").length)).toEqual([1, 1]);
    // 1, 2, then 1 again: the workers end with scene 1, so it is posted again.
    const b = pool.load(2, "{}");
    const c = pool.load(1, "{}");
    expect(c).not.toBe(a);
    expect(w.map((f) => f.sent("load").map((m) => m.sceneId))).toEqual([
      [1, 2, 1],
      [1, 2, 1],
    ]);
    expect(pool.hasScene(1)).toBe(false); // loads still on their way
    await expect(Promise.all([a, b, c])).resolves.toEqual(['{"scene":1}', '{"scene":2}', '{"scene":1}']);
    expect(pool.hasScene(1)).toBe(true);
  });
});

describe("WorkerPool requests", () => {
  it("routes each reply to its own request by id, errors untouched, and counts requests per worker", async () => {
    const w = fakes(2, { manual: true });
    const pool = poolOf(w);
    const p = pool.load(1, "{}");
    for (const f of w) f.answer();
    await p;
    const t1 = pool.request(1, "trace", { sceneId: 1, options: "{}", x: 3, y: 4 }, (r) => r.tree);
    const t2 = pool.request(1, "trace", { sceneId: 1, options: "{}", x: 5, y: 6 }, (r) => r.tree);
    const i1 = pool.request(1, "info", { sceneId: 1, camera: null }, (r) => r.info);
    expect(pool.slots.map((s) => s.requests)).toEqual([0, 3]);
    const [r1, r2, r3] = w[1]?.sent("trace").concat() ?? [];
    const info = w[1]?.sent("info")[0];
    if (!r1 || !r2 || r3 || !info) throw new Error("expected two traces and an info on worker 1");
    expect(new Set([r1.requestId, r2.requestId, info.requestId]).size).toBe(3);
    // Replies in any order reach their own promise.
    w[1]?.emit({ type: "trace", requestId: r2.requestId, tree: "B" });
    w[1]?.emit(failureFor(r1, '{"errors":[{"path":"x","message":"out of range"}]}'));
    w[1]?.emit({ type: "info", requestId: info.requestId, info: "I" });
    await expect(t2).resolves.toBe("B");
    await expect(t1).rejects.toThrow('{"errors":[{"path":"x","message":"out of range"}]}');
    await expect(i1).resolves.toBe("I");
    expect(pool.slots.map((s) => s.requests)).toEqual([0, 0]);
  });

  it("answers a request through the worker's scene guard", async () => {
    const w = fakes(1);
    const pool = poolOf(w);
    await expect(pool.request(0, "info", { sceneId: 9, camera: null }, (r) => r.info)).rejects.toThrow(
      "scene 9 is not loaded in this worker",
    );
  });

  it("a trace request is answered while the worker also renders tiles", async () => {
    const w = fakes(1);
    const pool = poolOf(w);
    await loaded(w, pool);
    const lane = pool.lane("tile", { depth: 2 });
    const r = recorder();
    lane.start(job(makeTiles(64, 64, 16)), r.handlers);
    const tree = pool.request(0, "trace", { sceneId: 1, options: "{}", x: 7, y: 8 }, (t) => t.tree);
    await expect(tree).resolves.toBe('{"x":7,"y":8}');
    expect(await r.ended).toBe("done");
    expect(r.log.tiles.length).toBe(16);
  });
});

describe("WorkerPool failures", () => {
  it("a fatal worker ends the run, the loads and the requests waiting on the pool, with its text", async () => {
    const w = fakes(2, { manual: true });
    const pool = poolOf(w);
    pool.load(1, "{}");
    for (const f of w) f.answer();
    const lane = pool.lane("tile");
    const r = recorder();
    lane.start(job(makeTiles(64, 64, 16)), r.handlers);
    const load = pool.load(2, "{}");
    const req = pool.request(0, "trace", { sceneId: 1, options: "{}", x: 0, y: 0 }, (t) => t.tree);
    w[1]?.emit({ type: "fatal", error: "could not start the wasm tracer: boom" });
    expect(r.log.errors).toEqual(["could not start the wasm tracer: boom"]);
    await expect(load).rejects.toThrow("could not start the wasm tracer: boom");
    await expect(req).rejects.toThrow("could not start the wasm tracer: boom");
    expect(pool.slots.map((s) => s.requests)).toEqual([0, 0]);
    // Late answers to what was rejected change nothing.
    for (const f of w) while (f.answer());
    expect(r.log.tiles).toEqual([]);
  });

  it("a worker that fails to start without a message reports the pool's own text", async () => {
    const w = fakes(1, { manual: true });
    const pool = poolOf(w);
    const load = pool.load(1, "{}");
    w[0]?.onerror?.({ message: "" } as ErrorEvent);
    await expect(load).rejects.toThrow("no start");
  });

  it("terminate() stops the workers, silences runs and rejects requests with its reason", async () => {
    const w = fakes(2, { manual: true });
    const pool = poolOf(w);
    pool.load(1, "{}");
    for (const f of w) f.answer();
    const lane = pool.lane("tile");
    const r = recorder();
    lane.start(job(makeTiles(64, 64, 16)), r.handlers);
    const req = pool.request(0, "trace", { sceneId: 1, options: "{}", x: 0, y: 0 }, (t) => t.tree);
    pool.terminate("gone");
    expect(w.every((f) => f.terminated)).toBe(true);
    await expect(req).rejects.toThrow("gone");
    await expect(pool.request(0, "info", { sceneId: 1, camera: null }, (t) => t.info)).rejects.toThrow(
      "gone",
    );
    await expect(pool.load(3, "{}")).rejects.toThrow("gone");
    expect(r.log.errors).toEqual([]);
    lane.start(job(makeTiles(16, 16, 16)), r.handlers); // posts nothing (a fake throws on that)
    expect(pool.terminated).toBe(true);
  });

  it("needs a worker", () => {
    expect(() => poolOf([])).toThrow("test pool needs at least one worker");
  });
});

describe("failureFor", () => {
  it("answers every message with its own error variant, the text untouched", () => {
    const tile = { index: 2, x: 0, y: 0, w: 1, h: 1 };
    const e = '{"errors":[]}';
    const msgs: ToWorker[] = [
      { type: "load", sceneId: 4, sceneJson: "{}" },
      { type: "tile", generation: 7, sceneId: 4, options: "{}", camera: null, tile },
      { type: "mask-tile", generation: 8, sceneId: 4, options: "{}", camera: null, tile },
      { type: "trace", requestId: 5, sceneId: 4, options: "{}", x: 0, y: 0 },
      { type: "info", requestId: 6, sceneId: 4, camera: null },
      { type: "sweep-render", requestId: 9, sceneId: 4, options: "{}", camera: "{}", runs: 1 },
    ];
    expect(msgs.map((m) => failureFor(m, e))).toEqual([
      { type: "load-error", sceneId: 4, error: e },
      { type: "tile-error", generation: 7, tile, error: e },
      { type: "mask-error", generation: 8, tile, error: e },
      { type: "request-error", requestId: 5, error: e },
      { type: "request-error", requestId: 6, error: e },
      { type: "request-error", requestId: 9, error: e },
    ]);
  });
});

describe("RenderPool on the shared pool (asynchronous fake workers)", () => {
  it("renders a frame over every worker: every pixel once, with the frame's stats", async () => {
    const w = fakes(2, { build: "simd" });
    let clock = 100;
    const pool = new RenderPool(w, () => clock, { inFlight: 2 });
    expect(JSON.parse(await pool.load(1, "{}"))).toEqual({ scene: 1 });
    expect(pool.build).toBe("simd");
    const [width, height] = [100, 70];
    const image = new Uint8Array(width * height * 4);
    const painted = new Uint8Array(width * height);
    const tiles = balancedTiles(width, height, { workers: pool.size, maxSize: 32 });
    const stats = await new Promise<RenderStats>((resolve, reject) => {
      pool.render(job(tiles), {
        tile(t, rgba) {
          clock += 1;
          for (let y = 0; y < t.h; y++) {
            image.set(rgba.subarray(y * t.w * 4, (y + 1) * t.w * 4), ((t.y + y) * width + t.x) * 4);
            for (let x = 0; x < t.w; x++) {
              const i = (t.y + y) * width + t.x + x;
              painted[i] = (painted[i] ?? 0) + 1;
            }
          }
        },
        progress() {},
        done: resolve,
        error: (m) => reject(new Error(m)),
      });
    });
    expect(painted.every((c) => c === 1)).toBe(true);
    expect([image[(5 * width + 7) * 4], image[(5 * width + 7) * 4 + 1]]).toEqual([7, 5]);
    expect(stats).toMatchObject({
      ms: tiles.length,
      rays: width * height + 3 * tiles.length,
      counts: [width * height, tiles.length, 0, 2 * tiles.length],
      tiles: tiles.length,
      workers: 2,
      build: "simd",
      generation: pool.generation,
    });
    expect(stats.busyMs[0]).toBeCloseTo(w[0]?.tileMs ?? -1, 9);
    expect(stats.busyMs[1]).toBeCloseTo(w[1]?.tileMs ?? -1, 9);
    expect(w.every((f) => f.maxTilesHeld === 2)).toBe(true);
  });

  it("a tile for a scene the workers do not hold fails with the worker's guard text", async () => {
    const w = fakes(1);
    const pool = new RenderPool(w);
    await pool.load(1, "{}");
    const error = await new Promise<string>((resolve) => {
      pool.render(
        { sceneId: 2, options: "{}", camera: null, tiles: makeTiles(16, 16, 8) },
        { tile() {}, progress() {}, done: () => resolve("done"), error: resolve },
      );
    });
    expect(error).toBe("scene 2 is not loaded in this worker");
  });

  it("the click tracer answers trace and info requests by id", async () => {
    const w = fakes(1);
    const inspector = new RenderPool(w);
    await inspector.load(1, "{}");
    const [a, b, c] = await Promise.all([
      inspector.trace(1, "{}", 1, 2),
      inspector.info(1, '{"width":8}'),
      inspector.trace(1, "{}", 3, 4),
    ]);
    expect([a, b, c]).toEqual(['{"x":1,"y":2}', '{"camera":"{\\"width\\":8}"}', '{"x":3,"y":4}']);
    inspector.terminate();
    await expect(inspector.trace(1, "{}", 0, 0)).rejects.toThrow("worker pool terminated");
  });
});
