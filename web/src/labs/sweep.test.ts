import { describe, expect, it } from "vitest";
import {
  cutoffLabel,
  FULL_GRID,
  imageError,
  makeRow,
  markPareto,
  median,
  paretoFront,
  SMALL_GRID,
  sizedCamera,
  summarize,
  sweepGrid,
} from "./sweep";

describe("sweep grid", () => {
  it("is the CLI's grid: 9 depths × 5 cutoffs × 3 offsets, offset-major", () => {
    const g = sweepGrid(FULL_GRID);
    expect(g).toHaveLength(9 * 5 * 3);
    expect(g[0]).toEqual({ offset: "robust", max_depth: 0, min_contribution: 0 });
    expect(g[4]).toEqual({ offset: "robust", max_depth: 0, min_contribution: 1 / 16 });
    expect(g[5]).toEqual({ offset: "robust", max_depth: 1, min_contribution: 0 });
    expect(g.at(-1)).toEqual({ offset: "none", max_depth: 8, min_contribution: 1 / 16 });
    expect(new Set(g.map((s) => `${s.offset}/${s.max_depth}/${s.min_contribution}`)).size).toBe(g.length);
  });
  it("has a small variant for tests", () => {
    expect(sweepGrid(SMALL_GRID)).toHaveLength(4 * 3 * 2);
  });
  it("resizes the camera to the longer side, keeping the aspect", () => {
    const cam = {
      eye: [0, 0, 5],
      target: [0, 0, 0],
      up: [0, 1, 0],
      fov_y_deg: 40,
      width: 400,
      height: 300,
    } as const;
    const s = sizedCamera({ ...cam, eye: [0, 0, 5], target: [0, 0, 0], up: [0, 1, 0] }, 128);
    expect([s.width, s.height]).toEqual([128, 96]);
    expect(sizedCamera({ ...s }, 1000)).toMatchObject({ width: 128, height: 96 });
    expect(sizedCamera({ ...s, width: 1000, height: 1 }, 10)).toMatchObject({ width: 10, height: 1 });
  });
});

describe("image error", () => {
  it("is zero for identical images and counts levels as the CLI", () => {
    const a = [10, 20, 30, 255, 0, 0, 0, 255];
    expect(imageError(a, a)).toEqual({ max_diff: 0, rmse: 0, share_over_one: 0 });
    const b = [...a];
    b[0] = 13;
    const e = imageError(b, a);
    expect(e.max_diff).toBe(3);
    expect(e.rmse).toBeCloseTo(Math.sqrt(9 / 6), 12);
    expect(e.share_over_one).toBe(0.5);
  });
  it("ignores alpha and treats one level as close", () => {
    const a = [0, 0, 0, 0, 100, 100, 100, 255];
    const b = [1, 1, 1, 255, 100, 99, 100, 0];
    const e = imageError(b, a);
    expect(e.max_diff).toBe(1);
    expect(e.share_over_one).toBe(0);
  });
  it("rejects images of different sizes", () => {
    expect(() => imageError([0, 0, 0, 0], [0, 0, 0, 0, 0, 0, 0, 0])).toThrow();
  });
});

describe("median and Pareto front", () => {
  it("takes the median of odd and even lists without sorting the input", () => {
    const v = [3, 1, 2];
    expect(median(v)).toBe(2);
    expect(v).toEqual([3, 1, 2]);
    expect(median([4, 1, 2, 3])).toBe(2.5);
    expect(() => median([])).toThrow();
  });
  it("keeps only undominated points (the CLI's test case)", () => {
    const pts = [
      [1, 5],
      [2, 1],
      [3, 1],
      [1.5, 6],
      [0.5, 9],
    ] as const;
    expect(paretoFront(pts)).toEqual([true, true, false, false, true]);
  });
  it("keeps ties (equal points dominate neither)", () => {
    expect(
      paretoFront([
        [1, 1],
        [1, 1],
      ]),
    ).toEqual([true, true]);
  });
});

describe("summary", () => {
  const err = (rmse: number, share: number, max = 1) => ({ max_diff: max, rmse, share_over_one: share });
  const rows = markPareto([
    makeRow(
      { offset: "robust", max_depth: 0, min_contribution: 0 },
      [1, 1.2, 0.9],
      [100, 0, 0, 100],
      err(30, 0.5, 160),
    ),
    makeRow({ offset: "robust", max_depth: 3, min_contribution: 0 }, [10], [100, 80, 40, 300], err(0.05, 0)),
    makeRow(
      { offset: "robust", max_depth: 3, min_contribution: 1 / 256 },
      [4],
      [100, 40, 20, 200],
      err(0.2, 0.0005, 2),
    ),
    makeRow(
      { offset: "robust", max_depth: 3, min_contribution: 1 / 16 },
      [3],
      [100, 20, 10, 150],
      err(1.5, 0.1, 9),
    ),
    makeRow(
      { offset: "none", max_depth: 3, min_contribution: 1 / 256 },
      [4.5],
      [100, 40, 20, 200],
      err(12, 0.3, 90),
    ),
  ]);
  it("marks the Pareto front on time and RMSE", () => {
    expect(rows.map((r) => r.pareto)).toEqual([true, true, true, true, false]);
    expect(rows[0]?.ms).toBe(1);
    expect(rows[0]?.rays).toBe(200);
  });
  it("quotes the deepest setting with and without each cutoff and the recommended one", () => {
    const s = summarize(rows, { ms: 50, rays: 5000 });
    expect(s.deepest).toBe(3);
    expect(s.noCutoff?.ms).toBe(10);
    expect(s.cutoffs.map((r) => r.setting.min_contribution)).toEqual([1 / 256, 1 / 16]);
    // fastest robust within one level on 99.9 % of pixels: depth 3, cutoff 1/256 (1/16 is off on 10 %)
    expect(s.recommended?.setting).toEqual({ offset: "robust", max_depth: 3, min_contribution: 1 / 256 });
    expect(s.front.map((r) => r.ms)).toEqual([1, 3, 4, 10]);
  });
  it("labels cutoffs as fractions", () => {
    expect(cutoffLabel(0)).toBe("0");
    expect(cutoffLabel(1 / 256)).toBe("1/256");
    expect(cutoffLabel(0.004)).toBe("1/250");
    expect(cutoffLabel(0.3)).toBe("0.3");
  });
});
