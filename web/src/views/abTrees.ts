// The A/B panel's tree comparison: the selected pixel's B tree, traced by the core and listed beside
// A's, and both trees' rays marked by the tree diff (treeDiff.ts): data-diff = only-a, only-b or
// changed on B's rows here and on A's rows in the main tree panel. Where B's tree comes from (A's
// scene with B's setting, or B's scene revision in its own workers) is the panel's business: it
// passes `traceB`.
//
// Hooks: [data-testid=ab-tree-b] (B's rows, data-testid=ray-node; data-pixel, data-marked).

import { errorLines } from "../core/errors";
import type { RayTree } from "../core/types";
import { flatten } from "../inspect/treeText";
import { el } from "../lib/dom";
import type { ViewsHost } from "./host";
import { diffTrees } from "./treeDiff";
import type { AbSetting } from "./viewState";

/** B's tree of pixel (x, y) for the setting `ab`. */
export type TraceB = (ab: AbSetting, x: number, y: number) => Promise<RayTree>;

export class AbTrees {
  /** The "B's tree" box the panel places under its images. */
  readonly root: HTMLElement;
  private readonly list: HTMLUListElement;
  private readonly status: HTMLElement;
  private seq = 0;

  constructor(
    private readonly app: ViewsHost,
    /** The main tree panel's list (A's rays get their data-diff there). */
    private readonly treeA: HTMLElement,
    private readonly traceB: TraceB,
    /** Called when a pair of trees has been compared and shown. */
    private readonly shown: () => void,
  ) {
    this.list = el("ul", {
      class: "ab-tree-list",
      "data-testid": "ab-tree-b",
      "aria-label": "B's ray tree",
    });
    this.status = el("p", { class: "hint" });
    this.root = el(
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
        this.status,
        this.list,
      ),
    );
  }

  /** No comparison to show (no setting B, or B missing): hidden, and A's rows unmarked. */
  clear(): void {
    this.root.hidden = true;
    this.markA(null);
  }

  /** Traces the selected pixel's B tree and marks both trees' differing rays. */
  update(): void {
    const ab = this.app.state.views.ab;
    const treeA = this.app.state.tree;
    const seq = ++this.seq;
    if (!ab || !treeA) {
      this.root.hidden = !ab;
      this.list.replaceChildren();
      this.status.textContent = ab ? "Select a pixel to compare its trees." : "";
      this.markA(null);
      return;
    }
    this.root.hidden = false;
    this.status.textContent = "tracing B…";
    const [x, y] = treeA.pixel;
    this.traceB(ab, x, y).then(
      (treeB) => {
        if (seq !== this.seq || this.app.state.tree !== treeA) return;
        this.show(treeA, treeB);
      },
      (e: Error) => {
        if (seq !== this.seq || e.message === "cancelled") return;
        this.status.textContent = `B's tree could not be traced: ${errorLines(e.message).errors.join("; ")}`;
      },
    );
  }

  private show(a: RayTree, b: RayTree): void {
    const d = diffTrees(a, b);
    this.markA(d.a);
    this.list.dataset.pixel = `${b.pixel[0]},${b.pixel[1]}`;
    this.list.replaceChildren(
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
    this.status.textContent = `Pixel ${b.pixel[0]},${b.pixel[1]} → B rgb8 (${b.rgb8.join(", ")}), A rgb8 (${a.rgb8.join(", ")}) · ${d.a.size} of A's and ${d.b.size} of B's rays marked`;
    this.list.dataset.marked = String(changed);
    this.shown();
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
