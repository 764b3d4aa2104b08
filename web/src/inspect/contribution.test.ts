import { describe, expect, it } from "vitest";
import type { RayNode, RayTree } from "../core/types";
import tirTree from "../teach/fixtures/tir-tree.json";
import { contributionFraction, contributionRgb, contributions, percentText } from "./contribution";
import { flatten } from "./treeText";

const tree = tirTree as unknown as RayTree;

describe("contribution", () => {
  it("is weight × colour as a share of the root's colour; the root is the whole pixel", () => {
    const c = contributions(flatten(tree));
    expect(c.get("0")).toBeCloseTo(1, 12);
    // The reflected child (weight 0.25) carries the whole colour of this pixel: its colour × 0.25 is
    // the root's colour; the transmitted child is black (its light is totally internally reflected).
    const reflected = tree.children.findIndex((n) => n.kind === "reflected");
    const transmitted = tree.children.findIndex((n) => n.kind === "transmitted");
    expect(c.get(`0.${reflected}`)).toBeCloseTo(1, 6);
    expect(c.get(`0.${transmitted}`)).toBe(0);
    // Pruned stubs contribute nothing.
    for (const f of flatten(tree)) if (f.node.pruned) expect(c.get(f.id)).toBe(0);
  });

  it("gives a visible shadow ray its hit's diffuse and specular light, a blocked one 0", () => {
    const parent = {
      kind: "primary",
      weight: [0.5, 0.5, 0.5],
      color: [0.4, 0.2, 0.1],
      terms: {
        emission: [0, 0, 0],
        ambient: [0.1, 0.1, 0.1],
        diffuse: [0.2, 0.1, 0],
        specular: [0.1, 0, 0.1],
        reflected: [0, 0, 0],
        transmitted: [0, 0, 0],
      },
    } as unknown as RayNode;
    const shadow = {
      kind: "shadow",
      blocked: false,
      weight: [1, 1, 1],
      color: [1, 1, 1],
    } as unknown as RayNode;
    expect(contributionRgb(shadow, parent)).toEqual([0.15000000000000002, 0.05, 0.05]);
    expect(contributionRgb({ ...shadow, blocked: true }, parent)).toEqual([0, 0, 0]);
    expect(contributionFraction([0.1, 0.1, 0], [0.2, 0.4, 0])).toBe(0.5);
    expect(contributionFraction([0.1, 0.1, 0.1], [0, 0, 0])).toBe(0);
  });

  it("prints shares readably", () => {
    expect(percentText(0)).toBe("0 %");
    expect(percentText(0.0004)).toBe("< 0.1 %");
    expect(percentText(0.05)).toBe("5.0 %");
    expect(percentText(0.37)).toBe("37 %");
  });
});
