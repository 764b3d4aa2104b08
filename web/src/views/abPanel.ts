// The A/B comparison: the main view's settings (A) against the same scene with one setting changed
// (B: any tracer option or term switch, ab=OPTION:VALUE in the link). A and B side by side or under
// a swipe divider, and the difference view: the pixels whose 8-bit values differ by more than one
// level, their count and share, the largest difference. Clicking a pixel selects it as usual; its B
// tree is traced by the core and shown beside A's, and both trees' rays are marked by the tree diff
// (data-diff = only-a, only-b or changed), computed from the two tree JSONs.
//
// Hooks: [data-testid=ab-setting] (B's OPTION:VALUE; a text box with suggestions), ab-mode
// (side, swipe, diff), ab-diff-count (the number of differing pixels; data-share, data-largest),
// ab-image-a / ab-image-b / ab-image-diff, ab-swipe, ab-tree-b; the panel's data-state is idle,
// rendering, done or error.

import { errorLines } from "../core/errors";
import { type RayTree, TERM_NAMES } from "../core/types";
import { optionsOf } from "../inspect/host";
import { flatten } from "../inspect/treeText";
import { el } from "../lib/dom";
import { compareImages, differenceRgba } from "./abDiff";
import type { ViewsHost } from "./host";
import type { StatsImage } from "./stats";
import type { StatsService } from "./statsRender";
import { diffTrees } from "./treeDiff";
import { AB_MODES, type AbMode, abText, optionsB, parseAb } from "./viewState";
import "./views.css";

const SUGGESTIONS = [
  "max_depth:1",
  "max_depth:2",
  "max_depth:5",
  "min_contribution:0",
  "min_contribution:0.05",
  "offset:fixed",
  "offset:robust",
  "offset:none",
  ...TERM_NAMES.map((t) => `${t}:off`),
];

const MODE_LABELS: Readonly<Record<AbMode, string>> = {
  side: "side by side",
  swipe: "swipe",
  diff: "difference",
};

export class AbPanel {
  readonly root: HTMLElement;
  private readonly input: HTMLInputElement;
  private readonly mode: HTMLSelectElement;
  private readonly problem: HTMLElement;
  private readonly summary: HTMLElement;
  private readonly count: HTMLOutputElement;
  private readonly images: HTMLElement;
  private readonly canvasA: HTMLCanvasElement;
  private readonly canvasB: HTMLCanvasElement;
  private readonly canvasDiff: HTMLCanvasElement;
  private readonly swipe: HTMLInputElement;
  private readonly trees: HTMLElement;
  private readonly treeB: HTMLUListElement;
  private readonly treeBStatus: HTMLElement;
  private seq = 0;
  private treeSeq = 0;

  constructor(
    private readonly app: ViewsHost,
    private readonly service: StatsService,
    /** The main tree panel's list (A's rays get their data-diff there). */
    private readonly treeA: HTMLElement,
  ) {
    const list = el(
      "datalist",
      { id: "ab-suggestions" },
      ...SUGGESTIONS.map((s) => el("option", { value: s })),
    );
    this.input = el("input", {
      type: "text",
      "data-testid": "ab-setting",
      list: "ab-suggestions",
      placeholder: "e.g. max_depth:1",
      spellcheck: "false",
      autocomplete: "off",
      "aria-label": "Setting B: OPTION:VALUE, e.g. max_depth:1, offset:fixed, shadows:off",
    });
    this.input.addEventListener("input", () => this.fromInput(false));
    this.input.addEventListener("change", () => this.fromInput(true));
    const clear = el("button", { type: "button", class: "small", "data-testid": "ab-clear" }, "Off");
    clear.addEventListener("click", () => {
      this.input.value = "";
      app.setViews({ ab: null });
    });
    this.mode = el("select", { "data-testid": "ab-mode", "aria-label": "How A and B are shown" });
    for (const m of AB_MODES) this.mode.append(el("option", { value: m }, MODE_LABELS[m]));
    this.mode.addEventListener("change", () => app.setViews({ abMode: this.mode.value as AbMode }));
    this.problem = el("p", { class: "options-error", role: "alert" });
    this.problem.hidden = true;
    this.summary = el("p", { class: "ab-summary", "data-testid": "ab-summary" });
    this.count = el("output", { "data-testid": "ab-diff-count" });

    this.canvasA = el("canvas", { "data-testid": "ab-image-a", class: "ab-a" });
    this.canvasB = el("canvas", { "data-testid": "ab-image-b", class: "ab-b" });
    this.canvasDiff = el("canvas", { "data-testid": "ab-image-diff" });
    this.swipe = el("input", {
      type: "range",
      min: "0",
      max: "100",
      value: "50",
      class: "ab-swipe",
      "data-testid": "ab-swipe",
      "aria-label": "Swipe divider: A on the left, B on the right",
    });
    this.swipe.addEventListener("input", () => this.layout());
    this.images = el("div", { class: "ab-images" });
    for (const c of [this.canvasA, this.canvasB, this.canvasDiff])
      c.addEventListener("pointerdown", (ev) => this.pick(ev, c));

    this.treeB = el("ul", {
      class: "ab-tree-list",
      "data-testid": "ab-tree-b",
      "aria-label": "B's ray tree",
    });
    this.treeBStatus = el("p", { class: "hint" });
    this.trees = el(
      "div",
      { class: "ab-trees" },
      el(
        "div",
        {},
        el("strong", {}, "B's tree"),
        el(
          "p",
          { class: "hint" },
          "marked: only in A (orange, in the tree panel), only in B (blue), colour changed (purple)",
        ),
        this.treeBStatus,
        this.treeB,
      ),
    );

    this.root = el(
      "section",
      { class: "ab-panel", "data-testid": "ab-panel", "data-state": "idle", "aria-label": "A/B comparison" },
      el(
        "div",
        { class: "ab-controls" },
        el("strong", {}, "A/B"),
        el("label", {}, "B = A with ", this.input),
        list,
        clear,
        el("label", {}, "show ", this.mode),
      ),
      this.problem,
      this.summary,
      el(
        "p",
        { class: "ab-count" },
        this.count,
        " pixels differ by more than one 8-bit level",
        el("span", { "data-testid": "ab-diff-detail" }),
      ),
      this.images,
      this.trees,
    );

    const s = app.store;
    s.watch(
      (st) => st.views.ab,
      () => this.update(),
    );
    s.watch(
      (st) => st.views.abMode,
      () => this.layout(),
    );
    s.watch(
      (st) => st.scene,
      (scene) => {
        if (scene) this.update();
      },
    );
    s.watch(optionsOf, () => this.update());
    s.watch(
      (st) => st.tree,
      () => this.traceB(),
    );
    this.update();
  }

  private fromInput(final: boolean): void {
    const text = this.input.value.trim();
    if (text === "") {
      this.problem.hidden = true;
      if (final) this.app.setViews({ ab: null });
      return;
    }
    const r = parseAb(text);
    if (!r.ab) {
      // While typing ("max_depth:"), only a finished entry is reported.
      if (final) {
        this.problem.textContent = r.problem ?? "";
        this.problem.hidden = false;
      }
      return;
    }
    this.problem.hidden = true;
    const now = this.app.state.views.ab;
    if (!now || abText(now) !== abText(r.ab)) this.app.setViews({ ab: r.ab });
  }

  /** Renders A and B (statistics renders: each image with its figures) and their difference. */
  private update(): void {
    const ab = this.app.state.views.ab;
    const scene = this.app.state.scene;
    this.mode.value = this.app.state.views.abMode;
    if (ab && document.activeElement !== this.input) this.input.value = abText(ab);
    const seq = ++this.seq;
    if (!ab || !scene) {
      this.root.dataset.state = "idle";
      this.images.hidden = true;
      this.trees.hidden = true;
      this.count.textContent = "";
      this.summary.textContent =
        "Choose a setting B to compare the image with (e.g. max_depth:1, offset:fixed, shadows:off).";
      this.markA(null);
      return;
    }
    this.root.dataset.state = "rendering";
    this.count.textContent = "…";
    const cam = scene.info.camera;
    const a = this.app.options();
    const b = optionsB(a, ab);
    this.summary.textContent = `A: the settings above · B: the same with ${abText(ab)}`;
    const run = (options: string) => ({ sceneId: scene.id, options, width: cam.width, height: cam.height });
    Promise.all([this.service.get(run(JSON.stringify(a))), this.service.get(run(JSON.stringify(b)))]).then(
      ([sa, sb]) => {
        if (seq !== this.seq) return;
        this.show(sa, sb);
        this.traceB();
      },
      (e: Error) => {
        if (seq !== this.seq || e.message === "cancelled") return;
        this.root.dataset.state = "error";
        this.problem.textContent = `B could not be rendered: ${errorLines(e.message).errors.join("; ")}`;
        this.problem.hidden = false;
      },
    );
  }

  private show(a: StatsImage, b: StatsImage): void {
    const ra = a.imageRgba();
    const rb = b.imageRgba();
    const paint = (c: HTMLCanvasElement, rgba: Uint8ClampedArray<ArrayBuffer>) => {
      c.width = a.width;
      c.height = a.height;
      c.getContext("2d")?.putImageData(new ImageData(rgba, a.width, a.height), 0, 0);
    };
    paint(this.canvasA, ra);
    paint(this.canvasB, rb);
    paint(this.canvasDiff, differenceRgba(ra, rb, a.pixels));
    const d = compareImages(ra, rb, a.pixels);
    const share = d.pixels ? d.count / d.pixels : 0;
    this.count.textContent = String(d.count);
    this.count.dataset.share = String(share);
    this.count.dataset.largest = String(d.largest);
    this.count.dataset.pixels = String(d.pixels);
    const detail = this.root.querySelector<HTMLElement>("[data-testid=ab-diff-detail]");
    if (detail)
      detail.textContent = ` (${(100 * share).toFixed(2)} % of ${d.pixels.toLocaleString("en")}) · largest difference ${d.largest} levels · rays A ${a.totals().rays.toLocaleString("en")}, B ${b.totals().rays.toLocaleString("en")}`;
    this.images.hidden = false;
    this.layout();
    this.root.dataset.state = "done";
  }

  /** Side by side, swipe (B over A, clipped at the divider) or the difference view. */
  private layout(): void {
    const mode = this.app.state.views.abMode;
    this.mode.value = mode;
    this.root.dataset.mode = mode;
    const fig = (c: HTMLCanvasElement, caption: string) => el("figure", {}, c, el("figcaption", {}, caption));
    this.canvasB.style.clipPath = "";
    if (mode === "side") {
      this.images.replaceChildren(fig(this.canvasA, "A"), fig(this.canvasB, "B"));
    } else if (mode === "swipe") {
      const at = Number(this.swipe.value);
      this.canvasB.style.clipPath = `inset(0 0 0 ${at}%)`;
      const stack = el("div", { class: "ab-swipe-stack" }, this.canvasA, this.canvasB);
      this.images.replaceChildren(el("figure", {}, stack, this.swipe, el("figcaption", {}, "A | B")));
    } else {
      this.images.replaceChildren(
        fig(
          this.canvasDiff,
          "difference: magenta where A and B differ by more than one level, A dimmed elsewhere",
        ),
      );
    }
  }

  private pick(ev: PointerEvent, c: HTMLCanvasElement): void {
    const r = c.getBoundingClientRect();
    if (!r.width || !r.height || !c.width) return;
    this.app.selectPixel(
      ((ev.clientX - r.left) / r.width) * c.width,
      ((ev.clientY - r.top) / r.height) * c.height,
    );
  }

  /** Traces the selected pixel's B tree and marks both trees' differing rays. */
  private traceB(): void {
    const ab = this.app.state.views.ab;
    const treeA = this.app.state.tree;
    const seq = ++this.treeSeq;
    if (!ab || !treeA) {
      this.trees.hidden = !ab;
      this.treeB.replaceChildren();
      this.treeBStatus.textContent = ab ? "Select a pixel to compare its trees." : "";
      this.markA(null);
      return;
    }
    this.trees.hidden = false;
    this.treeBStatus.textContent = "tracing B…";
    const [x, y] = treeA.pixel;
    this.app.traceWith(JSON.stringify(optionsB(this.app.options(), ab)), x, y).then(
      (treeB) => {
        if (seq !== this.treeSeq || this.app.state.tree !== treeA) return;
        this.showTrees(treeA, treeB);
      },
      (e: Error) => {
        if (seq !== this.treeSeq || e.message === "cancelled") return;
        this.treeBStatus.textContent = `B's tree could not be traced: ${errorLines(e.message).errors.join("; ")}`;
      },
    );
  }

  private showTrees(a: RayTree, b: RayTree): void {
    const d = diffTrees(a, b);
    this.markA(d.a);
    this.treeB.dataset.pixel = `${b.pixel[0]},${b.pixel[1]}`;
    this.treeB.replaceChildren(
      ...flatten(b).map((f) => {
        const n = f.node;
        const mark = d.b.get(f.id);
        const li = el(
          "li",
          {
            class: "ab-row",
            "data-testid": "ray-node",
            "data-node-id": f.id,
            "data-kind": n.kind,
            "data-depth": String(n.depth),
            "data-diff": mark,
            "data-pruned": n.pruned ?? undefined,
          },
          `${"  ".repeat(f.level - 1)}${n.kind} depth ${n.depth}${n.pruned ? ` · pruned: ${n.pruned}` : ""} · colour (${n.color.map((c) => c.toFixed(3)).join(", ")})${mark ? ` · ${mark}` : ""}`,
        );
        li.style.paddingLeft = `${(f.level - 1) * 12}px`;
        return li;
      }),
    );
    const changed = [...d.a.values(), ...d.b.values()].length;
    this.treeBStatus.textContent = `Pixel ${b.pixel[0]},${b.pixel[1]} → B rgb8 (${b.rgb8.join(", ")}), A rgb8 (${a.rgb8.join(", ")}) · ${d.a.size} of A's and ${d.b.size} of B's rays marked`;
    this.treeB.dataset.marked = String(changed);
    this.root.dataset.treeDiff = "done";
  }

  /** Sets (or clears) data-diff on the tree panel's rows of A's tree. */
  private markA(marks: Map<string, string> | null): void {
    for (const li of this.treeA.querySelectorAll<HTMLElement>("[data-testid=ray-node]")) {
      const m = marks?.get(li.dataset.nodeId ?? "");
      if (m) li.dataset.diff = m;
      else delete li.dataset.diff;
    }
  }
}
