// What both tree overlays (over the image and over the inspection view) share: sizing a canvas to
// the element it covers, and the drawing options that follow the highlight and the stepper.

import type { RayTree, SceneInfo } from "../core/types";
import { type DrawOptions, farDistanceFor } from "./draw";

/** Which rays to emphasise: the one under the pointer, else the stepper's, and what is not computed yet. */
export interface RayFocus {
  highlight(): string | null;
  pending(): ReadonlySet<string> | null;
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
    settings: tree?.settings ?? info.render,
    farDistance: farDistanceFor(info),
    labels,
    lineScale,
  };
}
