// Which rays the overlays draw: all of them, or (focus mode) only the path from the primary ray to
// the selected node and that node's children, and at most down to a chosen tree depth. Focus mode
// is the default for a tree of more than FOCUS_ABOVE rays (the classroom pixel has 42, and its
// shadow rays and stacked labels hide the image); F shows all / focuses again, D steps the depth
// limit (Shift+D back). The selected node is the ray focused or hovered in the tree panel, else
// the stepper's current ray, else the primary ray. Like the overlay switch (H), this is a view
// choice of the page's two overlays, not state of the tree: it lives here, and the views ask it.

import type { FlatNode } from "./treeText";

/** A tree with more rays than this opens in focus mode. */
export const FOCUS_ABOVE = 15;

export type FocusChoice = "auto" | "on" | "off";

export interface RayFilterState {
  /** auto: on for a tree of more than FOCUS_ABOVE rays. */
  focus: FocusChoice;
  /** The deepest tree depth drawn (the primary ray is depth 0); null: every depth. */
  maxDepth: number | null;
}

/** Whether focus mode is in effect for a tree of `rays` rays. */
export function focusOn(s: RayFilterState, rays: number): boolean {
  return s.focus === "on" || (s.focus === "auto" && rays > FOCUS_ABOVE);
}

/**
 * The rays to draw. `selected`: the focus node's id (a FlatNode id such as "0.2.1"); an unknown or
 * null id focuses on the primary ray. The path is every ancestor id of the selected one (ids are
 * child-index paths, so "0.2.1" has ancestors "0" and "0.2").
 */
export function visibleRays(
  flat: readonly FlatNode[],
  s: RayFilterState,
  selected: string | null,
): FlatNode[] {
  const root = flat[0]?.id ?? "0";
  const focus = focusOn(s, flat.length);
  const sel = selected && flat.some((f) => f.id === selected) ? selected : root;
  const onPath = (id: string) => id === sel || sel.startsWith(`${id}.`);
  return flat.filter((f) => {
    if (s.maxDepth !== null && f.node.depth > s.maxDepth) return false;
    if (!focus) return true;
    return onPath(f.id) || f.parentId === sel;
  });
}

/** The deepest depth in a tree (0 for a lone primary ray). */
export function deepest(flat: readonly FlatNode[]): number {
  return flat.reduce((m, f) => Math.max(m, f.node.depth), 0);
}

/** The next depth limit: all → 0 → 1 → … → deepest − 1 → all (backwards with `back`). */
export function nextDepth(current: number | null, deepestDepth: number, back = false): number | null {
  const steps: (number | null)[] = [null];
  for (let d = 0; d < deepestDepth; d++) steps.push(d);
  const i = steps.indexOf(current === null || current >= deepestDepth ? null : current);
  const j = (i + (back ? -1 : 1) + steps.length) % steps.length;
  return steps[j] ?? null;
}

export interface RayFilterElements {
  focus: HTMLButtonElement | null;
  depth: HTMLSelectElement | null;
}

/**
 * The focus switch and the depth filter: two controls of the image panel and the keys F and D.
 * `onChange` redraws the overlays.
 */
export class RayFilter {
  private s: RayFilterState = { focus: "auto", maxDepth: null };
  private flat: readonly FlatNode[] = [];

  constructor(
    private readonly e: RayFilterElements,
    private readonly onChange: () => void,
  ) {
    e.focus?.addEventListener("click", () => this.toggleFocus());
    e.depth?.addEventListener("change", () => {
      const v = e.depth?.value ?? "";
      this.set({ maxDepth: v === "" ? null : Number(v) });
    });
    this.sync();
  }

  get state(): Readonly<RayFilterState> {
    return this.s;
  }

  /** Whether focus mode is in effect for the current tree. */
  get focused(): boolean {
    return focusOn(this.s, this.flat.length);
  }

  /** A new tree: the depth menu lists its depths; focus mode follows its size unless chosen. */
  setTree(flat: readonly FlatNode[]): void {
    this.flat = flat;
    if (this.s.maxDepth !== null && this.s.maxDepth >= deepest(flat)) this.s = { ...this.s, maxDepth: null };
    this.sync();
  }

  /** The rays of `flat` to draw, focused on `selected` when focus mode is in effect. */
  visible(flat: readonly FlatNode[], selected: string | null): FlatNode[] {
    return visibleRays(flat, this.s, selected);
  }

  toggleFocus(): void {
    this.set({ focus: this.focused ? "off" : "on" });
  }

  set(patch: Partial<RayFilterState>): void {
    this.s = { ...this.s, ...patch };
    this.sync();
    this.onChange();
  }

  /** F: focus / show all; D (Shift+D): the next (previous) depth limit. Returns whether handled. */
  handleKey(ev: KeyboardEvent): boolean {
    if (ev.ctrlKey || ev.metaKey || ev.altKey) return false;
    const t = ev.target as HTMLElement | null;
    if (t?.closest("input, textarea, select, [contenteditable=true], .cm-editor")) return false;
    const k = ev.key.toLowerCase();
    if (k === "f") {
      this.toggleFocus();
      return true;
    }
    if (k === "d") {
      this.set({ maxDepth: nextDepth(this.s.maxDepth, deepest(this.flat), ev.shiftKey) });
      return true;
    }
    return false;
  }

  private sync(): void {
    const on = this.focused;
    const b = this.e.focus;
    // only changes are written: a DOM write beside a tree of thousands of rows costs a relayout
    if (b && b.getAttribute("aria-pressed") !== String(on)) {
      b.setAttribute("aria-pressed", String(on));
      b.textContent = on ? "Show all rays" : "Focus";
      b.title = on
        ? "Focus mode: only the path to the selected ray and its children are drawn. Show every ray (F)"
        : "Draw only the path to the selected ray and its children (F)";
    }
    const d = this.e.depth;
    if (d) {
      const max = deepest(this.flat);
      const want = ["", ...Array.from({ length: max }, (_, i) => String(i))];
      const have = [...d.options].map((o) => o.value);
      // (compared as lists: [""] and [] join alike, and a one-depth tree's menu stayed empty)
      if (want.length !== have.length || want.some((v, i) => v !== have[i])) {
        d.replaceChildren(
          ...want.map((v) => {
            const o = document.createElement("option");
            o.value = v;
            o.textContent = v === "" ? "all depths" : `depth ≤ ${v}`;
            return o;
          }),
        );
      }
      const value = this.s.maxDepth === null ? "" : String(this.s.maxDepth);
      if (d.value !== value) d.value = value;
      // a tree of one depth (or none yet) has no depth to choose: the menu is not offered
      if (d.hidden !== (max === 0)) d.hidden = max === 0;
    }
  }
}
