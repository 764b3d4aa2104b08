// The tracer settings: max_depth, min_contribution, epsilon, the offset method and the term
// switches, as overrides of the scene's own render block (a value equal to the scene's is no
// override, which keeps links short), with "reset to the scene's settings".

import { inRange, type RangedSetting, rangeText } from "../core/settingRanges";
import { type OffsetMethod, TERM_NAMES } from "../core/types";
import { num } from "../inspect/treeText";
import type { UrlState } from "../lib/urlState";
import { type App, optionsKey } from "./app";

export interface SettingsElements {
  form: HTMLFormElement;
  maxDepth: HTMLInputElement;
  minContribution: HTMLInputElement;
  epsilon: HTMLInputElement;
  offset: HTMLSelectElement;
  terms: HTMLElement;
  reset: HTMLButtonElement;
  error: HTMLElement;
}

/**
 * A field's number: null when empty, "bad" when not a number in the range the core accepts for
 * `key` (core/settingRanges.ts; the field's own min/max do not stop typing a value past them).
 */
export function readNumber(text: string, key: RangedSetting): number | null | "bad" {
  const s = text.trim();
  if (s === "") return null;
  const v = Number(s);
  return inRange(key, v) ? v : "bad";
}

/** Typing pauses this long (ms) before the settings apply. */
const TYPING_PAUSE_MS = 250;

export class SettingsPanel {
  private debounce = 0;
  /** The panel itself is changing the view: its fields already show the new values. */
  private own = false;

  constructor(
    private readonly app: App,
    private readonly e: SettingsElements,
  ) {
    this.buildTermSwitches();
    for (const input of [e.maxDepth, e.minContribution, e.epsilon]) {
      input.addEventListener("input", () => {
        window.clearTimeout(this.debounce);
        this.debounce = window.setTimeout(() => this.controlsChanged(), TYPING_PAUSE_MS);
      });
      input.addEventListener("change", () => {
        window.clearTimeout(this.debounce);
        this.controlsChanged();
      });
    }
    e.offset.addEventListener("change", () => this.controlsChanged());
    e.reset.addEventListener("click", () => {
      this.change({ max_depth: null, min_contribution: null, epsilon: null, offset: null, off: [] });
      this.sync();
    });
    e.form.addEventListener("submit", (ev) => ev.preventDefault());
    app.store.watch(
      (st) => st.scene,
      (scene) => {
        if (scene) this.sync();
      },
    );
    app.store.watch(optionsKey, () => {
      e.error.hidden = true;
      if (!this.own) this.sync();
    });
  }

  /** Shows why the render failed (the tracer refused the settings, or the scene was too costly at them). */
  showRenderError(lines: string[]): void {
    this.e.error.textContent = `The render failed: ${lines.join("; ")}`;
    this.e.error.hidden = false;
  }

  /** The fields show the view's overrides, else the scene's own values. */
  private sync(): void {
    const { e } = this;
    const v = this.app.view;
    const r = this.app.info?.render;
    e.maxDepth.value = String(v.max_depth ?? r?.max_depth ?? "");
    e.minContribution.value =
      v.min_contribution !== null ? String(v.min_contribution) : r ? num(r.min_contribution, 6) : "";
    e.epsilon.value = v.epsilon !== null ? String(v.epsilon) : r ? num(r.epsilon, 6) : "";
    e.offset.value = v.offset ?? r?.offset ?? "robust";
    for (const t of TERM_NAMES) {
      const box = document.getElementById(`term-${t}`) as HTMLInputElement | null;
      if (box) box.checked = !v.off.includes(t);
    }
  }

  private buildTermSwitches(): void {
    this.e.terms.replaceChildren();
    for (const t of TERM_NAMES) {
      const label = document.createElement("label");
      const box = document.createElement("input");
      box.type = "checkbox";
      box.id = `term-${t}`;
      box.dataset.testid = `term-${t}`;
      box.checked = !this.app.view.off.includes(t);
      box.addEventListener("change", () => {
        const off = this.app.view.off;
        this.change({ off: TERM_NAMES.filter((n) => (n === t ? !box.checked : off.includes(n))) });
      });
      label.append(box, document.createTextNode(t));
      this.e.terms.append(label);
    }
  }

  /** Applies the fields' values; committing unchanged values renders again (what a user expects of Enter). */
  private change(patch: Partial<UrlState>): void {
    const before = optionsKey(this.app.state);
    this.own = true;
    try {
      this.app.setView(patch);
    } finally {
      this.own = false;
    }
    this.e.error.hidden = true;
    if (optionsKey(this.app.state) === before) this.app.refresh();
  }

  private controlsChanged(): void {
    const { e } = this;
    const md = readNumber(e.maxDepth.value, "max_depth");
    const mc = readNumber(e.minContribution.value, "min_contribution");
    const ep = readNumber(e.epsilon.value, "epsilon");
    const bad: string[] = [];
    if (md === "bad") bad.push(`max_depth must be ${rangeText("max_depth")}`);
    if (mc === "bad") bad.push(`min_contribution must be ${rangeText("min_contribution")}`);
    if (ep === "bad") bad.push(`epsilon must be ${rangeText("epsilon")}`);
    if (md === "bad" || mc === "bad" || ep === "bad") {
      e.error.textContent = bad.join("; ");
      e.error.hidden = false;
      return;
    }
    const r = this.app.info?.render;
    // A value equal to the scene's own is not an override (keeps links short).
    const same = (a: number | null, b: number | undefined) =>
      a === null || (b !== undefined && Math.abs(a - b) <= 1e-7 * Math.max(1, Math.abs(b)));
    const off = e.offset.value as OffsetMethod;
    this.change({
      max_depth: md === null || md === r?.max_depth ? null : md,
      min_contribution: same(mc, r?.min_contribution) ? null : mc,
      epsilon: same(ep, r?.epsilon) ? null : ep,
      offset: off === r?.offset ? null : off,
    });
  }
}
