// A statistics render of the whole image, assembled from the workers' tiles: every pixel's figures
// as the core reports them (wasm `stats_tile`, docs/aov.md) and its colour. The views draw from it;
// nothing here traces — the figures are the core's, only summed and binned (the same bins as the
// CLI's `--aov-json` histograms). Pure (stats.test.ts).

import type { Tile } from "../render/tiles";
import { STOP_CLASSES, STOP_COLOURS, type StopClass, sequential } from "./colourScale";

/** Words per pixel of a statistics tile: 9 figures, then the pixel's RGBA8 packed little-endian. */
export const STATS_WORDS = 10;
const W = {
  primary: 0,
  reflected: 1,
  transmitted: 2,
  shadow: 3,
  depth: 4,
  nodes: 5,
  stop: 6,
  blocked: 7,
  selfhit: 8,
  rgba: 9,
} as const;

/** The pruned reasons in the order of their bits (`pixel_stats::STOP_REASONS`). */
export const STOP_REASONS = [
  "max_depth",
  "min_contribution",
  "total_internal_reflection",
  "light_behind_surface",
  "ray_budget",
] as const;
/** The reasons that stop the recursion (light_behind_surface is a shadow ray not needed). */
const RECURSION_STOPS = 0b1_0111;

/** The maps (view names other than `colour`). */
export const MAPS = ["rays", "depth", "nodes", "stop", "shadow", "selfhit"] as const;
export type MapName = (typeof MAPS)[number];

/** The views of the view switch: the image, then the maps. */
export const VIEWS = ["colour", ...MAPS] as const;
export type ViewName = (typeof VIEWS)[number];

/** What each map shows and its unit, for the legend and the hover readout. */
export const MAP_INFO: Readonly<Record<MapName, { label: string; unit: string }>> = {
  rays: { label: "rays cast (every kind)", unit: "rays" },
  depth: { label: "deepest depth of a cast ray", unit: "levels (primary = 0)" },
  nodes: { label: "tree nodes, pruned stubs included", unit: "nodes" },
  stop: { label: "why the recursion stopped", unit: "reasons in the pixel" },
  shadow: { label: "blocked shadow rays", unit: "rays" },
  selfhit: { label: "self-intersections", unit: "rays" },
};

/** The most bins a histogram has (the core's HISTOGRAM_BINS). */
export const HISTOGRAM_BINS = 32;

export interface Histogram {
  min: number;
  max: number;
  mean: number;
  bins: { from: number; to: number; count: number }[];
}

/** The stop class of a pixel's reason bits: budget, then TIR, then max_depth, then min_contribution. */
export function stopClass(bits: number): StopClass {
  if (bits & 16) return "ray_budget";
  if (bits & 4) return "total_internal_reflection";
  if (bits & 1) return "max_depth";
  if (bits & 2) return "min_contribution";
  return "none";
}

/** The reason names of a bit set, in the core's order. */
export function stopNames(bits: number): string[] {
  return STOP_REASONS.filter((_, i) => bits & (1 << i));
}

const popcount = (v: number) => {
  let n = 0;
  for (let x = v; x; x &= x - 1) n++;
  return n;
};

/** The figures of one pixel, for the hover readout. */
export interface PixelFigures {
  rays: number;
  byKind: [number, number, number, number];
  depth: number;
  nodes: number;
  stop: string[];
  shadow: number;
  selfhit: number;
  rgb: [number, number, number];
}

export class StatsImage {
  readonly words: Uint32Array;
  /** Tiles received (a statistics render is complete when every tile is in). */
  filled = 0;
  counts: [number, number, number, number] = [0, 0, 0, 0];

  constructor(
    readonly width: number,
    readonly height: number,
  ) {
    this.words = new Uint32Array(width * height * STATS_WORDS);
  }

  /** Copies a tile's words (STATS_WORDS per pixel of the tile) into place. */
  setTile(t: Tile, words: Uint32Array): void {
    for (let j = 0; j < t.h; j++) {
      const src = words.subarray(j * t.w * STATS_WORDS, (j + 1) * t.w * STATS_WORDS);
      this.words.set(src, ((t.y + j) * this.width + t.x) * STATS_WORDS);
    }
    this.filled++;
  }

  private w(i: number, k: number): number {
    return this.words[i * STATS_WORDS + k] ?? 0;
  }

  /** The figure map `m` shows for pixel index i (for `stop`: its recursion-stopping reasons). */
  value(m: MapName, i: number): number {
    switch (m) {
      case "rays":
        return this.w(i, W.primary) + this.w(i, W.reflected) + this.w(i, W.transmitted) + this.w(i, W.shadow);
      case "depth":
        return this.w(i, W.depth);
      case "nodes":
        return this.w(i, W.nodes);
      case "stop":
        return popcount(this.w(i, W.stop) & RECURSION_STOPS);
      case "shadow":
        return this.w(i, W.blocked);
      case "selfhit":
        return this.w(i, W.selfhit);
    }
  }

  stopBits(i: number): number {
    return this.w(i, W.stop);
  }

  /** The pixel's 8-bit colour, as the image shows it. */
  rgb(i: number): [number, number, number] {
    const v = this.w(i, W.rgba);
    return [v & 255, (v >>> 8) & 255, (v >>> 16) & 255];
  }

  figures(x: number, y: number): PixelFigures {
    const i = y * this.width + x;
    return {
      rays: this.value("rays", i),
      byKind: [this.w(i, W.primary), this.w(i, W.reflected), this.w(i, W.transmitted), this.w(i, W.shadow)],
      depth: this.w(i, W.depth),
      nodes: this.w(i, W.nodes),
      stop: stopNames(this.w(i, W.stop)),
      shadow: this.w(i, W.blocked),
      selfhit: this.w(i, W.selfhit),
      rgb: this.rgb(i),
    };
  }

  get pixels(): number {
    return this.width * this.height;
  }

  /** The smallest and largest figure of map `m` over the image. */
  range(m: MapName): [number, number] {
    let lo = Number.POSITIVE_INFINITY;
    let hi = Number.NEGATIVE_INFINITY;
    for (let i = 0; i < this.pixels; i++) {
      const v = this.value(m, i);
      if (v < lo) lo = v;
      if (v > hi) hi = v;
    }
    return this.pixels ? [lo, hi] : [0, 0];
  }

  /** The histogram of map `m`: at most 32 bins of width ceil((max − min + 1) / 32) from min (the core's rule). */
  histogram(m: MapName): Histogram {
    const [min, max] = this.range(m);
    const span = max - min + 1;
    const width = Math.max(1, Math.ceil(span / HISTOGRAM_BINS));
    const n = Math.ceil(span / width);
    const bins = Array.from({ length: n }, (_, k) => ({
      from: min + k * width,
      to: Math.min(max, min + k * width + width - 1),
      count: 0,
    }));
    let sum = 0;
    for (let i = 0; i < this.pixels; i++) {
      const v = this.value(m, i);
      sum += v;
      const b = bins[Math.floor((v - min) / width)];
      if (b) b.count++;
    }
    return { min, max, mean: this.pixels ? sum / this.pixels : 0, bins };
  }

  /** Pixels per stop class (what the stop map colours each class with). */
  stopClasses(): Record<StopClass, number> {
    const out = Object.fromEntries(STOP_CLASSES.map((c) => [c, 0])) as Record<StopClass, number>;
    for (let i = 0; i < this.pixels; i++) out[stopClass(this.stopBits(i))]++;
    return out;
  }

  /** Pixels each pruned reason occurred in. */
  stopPixels(): Record<string, number> {
    const out: Record<string, number> = Object.fromEntries(STOP_REASONS.map((r) => [r, 0]));
    for (let i = 0; i < this.pixels; i++) {
      const b = this.stopBits(i);
      STOP_REASONS.forEach((r, k) => {
        if (b & (1 << k)) out[r] = (out[r] ?? 0) + 1;
      });
    }
    return out;
  }

  /** Sums over the image: rays cast by kind, and the totals of the other figures. */
  totals(): {
    rays: number;
    byKind: [number, number, number, number];
    nodes: number;
    shadow: number;
    selfhit: number;
  } {
    const byKind: [number, number, number, number] = [0, 0, 0, 0];
    let nodes = 0;
    let shadow = 0;
    let selfhit = 0;
    for (let i = 0; i < this.pixels; i++) {
      for (let k = 0; k < 4; k++) byKind[k] = (byKind[k] ?? 0) + this.w(i, k);
      nodes += this.w(i, W.nodes);
      shadow += this.w(i, W.blocked);
      selfhit += this.w(i, W.selfhit);
    }
    return { rays: byKind[0] + byKind[1] + byKind[2] + byKind[3], byKind, nodes, shadow, selfhit };
  }

  /** Map `m` as RGBA8 (viridis over the image's range, or the stop classes' colours). */
  mapRgba(m: MapName): Uint8ClampedArray<ArrayBuffer> {
    const out = new Uint8ClampedArray(this.pixels * 4);
    const [lo, hi] = this.range(m);
    for (let i = 0; i < this.pixels; i++) {
      const c =
        m === "stop" ? STOP_COLOURS[stopClass(this.stopBits(i))] : sequential(this.value(m, i), lo, hi);
      out[i * 4] = c[0];
      out[i * 4 + 1] = c[1];
      out[i * 4 + 2] = c[2];
      out[i * 4 + 3] = 255;
    }
    return out;
  }

  /** The image's RGBA8 (the colours the statistics render computed with its figures). */
  imageRgba(): Uint8ClampedArray<ArrayBuffer> {
    const out = new Uint8ClampedArray(this.pixels * 4);
    const view = new Uint32Array(out.buffer);
    for (let i = 0; i < this.pixels; i++) view[i] = this.w(i, W.rgba);
    return out;
  }
}
