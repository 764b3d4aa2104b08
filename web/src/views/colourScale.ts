// The views' colour scales: viridis for counts (perceptually uniform, readable with every common
// colour-vision deficiency and in grey) and the Okabe–Ito palette for the stop reasons. The same
// polynomial and palette as the core's `pixel_stats::viridis` / `STOP_COLOURS`, so the app's maps
// and the CLI's `--aov` PNGs agree (docs/aov.md).

/** Matt Zucker's 6th-degree polynomial fit of matplotlib's viridis, coefficients c0 … c6 per channel. */
const VIRIDIS: readonly (readonly [number, number, number])[] = [
  [0.2777273, 0.0054073445, 0.3340998],
  [0.10509304, 1.4046135, 1.3845902],
  [-0.33086183, 0.21484756, 0.09509516],
  [-4.6342305, -5.799101, -19.332441],
  [6.22827, 14.179934, 56.69055],
  [4.776385, -13.745146, -65.35303],
  [-5.435456, 4.6458526, 26.312435],
];

/** The core's 8-bit rounding: clamp to [0, 1], ×255, round half up. */
const to8 = (c: number) => (Number.isNaN(c) ? 0 : Math.floor(Math.min(1, Math.max(0, c)) * 255 + 0.5));

/** Viridis at t ∈ [0, 1] as 8-bit RGB (dark purple → yellow). */
export function viridis(t: number): [number, number, number] {
  const x = Number.isNaN(t) ? 0 : Math.min(1, Math.max(0, t));
  const out: [number, number, number] = [0, 0, 0];
  for (let ch = 0; ch < 3; ch++) {
    let v = VIRIDIS[6]?.[ch] ?? 0;
    for (let k = 5; k >= 0; k--) v = v * x + (VIRIDIS[k]?.[ch] ?? 0);
    out[ch] = to8(v);
  }
  return out;
}

/** The colour of a count `v` in an image whose range is [lo, hi] (one value: the low end). */
export function sequential(v: number, lo: number, hi: number): [number, number, number] {
  return viridis(hi > lo ? (v - lo) / (hi - lo) : 0);
}

/** The stop map's classes, in the core's order (`pixel_stats::STOP_CLASSES`). */
export const STOP_CLASSES = [
  "none",
  "min_contribution",
  "max_depth",
  "total_internal_reflection",
  "ray_budget",
] as const;
export type StopClass = (typeof STOP_CLASSES)[number];

/** Okabe–Ito colours per class (grey for none), as the core's STOP_COLOURS. */
export const STOP_COLOURS: Readonly<Record<StopClass, readonly [number, number, number]>> = {
  none: [64, 64, 64],
  min_contribution: [86, 180, 233],
  max_depth: [230, 159, 0],
  total_internal_reflection: [204, 121, 167],
  ray_budget: [213, 94, 0],
};

/** What each class means, for the legend. */
export const STOP_LABELS: Readonly<Record<StopClass, string>> = {
  none: "no cutoff",
  min_contribution: "min_contribution",
  max_depth: "max_depth",
  total_internal_reflection: "total internal reflection",
  ray_budget: "ray budget",
};

/** CSS colour of an RGB triple. */
export const css = (c: readonly [number, number, number]) => `rgb(${c[0]}, ${c[1]}, ${c[2]})`;

/** A CSS linear-gradient of viridis (the legend's bar). */
export function viridisGradient(stops = 9): string {
  const parts: string[] = [];
  for (let i = 0; i < stops; i++) parts.push(css(viridis(i / (stops - 1))));
  return `linear-gradient(to right, ${parts.join(", ")})`;
}
