// The step-through debugger's controller and panel: step, back, over, out, end, restart, jump to a
// node; the call stack, the formula of the step (KaTeX) and the getColor pseudo-code with the line
// being executed. The script comes from steps.ts (derived from the tree JSON only).

import katex from "katex";
import { el } from "../lib/dom";
import { fitWidth } from "../lib/fitWidth";
import "katex/dist/katex.min.css";
import "./teach.css";
import type { RayTree } from "../core/types";
import { colour } from "../inspect/treeText";
import type { SceneCoefficients } from "./materials";
import {
  clampStep,
  deriveSteps,
  PHASE_TEXT,
  PSEUDO_CODE,
  pendingAt,
  type Step,
  type StepScript,
  stepOut,
  stepOver,
} from "./steps";

export interface StepperOptions {
  /** Embed mode: only the buttons and the step's title. */
  minimal?: boolean;
  /** The ray tree panel (classes step-current / step-pending on its items; click to jump). */
  treeEl?: HTMLElement | null;
  /** Called after every change of step (null: the stepper is off, the whole tree shows). */
  onChange(step: number | null): void;
}

export const SHORTCUTS: readonly [string, string, string][] = [
  ["next", "N", "step"],
  ["back", "B", "step back"],
  ["over", "O", "step over (skip the call's subtree)"],
  ["out", "U", "step out (finish this getColor)"],
  ["end", "E", "run to the end"],
  ["restart", "R", "restart at step 0"],
  ["stop", "Escape", "stop stepping (show the whole tree)"],
];

/** Keys of the page that are not the stepper's (inspect/imageView.ts, inspect/rayFilter.ts, presenter.ts). */
export const PAGE_KEYS: readonly [string[], string][] = [
  [["H"], "hide / show the rays over the image and the inspection view"],
  [["F"], "focus mode (the path to the selected ray and its children) / every ray"],
  [["D"], "draw rays down to the next tree depth (Shift+D: the previous)"],
  [["P"], "presenter mode on / off"],
  [["T"], "presenter mode, 1000 px and wider: show / hide the ray tree and the inspection view"],
  [
    ["B", "."],
    "presenter mode: black the screen out, as a clicker's blank button does (any key or a click brings it back; step back with , or PgUp)",
  ],
];

type Action = "next" | "back" | "over" | "out" | "end" | "restart" | "stop";

/**
 * A button's keys in presenter mode, where they differ (presenter.ts: B and "." black the screen
 * out, Esc keeps the step; a clicker's keys step): its title's words and its `aria-keyshortcuts`.
 */
const PRESENTER_KEYS: Partial<Record<Action, { title: string; aria: string }>> = {
  next: { title: "N, Page Down, → or Space", aria: "N PageDown ArrowRight Space" },
  back: { title: "comma, Page Up or ←", aria: ", PageUp ArrowLeft" },
  stop: { title: "no key in presenter mode: Esc there keeps the step", aria: "" },
};

const LABELS: Record<Action, string> = {
  restart: "« Restart",
  back: "◀ Back",
  next: "Step ▶",
  over: "Step over ⤼",
  out: "Step out ⤴",
  end: "Run to end »",
  stop: "✕ Stop",
};

/** A text's stretch without a comma longer than this (characters) may break at any space. */
const LONG_TEXT = 24;

/**
 * `tex` with places a line may break added (`\allowbreak`), so a step's formula wraps to the
 * stepper's column instead of running out of it (a projector at 1280×720 gives it ≈ 450 px of
 * 30 px type): after each `\quad` gap, after a vector's commas, and after the commas of a
 * `\text{…}` (KaTeX breaks only between top-level atoms, so a text is split in two there), and
 * after every space of a text's stretch without commas longer than `LONG_TEXT` characters
 * ("blocked by clay sphere #1" did not fit at 1280×720).
 */
export function breakable(tex: string): string {
  return tex
    .replace(/\\text\{([^{}]*)\}/g, (_, body: string) => {
      const cut = "}\\allowbreak\\text{ ";
      const pieces = body
        .split(/(?<=,) (?=\S)/)
        .map((p) => (p.length > LONG_TEXT ? p.replace(/ (?=\S)/g, cut) : p));
      return `\\text{${pieces.join(cut)}}`;
    })
    .replace(/\\quad(?![a-zA-Z])\s*/g, "\\quad\\allowbreak ")
    .replace(/,\\ /g, ",\\allowbreak\\ ");
}

export function renderTex(target: HTMLElement, tex: string, display = true): void {
  try {
    // Inline mode (with \displaystyle) so a long formula wraps at its relations and \quad gaps.
    const src = display ? `\\displaystyle ${breakable(tex)}` : tex;
    katex.render(src, target, { displayMode: false, throwOnError: false, output: "htmlAndMathml" });
  } catch {
    target.textContent = tex;
  }
}

export class Stepper {
  readonly root: HTMLElement;
  private readonly opts: StepperOptions;
  private script: StepScript | null = null;
  private tree: RayTree | null = null;
  private k: number | null = null;
  private pendingSet: Set<string> | null = null;
  private readonly counter: HTMLElement;
  private readonly titleEl: HTMLElement;
  private readonly textEl: HTMLElement;
  private readonly phaseEl: HTMLElement;
  private readonly formulaEl: HTMLElement;
  private readonly stackEl: HTMLOListElement;
  private readonly codeEl: HTMLElement;
  private readonly buttons = new Map<Action, HTMLButtonElement>();

  constructor(root: HTMLElement, opts: StepperOptions) {
    this.root = root;
    this.opts = opts;
    root.classList.add("stepper");
    if (opts.minimal) root.classList.add("minimal");
    root.dataset.testid = "stepper";
    const bar = el("div", { class: "step-bar", role: "toolbar" });
    bar.setAttribute("aria-label", "Step-through controls");
    const order: Action[] = opts.minimal
      ? ["restart", "back", "next", "over", "out", "end"]
      : ["restart", "back", "next", "over", "out", "end", "stop"];
    for (const a of order) {
      const sc = SHORTCUTS.find((s) => s[0] === a);
      const b = el("button", {
        type: "button",
        "data-testid": `step-${a}`,
        class: a === "next" ? "primary-btn" : "",
      });
      b.textContent = opts.minimal
        ? (LABELS[a].split(" ").find((w) => /[^\w]/.test(w)) ?? LABELS[a])
        : LABELS[a];
      b.title = `${sc?.[2] ?? a} (${sc?.[1] ?? ""})`;
      b.dataset.keys = sc?.[1] ?? "";
      b.setAttribute("aria-label", `${sc?.[2] ?? a}`);
      if (sc) b.setAttribute("aria-keyshortcuts", sc[1]);
      b.addEventListener("click", () => this.act(a));
      this.buttons.set(a, b);
      bar.append(b);
    }
    this.counter = el("span", { class: "step-counter", "data-testid": "step-counter" });
    this.counter.setAttribute("aria-live", "polite");
    bar.append(this.counter);
    this.titleEl = el("h4", { class: "step-title", "data-testid": "step-title" });
    this.textEl = el("p", { class: "step-text", "data-testid": "step-text" });
    this.phaseEl = el("p", { class: "step-phase muted", "data-testid": "step-phase" });
    this.formulaEl = el("div", { class: "step-formula", "data-testid": "step-formula" });
    // the formula's type fits its box again when the box's width changes (presenter mode on or off,
    // a resized column); its height changes with the type, which needs nothing
    let fittedWidth = 0;
    new ResizeObserver(() => {
      const w = this.formulaEl.clientWidth;
      if (w === fittedWidth) return;
      fittedWidth = w;
      fitWidth(this.formulaEl);
    }).observe(this.formulaEl);
    this.stackEl = el("ol", { class: "call-stack", "data-testid": "call-stack" });
    this.stackEl.setAttribute("aria-label", "Call stack");
    this.codeEl = el("pre", { class: "pseudo-code", "data-testid": "pseudo-code" });
    this.codeEl.setAttribute("aria-label", "getColor pseudo-code");
    PSEUDO_CODE.forEach((line, i) => {
      const s = el("span", { class: "code-line" });
      s.dataset.line = String(i + 1);
      const no = el("span", { class: "ln" });
      no.textContent = String(i + 1).padStart(2, " ");
      no.setAttribute("aria-hidden", "true");
      s.append(no, document.createTextNode(` ${line}\n`));
      this.codeEl.append(s);
    });
    if (opts.minimal) {
      root.append(bar, this.titleEl);
    } else {
      const cols = el("div", { class: "step-cols" });
      const left = el("div", { class: "step-main" });
      const sh = el("h5");
      sh.textContent = "Call stack (innermost first)";
      const legend = el(
        "p",
        { class: "stack-legend muted" },
        "getColor's second argument is rDepth, the depth that remains (it counts down from max_depth); a ray's tree depth counts up from the primary ray's 0: rDepth = max_depth − depth.",
      );
      left.append(this.textEl, this.phaseEl, sh, legend, this.stackEl);
      const right = el("div", { class: "step-side" });
      const ch = el("h5");
      ch.textContent = "getColor (the line executing is marked)";
      right.append(ch, this.codeEl);
      cols.append(left, right);
      const help = el("details", { class: "shortcuts" });
      const sum = el("summary");
      sum.textContent = "Keyboard shortcuts";
      const dl = el("dl");
      for (const [, key, what] of SHORTCUTS) {
        const dt = el("dt");
        const kbd = el("kbd");
        kbd.textContent = key === "Escape" ? "Esc" : key;
        dt.append(kbd);
        const dd = el("dd");
        dd.textContent = what;
        dl.append(dt, dd);
      }
      const dt = el("dt");
      dt.innerHTML = "<kbd>click</kbd>";
      const dd = el("dd");
      dd.textContent = "a node in the ray tree jumps to its step";
      const dt2 = el("dt");
      dt2.innerHTML = "<kbd>Space</kbd> <kbd>PgDn</kbd> <kbd>→</kbd>";
      const dd2 = el("dd");
      dd2.textContent = "presenter mode: advance, whatever was clicked last (PgUp, ←: back)";
      dl.append(dt, dd, dt2, dd2);
      // the page's other keys (the overlays and presenter mode), listed here so there is one help
      for (const [keys, what] of PAGE_KEYS) {
        const k = el("dt");
        for (const key of keys) {
          const kb = el("kbd");
          kb.textContent = key;
          k.append(kb, " ");
        }
        const d = el("dd");
        d.textContent = what;
        dl.append(k, d);
      }
      help.append(sum, dl);
      root.append(bar, this.titleEl, this.formulaEl, cols, help);
    }
    opts.treeEl?.addEventListener("click", (ev) => {
      if (this.k === null) return;
      const li = (ev.target as HTMLElement).closest<HTMLElement>("[data-node-id]");
      if (li?.dataset.nodeId) this.jumpToNode(li.dataset.nodeId);
    });
    this.render();
  }

  /**
   * A new tree (or none). `step` (e.g. from the URL) starts the stepper there; null leaves it off.
   * `coefficients`: the scene file's materials, for the shading steps' k_d, k_s, k_t and n.
   */
  setTree(
    tree: RayTree | null,
    step: number | null = this.k === null ? null : 0,
    coefficients: SceneCoefficients | null = null,
  ): void {
    this.tree = tree;
    this.script = tree ? deriveSteps(tree, coefficients) : null;
    this.k = this.script && step !== null ? clampStep(this.script, step) : null;
    this.update(false);
  }

  get active(): boolean {
    return this.k !== null;
  }
  get step(): number | null {
    return this.k;
  }
  get steps(): readonly Step[] {
    return this.script?.steps ?? [];
  }
  /** The node of the current step (highlighted), or null. */
  current(): string | null {
    return this.k !== null ? (this.script?.steps[this.k]?.nodeId ?? null) : null;
  }
  /** Nodes not yet computed at the current step (dimmed), or null when not stepping. */
  pending(): ReadonlySet<string> | null {
    return this.pendingSet;
  }

  go(k: number | null): void {
    if (!this.script) return;
    this.k = k === null ? null : clampStep(this.script, k);
    this.update(true);
  }

  act(a: Action): void {
    if (!this.script) return;
    const k = this.k;
    const last = this.script.steps.length - 1;
    switch (a) {
      case "next":
        this.go(k === null ? 0 : k + 1);
        break;
      case "back":
        this.go(k === null ? last : k - 1);
        break;
      case "over":
        this.go(k === null ? 0 : stepOver(this.script, k));
        break;
      case "out":
        this.go(k === null ? last : stepOut(this.script, k));
        break;
      case "end":
        this.go(last);
        break;
      case "restart":
        this.go(0);
        break;
      case "stop":
        this.go(null);
        break;
    }
  }

  jumpToNode(id: string): void {
    const k = this.script?.firstStep.get(id);
    if (k !== undefined) this.go(k);
  }

  /** The stepper's keyboard shortcuts; returns whether the key was handled. */
  handleKey(ev: KeyboardEvent): boolean {
    if (ev.ctrlKey || ev.metaKey || ev.altKey) return false;
    const t = ev.target as HTMLElement | null;
    if (t?.closest("input, textarea, select, [contenteditable=true]")) return false;
    const key = ev.key.length === 1 ? ev.key.toLowerCase() : ev.key;
    const map: Record<string, Action> = {
      n: "next",
      ".": "next",
      b: "back",
      ",": "back",
      o: "over",
      u: "out",
      e: "end",
      r: "restart",
    };
    let a = map[key];
    if (key === "Escape" && this.k !== null) a = "stop";
    if (!a || !this.script) return false;
    this.act(a);
    return true;
  }

  private update(notify: boolean): void {
    this.pendingSet = this.script && this.k !== null ? pendingAt(this.script, this.k) : null;
    this.render();
    this.markTree();
    if (notify) this.opts.onChange(this.k);
  }

  private markTree(): void {
    const treeEl = this.opts.treeEl;
    if (!treeEl) return;
    const cur = this.current();
    for (const li of treeEl.querySelectorAll<HTMLElement>("[data-node-id]")) {
      const id = li.dataset.nodeId ?? "";
      li.classList.toggle("step-pending", this.pendingSet?.has(id) ?? false);
      li.classList.toggle("step-current", id === cur);
    }
    this.revealCurrent();
    treeEl.classList.toggle("stepping", this.k !== null);
  }

  /** The buttons' titles name presenter mode's keys (`on`) or the page's. */
  presenterKeys(on: boolean): void {
    for (const [a, b] of this.buttons) {
      const what = SHORTCUTS.find((s) => s[0] === a)?.[2] ?? a;
      const own = on ? PRESENTER_KEYS[a] : undefined;
      b.title = `${what} (${own?.title ?? b.dataset.keys})`;
      // the keys a screen reader announces: presenter mode's own (none for Stop there)
      const keys = own ? own.aria : b.dataset.keys;
      if (keys) b.setAttribute("aria-keyshortcuts", keys);
      else b.removeAttribute("aria-keyshortcuts");
    }
  }

  /**
   * Scrolls the tree's panel to the current step's node, its ancestors expanded. Also for a panel
   * that was hidden while the steps went on (presenter mode's drawer, T: a hidden panel has no
   * scroll position to keep up).
   */
  revealCurrent(): void {
    const li = this.opts.treeEl?.querySelector<HTMLElement>(".step-current");
    if (!li) return;
    for (let p = li.parentElement?.closest<HTMLElement>("[aria-expanded]"); p; ) {
      p.setAttribute("aria-expanded", "true");
      p = p.parentElement?.closest<HTMLElement>("[aria-expanded]");
    }
    const row = li.querySelector<HTMLElement>(".node-row");
    const panel = li.closest<HTMLElement>(".tree-panel");
    if (row && panel) {
      const pr = panel.getBoundingClientRect();
      const r = row.getBoundingClientRect();
      if (r.top < pr.top || r.bottom > pr.bottom) panel.scrollTop += r.top - pr.top - pr.height / 3;
    }
  }

  private render(): void {
    const s = this.k !== null ? this.script?.steps[this.k] : undefined;
    const n = this.script?.steps.length ?? 0;
    const root = this.root;
    root.dataset.step = this.k === null ? "" : String(this.k);
    root.dataset.steps = String(n);
    root.dataset.nodeId = s?.nodeId ?? "";
    root.dataset.kind = s?.kind ?? "";
    root.dataset.phase = s?.phase ?? "";
    root.dataset.line = s ? String(s.line) : "";
    root.classList.toggle("active", !!s);
    for (const [a, b] of this.buttons) {
      const atEnd = this.k !== null && this.k >= n - 1;
      const atStart = this.k !== null && this.k <= 0;
      b.disabled =
        n === 0 ||
        (a === "stop" && this.k === null) ||
        ((a === "next" || a === "over" || a === "out" || a === "end") && atEnd) ||
        (a === "back" && atStart);
    }
    if (!this.script) {
      this.counter.textContent = "";
      this.titleEl.textContent = "Select a pixel, then step through its computation.";
      this.textEl.textContent = "";
      this.phaseEl.replaceChildren();
      this.formulaEl.replaceChildren();
      this.stackEl.replaceChildren();
      this.markLine(null);
      return;
    }
    if (!s) {
      this.counter.textContent = `${n} steps`;
      this.titleEl.textContent = this.opts.minimal
        ? "Press Step ▶ to follow the recursion"
        : `Press Step ▶ (N) to follow getColor for pixel ${this.tree?.pixel.join(",") ?? ""}, one operation at a time.`;
      this.textEl.textContent = "";
      this.phaseEl.replaceChildren();
      this.formulaEl.replaceChildren();
      this.stackEl.replaceChildren();
      this.markLine(null);
      return;
    }
    this.counter.textContent = `step ${s.index + 1} / ${n}`;
    this.titleEl.textContent = this.opts.minimal ? `${s.index + 1}/${n} · ${s.title}` : s.title;
    this.titleEl.title = s.text;
    if (this.opts.minimal) return;
    this.textEl.textContent = s.text;
    this.phaseEl.replaceChildren(
      "In the core: ",
      el("code", {}, s.phase),
      ` (tracer.rs) — ${PHASE_TEXT[s.phase]}.`,
    );
    renderTex(this.formulaEl, s.tex);
    this.formulaEl.dataset.tex = s.tex;
    fitWidth(this.formulaEl);
    this.stackEl.replaceChildren();
    const frames = [...s.frames].reverse();
    if (frames.length === 0) {
      const li = el("li", { class: "muted" });
      li.textContent = "(empty: about to call getColor)";
      this.stackEl.append(li);
    }
    for (const f of frames) {
      const li = el("li");
      li.dataset.testid = "stack-frame";
      li.dataset.depth = String(f.depth);
      li.dataset.nodeId = f.nodeId;
      const code = el("code");
      const ray = f.kind === "primary" ? "R" : f.kind === "reflected" ? "R'" : "T'";
      code.textContent = `getColor(${ray}, rDepth ${f.rDepth}, w ${colour(f.weight, 3)})`;
      const meta = el("span", { class: `muted kind-${f.kind}` });
      meta.textContent = ` ${f.kind} ray · tree depth ${f.depth} · rDepth ${f.rDepth} remaining = max_depth ${f.rDepth + f.depth} − ${f.depth}`;
      li.append(code, meta);
      this.stackEl.append(li);
    }
    this.markLine(s.line);
    this.revealStack();
  }

  /**
   * On a projector (presenter mode) the stepper's column scrolls, and a clicker cannot scroll it:
   * each step brings the innermost call-stack frame into view, as far as the step's title stays
   * on screen.
   */
  private revealStack(): void {
    if (!document.body.classList.contains("presenter")) return;
    const panel = this.root.closest<HTMLElement>(".stepper-panel");
    const frame = this.stackEl.firstElementChild;
    if (!panel || !frame || panel.scrollHeight <= panel.clientHeight) return;
    const box = panel.getBoundingClientRect();
    const below = frame.getBoundingClientRect().bottom - box.bottom;
    const room = this.titleEl.getBoundingClientRect().top - box.top;
    if (room < 0) panel.scrollTop += room;
    else if (below > 0) panel.scrollTop += Math.min(below + 8, room);
  }

  private markLine(line: number | null): void {
    for (const l of this.codeEl.querySelectorAll<HTMLElement>(".code-line")) {
      const on = line !== null && l.dataset.line === String(line);
      l.classList.toggle("exec", on);
      if (on) l.setAttribute("aria-current", "step");
      else l.removeAttribute("aria-current");
    }
    this.codeEl.dataset.line = line === null ? "" : String(line);
  }
}
