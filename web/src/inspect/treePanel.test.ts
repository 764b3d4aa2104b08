// @vitest-environment happy-dom
import { describe, expect, it } from "vitest";
import { settle, TEST_LESSON, testApp } from "../app/testApp";
import {
  collapseLevel,
  EXPAND_ALL_ROWS,
  LARGE_TREE_NODES,
  LARGE_TREE_ROWS,
  levelsWithin,
  TreePanel,
} from "./treePanel";
import type { FlatNode } from "./treeText";

function dom() {
  document.body.innerHTML = `<section id="panel"><p id="status"></p><ul id="tree" role="tree"></ul>
    <div id="details"></div><output id="px"></output><button id="ea"></button><button id="ca"></button></section>`;
  const q = <T extends HTMLElement>(id: string) => document.getElementById(id) as T;
  return {
    panel: q<HTMLElement>("panel"),
    tree: q<HTMLUListElement>("tree"),
    status: q<HTMLElement>("status"),
    details: q<HTMLElement>("details"),
    pixel: q<HTMLOutputElement>("px"),
    expandAll: q<HTMLButtonElement>("ea"),
    collapseAll: q<HTMLButtonElement>("ca"),
  };
}

async function withTree() {
  const { app } = testApp();
  const e = dom();
  new TreePanel(app, e);
  await app.openLesson(TEST_LESSON, [7, 8], (l) => l.sceneJson);
  await settle();
  return { app, e };
}

describe("TreePanel", () => {
  it("one treeitem per node of the core's tree, with its kind, depth and header", async () => {
    const { app, e } = await withTree();
    const items = e.tree.querySelectorAll<HTMLLIElement>("[data-testid=ray-node]");
    expect(items.length).toBe(app.state.flat.length);
    expect(items[0]?.dataset.kind).toBe("primary");
    expect(items[0]?.getAttribute("aria-level")).toBe("1");
    expect(e.tree.dataset.treeState).toBe("ready");
    expect(e.tree.dataset.pixel).toBe("7,8");
    expect(e.pixel.textContent).toBe("7,8");
    expect(e.status.textContent).toContain(`Pixel 7,8 → rgb8`);
    // the rays cast and the nodes of rays not cast (pruned stubs, lights behind), told apart
    const notCast = app.state.flat.filter((f) => f.node.pruned !== null).length;
    expect(notCast).toBeGreaterThan(0);
    expect(e.status.textContent).toContain(
      `${app.state.flat.length - notCast} rays cast + ${notCast} not cast`,
    );
    expect(e.status.dataset.notCast).toBe(String(notCast));
    expect(e.details.textContent).toContain("primary, depth 0");
    // the details are labelled with the tree's field names
    const labels = [...e.details.querySelectorAll("dt code")].map((c) => c.textContent);
    expect(labels).toContain("hit.object");
    expect(labels).toContain("entering");
  });

  it("arrow keys walk the visible items; ArrowLeft collapses", async () => {
    const { e } = await withTree();
    const root = e.tree.querySelector<HTMLLIElement>("li[role=treeitem]");
    if (!root) throw new Error("no root");
    root.focus();
    root.dispatchEvent(new KeyboardEvent("keydown", { key: "ArrowDown", bubbles: true }));
    expect((document.activeElement as HTMLElement).dataset.nodeId).toBe("0.0");
    const first = document.activeElement as HTMLLIElement;
    first.dispatchEvent(new KeyboardEvent("keydown", { key: "ArrowUp", bubbles: true }));
    expect(document.activeElement).toBe(root);
    root.dispatchEvent(new KeyboardEvent("keydown", { key: "ArrowLeft", bubbles: true }));
    expect(root.getAttribute("aria-expanded")).toBe("false");
  });

  it("a ray highlighted in a view is marked and its details shown", async () => {
    const { app, e } = await withTree();
    const id = app.state.flat[1]?.id ?? "";
    app.setHighlight(id, true);
    const li = document.getElementById(`node-${id.replace(/\./g, "-")}`);
    expect(li?.classList.contains("hl")).toBe(true);
    const n = app.state.flat[1]?.node;
    expect(e.details.textContent).toContain(`${n?.kind}, depth ${n?.depth}`);
  });
});

describe("collapseLevel (large trees open partly collapsed)", () => {
  /** A complete binary tree of `levels` levels, as flat nodes (only `level` matters here). */
  const binary = (levels: number) => {
    const out: FlatNode[] = [];
    const walk = (id: string, level: number) => {
      out.push({ id, level } as FlatNode);
      if (level < levels) for (const i of [0, 1]) walk(`${id}.${i}`, level + 1);
    };
    walk("0", 1);
    return out;
  };
  it("a tree of up to LARGE_TREE_NODES nodes opens whole", () => {
    expect(binary(9).length).toBeLessThanOrEqual(LARGE_TREE_NODES);
    expect(collapseLevel(binary(9))).toBeNull();
  });
  it("a larger one shows whole levels of at most LARGE_TREE_ROWS rows", () => {
    const flat = binary(13); // 8,191 nodes; levels 1–8 hold 255 rows, 1–9 hold 511
    expect(collapseLevel(flat)).toBe(8);
    const shown = flat.filter((f) => f.level <= 8).length;
    expect(shown).toBeLessThanOrEqual(LARGE_TREE_ROWS);
  });
  it("Expand all opens whole levels up to EXPAND_ALL_ROWS rows (levelsWithin)", () => {
    const flat = binary(13); // levels 1–9 hold 511 rows, 1–10 hold 1,023
    expect(EXPAND_ALL_ROWS).toBe(1000);
    expect(levelsWithin(flat, EXPAND_ALL_ROWS)).toBe(9);
    expect(levelsWithin(binary(9), EXPAND_ALL_ROWS)).toBeNull();
  });
  it("always the root and its children, however wide", () => {
    const wide = [
      { id: "0", level: 1 },
      ...Array.from({ length: 2000 }, (_, i) => ({ id: `0.${i}`, level: 2 })),
    ];
    expect(collapseLevel(wide as FlatNode[])).toBe(2);
  });
});
