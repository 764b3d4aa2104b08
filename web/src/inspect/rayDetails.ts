// The selected ray's details: every number the core reported for one node of the tree, each row
// under the tree JSON's own field name (treeText.ts FIELDS), so the words of the lessons, the CLI
// and docs/ray-tree.md are the words on the page.

import type { RayNode, Rejected, RenderSettings } from "../core/types";
import { el } from "../lib/dom";
import { KIND_COLOURS } from "./draw";
import {
  colour,
  FIELDS,
  type FieldName,
  frontDot,
  hasTiny,
  num,
  numAgainst,
  objectName,
  prunedLabel,
  TINY_NOTE,
  vec,
} from "./treeText";

/** The six terms of a hit, on one line (amounts below 10⁻⁶ as ≈0). */
export function termsLine(n: RayNode): string {
  if (!n.terms) return "";
  const t = n.terms;
  return `emission ${colour(t.emission)} · ambient ${colour(t.ambient)} · diffuse ${colour(t.diffuse)} · specular ${colour(t.specular)} · reflected ${colour(t.reflected)} · transmitted ${colour(t.transmitted)}`;
}

/** Why the closest-hit search passed over a candidate, in words. */
export const REJECTED: Record<Rejected, string> = {
  farther: "farther: a closer hit was found",
  behind_origin: "behind_origin: t ≤ 0, behind the ray's start",
  beyond_light: "beyond_light: past the light, so it cannot block",
  too_close: "too_close: nearer than the hit, yet within rounding of the ray's start",
};

/** What a `ray_budget` stub means (the pixel stopped casting; docs/scene-format.md `render`). */
export const RAY_BUDGET_NOTE = (settings: RenderSettings): string =>
  `this pixel had already cast its budget of ${settings.max_rays_per_pixel?.toLocaleString("en-US") ?? "max_rays_per_pixel"} rays (render.max_rays_per_pixel). This scene's rays double at every bounce, so the tree would never finish; the pixel keeps the colour it had`;

/** One row: the field names it shows (its label) and the value. */
export type DetailRow = [FieldName[], string];

/** The rows shown for a node. */
export function detailRows(n: RayNode, settings: RenderSettings): DetailRow[] {
  const rows: DetailRow[] = [
    [["kind"], n.kind],
    [
      ["depth"],
      n.kind === "shadow"
        ? `${n.depth} (a shadow ray has its hit's depth)`
        : `${n.depth} (tree depth; rDepth = max_depth − depth = ${settings.max_depth - n.depth} remaining)`,
    ],
    [["origin"], vec(n.origin, 4)],
    [["direction"], vec(n.direction, 4)],
    [["weight"], colour(n.weight, 4)],
  ];
  if (n.surface_point) rows.push([["surface_point"], vec(n.surface_point, 6)]);
  if (n.offset) {
    rows.push([["offset"], vec(n.offset, 3)]);
    rows.push([["offset_length", "offset_method"], `${num(n.offset_length, 3)} (${n.offset_method})`]);
  }
  if (n.kind === "shadow") {
    rows.push([["light"], `#${n.light ?? "?"} at ${vec(n.light_position ?? null)}`]);
    rows.push([["light_distance"], num(n.light_distance, 4)]);
    if (!n.pruned)
      rows.push([
        ["blocked"],
        n.blocked
          ? `true: by ${objectName(n.hit)} at hit.t = ${num(n.hit?.t, 4)}`
          : "false: the light is visible",
      ]);
  }
  if (n.hit) {
    const h = n.hit;
    rows.push([
      ["hit.object"],
      `${objectName(h)}${h.triangle !== null ? `, hit.triangle ${h.triangle}` : ""}`,
    ]);
    rows.push([["hit.t"], num(h.t, 6)]);
    rows.push([["hit.point"], vec(h.point, 5)]);
    rows.push([["hit.normal"], `${vec(h.normal, 4)}, toward the ray's start`]);
    const f = frontDot(n);
    rows.push([
      ["entering"],
      f
        ? `${h.entering}: d·N_front = ${num(f.dNFront, 4)} ${h.entering ? "< 0" : f.dNFront > 0 ? "> 0" : "= 0"}`
        : String(h.entering),
    ]);
    rows.push([["n_in", "n_out"], `${num(h.n_in, 4)} → ${num(h.n_out, 4)}`]);
    if (h.self_hit) rows.push([["self_hit"], "true: the ray re-hit the surface it left"]);
    if (h.refraction) {
      const r = h.refraction;
      rows.push([["beta"], num(r.beta, 4)]);
      rows.push([["cos_in"], num(r.cos_in, 4)]);
      rows.push([["theta_in_deg"], `θin = ${num(r.theta_in_deg, 4)}°`]);
      rows.push([["sin2_out"], `${numAgainst(r.sin2_out, 1, 4)} ${r.sin2_out > 1 ? "> 1" : "≤ 1"}`]);
      rows.push([
        ["theta_out_deg"],
        r.theta_out_deg === null ? "null" : `θout = ${num(r.theta_out_deg, 4)}°`,
      ]);
      rows.push([["tir"], r.tir ? "true: no transmitted ray (total internal reflection)" : "false"]);
    }
  } else if (n.kind !== "shadow" && !n.pruned)
    rows.push([["hit"], "null: the ray leaves the scene (background)"]);
  if (n.terms)
    rows.push([["terms"], termsLine(n) + (Object.values(n.terms).some(hasTiny) ? ` (${TINY_NOTE})` : "")]);
  rows.push([["color"], colour(n.color, 4)]);
  if (n.candidates?.length || n.candidates_left_off) {
    // What the closest-hit search saw along this ray besides its hit, as the core recorded it.
    const list = (n.candidates ?? []).map(
      (c) =>
        `t = ${num(c.t, 4)}: ${objectName(c)}${c.triangle !== null ? ` triangle ${c.triangle}` : ""}, ${c.entering ? "entering" : "leaving"} — ${REJECTED[c.rejected]}`,
    );
    if (n.candidates_left_off) list.push(`and ${n.candidates_left_off} more not listed`);
    rows.push([["candidates", "rejected"], list.join("; ")]);
  }
  if (n.pruned)
    rows.push([
      ["pruned"],
      n.pruned === "ray_budget"
        ? `ray_budget: not cast (${RAY_BUDGET_NOTE(settings)})`
        : `${n.pruned}: not cast (${prunedLabel(n, settings).replace(/^pruned: /, "")})`,
    ]);
  return rows;
}

/** Shows `n`'s rows in `host` under a heading in the ray kind's colour. */
export function showRayDetails(host: HTMLElement, n: RayNode, settings: RenderSettings): void {
  const dl = el("dl");
  for (const [names, v] of detailRows(n, settings)) {
    const dt = el("dt");
    names.forEach((name, i) => {
      if (i) dt.append(", ");
      const c = el("code", {}, name);
      c.title = FIELDS[name];
      dt.append(c);
    });
    dl.append(dt, el("dd", {}, v));
  }
  const h = el("h4", {}, `Selected ray: ${n.kind}, depth ${n.depth}`);
  h.style.margin = "0 0 4px";
  h.style.color = n.pruned ? "var(--pruned)" : KIND_COLOURS[n.kind];
  host.replaceChildren(h, dl);
}
