// Reading a ray tree for display: depth-first flattening, node ids, and the words and numbers shown.
// Nothing here computes optics: every value comes from the core's JSON.
import type { Hit, PruneReason, RayNode, RenderSettings, Vec3 } from "../core/types";
import { dot } from "../lib/vec";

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

/**
 * `v` printed with enough digits (at least `digits`) that the printed number compares with `bound`
 * as `v` itself does: a sin²θout of 1.00037 prints "1.0004 > 1", never "1 > 1".
 */
export function numAgainst(v: number | null | undefined, bound: number, digits = 4): string {
  if (v === null || v === undefined || Number.isNaN(v)) return "—";
  const want = Math.sign(v - bound);
  for (let d = digits; d <= 17; d++) {
    const s = num(v, d);
    if (Math.sign(Number(s) - bound) === want) return s;
  }
  return String(v);
}

/**
 * Amounts of light below this print as ≈0: a millionth is far below one 8-bit level (1/255 ≈ 0.004),
 * and a Phong power of a small R·V (0.4^120 ≈ 1e-48) would otherwise print as a number that reads
 * like a contribution.
 */
export const TINY_AMOUNT = 1e-6;
export const TINY_NOTE = "amounts below 10⁻⁶ print as ≈0: a thousandth of one 8-bit level (1/255 ≈ 0.004)";

/** An amount of light (a term, a colour channel): `num`, or ≈0 when it is below TINY_AMOUNT. */
export function amount(v: number | null | undefined, digits = 4): string {
  if (typeof v === "number" && v !== 0 && Math.abs(v) < TINY_AMOUNT) return "≈0";
  return num(v, digits);
}

/** Whether a colour has a channel printed as ≈0 (so the note saying why can be shown once). */
export const hasTiny = (v: Vec3 | null | undefined): boolean =>
  !!v?.some((x) => x !== 0 && Math.abs(x) < TINY_AMOUNT);

export const vec = (v: Vec3 | null | undefined, digits = 3): string =>
  v ? `(${v.map((x) => num(x, digits)).join(", ")})` : "—";

/** Whether all three channels are (numerically) equal, so one number says it. */
const grey = (v: Vec3) => Math.abs(v[0] - v[1]) < 1e-9 && Math.abs(v[1] - v[2]) < 1e-9;
export const colour = (v: Vec3 | null | undefined, digits = 3): string =>
  v ? (grey(v) ? amount(v[0], digits) : `(${v.map((x) => amount(x, digits)).join(", ")})`) : "—";

/** An object as every mention of it reads: its material, its type and its index, "clay sphere #0". */
export const objectName = (h: Pick<Hit, "material" | "object_type" | "object"> | null | undefined): string =>
  h ? `${h.material} ${h.object_type} #${h.object}` : "?";

/**
 * d·N_front at a node's hit, the test that decides `entering` (entering = d·N_front < 0): the tree
 * reports N already turned toward the ray's start (d·N ≤ 0) and `entering`, so N_front is N when
 * entering and −N when leaving, and d·N_front is ±d·N. A dot product of two reported vectors.
 */
export function frontDot(n: RayNode): { dN: number; dNFront: number; nFront: Vec3 } | null {
  const h = n.hit;
  if (!h || !n.direction) return null;
  const dN = dot(n.direction, h.normal);
  const nFront: Vec3 = h.entering ? h.normal : [-h.normal[0], -h.normal[1], -h.normal[2]];
  return { dN, dNFront: h.entering ? dN : -dN, nFront };
}

/** The rays of a tree that were cast, and the nodes recorded for rays that were not (pruned). */
export function castCounts(flat: readonly FlatNode[]): { cast: number; notCast: number } {
  const notCast = flat.filter((f) => f.node.pruned !== null).length;
  return { cast: flat.length - notCast, notCast };
}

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
      return settings
        ? `pruned: weight ${numAgainst(maxComponent(node.weight), settings.min_contribution, 2)} < ${num(settings.min_contribution, 3)}`
        : `pruned: weight ${num(maxComponent(node.weight), 2)} < min_contribution`;
    case "total_internal_reflection":
      return "total internal reflection";
    case "light_behind_surface":
      return "light behind surface";
    case "ray_budget":
      return settings?.max_rays_per_pixel !== undefined
        ? `ray budget spent (${settings.max_rays_per_pixel.toLocaleString("en-US")} rays)`
        : "ray budget spent";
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
      return `${to}: blocked by ${objectName(node.hit)}${node.hit ? ` at t=${num(node.hit.t, 3)}` : ""}`;
    return `${to}: lit`;
  }
  if (!node.hit) return "miss → background";
  const h = node.hit;
  return `hits ${objectName(h)} at t=${num(h.t, 4)}, ${h.entering ? "entering" : "leaving"}`;
}

/**
 * The names the page shows for the fields of the tree, each with what it means: the selected ray's
 * details (rayDetails.ts) label every row with one of these names (the tree JSON's own, as the CLI
 * prints and docs/ray-tree.md documents them), so a lesson text may write any of them in code font
 * and the student finds it on the page. The lesson checks (e2e/lessons.spec.ts) hold the lesson
 * texts to this list.
 */
export const FIELDS = {
  kind: "the ray's kind: primary, reflected, transmitted or shadow",
  depth: "tree depth: the primary ray is 0, a reflected or transmitted child one more than its parent",
  origin: "where the ray starts: the eye, or the offset surface point",
  direction: "the ray's unit direction d",
  weight: "the product of the coefficients along the ray's path",
  surface_point: "the point P the ray leaves, before the offset",
  offset: "origin − surface_point: the ray's start moved off the surface",
  offset_length: "|offset|, the length of the offset",
  offset_method: "robust, fixed or none",
  light: "the shadow ray's light (its index in the scene's lights)",
  light_distance: "from the shadow ray's origin to its light: only hits before it block",
  blocked: "an object lies between the point and the light",
  hit: "the closest intersection, null when the ray hits nothing",
  "hit.object": "the object hit: material, type and index in the scene's objects",
  "hit.triangle": "the triangle's index within a mesh or box",
  "hit.t": "the distance along the ray to the hit",
  "hit.point": "the hit point P",
  "hit.normal": "the unit normal N, turned toward the ray's start",
  entering: "the ray crosses the surface from its front side: d·N_front < 0",
  n_in: "the index of refraction on the ray's side",
  n_out: "the index of refraction on the far side",
  self_hit: "the ray found the very surface it left (an offset too small)",
  "hit.refraction": "Snell's law at this hit (the material transmits)",
  beta: "β = n_in/n_out",
  cos_in: "cos θin = −d·N",
  theta_in_deg: "θin, the angle between the incoming ray and the normal, in degrees",
  sin2_out: "sin²θout = β²(1 − cos²θin); above 1: total internal reflection",
  theta_out_deg: "θout, the transmitted ray's angle to −N, in degrees",
  tir: "total internal reflection: there is no transmitted ray",
  terms: "the amounts that add up to the ray's colour",
  emission: "the term I_e",
  ambient: "the term k_a I_a",
  diffuse: "the lit lights' k_d I_i (N·L_i)",
  specular: "the lit lights' k_s I_i max(0, R_i·V)^n",
  reflected: "k_s times the reflected child's colour",
  transmitted: "k_t times the transmitted child's colour",
  color: "what the ray returns, before its parent scales it",
  pruned: "why the ray was not cast",
  candidates: "the other surfaces the ray's line crosses, with the t the closest-hit search rejected",
  rejected: "why a candidate is not the hit: farther, behind_origin, beyond_light or too_close",
  pixel: "the pixel the tree is for",
  rgb8: "the rendered pixel: color clamped, ×255, rounded",
} as const;

export type FieldName = keyof typeof FIELDS;

/** Values of those fields the page prints as the tree writes them (a `pruned` reason, a kind). */
export const FIELD_VALUES: readonly string[] = [
  "primary",
  "reflected",
  "transmitted",
  "shadow",
  "max_depth",
  "min_contribution",
  "total_internal_reflection",
  "light_behind_surface",
  "ray_budget",
  "farther",
  "behind_origin",
  "beyond_light",
  "too_close",
  "true",
  "false",
  "null",
];
