// The ray-tree panel: the selected pixel's tree as an ARIA tree (one `treeitem` per node, arrow keys
// as in the WAI-ARIA tree pattern), its header line, and the selected ray's details. Hovering or
// focusing a row highlights that ray in both views; a ray highlighted in a view is revealed here.

import type { RayNode, RayTree, Vec3 } from "../core/types";
import { contributions, percentText } from "./contribution";
import "./contribution.css";
import type { InspectHost, InspectState } from "./host";
import { showRayDetails, termsLine } from "./rayDetails";
import {
  castCounts,
  colour,
  type FlatNode,
  findNode,
  num,
  numAgainst,
  objectName,
  summary,
} from "./treeText";

export interface TreePanelElements {
  /** The scrolling panel (only it scrolls to reveal a row, never the page). */
  panel: HTMLElement;
  tree: HTMLUListElement;
  status: HTMLElement;
  details: HTMLElement;
  pixel: HTMLOutputElement;
  expandAll: HTMLButtonElement;
  collapseAll: HTMLButtonElement;
}

const domId = (id: string) => `node-${id.replace(/\./g, "-")}`;

function swatch(c: Vec3): HTMLElement {
  const s = document.createElement("span");
  s.className = "chip";
  const b = (v: number) => Math.round(Math.max(0, Math.min(1, v)) * 255);
  s.style.background = `rgb(${b(c[0])}, ${b(c[1])}, ${b(c[2])})`;
  s.setAttribute("aria-hidden", "true");
  return s;
}

/** The numbers of a node on one line (depth, weight, hit, side, Snell, offset, colour). */
export function numsLine(n: RayNode): string {
  const parts: string[] = [`depth ${n.depth}`, `weight ${colour(n.weight)}`];
  if (n.hit) {
    parts.push(`t ${num(n.hit.t, 4)}`, objectName(n.hit));
    parts.push(n.hit.entering ? "entering" : "leaving");
    parts.push(`n ${num(n.hit.n_in, 3)} → ${num(n.hit.n_out, 3)}`);
    const rf = n.hit.refraction;
    if (rf) {
      parts.push(
        rf.tir
          ? `θin ${num(rf.theta_in_deg, 3)}°, θout — (TIR: sin²θout ${numAgainst(rf.sin2_out, 1, 3)} > 1)`
          : `θin ${num(rf.theta_in_deg, 3)}° → θout ${num(rf.theta_out_deg, 3)}°`,
      );
    }
  }
  if (n.kind === "shadow" && n.light_distance !== undefined)
    parts.push(`light at ${num(n.light_distance, 3)}`);
  if (n.offset_method) parts.push(`ε ${n.offset_method} ${num(n.offset_length, 2)}`);
  parts.push(`colour ${colour(n.color)}`);
  return parts.join(" · ");
}

/**
 * The header line above a tree: pixel, 8-bit colour, the rays cast and the nodes recorded for rays
 * that were not (a light behind the surface, a pruned child: a node, but no ray), and the settings
 * it was traced with.
 */
export function treeHeader(t: RayTree, flat: readonly FlatNode[]): string {
  const p = t.pixel;
  const s = t.settings;
  const { cast, notCast } = castCounts(flat);
  const rays = `${cast} ray${cast === 1 ? "" : "s"} cast${notCast ? ` + ${notCast} not cast` : ""}`;
  return `Pixel ${p[0]},${p[1]} → rgb8 (${t.rgb8.join(", ")}) · ${rays} · max_depth ${s.max_depth}, min_contribution ${num(s.min_contribution, 3)}, ε ${num(s.epsilon, 3)} (${s.offset})`;
}

export class TreePanel {
  /** Each node's fraction of the pixel's colour (largest channel), by node id. */
  private contribution = new Map<string, number>();
  private readonly sortBox: HTMLInputElement;
  private readonly hideBelow: HTMLInputElement;

  constructor(
    private readonly app: InspectHost,
    private readonly e: TreePanelElements,
  ) {
    // Contribution: sort each node's children by their share of the pixel's colour, and hide the
    // rays below a share, so the few rays that matter stand out of 40.
    this.sortBox = document.createElement("input");
    this.sortBox.type = "checkbox";
    this.sortBox.dataset.testid = "tree-sort-contribution";
    this.hideBelow = document.createElement("input");
    this.hideBelow.type = "number";
    this.hideBelow.min = "0";
    this.hideBelow.max = "100";
    this.hideBelow.step = "any";
    this.hideBelow.value = "0";
    this.hideBelow.dataset.testid = "tree-hide-below";
    const sortLabel = document.createElement("label");
    sortLabel.append(this.sortBox, " sort by contribution");
    const hideLabel = document.createElement("label");
    hideLabel.append("hide rays below ", this.hideBelow, " % of the pixel");
    const tools = document.createElement("div");
    tools.className = "tree-tools";
    tools.title =
      "contribution: a ray's weight × its colour as a share of the pixel's colour (largest channel); a shadow ray: the light it lets through";
    tools.append(sortLabel, hideLabel);
    e.tree.before(tools);
    this.sortBox.addEventListener("change", () => this.arrange());
    this.hideBelow.addEventListener("input", () => this.arrange());

    const s = app.store;
    s.watch(
      (st) => st.tree,
      () => this.build(app.state),
    );
    s.watch(
      (st) => st.treeStatus,
      () => this.showStatus(app.state),
    );
    s.watch(
      (st) => st.treeState,
      (state) => {
        if (state !== "none") e.tree.dataset.treeState = state;
      },
    );
    const showPixel = (p: readonly [number, number] | null) => {
      e.pixel.textContent = p ? `${p[0]},${p[1]}` : "";
    };
    showPixel(app.view.pixel);
    s.watch((st) => st.view.pixel, showPixel);
    s.watch(
      (st) => st.highlight,
      (id) => this.highlight(id, app.state.highlightFromView),
    );
    this.listen();
  }

  private showStatus(st: Readonly<InspectState>): void {
    const { status } = this.e;
    status.textContent = st.tree ? treeHeader(st.tree, st.flat) : st.treeStatus;
    const level = st.tree ? collapseLevel(st.flat) : null;
    if (level !== null)
      status.textContent += ` · a large tree: rays below level ${level} start collapsed (open one to see below it; Expand all opens ${EXPAND_ALL_ROWS.toLocaleString("en")} rows at most)`;
    if (st.tree) {
      const c = castCounts(st.flat);
      status.dataset.cast = String(c.cast);
      status.dataset.notCast = String(c.notCast);
      status.title =
        "not cast: nodes the tracer records for rays it decided not to cast — a light behind the surface, a child pruned by max_depth, min_contribution or total internal reflection, or a ray past the pixel's ray budget";
    } else status.removeAttribute("title");
    status.hidden = status.textContent === "";
  }

  private build(st: Readonly<InspectState>): void {
    const { tree: treeEl, details } = this.e;
    treeEl.replaceChildren();
    details.replaceChildren();
    this.showStatus(st);
    const t = st.tree;
    if (!t) return;
    this.contribution = contributions(st.flat);
    const byParent = new Map<string, FlatNode[]>();
    for (const f of st.flat) {
      if (f.parentId === null) continue;
      const list = byParent.get(f.parentId) ?? [];
      list.push(f);
      byParent.set(f.parentId, list);
    }
    // The tree is built, collapsed and arranged before it is attached: on the page, every node
    // moved or changed costs a relayout's worth of bookkeeping (a 7,000-node tree of max_depth 64
    // held the page for 1.8 s, most of it arrange() moving nodes that were in order already).
    const root = st.flat[0];
    const top = root ? this.item(t, root, byParent) : null;
    if (top) top.tabIndex = 0;
    if (st.treeTrace) {
      treeEl.dataset.options = st.treeTrace.options;
      treeEl.dataset.traceMs = String(st.treeTrace.ms);
    }
    treeEl.dataset.pixel = `${t.pixel[0]},${t.pixel[1]}`;
    const level = collapseLevel(st.flat);
    if (level !== null && top) {
      for (const li of top.querySelectorAll<HTMLLIElement>("li[aria-expanded]"))
        if (Number(li.getAttribute("aria-level")) >= level) li.setAttribute("aria-expanded", "false");
      treeEl.dataset.collapsedFrom = String(level);
    } else delete treeEl.dataset.collapsedFrom;
    if (top) {
      this.arrange(top);
      treeEl.append(top);
    }
    this.details("0");
  }

  /**
   * Applies "sort by contribution" and "hide rays below x %" to the tree (`top`: its root item,
   * before it is attached; by default the tree on the page). Only the lists out of order move.
   */
  private arrange(top: HTMLElement | null = this.e.tree.querySelector<HTMLElement>(":scope > li")): void {
    const sort = this.sortBox.checked;
    const below = Math.max(0, Number(this.hideBelow.value) || 0) / 100;
    const share = (li: Element) => Number((li as HTMLElement).dataset.contribution ?? 0);
    const index = (li: Element) => Number((li as HTMLElement).dataset.nodeId?.split(".").pop() ?? 0);
    if (top)
      for (const ul of top.querySelectorAll<HTMLUListElement>("ul[role=group]")) {
        const items = [...ul.children];
        items.sort((a, b) => (sort ? share(b) - share(a) || index(a) - index(b) : index(a) - index(b)));
        if (items.some((li, i) => ul.children[i] !== li)) ul.append(...items);
      }
    // A ray is hidden when it and every ray below it contribute less than the threshold.
    const largest = (li: HTMLElement): number => {
      let m = share(li);
      for (const c of li.querySelectorAll<HTMLElement>(":scope > ul > li")) m = Math.max(m, largest(c));
      li.hidden = li.dataset.nodeId !== "0" && below > 0 && m < below;
      return m;
    };
    if (top) largest(top);
    this.e.tree.dataset.sort = sort ? "contribution" : "tree";
    this.e.tree.dataset.hideBelow = String(below);
  }

  private item(t: RayTree, f: FlatNode, byParent: Map<string, FlatNode[]>): HTMLLIElement {
    const n = f.node;
    const children = byParent.get(f.id) ?? [];
    const li = document.createElement("li");
    li.setAttribute("role", "treeitem");
    li.id = domId(f.id);
    li.dataset.testid = "ray-node";
    li.dataset.nodeId = f.id;
    li.dataset.kind = n.kind;
    li.dataset.depth = String(n.depth);
    if (n.hit) li.dataset.entering = String(n.hit.entering);
    if (n.hit?.self_hit) li.dataset.selfHit = "true";
    if (n.pruned) li.dataset.pruned = n.pruned;
    if (n.kind === "shadow") li.dataset.blocked = String(!!n.blocked);
    const share = this.contribution.get(f.id) ?? 0;
    li.dataset.contribution = String(share);
    li.setAttribute("aria-level", String(f.level));
    li.setAttribute("aria-setsize", String(f.siblings));
    li.setAttribute("aria-posinset", String(f.index + 1));
    li.tabIndex = -1;
    const text = summary(n, t.settings);
    li.setAttribute("aria-label", `${n.kind}, depth ${n.depth}: ${text}`);

    const row = document.createElement("div");
    row.className = "node-row";
    const tw = document.createElement("button");
    tw.type = "button";
    tw.className = "twisty";
    tw.tabIndex = -1;
    tw.setAttribute("aria-hidden", "true");
    tw.hidden = children.length === 0;
    tw.textContent = "▾";
    tw.addEventListener("click", (ev) => {
      ev.stopPropagation();
      toggle(li);
    });
    const main = document.createElement("div");
    main.className = "node-main";
    const badge = document.createElement("span");
    badge.className = n.pruned ? "badge pruned" : `badge kind-${n.kind}`;
    badge.textContent = n.kind;
    const contrib = document.createElement("span");
    contrib.className = "contrib";
    contrib.textContent = percentText(share);
    contrib.title =
      "this ray's share of the pixel's colour: weight × colour ÷ the pixel's colour, largest channel";
    if (f.level > INDENT_LEVELS) {
      // past the last indented level (style.css): the row says how deep it is
      const tag = document.createElement("span");
      tag.className = "depth-tag";
      tag.textContent = `depth ${n.depth}`;
      main.append(tag);
    }
    main.append(badge, swatch(n.color), document.createTextNode(text), contrib);
    if (n.hit?.self_hit) {
      const tag = document.createElement("span");
      tag.className = "badge self-hit";
      tag.textContent = "self-intersection";
      tag.title = "this ray re-hit the surface it left (hit.self_hit): the offset was too small";
      main.append(tag);
    }
    const nums = document.createElement("div");
    nums.className = "node-nums";
    nums.textContent = numsLine(n);
    row.append(tw, main, nums);
    const tl = termsLine(n);
    if (tl) {
      const terms = document.createElement("div");
      terms.className = "node-nums";
      terms.textContent = tl;
      row.append(terms);
    }
    li.append(row);
    if (children.length) {
      li.setAttribute("aria-expanded", "true");
      const ul = document.createElement("ul");
      ul.setAttribute("role", "group");
      for (const c of children) ul.append(this.item(t, c, byParent));
      li.append(ul);
    }
    row.addEventListener("mouseenter", () => this.app.setHighlight(f.id, false));
    row.addEventListener("mouseleave", () => {
      if (this.app.state.highlight === f.id && document.activeElement !== li) this.app.setHighlight(null);
    });
    row.addEventListener("click", () => this.focusItem(li));
    li.addEventListener("focus", () => this.app.setHighlight(f.id, false));
    return li;
  }

  private details(id: string): void {
    const t = this.app.state.tree;
    const n = t ? findNode(t, id) : null;
    if (t && n) showRayDetails(this.e.details, n, t.settings);
  }

  private highlight(id: string | null, fromView: boolean): void {
    for (const el of this.e.tree.querySelectorAll(".hl")) el.classList.remove("hl");
    if (!id) return;
    const li = document.getElementById(domId(id));
    li?.classList.add("hl");
    if (fromView && li) {
      for (let p = parentItem(li); p; p = parentItem(p)) p.setAttribute("aria-expanded", "true");
      const row = li.querySelector<HTMLElement>(".node-row");
      if (row) this.reveal(row);
    }
    this.details(id);
  }

  /** Scrolls the tree panel (only it, never the page) so that `row` is visible. */
  private reveal(row: HTMLElement): void {
    const p = this.e.panel.getBoundingClientRect();
    const r = row.getBoundingClientRect();
    if (r.top < p.top) this.e.panel.scrollTop -= p.top - r.top + 8;
    else if (r.bottom > p.bottom) this.e.panel.scrollTop += r.bottom - p.bottom + 8;
  }

  /** The items not inside a collapsed one, in document order. */
  private visibleItems(): HTMLLIElement[] {
    return [...this.e.tree.querySelectorAll<HTMLLIElement>("li[role=treeitem]")].filter((li) => {
      for (let p = parentItem(li); p; p = parentItem(p))
        if (p.getAttribute("aria-expanded") === "false") return false;
      return true;
    });
  }

  private focusItem(li: HTMLLIElement): void {
    for (const other of this.e.tree.querySelectorAll<HTMLLIElement>("li[role=treeitem]")) other.tabIndex = -1;
    li.tabIndex = 0;
    li.focus();
  }

  private listen(): void {
    const { tree: treeEl, expandAll, collapseAll } = this.e;
    treeEl.addEventListener("keydown", (ev) => {
      const li = (ev.target as HTMLElement).closest<HTMLLIElement>("li[role=treeitem]");
      if (!li) return;
      if (this.treeKey(ev.key, li)) ev.preventDefault();
    });
    treeEl.addEventListener("focusout", (ev) => {
      if (!treeEl.contains(ev.relatedTarget as Node | null)) this.app.setHighlight(null);
    });
    expandAll.addEventListener("click", () => {
      // A large tree opens whole levels up to EXPAND_ALL_ROWS rows: laying out thousands of rows
      // at once freezes the page for seconds (and no one reads them); a ray deeper down still
      // opens by hand.
      const level = levelsWithin(this.app.state.flat, EXPAND_ALL_ROWS);
      for (const li of treeEl.querySelectorAll<HTMLLIElement>("li[aria-expanded]"))
        toggle(li, level === null || Number(li.getAttribute("aria-level")) < level);
      if (level === null) delete treeEl.dataset.collapsedFrom;
      else treeEl.dataset.collapsedFrom = String(level);
    });
    collapseAll.addEventListener("click", () => {
      for (const li of treeEl.querySelectorAll<HTMLLIElement>("li[aria-expanded]"))
        toggle(li, li.dataset.nodeId === "0");
    });
  }

  /** The WAI-ARIA tree keys; returns whether `key` was one. */
  private treeKey(key: string, li: HTMLLIElement): boolean {
    const items = this.visibleItems();
    const i = items.indexOf(li);
    const go = (el: HTMLLIElement | undefined | null) => {
      if (el) this.focusItem(el);
    };
    const expanded = li.getAttribute("aria-expanded");
    switch (key) {
      case "ArrowDown":
        go(items[i + 1]);
        return true;
      case "ArrowUp":
        go(items[i - 1]);
        return true;
      case "Home":
        go(items[0]);
        return true;
      case "End":
        go(items[items.length - 1]);
        return true;
      case "ArrowRight":
        if (expanded === "false") toggle(li, true);
        else if (expanded === "true") go(li.querySelector<HTMLLIElement>(":scope > ul > li"));
        return true;
      case "ArrowLeft":
        if (expanded === "true") toggle(li, false);
        else go(parentItem(li));
        return true;
      case "Enter":
      case " ":
        toggle(li);
        return true;
      case "*":
        for (const s of li.parentElement?.querySelectorAll<HTMLLIElement>(":scope > li[aria-expanded]") ?? [])
          toggle(s, true);
        return true;
      default:
        return false;
    }
  }
}

/** Tree levels (aria-level, the root is 1) whose rows are indented; style.css stops below them. */
export const INDENT_LEVELS = 9;

/** Trees larger than this many nodes open partly collapsed: a 5,000-ray tree laid out whole takes
 *  seconds on a slow machine and no one reads it row by row. */
export const LARGE_TREE_NODES = 1000;
/** "Expand all" shows at most this many rows (whole levels) of a larger tree. */
export const EXPAND_ALL_ROWS = 1000;
/** How many rows a large tree shows at first, at most (whole levels). */
export const LARGE_TREE_ROWS = 300;

/** The aria-level from which a large tree's items start collapsed (their children hidden): see
 *  levelsWithin; null for a tree small enough to open whole. */
export function collapseLevel(flat: readonly FlatNode[]): number | null {
  return flat.length <= LARGE_TREE_NODES ? null : levelsWithin(flat, LARGE_TREE_ROWS);
}

/** The aria-level from which items are to be collapsed so that the levels shown hold at most
 *  `rows` rows (at least the root and its children); null when the whole tree fits. Levels count
 *  from 1 at the root, as aria-level does. */
export function levelsWithin(flat: readonly FlatNode[], rows: number): number | null {
  if (flat.length <= rows) return null;
  const perLevel: number[] = [];
  for (const f of flat) perLevel[f.level] = (perLevel[f.level] ?? 0) + 1;
  let shown = perLevel[1] ?? 0;
  let level = 1;
  while (level + 1 < perLevel.length && shown + (perLevel[level + 1] ?? 0) <= rows) {
    level += 1;
    shown += perLevel[level] ?? 0;
  }
  // items at `level` are shown; their children are not
  return Math.max(level, 2);
}

function parentItem(li: Element): HTMLLIElement | null {
  return li.parentElement?.closest<HTMLLIElement>("li[role=treeitem]") ?? null;
}

function toggle(li: HTMLLIElement, open?: boolean): void {
  if (!li.hasAttribute("aria-expanded")) return;
  const now = li.getAttribute("aria-expanded") === "true";
  li.setAttribute("aria-expanded", String(open ?? !now));
}
