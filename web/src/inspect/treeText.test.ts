import { describe, expect, it } from "vitest";
import type { RayNode } from "../core/types";
import { detailRows } from "./rayDetails";
import { findNode, flatten, num, prunedLabel } from "./treeText";

function node(
  kind: RayNode["kind"],
  depth: number,
  children: RayNode[] = [],
  extra: Partial<RayNode> = {},
): RayNode {
  return {
    kind,
    depth,
    origin: [0, 0, 0],
    direction: [0, 0, -1],
    surface_point: null,
    offset: null,
    offset_method: null,
    offset_length: null,
    weight: [1, 1, 1],
    hit: null,
    color: [0, 0, 0],
    terms: null,
    pruned: null,
    children,
    ...extra,
  };
}

describe("tree flattening", () => {
  const root = node("primary", 0, [
    node("shadow", 0),
    node("reflected", 1, [node("shadow", 1), node("reflected", 2, [], { pruned: "max_depth" })]),
    node("transmitted", 1),
  ]);
  it("lists nodes depth-first with path ids, levels and sibling positions", () => {
    const flat = flatten(root);
    expect(flat.map((f) => f.id)).toEqual(["0", "0.0", "0.1", "0.1.0", "0.1.1", "0.2"]);
    expect(flat.map((f) => f.node.kind)).toEqual([
      "primary",
      "shadow",
      "reflected",
      "shadow",
      "reflected",
      "transmitted",
    ]);
    expect(flat.map((f) => f.level)).toEqual([1, 2, 2, 3, 3, 2]);
    expect(flat[2]).toMatchObject({ parentId: "0", index: 1, siblings: 3 });
  });
  it("finds a node by id", () => {
    expect(findNode(root, "0.1.1")?.pruned).toBe("max_depth");
    expect(findNode(root, "0.5")).toBeNull();
    expect(findNode(root, "1")).toBeNull();
  });
});

describe("labels", () => {
  it("explains a min_contribution stub with the weight and the threshold", () => {
    const n = node("reflected", 3, [], { pruned: "min_contribution", weight: [0.003, 0.0021, 0.001] });
    expect(prunedLabel(n, { max_depth: 5, min_contribution: 0.004, epsilon: 1e-4, offset: "robust" })).toBe(
      "pruned: weight 0.003 < 0.004",
    );
    expect(prunedLabel(node("reflected", 1, [], { pruned: "max_depth" }), null)).toBe("max depth");
    expect(prunedLabel(node("transmitted", 1, [], { pruned: "total_internal_reflection" }), null)).toBe(
      "total internal reflection",
    );
  });
  it("formats numbers compactly", () => {
    expect(num(0.5)).toBe("0.5");
    expect(num(1.23456789)).toBe("1.235");
    expect(num(2.856e-6, 3)).toBe("2.86e-6");
    expect(num(0)).toBe("0");
    expect(num(null)).toBe("—");
  });
});

describe("the ray budget and the rejected candidates", () => {
  const settings = {
    max_depth: 64,
    min_contribution: 0,
    epsilon: 1e-4,
    offset: "robust" as const,
    max_rays_per_pixel: 5000,
  };
  it("labels a ray_budget stub with the pixel's budget", () => {
    const stub = node("reflected", 9, [], { pruned: "ray_budget", direction: null });
    expect(prunedLabel(stub, settings)).toBe("ray budget spent (5,000 rays)");
    expect(prunedLabel(stub, null)).toBe("ray budget spent");
  });
  it("lists the candidates of the selected ray as the core recorded them, and explains a budget stub", () => {
    const n = node("primary", 0, [], {
      candidates: [
        {
          t: 7.2153,
          point: [0, 0, 0],
          object: 0,
          object_type: "sphere",
          triangle: null,
          material: "blue",
          entering: true,
          rejected: "farther",
        },
      ],
      candidates_left_off: 2,
    });
    const rows = detailRows(n, settings);
    const row = rows.find(([names]) => names.includes("candidates"));
    expect(row?.[1]).toBe(
      "t = 7.215: blue sphere #0, entering — farther: a closer hit was found; and 2 more not listed",
    );
    const stub = detailRows(node("shadow", 3, [], { pruned: "ray_budget" }), settings);
    expect(stub.find(([names]) => names.includes("pruned"))?.[1]).toMatch(
      /^ray_budget: not cast \(this pixel had already cast its budget of 5,000 rays .*rays double at every bounce/,
    );
  });
});
