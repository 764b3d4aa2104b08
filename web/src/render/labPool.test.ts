import { describe, expect, it } from "vitest";
import { drain, FakeTracerWorker, OPTIONS_ERROR, pixels, SCENE_ERROR } from "./fakeWorker";
import { LabPool, type MaskListener } from "./labPool";
import { makeTiles, type Tile } from "./tiles";

const fakes = (n: number, manual = false) =>
  Array.from({ length: n }, () => new FakeTracerWorker({ manual }));
const camera = (width: number, height: number) => JSON.stringify({ width, height });

function maskRecorder() {
  const log = { tiles: [] as { tile: Tile; count: number; first: number }[], errors: [] as string[] };
  let finish: (total: { count: number; ms: number } | string) => void = () => {};
  const ended = new Promise<{ count: number; ms: number } | string>((resolve) => {
    finish = resolve;
  });
  const listener: MaskListener = {
    tile: (tile, rgba, count) => log.tiles.push({ tile, count, first: rgba[0] ?? -1 }),
    done: (total) => finish(total),
    error: (message) => {
      log.errors.push(message);
      finish(message);
    },
  };
  return { log, listener, ended };
}

describe("LabPool", () => {
  it("loads a scene once per scene id, sharing a load in flight, and retries after an error", async () => {
    const w = fakes(2);
    const lab = new LabPool(w);
    await Promise.all([lab.ensureScene(1, "{}"), lab.ensureScene(1, "{}")]);
    await lab.ensureScene(1, "{}");
    expect(w.map((f) => f.sent("load").length)).toEqual([1, 1]);
    await lab.ensureScene(2, "{}");
    expect(w.map((f) => f.sent("load").length)).toEqual([2, 2]);
    await expect(lab.ensureScene(3, '"bad"')).rejects.toThrow(SCENE_ERROR);
    await drain(w);
    await expect(lab.ensureScene(3, '"bad"')).rejects.toThrow(SCENE_ERROR);
    expect(w.map((f) => f.sent("load").length)).toEqual([4, 4]);
  });

  it("loads a scene again when another is on its way to the workers", async () => {
    const w = fakes(1, true);
    const lab = new LabPool(w);
    const one = lab.ensureScene(1, "{}");
    w[0]?.answer();
    await one;
    lab.ensureScene(2, "{}");
    lab.ensureScene(1, "{}");
    expect(w[0]?.sent("load").map((m) => m.sceneId)).toEqual([1, 2, 1]);
  });

  it("renders a mask tile by tile over every worker and sums the counts", async () => {
    const w = fakes(3);
    let clock = 0;
    const lab = new LabPool(w, () => (clock += 5));
    await lab.ensureScene(1, "{}");
    const tiles = makeTiles(50, 40, 16); // 4 × 3 tiles, 50 columns in all per tile row
    const r = maskRecorder();
    lab.renderMask({ sceneId: 1, options: "{}", camera: null, tiles }, r.listener);
    expect(w.map((f) => f.sent("mask-tile").length)).toEqual([1, 1, 1]);
    const total = await r.ended;
    expect(total).toEqual({ count: 50 * 3, ms: 5 });
    expect(r.log.tiles.map((t) => t.tile.index).sort((a, b) => a - b)).toEqual(tiles.map((t) => t.index));
    expect(r.log.tiles.every((t) => t.count === t.tile.w && t.first === t.tile.x % 256)).toBe(true);
    expect(w.every((f) => f.maxTilesHeld === 1)).toBe(true);
  });

  it("an empty mask is done at once with nothing counted", () => {
    const lab = new LabPool(fakes(1, true));
    const r = maskRecorder();
    lab.renderMask({ sceneId: 1, options: "{}", camera: null, tiles: [] }, r.listener);
    return expect(r.ended).resolves.toEqual({ count: 0, ms: 0 });
  });

  it("cancelMask and a new mask drop the old mask's tiles", async () => {
    const [f] = fakes(1, true) as [FakeTracerWorker];
    const lab = new LabPool([f]);
    const loading = lab.ensureScene(1, "{}");
    f.answer();
    await loading;
    const a = maskRecorder();
    lab.renderMask({ sceneId: 1, options: "{}", camera: null, tiles: makeTiles(32, 32, 16) }, a.listener);
    const b = maskRecorder();
    lab.renderMask({ sceneId: 1, options: "{}", camera: null, tiles: makeTiles(16, 16, 16) }, b.listener);
    expect(f.tilesHeld()).toBe(1);
    f.answer(); // the old mask's tile: dropped
    f.answer();
    await expect(b.ended).resolves.toEqual({ count: 16, ms: expect.any(Number) });
    expect(a.log.tiles).toEqual([]);
    const c = maskRecorder();
    lab.renderMask({ sceneId: 1, options: "{}", camera: null, tiles: makeTiles(32, 32, 16) }, c.listener);
    lab.cancelMask();
    f.answer();
    expect(f.queue.length).toBe(0);
    expect(c.log.tiles).toEqual([]);
  });

  it("reports a mask tile's error text untouched and stops the mask", async () => {
    const w = fakes(2);
    const lab = new LabPool(w);
    await lab.ensureScene(1, "{}");
    const r = maskRecorder();
    lab.renderMask(
      { sceneId: 1, options: '{"bad":1}', camera: null, tiles: makeTiles(64, 64, 16) },
      r.listener,
    );
    await expect(r.ended).resolves.toBe(OPTIONS_ERROR);
    await drain(w);
    expect(r.log.errors).toEqual([OPTIONS_ERROR]);
    expect(w.map((f) => f.sent("mask-tile").length)).toEqual([1, 1]);
  });

  it("keeps mask tiles off a worker rendering a sweep, and sends sweeps to a free worker", async () => {
    const w = fakes(2, true);
    const lab = new LabPool(w);
    const loading = lab.ensureScene(1, "{}");
    for (const f of w) f.answer();
    await loading;
    expect(lab.freeForSweep).toBe(2);
    const sweep = lab.sweepRender(1, "{}", camera(4, 3), 3);
    expect(w.map((f) => f.sent("sweep-render").length)).toEqual([1, 0]);
    expect(lab.freeForSweep).toBe(1);
    const r = maskRecorder();
    lab.renderMask({ sceneId: 1, options: "{}", camera: null, tiles: makeTiles(32, 16, 16) }, r.listener);
    expect(w.map((f) => f.sent("mask-tile").length)).toEqual([0, 1]);
    expect(lab.freeForSweep).toBe(0);
    w[0]?.answer(); // the sweep is back: worker 0 may take the second mask tile
    const result = await sweep;
    expect(result.times).toEqual([1, 2, 3]);
    expect(result.counts).toEqual([12, 0, 0, 0]);
    expect(result.rgba).toEqual(new Uint8Array(pixels(0, 0, 4, 3, 0)));
    expect(w.map((f) => f.sent("mask-tile").length)).toEqual([1, 1]);
    for (const f of w) f.answer();
    await expect(r.ended).resolves.toEqual({ count: 32, ms: expect.any(Number) });
  });

  it("rejects a sweep render with the worker's error text", async () => {
    const w = fakes(1);
    const lab = new LabPool(w);
    await lab.ensureScene(1, "{}");
    await expect(lab.sweepRender(1, '{"bad":1}', camera(2, 2), 1)).rejects.toThrow(OPTIONS_ERROR);
    expect(lab.freeForSweep).toBe(1);
  });

  it("renders the reference in row bands over every worker and assembles them", async () => {
    const w = fakes(2);
    const lab = new LabPool(w);
    await lab.ensureScene(1, "{}");
    const [width, height] = [5, 13];
    const ref = await lab.renderSplit(1, "{}", camera(width, height), width, height);
    const bands = w.flatMap((f) => f.sent("tile"));
    expect(bands.length).toBe(8); // 4 per worker
    expect(w.every((f) => f.sent("tile").length > 0 && f.maxTilesHeld === 1)).toBe(true);
    const expected = new Uint8Array(pixels(0, 0, width, height, 0));
    // Channel 2 holds the lane's generation; the rest is the image.
    const generation = bands[0]?.generation ?? -1;
    for (let i = 2; i < expected.length; i += 4) expected[i] = generation;
    expect(ref.rgba).toEqual(expected);
    expect(ref.counts).toEqual([width * height, 8, 0, 16]);
    expect(ref.ms).toBeCloseTo(width * height * 0.01, 9);
  });

  it("rejects the reference with a band's error, and with 'cancelled' when terminated", async () => {
    const w = fakes(2);
    const lab = new LabPool(w);
    await lab.ensureScene(1, "{}");
    await expect(lab.renderSplit(1, '{"bad":1}', camera(4, 4), 4, 4)).rejects.toThrow(OPTIONS_ERROR);
    const split = lab.renderSplit(1, "{}", camera(4, 4), 4, 4);
    const sweep = lab.sweepRender(1, "{}", camera(4, 4), 1);
    lab.terminate();
    await expect(split).rejects.toThrow("cancelled");
    await expect(sweep).rejects.toThrow("cancelled");
    await expect(lab.sweepRender(1, "{}", camera(4, 4), 1)).rejects.toThrow("the lab workers are gone");
  });

  it("a broken worker ends the mask, the sweep and the reference in flight with its text", async () => {
    const w = fakes(2, true);
    const lab = new LabPool(w);
    const loading = lab.ensureScene(1, "{}");
    for (const f of w) f.answer();
    await loading;
    const r = maskRecorder();
    lab.renderMask({ sceneId: 1, options: "{}", camera: null, tiles: makeTiles(64, 64, 16) }, r.listener);
    const sweep = lab.sweepRender(1, "{}", camera(4, 4), 1);
    const split = lab.renderSplit(1, "{}", camera(4, 4), 4, 4);
    w[0]?.onerror?.({ message: "" } as ErrorEvent);
    await expect(r.ended).resolves.toBe("a lab worker failed to start");
    await expect(sweep).rejects.toThrow("a lab worker failed to start");
    await expect(split).rejects.toThrow("a lab worker failed to start");
  });

  it("needs a worker", () => {
    expect(() => new LabPool([])).toThrow("LabPool needs at least one worker");
  });
});
