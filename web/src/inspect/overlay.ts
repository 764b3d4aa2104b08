// What both tree overlays (over the image and over the inspection view) share: sizing a canvas to
// the element it covers, and the drawing options that follow the highlight and the stepper.

import type { RayTree, SceneInfo } from "../core/types";
import { type DrawOptions, type DrawResult, farDistanceFor } from "./draw";
import type { Box } from "./labelLayout";
import type { FlatNode } from "./treeText";

/** Which rays to emphasise: the one under the pointer, else the stepper's, and what is not computed yet. */
export interface RayFocus {
  highlight(): string | null;
  pending(): ReadonlySet<string> | null;
  /** The selected node: focus mode's, and the hit point no label may cover; absent = the primary ray. */
  selected?(): string | null;
  /** The rays to draw (focus mode, depth filter: rayFilter.ts); absent = all of them. */
  rays?(flat: readonly FlatNode[]): readonly FlatNode[];
  /** Whether focus mode is in effect (published as the overlay's data-focus). */
  focused?(): boolean;
}

/** A box in the overlay's CSS pixels → [x, y, width, height] in CSS pixels of the page. */
function pageBox(b: Box, origin: DOMRect): [number, number, number, number] {
  const r = (v: number) => Math.round(v * 100) / 100;
  return [r(b.x + origin.left + window.scrollX), r(b.y + origin.top + window.scrollY), r(b.w), r(b.h)];
}

/**
 * Publishes what was drawn on the overlay element, for tests and tools: `data-label-boxes` (the
 * labels' boxes as a JSON array of [x, y, width, height], page CSS pixels), `data-hit-box` (the
 * selected ray's hit point, the same units, or empty), `data-focus` (on/off), `data-rays` (rays
 * drawn), `data-labels-dropped` (labels that fit nowhere).
 */
export function publishDrawing(
  overlay: HTMLElement,
  result: DrawResult | null,
  focused: boolean,
  rays: number,
  origin: DOMRect = overlay.getBoundingClientRect(),
): void {
  const set = (k: string, v: string) => {
    if (overlay.dataset[k] !== v) overlay.dataset[k] = v;
  };
  set("labelBoxes", JSON.stringify(result ? result.labels.map((b) => pageBox(b, origin)) : []));
  set("hitBox", result?.hitBox ? JSON.stringify(pageBox(result.hitBox, origin)) : "");
  set("focus", focused ? "on" : "off");
  set("rays", String(rays));
  set("labelsDropped", String(result?.dropped ?? 0));
}

/**
 * Sizes `overlay` to `base`'s CSS box at the device pixel ratio and clears it; the context draws in
 * CSS pixels. Null when the canvas has no 2D context.
 */
export function sizeOverlay(overlay: HTMLCanvasElement, base: HTMLElement): CanvasRenderingContext2D | null {
  const r = base.getBoundingClientRect();
  const dpr = window.devicePixelRatio || 1;
  const w = Math.max(1, Math.round(r.width * dpr));
  const h = Math.max(1, Math.round(r.height * dpr));
  if (overlay.width !== w || overlay.height !== h) {
    overlay.width = w;
    overlay.height = h;
  }
  const g = overlay.getContext("2d");
  if (!g) return null;
  g.setTransform(dpr, 0, 0, dpr, 0, 0);
  g.clearRect(0, 0, r.width, r.height);
  return g;
}

/** Presenter mode draws thicker rays (the class is set by teach/presenter.ts). */
export const presenterLineScale = (): number => (document.body.classList.contains("presenter") ? 1.6 : 1);

export function drawOptions(
  focus: RayFocus,
  info: SceneInfo,
  tree: RayTree | null,
  pixelScale: number,
  labels: boolean,
  lineScale = presenterLineScale(),
): DrawOptions {
  return {
    pixelScale,
    highlight: focus.highlight(),
    pending: focus.pending(),
    selected: focus.selected?.() ?? null,
    settings: tree?.settings ?? info.render,
    farDistance: farDistanceFor(info),
    labels,
    lineScale,
  };
}
