// Each ray's share of its pixel's final colour, from the tree JSON: a ray's colour reaches the pixel
// scaled by its weight (the product of the coefficients on its path), so its contribution is
// weight × colour per channel, and as a fraction of the root's colour. Pure (contribution.test.ts).
//
// A shadow ray carries no colour of its own to the pixel: it lets its light's diffuse and specular
// terms through. A visible one is given its hit's diffuse + specular terms times the hit's weight
// (with several visible lights, their sum: the tree does not split the terms by light); a blocked
// or pruned one contributes 0. A pruned ray contributes 0 (its colour is zero).

import type { RayNode, Vec3 } from "../core/types";
import type { FlatNode } from "./treeText";

/** The node's contribution per channel (weight × colour, or for a shadow ray what it lets through). */
export function contributionRgb(node: RayNode, parent: RayNode | null): Vec3 {
  if (node.pruned) return [0, 0, 0];
  if (node.kind === "shadow") {
    if (node.blocked || !parent?.terms) return [0, 0, 0];
    const t = parent.terms;
    const w = parent.weight;
    return [
      w[0] * (t.diffuse[0] + t.specular[0]),
      w[1] * (t.diffuse[1] + t.specular[1]),
      w[2] * (t.diffuse[2] + t.specular[2]),
    ];
  }
  const [w, c] = [node.weight, node.color];
  return [w[0] * c[0], w[1] * c[1], w[2] * c[2]];
}

/**
 * The fraction of the root's colour, largest channel: max over channels with a non-zero root of
 * contribution / root colour (0 when the root is black).
 */
export function contributionFraction(rgb: Vec3, root: Vec3): number {
  let best = 0;
  for (let k = 0; k < 3; k++) {
    const r = root[k] ?? 0;
    if (r > 0) best = Math.max(best, (rgb[k] ?? 0) / r);
  }
  return best;
}

/** Every node's fraction of the root's colour, by FlatNode id. */
export function contributions(flat: readonly FlatNode[]): Map<string, number> {
  const byId = new Map(flat.map((f) => [f.id, f.node]));
  const root = flat[0]?.node;
  const out = new Map<string, number>();
  if (!root) return out;
  for (const f of flat) {
    const parent = f.parentId === null ? null : (byId.get(f.parentId) ?? null);
    out.set(f.id, contributionFraction(contributionRgb(f.node, parent), root.color));
  }
  return out;
}

/** "37 %", "0.2 %", "< 0.1 %". */
export function percentText(fraction: number): string {
  const p = fraction * 100;
  if (p === 0) return "0 %";
  if (p < 0.1) return "< 0.1 %";
  return `${p < 10 ? p.toFixed(1) : p.toFixed(0)} %`;
}
