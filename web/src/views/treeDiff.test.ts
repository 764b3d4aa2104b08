import { describe, expect, it } from "vitest";
import type { RayNode } from "../core/types";
import { diffTrees, pathKeys } from "./treeDiff";

/** A node of a constructed tree: kind, colour (one grey), children; `pruned` for a stub. */
function n(kind: string, grey: number, children: RayNode[] = [], extra: Partial<RayNode> = {}): RayNode {
  return {
    kind,
    depth: 0,
    color: [grey, grey, grey],
    weight: [1, 1, 1],
    children,
    ...extra,
  } as unknown as RayNode;
}
const shadow = (light: number, grey: number) => n("shadow", grey, [], { light } as Partial<RayNode>);

describe("treeDiff", () => {
  it("names rays by their path of kinds (and a shadow ray's light)", () => {
    const t = n("primary", 1, [shadow(0, 1), shadow(1, 0), n("reflected", 0.5, [shadow(0, 1)])]);
    expect([...pathKeys(t).entries()]).toEqual([
      ["0", "primary"],
      ["0.0", "primary/shadow#0"],
      ["0.1", "primary/shadow#1"],
      ["0.2", "primary/reflected"],
      ["0.2.0", "primary/reflected/shadow#0"],
    ]);
  });

  it("marks nothing for equal trees", () => {
    const t = () => n("primary", 0.3, [shadow(0, 1), n("reflected", 0.2, [shadow(0, 1)])]);
    const d = diffTrees(t(), t());
    expect(d.a.size).toBe(0);
    expect(d.b.size).toBe(0);
  });

  it("marks exactly the rays in only one tree and the ones whose colour or pruning differs", () => {
    // A: max_depth 2 — the reflected chain goes two deep; B: max_depth 1 — the second is pruned.
    const a = n("primary", 0.5, [
      shadow(0, 1),
      n("reflected", 0.4, [shadow(0, 1), n("reflected", 0.3, [shadow(0, 1)]), n("transmitted", 0.1)]),
    ]);
    const b = n("primary", 0.45, [
      shadow(0, 1),
      n("reflected", 0.35, [
        shadow(0, 1),
        n("reflected", 0, [], { pruned: "max_depth" } as Partial<RayNode>),
      ]),
      n("transmitted", 0.2),
    ]);
    const d = diffTrees(a, b);
    expect(Object.fromEntries(d.a)).toEqual({
      "0": "changed",
      "0.1": "changed",
      "0.1.1": "changed",
      "0.1.1.0": "only-a",
      "0.1.2": "only-a",
    });
    expect(Object.fromEntries(d.b)).toEqual({
      "0": "changed",
      "0.1": "changed",
      "0.1.1": "changed",
      "0.2": "only-b",
    });
  });
});
