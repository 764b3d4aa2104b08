// A whole-image view in embed mode (embed.html?…&view=depth): the map as a layer over the image and
// a one-line legend with its range, drawn from the same statistics render as the app's views.

import { el } from "../lib/dom";
import type { RenderPool } from "../render/pool";
import { css, STOP_CLASSES, STOP_COLOURS, STOP_LABELS, viridisGradient } from "./colourScale";
import { MAP_INFO, type MapName } from "./stats";
import { renderStats } from "./statsRender";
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
