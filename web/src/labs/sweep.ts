// Speed against error, the in-app version of `raytree bench` (wasm-core/src/bin/raytree/bench.rs):
// the grid of settings, the image error against a reference, the median of timings, the Pareto
// front and the numbers the panel quotes. Pure functions (no DOM, no workers); see sweep.test.ts.
import type { CameraSpec, OffsetMethod } from "../core/types";

/** The CLI's grid: max_depth 0…8 × these cutoffs × the three offset methods. */
export const SWEEP_MIN_CONTRIBUTIONS: readonly number[] = [0, 1 / 1024, 1 / 256, 1 / 64, 1 / 16];
export const SWEEP_OFFSETS: readonly OffsetMethod[] = ["robust", "fixed", "none"];
export const SWEEP_MAX_DEPTH = 8;
/** The reference: what `raytree bench` compares with (here in f32, the only browser build). */
export const REFERENCE_SETTING: SweepSetting = { offset: "robust", max_depth: 32, min_contribution: 0 };

export interface SweepSetting {
  offset: OffsetMethod;
  max_depth: number;
  min_contribution: number;
}

export interface GridSpec {
  maxDepth: number;
  minContributions: readonly number[];
  offsets: readonly OffsetMethod[];
  /** Longer side of the sweep's images, in pixels. */
  maxSide: number;
  /** Timed runs per setting (the median is kept). */
  runs: number;
}

export const FULL_GRID: GridSpec = {
  maxDepth: SWEEP_MAX_DEPTH,
  minContributions: SWEEP_MIN_CONTRIBUTIONS,
  offsets: SWEEP_OFFSETS,
  maxSide: 128,
  runs: 3,
};

/** `?sweep=small`: a quick grid for tests and slow machines. */
export const SMALL_GRID: GridSpec = {
  maxDepth: 3,
  minContributions: [0, 1 / 256, 1 / 16],
  offsets: ["robust", "fixed"],
  maxSide: 64,
  runs: 1,
};

/** The settings of a grid, in the CLI's order: offset, then max_depth, then min_contribution. */
export function sweepGrid(g: Pick<GridSpec, "maxDepth" | "minContributions" | "offsets">): SweepSetting[] {
  const out: SweepSetting[] = [];
  for (const offset of g.offsets)
    for (let max_depth = 0; max_depth <= g.maxDepth; max_depth++)
      for (const min_contribution of g.minContributions) out.push({ offset, max_depth, min_contribution });
  return out;
}

/** The camera resized so its longer side is at most maxSide (aspect kept), as `raytree bench --size`. */
export function sizedCamera(cam: CameraSpec, maxSide: number): CameraSpec {
  const scale = Math.min(1, maxSide / Math.max(cam.width, cam.height));
  return {
    eye: cam.eye,
    target: cam.target,
    up: cam.up,
    fov_y_deg: cam.fov_y_deg,
    width: Math.max(1, Math.round(cam.width * scale)),
    height: Math.max(1, Math.round(cam.height * scale)),
  };
}

export interface ImageError {
  /** Largest difference of any RGB channel, in 8-bit levels. */
  max_diff: number;
  /** Root-mean-square difference over all RGB channels, in levels. */
  rmse: number;
  /** Share (0…1) of pixels with some channel more than one level off. */
  share_over_one: number;
}

/** Compares two RGBA8 buffers of equal length over RGB (alpha ignored); as `raytree::bench::image_error`. */
export function imageError(actual: ArrayLike<number>, reference: ArrayLike<number>): ImageError {
  if (actual.length !== reference.length) throw new Error("images differ in size");
  const pixels = Math.floor(actual.length / 4);
  let maxDiff = 0;
  let sumSq = 0;
  let over = 0;
  for (let p = 0; p < pixels; p++) {
    let worst = 0;
    for (let c = 0; c < 3; c++) {
      const i = p * 4 + c;
      const d = Math.abs((actual[i] ?? 0) - (reference[i] ?? 0));
      if (d > worst) worst = d;
      sumSq += d * d;
    }
    if (worst > maxDiff) maxDiff = worst;
    if (worst > 1) over++;
  }
  return {
    max_diff: maxDiff,
    rmse: Math.sqrt(sumSq / Math.max(1, pixels * 3)),
    share_over_one: over / Math.max(1, pixels),
  };
}

/** The median of a non-empty list (not modified). */
export function median(values: readonly number[]): number {
  if (values.length === 0) throw new Error("median of an empty list");
  const s = [...values].sort((a, b) => a - b);
  const n = s.length;
  return n % 2 === 1 ? (s[(n - 1) / 2] as number) : 0.5 * ((s[n / 2 - 1] as number) + (s[n / 2] as number));
}

/** For each (time, error) point: true when no other point is at least as good on both and better on one. */
export function paretoFront(points: readonly (readonly [number, number])[]): boolean[] {
  return points.map(([t, e]) => !points.some(([t2, e2]) => t2 <= t && e2 <= e && (t2 < t || e2 < e)));
}

export type RayCounts = [primary: number, reflected: number, transmitted: number, shadow: number];

export interface SweepRow {
  setting: SweepSetting;
  /** Median render time, ms. */
  ms: number;
  times: number[];
  counts: RayCounts;
  rays: number;
  error: ImageError;
  pareto: boolean;
}

export function makeRow(
  setting: SweepSetting,
  times: number[],
  counts: RayCounts,
  error: ImageError,
): SweepRow {
  return {
    setting,
    ms: median(times),
    times,
    counts,
    rays: counts[0] + counts[1] + counts[2] + counts[3],
    error,
    pareto: false,
  };
}

/** Marks the Pareto front on time and RMSE (as the CLI does); returns the same rows. */
export function markPareto(rows: SweepRow[]): SweepRow[] {
  const front = paretoFront(rows.map((r) => [r.ms, r.error.rmse] as const));
  rows.forEach((r, i) => {
    r.pareto = front[i] ?? false;
  });
  return rows;
}

/** "0", "1/256", or the number when it is not 1/n. */
export function cutoffLabel(x: number): string {
  if (x === 0) return "0";
  const n = Math.round(1 / x);
  return Math.abs(1 / n - x) <= 1e-9 * x ? `1/${n}` : String(x);
}

export function settingLabel(s: SweepSetting): string {
  return `${s.offset} · max_depth ${s.max_depth} · min_contribution ${cutoffLabel(s.min_contribution)}`;
}

export const sameSetting = (a: SweepSetting, b: SweepSetting): boolean =>
  a.offset === b.offset &&
  a.max_depth === b.max_depth &&
  Math.abs(a.min_contribution - b.min_contribution) < 1e-12;

/** "Within one level": no more than 0.1 % of pixels more than one level off (the CLI's criterion). */
export const GOOD_ENOUGH_SHARE = 0.001;

export interface SweepSummary {
  reference: { ms: number; rays: number };
  /** The deepest robust setting of the grid without a cutoff, and with each cutoff. */
  deepest: number;
  noCutoff: SweepRow | null;
  cutoffs: SweepRow[];
  /** The fastest robust setting within one level on 99.9 % of the pixels. */
  recommended: SweepRow | null;
  front: SweepRow[];
}

/** The numbers behind "the cutoff buys most of the speed for almost none of the error". */
export function summarize(rows: readonly SweepRow[], reference: { ms: number; rays: number }): SweepSummary {
  const robust = rows.filter((r) => r.setting.offset === "robust");
  const deepest = robust.reduce((m, r) => Math.max(m, r.setting.max_depth), 0);
  const atDeepest = robust
    .filter((r) => r.setting.max_depth === deepest)
    .sort((a, b) => a.setting.min_contribution - b.setting.min_contribution);
  const noCutoff = atDeepest.find((r) => r.setting.min_contribution === 0) ?? null;
  const cutoffs = atDeepest.filter((r) => r.setting.min_contribution > 0);
  const good = robust.filter((r) => r.error.share_over_one <= GOOD_ENOUGH_SHARE);
  const recommended = good.reduce<SweepRow | null>((best, r) => (!best || r.ms < best.ms ? r : best), null);
  const front = rows.filter((r) => r.pareto).sort((a, b) => a.ms - b.ms);
  return { reference, deepest, noCutoff, cutoffs, recommended, front };
}
