// The A/B comparison: the main view's settings (A) against the same scene with one setting changed
// (B: any tracer option or term switch, ab=OPTION:VALUE in the link), or against a second revision
// of the scene with the same settings (ab=scene:original, the lesson's own scene, or
// ab=scene:pinned, the revision kept with "Pin this scene as B" while A is edited further; B's scene
// renders in workers of its own, sceneB.ts, and travels in a link as #sceneb=, scenePin.ts). Two
// revisions whose images differ in size are shown side by side but not compared pixel by pixel;
// differing cameras of the same size are compared and said to differ. A and B side by side or under
// a swipe divider, and the difference view: the pixels whose 8-bit values differ by more than one
// level, their count and share, the largest difference. Clicking a pixel selects it as usual; its B
// tree is traced by the core and shown beside A's, both trees' rays marked by the tree diff
// (abTrees.ts).
//
// Hooks: [data-testid=ab-setting] (B's OPTION:VALUE; a text box with suggestions), ab-mode
// (side, swipe, diff), ab-diff-count (the number of differing pixels; data-share, data-largest;
// data-comparable="false" and no number when two revisions' images differ in size), ab-image-a /
// ab-image-b / ab-image-diff, ab-swipe, ab-tree-b (abTrees.ts), ab-pin (and the editor's scene-pin:
// "Pin this scene as B"), ab-pin-status, ab-camera-note; the panel's data-state is idle, rendering,
// done or error, and its data-tree-diff "done" once a pixel's two trees have been compared.

import { errorLines } from "../core/errors";
import { type RayTree, TERM_NAMES, type ValidationResult } from "../core/types";
import { type LoadedScene, optionsOf } from "../inspect/host";
import { el } from "../lib/dom";
import { RenderPool } from "../render/pool";
import { compareImages, differenceRgba } from "./abDiff";
import { AbTrees } from "./abTrees";
import type { ViewsHost } from "./host";
import { PinKeeper } from "./pinKeeper";
import { compareCameras, SceneB } from "./sceneB";
import { pinLabel } from "./scenePin";
import type { StatsImage } from "./stats";
import type { StatsService } from "./statsRender";
import {
  AB_MODES,
  type AbMode,
  type AbSetting,
  abText,
  isSceneAb,
  optionsB,
  parseAb,
  type SceneRevision,
} from "./viewState";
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
  "scene:original",
  "scene:pinned",
];

const REVISION_LABELS: Readonly<Record<SceneRevision, string>> = {
  original: "the lesson's original scene",
  pinned: "the pinned revision",
};

/** What B is when it is a scene revision: its text, or why there is none yet. */
type RevisionB = { text: string; label: string } | { missing: string };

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
  /** The selected pixel's A and B trees, compared. */
  private readonly trees: AbTrees;
  private readonly cameraNote: HTMLElement;
  private readonly pinStatus: HTMLElement;
  private readonly pinButtons: HTMLButtonElement[] = [];
  private seq = 0;
  /** B's scene for ab=scene:…, in workers of its own (made on first use). */
  private readonly sceneB: SceneB;
  /** Whether B's image can be compared with A's pixel by pixel (false: the sizes differ). */
  private comparable = true;
  /** The pinned revision: its lesson, storage and link (pinKeeper.ts). */
  private readonly pins: PinKeeper;

  constructor(
    private readonly app: ViewsHost,
    private readonly service: StatsService,
    /** The main tree panel's list (A's rays get their data-diff there). */
    treeA: HTMLElement,
    /** Where pinned revisions are kept per lesson (null: only in the page). */
    storage: Storage | null = null,
  ) {
    this.sceneB = new SceneB(
      () => new RenderPool({ size: Math.max(1, Math.min(4, app.workerCount)), make: () => app.makeWorker() }),
    );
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
      "aria-label":
        "Setting B: OPTION:VALUE, e.g. max_depth:1, offset:fixed, shadows:off, or scene:original, scene:pinned",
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
    this.cameraNote = el("p", { class: "ab-camera-note", "data-testid": "ab-camera-note", role: "status" });
    this.cameraNote.hidden = true;
    this.pinStatus = el("span", { class: "hint", "data-testid": "ab-pin-status" });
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

    this.trees = new AbTrees(
      app,
      treeA,
      (ab, x, y) => this.traceTreeB(ab, x, y),
      () => {
        this.root.dataset.treeDiff = "done";
      },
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
        this.pinButton("ab-pin"),
        this.pinStatus,
      ),
      this.problem,
      this.summary,
      this.cameraNote,
      el(
        "p",
        { class: "ab-count" },
        this.count,
        " pixels differ by more than one 8-bit level",
        el("span", { "data-testid": "ab-diff-detail" }),
      ),
      this.images,
      this.trees.root,
    );

    // Before the panel's own watchers: it may set the lesson's stored pin right away.
    this.pins = new PinKeeper(app, storage, () => this.update());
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
      () => this.trees.update(),
    );
    s.watch(
      (st) => st.views.pin,
      () => {
        this.showPin();
        if (this.app.state.views.ab?.option === "scene") this.update();
      },
    );
    this.showPin();
    this.update();
  }

  /**
   * A "Pin this scene as B" button (the panel has one; the scene editor gets another): keeps the
   * scene in use as B (ab=scene:pinned) while A goes on being edited.
   */
  pinButton(testid: string): HTMLButtonElement {
    const b = el(
      "button",
      {
        type: "button",
        class: "small",
        "data-testid": testid,
        title: "Keep the scene as it is now as B, then go on editing A: the A/B compares the two revisions",
      },
      "Pin this scene as B",
    );
    b.addEventListener("click", () => this.pin());
    this.pinButtons.push(b);
    this.showPin();
    return b;
  }

  /** Pins the scene in use as B and compares with it. */
  pin(): void {
    const kept = this.pins.pin();
    if (kept === null) return;
    this.input.value = "scene:pinned";
    this.problem.hidden = true;
    if (!kept) this.pinStatus.textContent += " (too large to keep in this browser: a reload forgets it)";
  }

  /** The pinned revision a link carries (`#sceneb=`), checked by `validate` first (PinKeeper). */
  adoptLinkPin(
    hash: string,
    lessonId: string | null,
    validate: (text: string) => Promise<ValidationResult>,
  ): Promise<void> {
    return this.pins.adoptLinkPin(hash, lessonId, validate);
  }

  private showPin(): void {
    const pin = this.app.state.views.pin;
    this.pinStatus.textContent = pin
      ? `B = scene:pinned is ${pinLabel(pin)} (${pin.text.length.toLocaleString("en")} characters)`
      : "";
    const ready = this.app.state.scene !== null;
    for (const b of this.pinButtons) b.disabled = !ready;
  }

  /** B's scene text for a scene revision, or why there is none. */
  private revision(value: SceneRevision): RevisionB {
    const st = this.app.state;
    if (value === "original") {
      const text = st.lesson?.sceneJson;
      return text
        ? { text, label: REVISION_LABELS.original }
        : { missing: "There is no lesson scene to compare with." };
    }
    const pin = st.views.pin;
    if (pin) return { text: pin.text, label: pinLabel(pin) };
    const link = this.pins.linkPin;
    if (link === "reading") return { missing: "Reading the pinned revision from the link…" };
    if (link) return { missing: `${link.error} B has no pinned revision to show.` };
    return {
      missing:
        'No revision is pinned for this lesson yet: press "Pin this scene as B" (here or under the scene editor), then edit the scene; A/B then compares the edit with the pinned revision.',
    };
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
    this.showPin();
    // B's own workers (up to 4 wasm instances) live only while two scene revisions are compared.
    if (!ab || !isSceneAb(ab)) this.sceneB.terminate();
    if (!ab || !scene) {
      this.root.dataset.state = "idle";
      this.images.hidden = true;
      this.trees.clear();
      this.count.textContent = "";
      this.summary.textContent =
        "Choose a setting B to compare the image with (e.g. max_depth:1, offset:fixed, shadows:off).";
      return;
    }
    this.cameraNote.hidden = true;
    this.comparable = true;
    delete this.count.dataset.comparable;
    if (isSceneAb(ab)) {
      this.updateRevision(ab.value, scene, seq);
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
        this.trees.update();
      },
      (e: Error) => {
        if (seq !== this.seq || e.message === "cancelled") return;
        this.root.dataset.state = "error";
        this.problem.textContent = `B could not be rendered: ${errorLines(e.message).errors.join("; ")}`;
        this.problem.hidden = false;
      },
    );
  }

  /**
   * A/B of two scene revisions with A's settings: A's statistics render on the image's workers, B's
   * on B's own; their cameras compared first (a different image size is shown, not compared).
   */
  private updateRevision(value: SceneRevision, scene: LoadedScene, seq: number): void {
    const rev = this.revision(value);
    if ("missing" in rev) {
      const link = this.pins.linkPin;
      this.root.dataset.state = link && link !== "reading" ? "error" : "idle";
      this.images.hidden = true;
      this.trees.clear();
      this.count.textContent = "";
      this.summary.textContent = rev.missing;
      return;
    }
    this.root.dataset.state = "rendering";
    this.count.textContent = "…";
    const st = this.app.state;
    const aName = st.customScene ? "the edited scene" : st.preset ? st.preset.title : "the lesson's scene";
    const same = rev.text === st.sceneJson;
    this.summary.textContent = `A: ${aName} · B: ${rev.label}, with the same settings${same ? " — the same text as A: edit the scene (in the scene editor) to see what the edit changes" : ""}`;
    const options = JSON.stringify(this.app.options());
    const camA = scene.info.camera;
    this.sceneB
      .load(rev.text)
      .then(
        (b) => {
          if (seq !== this.seq) return;
          const cmp = compareCameras(camA, b.info.camera);
          this.comparable = !cmp.size;
          if (cmp.size) {
            this.cameraNote.textContent = `A's image is ${camA.width}×${camA.height} pixels and B's ${b.info.camera.width}×${b.info.camera.height}: the two revisions' cameras make images of different sizes, so their pixels are not compared (no difference count, no tree diff). Both images are shown side by side.`;
            this.cameraNote.hidden = false;
          } else if (cmp.fields.length) {
            this.cameraNote.textContent = `The two revisions' cameras differ (${cmp.fields.map((f) => `camera.${f}`).join(", ")}): a pixel of B looks along another ray than the same pixel of A, so the difference also counts the change of view.`;
            this.cameraNote.hidden = false;
          }
          const runB = { sceneId: b.id, options, width: b.info.camera.width, height: b.info.camera.height };
          const runA = { sceneId: scene.id, options, width: camA.width, height: camA.height };
          return Promise.all([this.service.get(runA), this.sceneB.stats(runB)]).then(([sa, sb]) => {
            if (seq !== this.seq) return;
            this.show(sa, sb);
            this.trees.update();
          });
        },
        (e: Error) => {
          if (seq !== this.seq || e.message === "cancelled") return;
          throw new Error(`B (${rev.label}) could not be loaded: ${errorLines(e.message).errors.join("; ")}`);
        },
      )
      .catch((e: Error) => {
        if (seq !== this.seq || e.message === "cancelled") return;
        this.root.dataset.state = "error";
        this.count.textContent = "";
        this.problem.textContent = e.message.startsWith("B (")
          ? e.message
          : `B could not be rendered: ${errorLines(e.message).errors.join("; ")}`;
        this.problem.hidden = false;
      });
  }

  private show(a: StatsImage, b: StatsImage): void {
    const ra = a.imageRgba();
    const rb = b.imageRgba();
    const paint = (c: HTMLCanvasElement, rgba: Uint8ClampedArray<ArrayBuffer>, s: StatsImage) => {
      c.width = s.width;
      c.height = s.height;
      c.getContext("2d")?.putImageData(new ImageData(rgba, s.width, s.height), 0, 0);
    };
    paint(this.canvasA, ra, a);
    paint(this.canvasB, rb, b);
    if (!this.comparable) {
      this.count.textContent = "";
      this.count.dataset.comparable = "false";
      for (const k of ["share", "largest", "pixels"]) delete this.count.dataset[k];
      const detail = this.root.querySelector<HTMLElement>("[data-testid=ab-diff-detail]");
      if (detail) detail.textContent = " (not compared: the images differ in size)";
      this.images.hidden = false;
      this.layout();
      this.root.dataset.state = "done";
      return;
    }
    paint(this.canvasDiff, differenceRgba(ra, rb, a.pixels), a);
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
    // Images of different sizes (two revisions' cameras) can only be shown side by side.
    const mode = this.comparable ? this.app.state.views.abMode : "side";
    this.mode.value = this.app.state.views.abMode;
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

  /**
   * B's tree of pixel (x, y): A's scene with B's setting on the click tracer, or B's scene revision
   * with A's settings on B's own workers.
   */
  private async traceTreeB(ab: AbSetting, x: number, y: number): Promise<RayTree> {
    const options = JSON.stringify(optionsB(this.app.options(), ab));
    if (!isSceneAb(ab)) return this.app.traceWith(options, x, y);
    const rev = this.revision(ab.value);
    if ("missing" in rev) throw new Error(rev.missing);
    const b = await this.sceneB.load(rev.text);
    const cam = b.info.camera;
    const a = this.app.info?.camera;
    if (a && (a.width !== cam.width || a.height !== cam.height))
      throw new Error(
        `the two revisions' images differ in size (${a.width}×${a.height} and ${cam.width}×${cam.height}), so pixel ${x},${y} has no counterpart in B`,
      );
    return JSON.parse(await this.sceneB.trace(b.id, options, x, y)) as RayTree;
  }
}
