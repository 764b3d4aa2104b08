// The epsilon lab: switch the offset method, move epsilon over seven decades, open preset scenes
// that show each failure, and highlight the pixels whose tree has a self-intersection (the core's
// self_hit_mask, computed tile by tile in lab workers and painted as a magenta layer).

import type { OffsetMethod } from "../core/types";
import { el } from "../lib/dom";
import { LabPool } from "../render/labPool";
import { maskCountText } from "../render/mask";
import { makeTiles } from "../render/tiles";
import type { LabHost } from "./labHost";
import { type LabState, labParams } from "./labState";
import { EPSILON_SCALE, formatEpsilon, positionToValue, valueToPosition } from "./logSlider";
import { loadPresets, type Preset } from "./presets";
import "./labs.css";

const METHODS: { value: OffsetMethod; label: string; hint: string }[] = [
  { value: "robust", label: "robust", hint: "sized from the hit point's rounding error (pbrt-v4)" },
  { value: "fixed", label: "fixed ε", hint: "the lecture's: ε along the normal" },
  { value: "none", label: "none", hint: "no offset: shows what goes wrong" },
];

export class EpsilonLab {
  readonly root: HTMLDetailsElement;
  private readonly presets: Preset[];
  readonly problems: string[];
  private readonly presetSelect: HTMLSelectElement;
  private readonly presetLook: HTMLParagraphElement;
  private readonly radios: HTMLInputElement[] = [];
  private readonly slider: HTMLInputElement;
  private readonly number: HTMLInputElement;
  private readonly sliderText: HTMLOutputElement;
  private readonly highlightBox: HTMLInputElement;
  private readonly countOut: HTMLOutputElement;
  private readonly maskCanvas: HTMLCanvasElement;
  private readonly maskCtx: CanvasRenderingContext2D;
  private pool: LabPool | null = null;
  private maskSeq = 0;
  private epsDebounce = 0;

  constructor(
    private readonly host: LabHost,
    private readonly lab: LabState,
  ) {
    const loaded = loadPresets();
    this.presets = loaded.presets;
    this.problems = loaded.problems;

    this.presetSelect = el("select", { id: "eps-preset", "data-testid": "eps-preset" });
    this.presetSelect.append(el("option", { value: "" }, "— the current scene —"));
    for (const p of this.presets) this.presetSelect.append(el("option", { value: p.id }, p.title));
    this.presetLook = el("p", { class: "hint lab-look", id: "eps-look", "aria-live": "polite" });

    const methods = el("div", { class: "seg", role: "radiogroup", "aria-label": "Offset method" });
    for (const m of METHODS) {
      const r = el("input", {
        type: "radio",
        name: "eps-method",
        value: m.value,
        id: `eps-method-${m.value}`,
        "data-testid": `eps-method-${m.value}`,
      });
      this.radios.push(r);
      methods.append(el("label", { for: r.id, title: m.hint }, r, el("span", {}, m.label)));
    }

    this.slider = el("input", {
      type: "range",
      id: "eps-slider",
      "data-testid": "eps-slider",
      min: "0",
      max: String(EPSILON_SCALE.steps),
      step: "1",
      "aria-label": "epsilon (logarithmic, 1e-7 to 1)",
    });
    this.sliderText = el("output", { id: "eps-slider-text", for: "eps-slider", class: "eps-value" });
    this.number = el("input", {
      type: "number",
      id: "eps-number",
      "data-testid": "eps-number",
      min: "0",
      step: "any",
      "aria-label": "epsilon",
    });
    const ticks = el("div", { class: "eps-ticks", "aria-hidden": "true" });
    for (const [t, v] of [
      ["1e-7", 1e-7],
      ["1e-5", 1e-5],
      ["1e-3", 1e-3],
      ["0.1", 0.1],
    ] as const) {
      const tick = el("span", { class: "eps-tick" }, t);
      tick.style.left = `${(100 * valueToPosition(v)) / EPSILON_SCALE.steps}%`;
      ticks.append(tick);
    }

    this.highlightBox = el("input", {
      type: "checkbox",
      id: "eps-highlight",
      "data-testid": "eps-highlight",
    });
    this.countOut = el("output", {
      id: "self-hit-count",
      "data-testid": "self-hit-count",
      "aria-live": "polite",
      "data-state": "off",
    });

    const summary = el("summary", {}, el("span", { class: "lab-title" }, "Epsilon lab"));
    summary.append(el("span", { class: "muted lab-sub" }, " offsets, presets, self-intersections"));
    this.root = el(
      "details",
      { class: "lab epsilon-lab", id: "epsilon-lab", "data-testid": "epsilon-lab" },
      summary,
      el(
        "div",
        { class: "lab-body" },
        el("label", { class: "lab-row" }, el("span", { class: "lab-label" }, "Preset"), this.presetSelect),
        this.presetLook,
        el(
          "div",
          { class: "lab-row" },
          el("span", { class: "lab-label", id: "eps-method-h" }, "Offset"),
          methods,
        ),
        el(
          "div",
          { class: "lab-row eps-row" },
          el("label", { class: "lab-label", for: "eps-slider" }, "ε"),
          el("div", { class: "eps-slider-wrap" }, this.slider, ticks),
          this.number,
        ),
        el(
          "div",
          { class: "lab-row" },
          el(
            "label",
            { class: "check", for: "eps-highlight" },
            this.highlightBox,
            el("span", {}, "Highlight self-intersections"),
            el("i", { class: "sw-mask", "aria-hidden": "true" }),
          ),
          this.countOut,
        ),
        el(
          "p",
          { class: "hint" },
          "Magenta: pixels whose ray tree has a ray that re-hit the surface it left (",
          el("code", {}, "hit.self_hit"),
          "). ε only matters for fixed; robust sizes its own offset.",
        ),
      ),
    ) as HTMLDetailsElement;
    methods.setAttribute("aria-labelledby", "eps-method-h");

    this.maskCanvas = el("canvas", {
      class: "mask-layer",
      "aria-hidden": "true",
      "data-testid": "mask-layer",
    });
    this.maskCanvas.width = 1;
    this.maskCanvas.height = 1;
    this.maskCtx = this.maskCanvas.getContext("2d") as CanvasRenderingContext2D;
    host.imageStack.insertBefore(this.maskCanvas, host.overlay);

    this.wire();
    this.root.open = lab.labs.includes("epsilon");
    this.highlightBox.checked = lab.highlight;
    this.maskCanvas.hidden = !lab.highlight;
    if (lab.preset && !this.presets.some((p) => p.id === lab.preset)) {
      this.problems.push(`preset=${lab.preset}: there is no such epsilon preset`);
      lab.preset = null;
    }
    this.presetSelect.value = lab.preset ?? "";
    this.showLook();
  }

  /** Opens the URL's preset (true) or leaves the start to the lesson (false). */
  openFromUrl(): boolean {
    const p = this.presets.find((x) => x.id === this.lab.preset);
    if (!p) return false;
    void this.openPreset(p, false);
    return true;
  }

  /** main.ts: a scene finished loading (sizes the mask layer, restarts the highlight). */
  sceneLoaded(): void {
    const info = this.host.info();
    if (info) {
      this.maskCanvas.width = info.camera.width;
      this.maskCanvas.height = info.camera.height;
    }
    this.sync();
    this.restartMask();
  }

  /** main.ts: the settings changed (the image is re-rendering). */
  optionsChanged(): void {
    this.sync();
    this.restartMask();
  }

  /** main.ts: another scene is being opened (a lesson, an edited scene). */
  leavePreset(): void {
    if (this.lab.preset === null) return;
    this.lab.preset = null;
    this.presetSelect.value = "";
    this.showLook();
  }

  private wire(): void {
    this.root.addEventListener("toggle", () => {
      const open = this.root.open;
      const has = this.lab.labs.includes("epsilon");
      if (open && !has) this.lab.labs.push("epsilon");
      if (!open && has) this.lab.labs = this.lab.labs.filter((l) => l !== "epsilon");
      this.host.writeUrl();
    });
    this.presetSelect.addEventListener("change", () => {
      const p = this.presets.find((x) => x.id === this.presetSelect.value);
      if (p) void this.openPreset(p, true);
      else {
        this.lab.preset = null;
        this.showLook();
        this.host.writeUrl();
      }
    });
    for (const r of this.radios)
      r.addEventListener("change", () => {
        if (r.checked) this.host.apply({ offset: r.value as OffsetMethod });
      });
    this.slider.addEventListener("input", () => {
      const v = positionToValue(Number(this.slider.value));
      this.number.value = String(v);
      this.sliderText.textContent = formatEpsilon(v);
      window.clearTimeout(this.epsDebounce);
      this.epsDebounce = window.setTimeout(() => this.host.apply({ epsilon: v }), 120);
    });
    this.slider.addEventListener("change", () => {
      window.clearTimeout(this.epsDebounce);
      this.host.apply({ epsilon: positionToValue(Number(this.slider.value)) });
    });
    this.number.addEventListener("change", () => {
      const v = Number(this.number.value);
      if (this.number.value.trim() === "" || !Number.isFinite(v) || v < 0) {
        this.number.setAttribute("aria-invalid", "true");
        return;
      }
      this.number.removeAttribute("aria-invalid");
      this.host.apply({ epsilon: v });
    });
    this.highlightBox.addEventListener("change", () => {
      this.lab.highlight = this.highlightBox.checked;
      this.maskCanvas.hidden = !this.lab.highlight;
      this.host.writeUrl();
      this.restartMask();
    });
  }

  private async openPreset(p: Preset, applyFailure: boolean): Promise<void> {
    this.lab.preset = p.id;
    if (!this.lab.labs.includes("epsilon")) this.lab.labs.push("epsilon");
    this.root.open = true;
    this.presetSelect.value = p.id;
    this.showLook();
    await this.host.openPreset({
      title: `Epsilon lab: ${p.title}`,
      summary: p.look,
      sceneJson: p.sceneJson,
      pixel: p.pixel,
      settings: applyFailure ? { ...p.failure } : null,
    });
  }

  private showLook(): void {
    const p = this.presets.find((x) => x.id === this.lab.preset);
    this.presetLook.textContent = p
      ? `${p.look} Shown with ${p.failure.offset} ε = ${formatEpsilon(p.failure.epsilon)}.`
      : "Pick a preset scene that shows one failure of the offset, or keep the current scene.";
  }

  /** Brings the controls to the settings in effect. */
  private sync(): void {
    const eff = this.host.effective();
    if (!eff) return;
    for (const r of this.radios) r.checked = r.value === eff.offset;
    if (document.activeElement !== this.slider) this.slider.value = String(valueToPosition(eff.epsilon));
    if (document.activeElement !== this.number)
      this.number.value = String(Number(eff.epsilon.toPrecision(6)));
    this.sliderText.textContent = formatEpsilon(eff.epsilon);
    this.slider.setAttribute("aria-valuetext", `epsilon ${formatEpsilon(eff.epsilon)}`);
    const fixedOnly = eff.offset !== "fixed";
    this.root.classList.toggle("eps-unused", fixedOnly);
    this.slider.title = fixedOnly ? `ε is used by fixed offsets only (now: ${eff.offset})` : "";
  }

  private restartMask(): void {
    const seq = ++this.maskSeq;
    this.pool?.cancelMask();
    this.maskCtx.clearRect(0, 0, this.maskCanvas.width, this.maskCanvas.height);
    const info = this.host.info();
    if (!this.lab.highlight || !info) {
      this.countOut.textContent = "";
      this.countOut.dataset.state = "off";
      delete this.countOut.dataset.count;
      return;
    }
    if (!this.pool) {
      const n = Math.max(1, Math.min(4, this.host.workerCount));
      this.pool = new LabPool({ size: n, make: () => this.host.makeWorker() });
    }
    const pool = this.pool;
    const { width, height } = info.camera;
    const total = width * height;
    this.countOut.dataset.state = "counting";
    this.countOut.textContent = "counting self-intersections…";
    const sceneId = this.host.sceneId();
    const options = JSON.stringify(this.host.options());
    pool.ensureScene(sceneId, this.host.sceneJson()).then(
      () => {
        if (seq !== this.maskSeq) return;
        let sofar = 0;
        pool.renderMask(
          { sceneId, options, camera: null, tiles: makeTiles(width, height, 32) },
          {
            tile: (t, rgba, count) => {
              if (seq !== this.maskSeq) return;
              sofar += count;
              if (count) this.maskCtx.putImageData(new ImageData(rgba, t.w, t.h), t.x, t.y);
              this.countOut.textContent = `counting… ${sofar.toLocaleString("en")} so far`;
            },
            done: ({ count, ms }) => {
              if (seq !== this.maskSeq) return;
              this.countOut.dataset.state = "done";
              this.countOut.dataset.count = String(count);
              this.countOut.dataset.total = String(total);
              this.countOut.dataset.options = options;
              this.countOut.textContent = `self-intersections: ${maskCountText(count, total)}`;
              this.countOut.title = `mask computed in ${ms.toFixed(0)} ms`;
            },
            error: (message) => {
              if (seq !== this.maskSeq) return;
              this.countOut.dataset.state = "error";
              this.countOut.textContent = `highlight failed: ${message}`;
            },
          },
        );
      },
      (e: Error) => {
        if (seq !== this.maskSeq) return;
        this.countOut.dataset.state = "error";
        this.countOut.textContent = `highlight failed: ${e.message.slice(0, 120)}`;
      },
    );
  }

  /** The lab's URL parameters (for main.ts's writeUrl). */
  static params(lab: LabState): [string, string][] {
    return labParams(lab);
  }
}
