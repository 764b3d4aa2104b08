import { describe, expect, it } from "vitest";
import { type Box, type LabelRequest, overlaps, placeLabels } from "./labelLayout";

const req = (x: number, y: number, priority = 0, w = 80, h = 18): LabelRequest => ({
  text: `label at ${x},${y}`,
  at: { x, y },
  side: "left",
  priority,
  w,
  h,
});

/** A seeded generator (mulberry32), so a failing case can be replayed. */
function rng(seed: number): () => number {
  let a = seed >>> 0;
  return () => {
    a = (a + 0x6d2b79f5) >>> 0;
    let t = a;
    t = Math.imul(t ^ (t >>> 15), t | 1);
    t ^= t + Math.imul(t ^ (t >>> 7), t | 61);
    return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
  };
}

describe("placeLabels (the overlay's collision-avoiding label layout)", () => {
  it("keeps a lone label beside its point, on its side", () => {
    const { placed } = placeLabels([req(100, 100)], { w: 400, h: 300 });
    expect(placed).toHaveLength(1);
    expect(placed[0]?.box).toEqual({ x: 14, y: 91, w: 80, h: 18 });
    expect(placed[0]?.leader).toBe(false);
  });

  it("moves labels of one point apart instead of stacking them", () => {
    const { placed, dropped } = placeLabels([req(200, 150), req(200, 150), req(200, 150)], {
      w: 400,
      h: 300,
    });
    expect(dropped).toBe(0);
    const boxes = placed.map((p) => p.box);
    for (let i = 0; i < boxes.length; i++)
      for (let j = i + 1; j < boxes.length; j++)
        expect(overlaps(boxes[i] as Box, boxes[j] as Box)).toBe(false);
    expect(placed.filter((p) => p.leader).length).toBeGreaterThan(0);
  });

  it("never covers an obstacle (the selected ray's hit point) and stays inside the canvas", () => {
    const hit: Box = { x: 90, y: 90, w: 20, h: 20 };
    const { placed } = placeLabels([req(100, 100), req(395, 295)], { w: 400, h: 300 }, [hit]);
    for (const p of placed) {
      expect(overlaps(p.box, hit)).toBe(false);
      expect(p.box.x).toBeGreaterThanOrEqual(1);
      expect(p.box.x + p.box.w).toBeLessThanOrEqual(399);
      expect(p.box.y + p.box.h).toBeLessThanOrEqual(299);
    }
  });

  it("places the higher priority first and drops what fits nowhere", () => {
    // a canvas with room for one label only
    const { placed, dropped } = placeLabels([req(50, 12, 5), req(50, 12, 0)], { w: 150, h: 24 }, []);
    expect(placed).toHaveLength(1);
    expect(placed[0]?.request.priority).toBe(0);
    expect(dropped).toBe(1);
  });

  it("no two placed labels overlap, over many random crowded scenes", () => {
    const r = rng(12);
    for (let k = 0; k < 200; k++) {
      const n = 1 + Math.floor(r() * 20);
      const reqs = Array.from({ length: n }, (_, i) =>
        req(r() * 300, r() * 300, Math.floor(r() * 5), 30 + r() * 150, 14 + r() * 10 + (i % 2)),
      );
      const obstacle: Box = { x: r() * 280, y: r() * 280, w: 20, h: 20 };
      const { placed, dropped } = placeLabels(reqs, { w: 300, h: 300 }, [obstacle]);
      expect(placed.length + dropped).toBe(n);
      for (let i = 0; i < placed.length; i++) {
        const a = placed[i]?.box as Box;
        expect(overlaps(a, obstacle)).toBe(false);
        for (let j = i + 1; j < placed.length; j++) expect(overlaps(a, placed[j]?.box as Box)).toBe(false);
      }
    }
  });
});
