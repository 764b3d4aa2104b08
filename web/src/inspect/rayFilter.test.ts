import { describe, expect, it } from "vitest";
import type { RayNode } from "../core/types";
import { fitSize } from "./imageFit";
import { deepest, FOCUS_ABOVE, focusOn, nextDepth, visibleRays } from "./rayFilter";
import type { FlatNode } from "./treeText";

/** A flat tree from ids (depth = the id's length in parts − 1). */
function flatOf(ids: string[]): FlatNode[] {
  return ids.map((id) => {
    const parts = id.split(".");
    return {
      id,
      node: { depth: parts.length - 1 } as unknown as RayNode,
      parentId: parts.length > 1 ? parts.slice(0, -1).join(".") : null,
      index: 0,
      siblings: 1,
      level: parts.length,
    };
  });
}

const tree = flatOf(["0", "0.0", "0.1", "0.1.0", "0.1.1", "0.1.1.0", "0.2", "0.2.0"]);

describe("visibleRays (focus mode and the depth filter)", () => {
  it("draws every ray when focus is off", () => {
    expect(visibleRays(tree, { focus: "off", maxDepth: null }, "0.1").map((f) => f.id)).toEqual(
      tree.map((f) => f.id),
    );
  });
  it("focus: the path to the selected node and its children", () => {
    expect(visibleRays(tree, { focus: "on", maxDepth: null }, "0.1.1").map((f) => f.id)).toEqual([
      "0",
      "0.1",
      "0.1.1",
      "0.1.1.0",
    ]);
    // no selection (or an id not in the tree): the primary ray and its children
    expect(visibleRays(tree, { focus: "on", maxDepth: null }, null).map((f) => f.id)).toEqual([
      "0",
      "0.0",
      "0.1",
      "0.2",
    ]);
    expect(visibleRays(tree, { focus: "on", maxDepth: null }, "0.9").length).toBe(4);
  });
  it("ids that share a prefix are not ancestors (0.1 is not on the path to 0.10)", () => {
    const t = flatOf(["0", "0.1", "0.10", "0.10.0"]);
    expect(visibleRays(t, { focus: "on", maxDepth: null }, "0.10").map((f) => f.id)).toEqual([
      "0",
      "0.10",
      "0.10.0",
    ]);
  });
  it("the depth limit applies on top", () => {
    expect(visibleRays(tree, { focus: "off", maxDepth: 1 }, null).map((f) => f.id)).toEqual([
      "0",
      "0.0",
      "0.1",
      "0.2",
    ]);
    expect(visibleRays(tree, { focus: "on", maxDepth: 0 }, "0.1.1").map((f) => f.id)).toEqual(["0"]);
  });
  it("auto: focus above FOCUS_ABOVE rays", () => {
    expect(focusOn({ focus: "auto", maxDepth: null }, FOCUS_ABOVE)).toBe(false);
    expect(focusOn({ focus: "auto", maxDepth: null }, FOCUS_ABOVE + 1)).toBe(true);
    expect(focusOn({ focus: "off", maxDepth: null }, 100)).toBe(false);
    expect(focusOn({ focus: "on", maxDepth: null }, 1)).toBe(true);
  });
  it("D steps all → 0 → … → deepest − 1 → all, Shift+D back", () => {
    expect(deepest(tree)).toBe(3);
    const seq: (number | null)[] = [null];
    for (let i = 0; i < 4; i++) seq.push(nextDepth(seq[seq.length - 1] ?? null, 3));
    expect(seq).toEqual([null, 0, 1, 2, null]);
    expect(nextDepth(null, 3, true)).toBe(2);
    expect(nextDepth(0, 3, true)).toBeNull();
    expect(nextDepth(null, 0)).toBeNull();
  });
});

describe("fitSize (the image's size on the page)", () => {
  it("fits the room, keeping the aspect", () => {
    expect(fitSize(400, 300, { w: 700, h: 1000 })).toMatchObject({ w: 700, h: 525 });
    expect(fitSize(512, 512, { w: 900, h: 506 })).toMatchObject({ w: 506, h: 506 });
  });
  it("snaps to an integer scale of 2 or more when it keeps 90 % of the size", () => {
    expect(fitSize(400, 300, { w: 830, h: 1000 })).toMatchObject({ w: 800, h: 600, scale: 2 });
    // 1.95 stays smooth
    expect(fitSize(400, 300, { w: 780, h: 1000 }).scale).toBeCloseTo(1.95);
  });
  it("an empty image or room gives nothing", () => {
    expect(fitSize(0, 10, { w: 100, h: 100 }).w).toBe(0);
    expect(fitSize(10, 10, { w: -5, h: 100 }).w).toBe(0);
  });
});
