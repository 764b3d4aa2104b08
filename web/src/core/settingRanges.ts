// The tracer's numeric settings and the ranges the core accepts (wasm-core/src/options.rs:
// MAX_DEPTH_LIMIT, and min_contribution's and epsilon's `number_in`). The page checks a value
// against them where it comes from — a link's parameter, a lesson's settings, an A/B setting — so
// a bad one is named there and ignored, instead of reaching the core and failing the render.

export const SETTING_RANGES = {
  max_depth: { min: 0, max: 64, whole: true },
  min_contribution: { min: 0, max: 1, whole: false },
  epsilon: { min: 0, max: 1e6, whole: false },
} as const;

export type RangedSetting = keyof typeof SETTING_RANGES;

/** Whether `v` is a value the core accepts for `key`. */
export function inRange(key: RangedSetting, v: unknown): v is number {
  const r = SETTING_RANGES[key];
  return typeof v === "number" && v >= r.min && v <= r.max && (!r.whole || Number.isInteger(v));
}

/** "a whole number from 0 to 64", "a number from 0 to 1e6": what `key` takes, in words. */
export function rangeText(key: RangedSetting): string {
  const r = SETTING_RANGES[key];
  const n = (x: number) => (x >= 1e5 ? x.toExponential().replace("e+", "e") : String(x));
  return `${r.whole ? "a whole number" : "a number"} from ${n(r.min)} to ${n(r.max)}`;
}
