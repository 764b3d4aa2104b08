// The selected ray's details: every number the core reported for one node of the tree.

import type { RayNode, RenderSettings } from "../core/types";
import { el } from "../lib/dom";
import { KIND_COLOURS } from "./draw";
import { colour, num, prunedLabel, vec } from "./treeText";

/** The six terms of a hit, on one line. */
export function termsLine(n: RayNode): string {
  if (!n.terms) return "";
  const t = n.terms;
  return `emission ${colour(t.emission)} · ambient ${colour(t.ambient)} · diffuse ${colour(t.diffuse)} · specular ${colour(t.specular)} · reflected ${colour(t.reflected)} · transmitted ${colour(t.transmitted)}`;
}

/** The label/value rows shown for a node. */
export function detailRows(n: RayNode, settings: RenderSettings): [string, string][] {
  const rows: [string, string][] = [
    ["ray", `${n.kind}, depth ${n.depth}`],
    ["origin", vec(n.origin, 4)],
    ["direction", vec(n.direction, 4)],
    ["weight", colour(n.weight, 4)],
  ];
  if (n.surface_point) rows.push(["surface point", vec(n.surface_point, 6)]);
  if (n.offset)
    rows.push(["ε offset", `${vec(n.offset, 3)} · |offset| ${num(n.offset_length, 3)} (${n.offset_method})`]);
  if (n.kind === "shadow") {
    rows.push([
      "light",
      `#${n.light ?? "?"} at ${vec(n.light_position ?? null)} · distance ${num(n.light_distance, 4)}`,
    ]);
    rows.push([
      "verdict",
      n.pruned ? prunedLabel(n, settings) : n.blocked ? `blocked by object #${n.hit?.object}` : "lit",
    ]);
  }
  if (n.hit) {
    const h = n.hit;
    rows.push([
      "hit",
      `${h.material} ${h.object_type} #${h.object}${h.triangle !== null ? ` triangle ${h.triangle}` : ""} at t = ${num(h.t, 6)}`,
    ]);
    rows.push(["point", vec(h.point, 5)]);
    rows.push(["normal (toward ray start)", vec(h.normal, 4)]);
    rows.push([
      "side",
      `${h.entering ? "entering" : "leaving"} · n_in ${num(h.n_in, 4)} → n_out ${num(h.n_out, 4)}`,
    ]);
    if (h.refraction) {
      const r = h.refraction;
      rows.push([
        "Snell",
        `β = ${num(r.beta, 4)} · cos θin ${num(r.cos_in, 4)} · θin ${num(r.theta_in_deg, 4)}° · sin²θout ${num(r.sin2_out, 4)} · θout ${r.theta_out_deg === null ? "— (total internal reflection)" : `${num(r.theta_out_deg, 4)}°`}`,
      ]);
    }
  } else if (n.kind !== "shadow" && !n.pruned)
    rows.push(["hit", "none: the ray leaves the scene (background)"]);
  if (n.terms) rows.push(["terms", termsLine(n)]);
  rows.push(["colour", colour(n.color, 4)]);
  if (n.pruned) rows.push(["pruned", prunedLabel(n, settings)]);
  return rows;
}

/** Shows `n`'s rows in `host` under a heading in the ray kind's colour. */
export function showRayDetails(host: HTMLElement, n: RayNode, settings: RenderSettings): void {
  const dl = el("dl");
  for (const [k, v] of detailRows(n, settings)) dl.append(el("dt", {}, k), el("dd", {}, v));
  const h = el("h4", {}, "Selected ray");
  h.style.margin = "0 0 4px";
  h.style.color = n.pruned ? "var(--pruned)" : KIND_COLOURS[n.kind];
  host.replaceChildren(h, dl);
}
