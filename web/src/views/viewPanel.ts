// The view switch over the image: the colour image, or a map of what the recursion did at every
// pixel (rays, depth, nodes, stop reason, blocked shadow rays, self-hits), drawn from the core's
// per-pixel statistics (docs/aov.md) as a layer over the image. With it: the legend (range and unit,
// `data-min`/`data-max`; the classes for the stop map), the histogram, the totals, and the hovered
// pixel's figures. A click still selects the pixel and its tree (the image's own handler).
//
// Hooks: [data-testid=view-select] (options colour, rays, depth, nodes, stop, shadow, selfhit),
// [data-testid=view-legend] (data-view, data-min, data-max), view-histogram (a bar per bin with
// data-from/data-to/data-count), view-totals, view-hover, view-layer (the map's canvas); the panel's
// data-state is idle, rendering, done or error.

import { errorLines } from "../core/errors";
import { optionsOf } from "../inspect/host";
import { el } from "../lib/dom";
import { css, STOP_CLASSES, STOP_COLOURS, STOP_LABELS, viridisGradient } from "./colourScale";
import type { ViewsHost } from "./host";
import { MAP_INFO, type MapName, type StatsImage, VIEWS, type ViewName } from "./stats";
import type { StatsService } from "./statsRender";
import "./views.css";

export interface ViewPanelElements {
  imageStack: HTMLElement;
  /** The tree overlay canvas (the map layer goes under it). */
  overlay: HTMLCanvasElement;
  /** Where the switch goes (the image panel's tools). */
  tools: HTMLElement;
}

const VIEW_LABELS: Readonly<Record<ViewName, string>> = {
  colour: "Colour",
  rays: "Rays cast",
  depth: "Depth",
  nodes: "Tree nodes",
  stop: "Stop reason",
  shadow: "Shadows blocked",
  selfhit: "Self-hits",
};

export class ViewPanel {
  readonly root: HTMLElement;
  readonly select: HTMLSelectElement;
  private readonly layer: HTMLCanvasElement;
  private readonly legend: HTMLElement;
  private readonly histogram: HTMLElement;
  private readonly totals: HTMLElement;
  private readonly hoverOut: HTMLElement;
  private readonly status: HTMLElement;
  private stats: StatsImage | null = null;
  private seq = 0;

  constructor(
    private readonly app: ViewsHost,
    private readonly service: StatsService,
    e: ViewPanelElements,
  ) {
    this.select = el("select", {
      "data-testid": "view-select",
      "aria-label": "View: the image, or a map of what the recursion did at every pixel",
      title: "What the image shows: the colour, or a map of the recursion at every pixel",
    });
    for (const v of VIEWS) this.select.append(el("option", { value: v }, VIEW_LABELS[v]));
    this.select.addEventListener("change", () => app.setViews({ view: this.select.value as ViewName }));
    e.tools.prepend(el("label", { class: "view-switch" }, "View ", this.select));

    this.layer = el("canvas", { class: "view-layer", "data-testid": "view-layer", "aria-hidden": "true" });
    this.layer.width = 1;
    this.layer.height = 1;
    this.layer.hidden = true;
    e.imageStack.insertBefore(this.layer, e.overlay);

    this.status = el("p", { class: "hint view-status", "aria-live": "polite" });
    this.legend = el("div", { class: "view-legend", "data-testid": "view-legend" });
    this.histogram = el("div", {
      class: "view-histogram",
      "data-testid": "view-histogram",
      role: "img",
    });
    this.totals = el("p", { class: "view-totals", "data-testid": "view-totals" });
    this.hoverOut = el("p", { class: "view-hover", "data-testid": "view-hover", "aria-live": "off" });
    this.root = el(
      "div",
      { class: "views-panel", "data-testid": "views-panel", "data-state": "idle" },
      this.status,
      this.legend,
      this.histogram,
      this.totals,
      this.hoverOut,
    );
    this.root.hidden = true;

    e.imageStack.addEventListener("pointermove", (ev) => this.hover(ev, e.imageStack));
    e.imageStack.addEventListener("pointerleave", () => {
      this.hoverOut.textContent = "";
    });

    const s = app.store;
    s.watch(
      (st) => st.views.view,
      () => this.update(),
    );
    s.watch(
      (st) => st.scene,
      (scene) => {
        this.service.reset();
        this.stats = null;
        if (scene) this.update();
      },
    );
    // New tracer options: the map follows the image.
    s.watch(optionsOf, () => this.update());
    s.watch(
      (st) => st.refreshes,
      () => this.update(),
    );
    this.update();
  }

  /** The statistics of the main view's image (for the A/B panel and tests). */
  get current(): StatsImage | null {
    return this.stats;
  }

  /** Shows the chosen view: renders the statistics the map needs (cached when unchanged). */
  update(): void {
    const view = this.app.state.views.view;
    this.select.value = view;
    this.root.dataset.view = view;
    const scene = this.app.state.scene;
    if (view === "colour" || !scene) {
      this.layer.hidden = true;
      this.root.hidden = true;
      this.root.dataset.state = "idle";
      return;
    }
    this.root.hidden = false;
    const cam = scene.info.camera;
    const seq = ++this.seq;
    this.root.dataset.state = "rendering";
    this.status.textContent = "computing the map…";
    this.service
      .get(
        { sceneId: scene.id, options: this.app.optionsJson(), width: cam.width, height: cam.height },
        (done, total) => {
          if (seq === this.seq) this.status.textContent = `computing the map… ${done}/${total} tiles`;
        },
      )
      .then(
        (stats) => {
          if (seq !== this.seq) return;
          this.stats = stats;
          this.show(view, stats);
        },
        (err: Error) => {
          if (seq !== this.seq || err.message === "cancelled") return;
          this.root.dataset.state = "error";
          this.layer.hidden = true;
          this.status.textContent = `The map could not be computed: ${errorLines(err.message).errors.join("; ")}`;
        },
      );
  }

  private show(view: MapName, stats: StatsImage): void {
    this.layer.width = stats.width;
    this.layer.height = stats.height;
    const ctx = this.layer.getContext("2d");
    ctx?.putImageData(new ImageData(stats.mapRgba(view), stats.width, stats.height), 0, 0);
    this.layer.hidden = false;
    this.status.textContent = `${VIEW_LABELS[view]}: ${MAP_INFO[view].label}. Hover for a pixel's figures; click to see its tree.`;
    this.showLegend(view, stats);
    this.showHistogram(view, stats);
    this.showTotals(stats);
    this.root.dataset.state = "done";
  }

  private showLegend(view: MapName, stats: StatsImage): void {
    const h = stats.histogram(view);
    const lg = this.legend;
    lg.dataset.view = view;
    lg.dataset.min = String(h.min);
    lg.dataset.max = String(h.max);
    lg.dataset.mean = String(h.mean);
    const info = MAP_INFO[view];
    if (view === "stop") {
      const classes = stats.stopClasses();
      const list = el("ul", { class: "view-classes" });
      for (const c of STOP_CLASSES) {
        const sw = el("i", { class: "view-swatch", "aria-hidden": "true" });
        sw.style.background = css(STOP_COLOURS[c]);
        list.append(
          el(
            "li",
            { "data-class": c, "data-count": String(classes[c]) },
            sw,
            `${STOP_LABELS[c]}: ${classes[c].toLocaleString("en")} px`,
          ),
        );
      }
      lg.replaceChildren(
        el(
          "span",
          { class: "view-legend-title" },
          `Stop reason (a pixel with several: the first of ray budget, TIR, max_depth, min_contribution) · ${h.min}–${h.max} ${info.unit}`,
        ),
        list,
      );
      return;
    }
    const bar = el("span", { class: "view-bar", "aria-hidden": "true" });
    bar.style.background = viridisGradient();
    lg.replaceChildren(
      el("span", { class: "view-legend-title" }, `${info.label} (${info.unit})`),
      el(
        "span",
        { class: "view-range" },
        el("span", { "data-testid": "view-legend-min" }, String(h.min)),
        bar,
        el("span", { "data-testid": "view-legend-max" }, String(h.max)),
      ),
      el(
        "span",
        { class: "hint" },
        `mean ${h.mean.toFixed(2)} · viridis, dark = ${h.min}, yellow = ${h.max}`,
      ),
    );
  }

  private showHistogram(view: MapName, stats: StatsImage): void {
    const h = stats.histogram(view);
    const most = Math.max(1, ...h.bins.map((b) => b.count));
    this.histogram.setAttribute(
      "aria-label",
      `Histogram of ${MAP_INFO[view].label}: ${h.bins.map((b) => `${b.from === b.to ? b.from : `${b.from}–${b.to}`}: ${b.count}`).join(", ")}`,
    );
    this.histogram.replaceChildren(
      ...h.bins.map((b) => {
        const bar = el("span", {
          class: "view-hbar",
          "data-from": String(b.from),
          "data-to": String(b.to),
          "data-count": String(b.count),
          title: `${b.from === b.to ? b.from : `${b.from}–${b.to}`} ${MAP_INFO[view].unit}: ${b.count.toLocaleString("en")} pixels`,
        });
        // Log-scaled heights: a few deep pixels stay visible next to thousands of shallow ones.
        bar.style.height = `${b.count ? 8 + (92 * Math.log1p(b.count)) / Math.log1p(most) : 0}%`;
        return bar;
      }),
    );
  }

  private showTotals(stats: StatsImage): void {
    const t = stats.totals();
    const [p, r, tr, sh] = t.byKind.map((v) => v.toLocaleString("en"));
    this.totals.dataset.rays = String(t.rays);
    this.totals.dataset.counts = t.byKind.join(",");
    this.totals.textContent = `Totals: ${t.rays.toLocaleString("en")} rays cast (primary ${p}, reflected ${r}, transmitted ${tr}, shadow ${sh}) · ${t.nodes.toLocaleString("en")} tree nodes · ${t.shadow.toLocaleString("en")} blocked shadow rays · ${t.selfhit.toLocaleString("en")} self-hits`;
  }

  private hover(ev: PointerEvent, stack: HTMLElement): void {
    const s = this.stats;
    if (!s || this.layer.hidden) return;
    // The image's own box (the stack around it may be larger than the drawn image).
    const r = (stack.querySelector("#image") ?? stack).getBoundingClientRect();
    const x = Math.floor(((ev.clientX - r.left) / r.width) * s.width);
    const y = Math.floor(((ev.clientY - r.top) / r.height) * s.height);
    if (x < 0 || y < 0 || x >= s.width || y >= s.height) return;
    const f = s.figures(x, y);
    this.hoverOut.dataset.pixel = `${x},${y}`;
    this.hoverOut.textContent = `Pixel ${x},${y}: ${f.rays} rays (primary ${f.byKind[0]}, reflected ${f.byKind[1]}, transmitted ${f.byKind[2]}, shadow ${f.byKind[3]}) · depth ${f.depth} · ${f.nodes} nodes · stopped by ${f.stop.length ? f.stop.join(", ") : "nothing"} · ${f.shadow} shadow rays blocked · ${f.selfhit} self-hits · rgb8 (${f.rgb.join(", ")})`;
  }
}
