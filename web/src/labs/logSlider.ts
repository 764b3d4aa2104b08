// A logarithmic slider for epsilon: integer positions 0…steps map to min…max evenly in log10, and
// values back to the nearest position. Pure (see logSlider.test.ts).

export interface LogScale {
  min: number;
  max: number;
  /** Number of slider steps from min to max. */
  steps: number;
}

/** ε from 1e-7 to 1, 20 steps a decade (each step ×10^0.05 ≈ ×1.12). */
export const EPSILON_SCALE: LogScale = { min: 1e-7, max: 1, steps: 140 };

/** Rounds to `digits` significant digits, so slider values read as 1e-4, 2.2e-3, 0.35. */
export function roundSig(v: number, digits = 2): number {
  if (!(v > 0) || !Number.isFinite(v)) return v;
  return Number(v.toPrecision(digits));
}

/** The value at an integer slider position (clamped to 0…steps). */
export function positionToValue(pos: number, s: LogScale = EPSILON_SCALE): number {
  const p = Math.max(0, Math.min(s.steps, Math.round(pos)));
  if (p === 0) return s.min;
  if (p === s.steps) return s.max;
  const lo = Math.log10(s.min);
  const hi = Math.log10(s.max);
  return roundSig(10 ** (lo + ((hi - lo) * p) / s.steps));
}

/** The nearest slider position for a value (values at or below min → 0, at or above max → steps). */
export function valueToPosition(v: number, s: LogScale = EPSILON_SCALE): number {
  if (!(v > s.min)) return 0;
  if (v >= s.max) return s.steps;
  const lo = Math.log10(s.min);
  const hi = Math.log10(s.max);
  return Math.round(((Math.log10(v) - lo) / (hi - lo)) * s.steps);
}

/** Short text for an epsilon: "1e-4", "2.2e-3", "0.35", "1". */
export function formatEpsilon(v: number): string {
  if (v === 0) return "0";
  if (v >= 0.01 && v < 1000) return String(roundSig(v, 3));
  const [m, e] = roundSig(v, 2).toExponential().split("e");
  return `${Number(m)}e${Number(e)}`;
}
