// Reading a ray tree for display: depth-first flattening, node ids, and the words and numbers shown.
// Nothing here computes optics: every value comes from the core's JSON.
import type { PruneReason, RayNode, RenderSettings, Vec3 } from "../core/types";

export interface FlatNode {
  /** Path of child indices from the root, e.g. "0", "0.3", "0.3.1". */
  id: string;
  node: RayNode;
  parentId: string | null;
  /** Index among its parent's children and the number of siblings (ARIA posinset / setsize). */
  index: number;
  siblings: number;
  level: number;
}

/** The nodes in depth-first order: a node, then its children in order. */
export function flatten(root: RayNode): FlatNode[] {
  const out: FlatNode[] = [];
  const walk = (
    node: RayNode,
    id: string,
    parentId: string | null,
    index: number,
    siblings: number,
    level: number,
  ) => {
    out.push({ id, node, parentId, index, siblings, level });
    node.children.forEach((c, i) => {
      walk(c, `${id}.${i}`, id, i, node.children.length, level + 1);
    });
  };
  walk(root, "0", null, 0, 1, 1);
  return out;
}

export function findNode(root: RayNode, id: string): RayNode | null {
  const parts = id.split(".").map(Number);
  if (parts[0] !== 0) return null;
  let n: RayNode | undefined = root;
  for (const i of parts.slice(1)) {
    n = n?.children[i];
    if (!n) return null;
  }
  return n ?? null;
}

export const maxComponent = (v: Vec3): number => Math.max(v[0], v[1], v[2]);

/** A number in at most `digits` significant digits, without trailing zeros. */
export function num(v: number | null | undefined, digits = 4): string {
  if (v === null || v === undefined || Number.isNaN(v)) return "—";
  if (v === 0) return "0";
  const a = Math.abs(v);
  if (a < 1e-3 || a >= 1e5)
    return v
      .toExponential(Math.max(0, digits - 1))
      .replace(/(\.\d*?)0+e/, "$1e")
      .replace(".e", "e");
  return String(Number(v.toPrecision(digits)));
}

export const vec = (v: Vec3 | null | undefined, digits = 3): string =>
  v ? `(${v.map((x) => num(x, digits)).join(", ")})` : "—";

/** Whether all three channels are (numerically) equal, so one number says it. */
const grey = (v: Vec3) => Math.abs(v[0] - v[1]) < 1e-9 && Math.abs(v[1] - v[2]) < 1e-9;
export const colour = (v: Vec3 | null | undefined, digits = 3): string =>
  v ? (grey(v) ? num(v[0], digits) : vec(v, digits)) : "—";

/** The stub label of a pruned branch, e.g. "pruned: weight 0.003 < 0.004". */
export function prunedLabel(node: RayNode, settings: RenderSettings | null): string {
  return prunedText(node.pruned, node, settings);
}

export function prunedText(
  reason: PruneReason | null,
  node: RayNode,
  settings: RenderSettings | null,
): string {
  switch (reason) {
    case null:
      return "";
    case "max_depth":
      return settings ? `max depth (${settings.max_depth})` : "max depth";
    case "min_contribution":
      return `pruned: weight ${num(maxComponent(node.weight), 2)} < ${settings ? num(settings.min_contribution, 3) : "min_contribution"}`;
    case "total_internal_reflection":
      return "total internal reflection";
    case "light_behind_surface":
      return "light behind surface";
  }
}

export const KIND_LABEL: Record<RayNode["kind"], string> = {
  primary: "primary",
  reflected: "reflected",
  transmitted: "transmitted",
  shadow: "shadow",
};

/** One line summary of a node for the tree panel. */
export function summary(node: RayNode, settings: RenderSettings | null): string {
  if (node.pruned) return prunedLabel(node, settings);
  if (node.kind === "shadow") {
    const to = `to light ${node.light ?? "?"}`;
    if (node.blocked)
      return `${to}: blocked by object ${node.hit?.object ?? "?"}${node.hit ? ` at t=${num(node.hit.t, 3)}` : ""}`;
    return `${to}: lit`;
  }
  if (!node.hit) return "miss → background";
  const h = node.hit;
  return `hits ${h.material} ${h.object_type} #${h.object} at t=${num(h.t, 4)}, ${h.entering ? "entering" : "leaving"}`;
}
