import { describe, expect, it } from "vitest";
import { viridis } from "./colourScale";
import { STATS_WORDS, StatsImage, stopClass, stopNames } from "./stats";

/** A w×h statistics image whose pixel i has depth depths[i] and stop bits stops[i]. */
function image(depths: number[], stops: number[] = []): StatsImage {
  const s = new StatsImage(depths.length, 1);
  const words = new Uint32Array(depths.length * STATS_WORDS);
  depths.forEach((d, i) => {
    words.set([1, d, 0, 2, d, 3 + d, stops[i] ?? 0, 1, 0, 0xff_33_22_11], i * STATS_WORDS);
  });
  s.setTile({ index: 0, x: 0, y: 0, w: depths.length, h: 1 }, words);
  return s;
}

describe("StatsImage", () => {
  it("reads the core's words: rays by kind, depth, nodes, stop bits, colour", () => {
    const s = image([2], [1 | 8]);
    const f = s.figures(0, 0);
    expect(f.rays).toBe(5);
    expect(f.byKind).toEqual([1, 2, 0, 2]);
    expect(f.depth).toBe(2);
    expect(f.nodes).toBe(5);
    expect(f.stop).toEqual(["max_depth", "light_behind_surface"]);
    expect(f.rgb).toEqual([0x11, 0x22, 0x33]);
    // light_behind_surface does not count as a stop of the recursion.
    expect(s.value("stop", 0)).toBe(1);
  });

  it("bins like the core: one bin per value for a small range, at most 32 otherwise", () => {
    const h = image([0, 1, 1, 3]).histogram("depth");
    expect([h.min, h.max, h.mean]).toEqual([0, 3, 1.25]);
    expect(h.bins.map((b) => b.count)).toEqual([1, 2, 0, 1]);
    const big = image(Array.from({ length: 1000 }, (_, i) => i)).histogram("depth");
    expect(big.bins.length).toBeLessThanOrEqual(32);
    expect(big.bins[0]?.from).toBe(0);
    expect(big.bins.at(-1)?.to).toBe(999);
    expect(big.bins.reduce((a, b) => a + b.count, 0)).toBe(1000);
  });

  it("colours stop classes by priority and counts them", () => {
    expect(stopClass(0)).toBe("none");
    expect(stopClass(8)).toBe("none");
    expect(stopClass(2 | 1)).toBe("max_depth");
    expect(stopClass(4 | 1)).toBe("total_internal_reflection");
    expect(stopClass(16 | 4)).toBe("ray_budget");
    expect(stopNames(16 | 2)).toEqual(["min_contribution", "ray_budget"]);
    const s = image([0, 0, 0], [0, 1, 4]);
    expect(s.stopClasses()).toMatchObject({ none: 1, max_depth: 1, total_internal_reflection: 1 });
  });

  it("draws viridis from dark purple to yellow (the core's polynomial)", () => {
    expect(viridis(0)).toEqual([71, 1, 85]);
    const hi = viridis(1);
    expect(hi[0]).toBeGreaterThan(200);
    expect(hi[2]).toBeLessThan(80);
    const m = image([0, 4]).mapRgba("depth");
    expect([...m.slice(0, 4)]).toEqual([...viridis(0), 255]);
    expect([...m.slice(4, 8)]).toEqual([...viridis(1), 255]);
  });
});
