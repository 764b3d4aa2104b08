// The A/B tree diff: which rays of a pixel's tree exist in only one of two trees, or whose colour
// differs, computed from the two tree JSONs the core traced (nothing is traced again here). Rays
// are matched by their path from the root: at each node its reflected and transmitted child and
// its shadow ray to each light are unique, so (kind, light) names a child. Pure (treeDiff.test.ts).

import type { RayNode } from "../core/types";
import { flatten } from "../inspect/treeText";

export type DiffMark = "only-a" | "only-b" | "changed";

/** A child's name among its siblings: its kind, and a shadow ray's light. */
const step = (n: RayNode) => (n.kind === "shadow" ? `shadow#${n.light ?? 0}` : n.kind);

/** Each node's path key ("primary/reflected/shadow#0"), by the node's FlatNode id. */
export function pathKeys(root: RayNode): Map<string, string> {
  const out = new Map<string, string>();
  for (const f of flatten(root)) {
    const parent = f.parentId === null ? null : out.get(f.parentId);
    out.set(f.id, parent ? `${parent}/${step(f.node)}` : step(f.node));
  }
  return out;
}

/** Whether a ray matched in both trees differs: cast in one and pruned in the other, or its colour. */
function differs(a: RayNode, b: RayNode): boolean {
  if ((a.pruned ?? null) !== (b.pruned ?? null)) return true;
  return a.color.some((c, k) => c !== b.color[k]);
}

export interface TreeDiff {
  /** Marks of tree A's nodes by FlatNode id (unmarked nodes are absent). */
  a: Map<string, DiffMark>;
  /** Marks of tree B's nodes by FlatNode id. */
  b: Map<string, DiffMark>;
}

/** The marks of two trees of the same pixel. */
export function diffTrees(a: RayNode, b: RayNode): TreeDiff {
  const keysA = pathKeys(a);
  const keysB = pathKeys(b);
  const nodesA = new Map(flatten(a).map((f) => [keysA.get(f.id) ?? "", { id: f.id, node: f.node }]));
  const nodesB = new Map(flatten(b).map((f) => [keysB.get(f.id) ?? "", { id: f.id, node: f.node }]));
  const out: TreeDiff = { a: new Map(), b: new Map() };
  for (const [key, x] of nodesA) {
    const y = nodesB.get(key);
    if (!y) out.a.set(x.id, "only-a");
    else if (differs(x.node, y.node)) {
      out.a.set(x.id, "changed");
      out.b.set(y.id, "changed");
    }
  }
  for (const [key, y] of nodesB) if (!nodesA.has(key)) out.b.set(y.id, "only-b");
  return out;
}
