// A whole-image view in embed mode (embed.html?…&view=depth): the map as a layer over the image and
// a one-line legend with its range, drawn from the same statistics render as the app's views.

import { el } from "../lib/dom";
import type { RenderPool } from "../render/pool";
import { compareImages, differenceRgba } from "./abDiff";
import { css, STOP_CLASSES, STOP_COLOURS, STOP_LABELS, viridisGradient } from "./colourScale";
import { MAP_INFO, type MapName } from "./stats";
import { renderStats, type StatsRun } from "./statsRender";
import "./views.css";

/** Renders map `view` of scene `sceneId` and shows it over `overlay`'s stack, with a legend after `stack`. */
export async function showEmbedView(
  pool: RenderPool,
  run: { sceneId: number; options: string; width: number; height: number },
  view: MapName,
  stack: HTMLElement,
  overlay: HTMLCanvasElement,
): Promise<void> {
  const layer = el("canvas", {
    class: "view-layer embed-view-layer",
    "data-testid": "view-layer",
    "aria-hidden": "true",
  });
  const legend = el("div", {
    class: "view-legend embed-view-legend",
    "data-testid": "view-legend",
    "data-view": view,
  });
  stack.insertBefore(layer, overlay);
  stack.after(legend);
  legend.textContent = "computing the map…";
  const stats = await renderStats(pool, run);
  layer.width = stats.width;
  layer.height = stats.height;
  layer.getContext("2d")?.putImageData(new ImageData(stats.mapRgba(view), stats.width, stats.height), 0, 0);
  const h = stats.histogram(view);
  legend.dataset.min = String(h.min);
  legend.dataset.max = String(h.max);
  if (view === "stop") {
    const classes = stats.stopClasses();
    legend.replaceChildren(
      ...STOP_CLASSES.filter((c) => classes[c] > 0).map((c) => {
        const sw = el("i", { class: "view-swatch", "aria-hidden": "true" });
        sw.style.background = css(STOP_COLOURS[c]);
        return el("span", { "data-class": c, "data-count": String(classes[c]) }, sw, `${STOP_LABELS[c]} `);
      }),
    );
    return;
  }
  const bar = el("span", { class: "view-bar", "aria-hidden": "true" });
  bar.style.background = viridisGradient();
  legend.replaceChildren(
    el("span", {}, `${MAP_INFO[view].label}: `),
    el("span", { class: "view-range" }, String(h.min), bar, String(h.max)),
  );
}

/**
 * The A/B difference in embed mode (embed.html?…&ab=max_depth:1, or ab=scene:… with B's scene in a
 * pool of its own): the difference view over the image (magenta where A and B differ by more than
 * one level) and the count, as in the app. `b`: B's run and the pool it is loaded in (A's pool with
 * B's options for a setting; B's own for a scene revision). Images of different sizes are refused
 * with the reason (two revisions' cameras), never compared.
 */
export async function showEmbedAb(
  pool: RenderPool,
  runA: StatsRun,
  b: { pool: RenderPool; run: StatsRun },
  label: string,
  stack: HTMLElement,
  overlay: HTMLCanvasElement,
): Promise<void> {
  const layer = el("canvas", {
    class: "view-layer embed-view-layer",
    "data-testid": "ab-image-diff",
    "aria-hidden": "true",
  });
  const count = el("output", { "data-testid": "ab-diff-count" });
  const line = el(
    "div",
    { class: "view-legend embed-view-legend" },
    "A/B ",
    label,
    ": ",
    count,
    " pixels differ",
  );
  stack.after(line);
  if (b.run.width !== runA.width || b.run.height !== runA.height) {
    count.dataset.comparable = "false";
    line.textContent = `A/B ${label}: not compared — A's image is ${runA.width}×${runA.height} pixels and B's ${b.run.width}×${b.run.height} (the two revisions' cameras differ in size).`;
    return;
  }
  stack.insertBefore(layer, overlay);
  const a = await renderStats(pool, runA);
  const sb = await renderStats(b.pool, b.run);
  const ra = a.imageRgba();
  const rb = sb.imageRgba();
  layer.width = a.width;
  layer.height = a.height;
  layer
    .getContext("2d")
    ?.putImageData(new ImageData(differenceRgba(ra, rb, a.pixels), a.width, a.height), 0, 0);
  const d = compareImages(ra, rb, a.pixels);
  count.textContent = String(d.count);
  count.dataset.largest = String(d.largest);
}
