// The step-through debugger's script: the inspected pixel's computation as a list of steps, in the
// order the recursion (wasm-core/src/tracer.rs, docs/ray-tree.md) evaluates it. Derived only from the
// tree JSON the core returns: the tree's depth-first order is the evaluation order (shadow children
// first, then the reflected child, then the transmitted child). Nothing here traces or does optics;
// every number shown is a field of the tree, a coefficient of the scene file (materials.ts), or one
// of two kinds of arithmetic on them: rDepth = max_depth − depth, and dot products of the unit
// vectors the tree reports (d·N_front, N·L_i, R_i·V), which the lecture's tests and terms read.

import type { RayNode, RayTree, RenderSettings, Vec3 } from "../core/types";
import {
  amount,
  colour,
  type FlatNode,
  flatten,
  frontDot,
  hasTiny,
  maxComponent,
  num,
  numAgainst,
  objectName,
  TINY_AMOUNT,
  TINY_NOTE,
} from "../inspect/treeText";
import { dot } from "../lib/vec";
import type { SceneCoefficients } from "./materials";

/** The pseudo-code of getColor shown beside the stepper; `line` in a step is an index into it (1-based). */
export const PSEUDO_CODE: readonly string[] = [
  "getColor(R, rDepth, w):",
  "  hit ← closest intersection of R",
  "  if no hit: return background",
  "  entering ← d·N_front < 0; N ← ±N_front to face R",
  "  color ← emission + ambient",
  "  for each light i:",
  "    if N·L_i ≤ 0: continue       # light behind",
  "    if shadow ray P→L_i unblocked:",
  "                 color += diffuse_i + specular_i",
  "  if k_s ≠ 0:",
  "    if rDepth = 0 or max(w·k_s) < min: prune",
  "    else color += k_s·getColor(R', rDepth−1, w·k_s)",
  "  if k_t ≠ 0:",
  "    if β²(1 − cos²θ_in) > 1: total internal reflection",
  "    elif rDepth = 0 or max(w·k_t) < min: prune",
  "    else color += k_t·getColor(T', rDepth−1, w·k_t)",
  "  return color",
];

export type StepKind =
  | "call"
  | "cast"
  | "hit"
  | "miss"
  | "normal"
  | "emission"
  | "ambient"
  | "light-behind"
  | "shadow"
  | "diffuse"
  | "specular"
  | "prune"
  | "snell"
  | "tir"
  | "accumulate"
  | "return";

/**
 * The phase of the core's `get_color` a step happens in: the names of the functions in
 * wasm-core/src/tracer.rs (a test checks that each one exists there), so the stepper and the
 * source read alike.
 */
export type Phase = "get_color" | "orient_hit" | "shade_local" | "cast_shadow_ray" | "cast_child";

export const PHASES: readonly Phase[] = [
  "get_color",
  "orient_hit",
  "shade_local",
  "cast_shadow_ray",
  "cast_child",
];

/** What each phase computes, as the stepper says it. */
export const PHASE_TEXT: Record<Phase, string> = {
  get_color: "the closest hit of the ray, or the background; the sum of the terms",
  orient_hit: "the lecture's rules at the hit: N toward the ray's start, entering, n_in/n_out, Snell's law",
  shade_local: "the local terms: emission, ambient, and diffuse + specular of every lit light",
  cast_shadow_ray: "a shadow ray toward one light: is anything in the way?",
  cast_child: "a reflected or transmitted child: the stop test, the recursive call, the weighting",
};

const PHASE_OF: Record<StepKind, Phase> = {
  call: "get_color",
  cast: "get_color",
  hit: "get_color",
  miss: "get_color",
  return: "get_color",
  normal: "orient_hit",
  snell: "orient_hit",
  tir: "orient_hit",
  emission: "shade_local",
  ambient: "shade_local",
  "light-behind": "shade_local",
  diffuse: "shade_local",
  specular: "shade_local",
  shadow: "cast_shadow_ray",
  prune: "cast_child",
  accumulate: "cast_child",
};

/** One getColor frame on the call stack. */
export interface Frame {
  nodeId: string;
  kind: RayNode["kind"];
  /** Tree depth (primary 0), counting up from the primary ray. */
  depth: number;
  /** The lecture's remaining depth, getColor's second argument, counting down: max_depth − depth. */
  rDepth: number;
  weight: Vec3;
}

export interface Step {
  index: number;
  kind: StepKind;
  /** The phase of the core's get_color this step is in (its function name in tracer.rs). */
  phase: Phase;
  /** The node whose ray this step is about (highlighted in the views and the tree). */
  nodeId: string;
  /** The pseudo-code line executing (1-based, PSEUDO_CODE). */
  line: number;
  /** The getColor frames active during this step, outermost first. */
  frames: Frame[];
  title: string;
  /** The lecture's formula with this step's numbers, KaTeX source. */
  tex: string;
  /** A plain-text sentence saying the same. */
  text: string;
}

export interface StepScript {
  steps: Step[];
  flat: FlatNode[];
  /** For each node id, the index of the first step about it (when it is reached). */
  firstStep: Map<string, number>;
}

// ---------------------------------------------------------------------------------------------- formatting

const grey = (v: Vec3) => Math.abs(v[0] - v[1]) < 1e-9 && Math.abs(v[1] - v[2]) < 1e-9;

/** A printed number for TeX: the exponent written as ×10^{…}, ≈0 as \approx 0. */
function texOf(s: string): string {
  if (s === "—") return "\\text{—}";
  if (s === "≈0") return "{\\approx}0";
  const m = /^(-?[\d.]+)e([+-]?)(\d+)$/.exec(s);
  if (!m) return s;
  return `${m[1]}\\times10^{${m[2] === "-" ? "-" : ""}${m[3]}}`;
}

/** A number for TeX: `num` with the exponent written as ×10^{…}. */
export function texNum(v: number | null | undefined, digits = 4): string {
  return texOf(num(v, digits));
}

/** A number for TeX with the digits its comparison with `bound` needs (numAgainst). */
export const texAgainst = (v: number | null | undefined, bound: number, digits = 4): string =>
  texOf(numAgainst(v, bound, digits));

/** A colour (or weight) for TeX: one number when the channels agree, else (r, g, b); ≈0 below 10⁻⁶. */
export function texColour(v: Vec3 | null | undefined, digits = 4): string {
  if (!v) return "\\text{—}";
  if (grey(v)) return texOf(amount(v[0], digits));
  return `(${v.map((x) => texOf(amount(x, digits))).join(",\\ ")})`;
}

export const texVec = (v: Vec3 | null | undefined, digits = 4): string =>
  v ? `(${v.map((x) => texNum(x, digits)).join(",\\ ")})` : "\\text{—}";

const plainColour = (v: Vec3 | null | undefined, digits = 4): string => colour(v, digits);

const isZero = (v: Vec3) => v[0] === 0 && v[1] === 0 && v[2] === 0;
const allTiny = (v: Vec3) => v.every((x) => Math.abs(x) < TINY_AMOUNT);

/** Text inside \text{…}: TeX's special characters escaped. */
const texText = (s: string): string => s.replace(/[#$%&_{}]/g, (c) => `\\${c}`);

const rayName = (n: RayNode, id: string): string => {
  if (n.kind === "primary") return "R";
  const sub = id.split(".").length - 1;
  return n.kind === "reflected" ? `R'_{${sub}}` : n.kind === "transmitted" ? `T'_{${sub}}` : "S";
};

const lightOf = (s: RayNode): string => String(s.light ?? "?");

// ---------------------------------------------------------------------------------------------- derivation

/**
 * Derives the step list of a tree. `coefficients` (the scene file's materials, materials.ts) give
 * the shading steps their k_d, k_s, k_t and n; without them the steps name the symbols only.
 */
export function deriveSteps(tree: RayTree, coefficients: SceneCoefficients | null = null): StepScript {
  const flat = flatten(tree);
  const idOf = new Map<RayNode, string>(flat.map((f) => [f.node, f.id]));
  const settings: RenderSettings = tree.settings;
  const maxDepth = settings.max_depth;
  const steps: Step[] = [];
  const stack: Frame[] = [];
  const push = (s: Omit<Step, "index" | "frames" | "phase"> & { phase?: Phase }, frames: Frame[] = stack) => {
    const phase = s.phase ?? PHASE_OF[s.kind];
    steps.push({ ...s, phase, index: steps.length, frames: frames.map((f) => ({ ...f })) });
  };
  const frameOf = (n: RayNode, id: string): Frame => ({
    nodeId: id,
    kind: n.kind,
    depth: n.depth,
    rDepth: maxDepth - n.depth,
    weight: n.weight,
  });

  const selfHit = (n: RayNode): boolean => !!n.hit?.self_hit;
  const visit = (n: RayNode, id: string): void => {
    stack.push(frameOf(n, id));
    const R = rayName(n, id);
    const frame = stack[stack.length - 1] as Frame;
    // cast
    if (n.kind === "primary") {
      push({
        kind: "cast",
        nodeId: id,
        line: 2,
        title: "Cast the primary ray through the pixel",
        tex: `${R}(t) = \\mathbf O + t\\,\\mathbf d,\\quad \\mathbf O = ${texVec(n.origin)}\\ (\\text{eye}),\\quad \\mathbf d = ${texVec(n.direction)}`,
        text: `The primary ray leaves the eye ${plainVec(n.origin)} through pixel ${tree.pixel.join(",")}'s centre, direction ${plainVec(n.direction)}.`,
      });
    } else {
      const method = n.offset_method ?? "none";
      push({
        kind: "cast",
        nodeId: id,
        line: 2,
        title: `Cast the ${n.kind} ray from the offset origin`,
        tex: `${R}(t) = \\mathbf O + t\\,\\mathbf d,\\quad \\mathbf O = \\mathbf P + \\boldsymbol\\delta,\\quad \\lVert\\boldsymbol\\delta\\rVert = ${texNum(n.offset_length, 3)}\\ (\\text{${method}}),\\quad \\mathbf d = ${texVec(n.direction)}`,
        text: `The ${n.kind} ray starts at the surface point moved by the ε offset (${method}, offset_length ${num(n.offset_length, 3)}) so it does not find P again; direction ${plainVec(n.direction)}.`,
      });
    }
    const h = n.hit;
    if (!h) {
      push({
        kind: "miss",
        nodeId: id,
        line: 3,
        title: "No hit: return the background",
        tex: `\\text{no } t > 0 \\;\\Rightarrow\\; \\text{getColor} = \\text{background} = ${texColour(n.color)}`,
        text: `The ray hits nothing: getColor returns the background ${plainColour(n.color)}.`,
      });
      stack.pop();
      return;
    }
    const name = objectName(h);
    push({
      kind: "hit",
      nodeId: id,
      line: 2,
      title: `Closest hit: ${name}`,
      tex: `t_{\\min} = ${texNum(h.t, 5)},\\quad \\mathbf P = \\mathbf O + t_{\\min}\\mathbf d = ${texVec(h.point)}\\quad(\\text{${texText(name)}}${h.triangle !== null ? `,\\ \\text{triangle } ${h.triangle}` : ""})`,
      text: `Of all intersections the closest is ${name}${h.triangle !== null ? ` (triangle ${h.triangle})` : ""} at t = ${num(h.t, 5)}.`,
    });
    // The lecture's rule at the hit: the sign of d·N_front decides entering, then N is turned
    // toward the ray's start (flipped when leaving). Both from the reported d, N and entering.
    const f = frontDot(n);
    const dNF = f ? texNum(f.dNFront, 4) : "\\text{—}";
    const sign = h.entering ? "< 0" : f && f.dNFront === 0 ? "= 0" : "> 0";
    const side = h.entering
      ? `n_{in} = ${texNum(h.n_in)},\\ n_{out} = ${texNum(h.n_out)}\\ (\\text{entering: } 1 \\to \\text{ior})`
      : `n_{in} = ${texNum(h.n_in)},\\ n_{out} = ${texNum(h.n_out)}\\ (\\text{leaving: ior} \\to 1)`;
    push({
      kind: "normal",
      nodeId: id,
      line: 4,
      title: h.entering
        ? "Entering: d·N_front < 0, so N = N_front already faces the ray's start"
        : "Leaving: d·N_front > 0, so N = −N_front is turned toward the ray's start",
      tex: h.entering
        ? `\\mathbf d\\cdot\\mathbf N_{front} = ${dNF} ${sign} \\;\\Rightarrow\\; \\text{entering} = \\text{true};\\quad \\mathbf N = \\mathbf N_{front} = ${texVec(h.normal)};\\quad ${side}`
        : `\\mathbf d\\cdot\\mathbf N_{front} = ${dNF} ${sign} \\;\\Rightarrow\\; \\text{entering} = \\text{false};\\quad \\mathbf N = -\\mathbf N_{front} = ${texVec(h.normal)},\\ \\mathbf N\\cdot\\mathbf d = ${texNum(f?.dN, 4)} \\le 0;\\quad ${side}`,
      text: h.entering
        ? `d·N_front = ${f ? num(f.dNFront, 4) : "—"} < 0: the ray meets the surface's front side, so it is entering and N_front already faces the ray's start (N = N_front); n_in = ${num(h.n_in)}, n_out = ${num(h.n_out)}.`
        : `d·N_front = ${f ? num(f.dNFront, 4) : "—"} ${f && f.dNFront === 0 ? "is not < 0" : "> 0"}: the ray meets the surface from behind its front, so it is leaving, and N is flipped to −N_front to face the ray's start (N·d = ${f ? num(f.dN, 4) : "—"} ≤ 0); n_in = ${num(h.n_in)}, n_out = ${num(h.n_out)}.`,
    });
    const t = n.terms;
    const mat = coefficients?.materials[h.material] ?? null;
    const coef = (tex: string, v: Vec3 | undefined) => (v ? `${tex} = ${texColour(v)}` : tex);
    if (t) {
      push({
        kind: "emission",
        nodeId: id,
        line: 5,
        title: "Local term: emission",
        tex: `I_{emission} = I_e = ${texColour(t.emission)}`,
        text: `Emission: ${plainColour(t.emission)}.`,
      });
      push({
        kind: "ambient",
        nodeId: id,
        line: 5,
        title: "Local term: ambient",
        tex: mat
          ? `I_{ambient} = k_a\\,I_a,\\quad k_a = ${texColour(mat.ambient)},\\ I_a = ${texColour(coefficients?.ambient)} \\;\\Rightarrow\\; I_{ambient} = ${texColour(t.ambient)}`
          : `I_{ambient} = k_a\\,I_a = ${texColour(t.ambient)}`,
        text: mat
          ? `Ambient: k_a = ${plainColour(mat.ambient)} (material ${h.material}) times the scene's I_a = ${plainColour(coefficients?.ambient)}: ${plainColour(t.ambient)}.`
          : `Ambient: k_a·I_a = ${plainColour(t.ambient)}.`,
      });
    }
    const shadows = n.children.filter((c) => c.kind === "shadow");
    // N·L_i from the reported normal and the shadow ray's direction (toward light i).
    const nl = (s: RayNode): number | null => (s.direction ? dot(h.normal, s.direction) : null);
    for (const s of shadows) {
      const sid = idOf.get(s) ?? "";
      const i = lightOf(s);
      const L = `\\mathbf L_{${i}}`;
      if (s.pruned === "light_behind_surface") {
        push({
          kind: "light-behind",
          nodeId: sid,
          line: 7,
          title: `Light ${i} is behind the surface`,
          tex: `\\mathbf N\\cdot${L} = ${texAgainst(nl(s), 0, 3)} \\le 0 \\;\\Rightarrow\\; \\text{no shadow ray, light ${i} adds } 0`,
          text: `Light ${i} is behind the surface (N·L = ${numAgainst(nl(s), 0, 3)} ≤ 0): no shadow ray is cast and it adds nothing.`,
        });
        continue;
      }
      if (s.pruned === "ray_budget") {
        push({
          kind: "prune",
          nodeId: sid,
          line: 8,
          title: `Ray budget spent: no shadow ray to light ${i}`,
          tex: `\\text{rays cast} = \\text{max\\_rays\\_per\\_pixel} = ${texNum(settings.max_rays_per_pixel ?? 0)} \\;\\Rightarrow\\; \\text{no shadow ray, light ${i} adds } 0`,
          text: `This pixel has cast its whole ray budget (${num(settings.max_rays_per_pixel ?? 0)} rays, render.max_rays_per_pixel): the shadow ray toward light ${i} is not cast and that light adds nothing. This scene's rays double at every bounce, so its tree would never finish.`,
        });
        continue;
      }
      if (s.blocked) {
        const by = objectName(s.hit);
        push({
          kind: "shadow",
          nodeId: sid,
          line: 8,
          title: `Shadow ray to light ${i}: blocked by ${by}`,
          tex: `t_{blocker} = ${texAgainst(s.hit?.t, s.light_distance ?? 0, 4)} < d_{light} = ${texNum(s.light_distance, 4)} \\;\\Rightarrow\\; \\text{blocked by ${texText(by)}}${selfHit(s) ? "\\ (\\text{self-hit: shadow acne})" : ""},\\ I_{${i}} \\to 0`,
          text: `The shadow ray toward light ${i} (light_distance ${num(s.light_distance, 4)}) is blocked by ${by} at t = ${num(s.hit?.t, 4)}${selfHit(s) ? " — the surface it left (shadow acne)" : ""}: that light's diffuse and specular terms are not added.`,
        });
      } else {
        push({
          kind: "shadow",
          nodeId: sid,
          line: 8,
          title: `Shadow ray to light ${i}: lit`,
          tex: `\\text{no hit with } t < d_{light} = ${texNum(s.light_distance, 4)} \\;\\Rightarrow\\; I_{${i}} = ${texColour(s.color)}\\ \\text{arrives}`,
          text: `The shadow ray reaches light ${i} (light_distance ${num(s.light_distance, 4)}): its light ${plainColour(s.color)} arrives, so its diffuse and specular terms count.`,
        });
      }
    }
    if (t) {
      const lit = shadows.filter((s) => !s.pruned && !s.blocked);
      const notLit = shadows
        .filter((s) => s.pruned || s.blocked)
        .map(
          (s) =>
            `${lightOf(s)} ${s.pruned === "ray_budget" ? "not cast (ray budget)" : s.pruned ? "behind" : "blocked"}`,
        );
      const absent =
        shadows.length === 0
          ? "the tree has no shadow rays here (no lights, or shadows off), so it records no L_i"
          : "";
      const notLitTex = notLit.length ? `;\\quad \\text{not counted: light ${notLit.join(", light ")}}` : "";
      const notLitText = notLit.length ? `; not counted: light ${notLit.join(", light ")}` : "";
      const perLightD = lit.map(
        (s) =>
          `\\mathbf N\\cdot\\mathbf L_{${lightOf(s)}} = ${texNum(nl(s), 3)},\\ I_{${lightOf(s)}} = ${texColour(s.color, 3)}`,
      );
      push({
        kind: "diffuse",
        nodeId: id,
        line: 9,
        title: "Local term: diffuse (lit lights)",
        tex: `I_{diffuse} = k_d \\sum_{i\\ \\text{lit}} I_i\\,(\\mathbf N\\cdot\\mathbf L_i),\\quad ${coef("k_d", mat?.diffuse)}${perLightD.length ? `;\\quad ${perLightD.join(";\\quad ")}` : ""}${notLitTex} \\;\\Rightarrow\\; I_{diffuse} = ${texColour(t.diffuse)}`,
        text: `Diffuse, k_d${mat ? ` = ${plainColour(mat.diffuse)}` : ""} times each lit light's I_i (N·L_i): ${lit.map((s) => `light ${lightOf(s)}: N·L = ${num(nl(s), 3)}, I = ${plainColour(s.color, 3)}`).join("; ") || absent || "no light is lit"}${notLitText}. The tree's sum: ${plainColour(t.diffuse)}.`,
      });
      // R_i·V = (2(N·L_i)N − L_i)·V = 2(N·L_i)(N·V) − L_i·V with V = −d: dot products of reported vectors.
      const d = n.direction;
      const nv = d ? -dot(h.normal, d) : null;
      const rv = (s: RayNode): number | null => {
        const a = nl(s);
        return a !== null && nv !== null && s.direction && d ? 2 * a * nv + dot(s.direction, d) : null;
      };
      const perLightS = lit.map(
        (s) =>
          `\\mathbf R_{${lightOf(s)}}\\cdot\\mathbf V = 2(\\mathbf N\\cdot\\mathbf L_{${lightOf(s)}})(\\mathbf N\\cdot\\mathbf V) - \\mathbf L_{${lightOf(s)}}\\cdot\\mathbf V = ${texNum(rv(s), 4)}`,
      );
      const tiny = hasTiny(t.specular) ? ` (${TINY_NOTE})` : "";
      push({
        kind: "specular",
        nodeId: id,
        line: 9,
        title: "Local term: specular (Phong, lit lights)",
        tex: `I_{specular} = k_s \\sum_{i\\ \\text{lit}} I_i \\max(0, \\mathbf R_i\\cdot\\mathbf V)^{n},\\quad ${coef("k_s", mat?.specular)},\\ n = ${mat ? texNum(mat.shininess) : "\\text{shininess}"}${nv !== null && lit.length ? `;\\quad \\mathbf N\\cdot\\mathbf V = ${texNum(nv, 3)};\\quad ${perLightS.join(";\\quad ")}` : ""}${notLitTex} \\;\\Rightarrow\\; I_{specular} = ${texColour(t.specular)}`,
        text: `Specular (the Phong highlight), k_s${mat ? ` = ${plainColour(mat.specular)}` : ""} times each lit light's I_i max(0, R_i·V)^n with n = ${mat ? num(mat.shininess) : "the shininess"}: ${lit.map((s) => `light ${lightOf(s)}: R·V = ${num(rv(s), 4)}`).join("; ") || absent || "no light is lit"}. The tree's sum: ${plainColour(t.specular)}${tiny}.`,
      });
    }
    for (const c of n.children) {
      if (c.kind === "shadow") continue;
      const cid = idOf.get(c) ?? "";
      const refl = c.kind === "reflected";
      const k = refl ? "k_s" : "k_t";
      const kPlain = refl ? "k_s" : "k_t";
      // The child's coefficient: the scene file's, else the ratio of the weights the tree reports.
      const kv: Vec3 =
        (mat && (refl ? mat.specular : mat.transmission)) ??
        (c.weight.map((w, j) => {
          const p = n.weight[j] ?? 0;
          return p ? w / p : 0;
        }) as Vec3);
      const kTex = texColour(kv, 3);
      const callLine = refl ? 12 : 16;
      const pruneLine = refl ? 11 : 15;
      const rf = h.refraction;
      if (!refl && rf) {
        const sin2 = texAgainst(rf.sin2_out, 1);
        const snell = rf.tir
          ? `\\sin^2\\theta_{out} = \\beta^2(1-\\cos^2\\theta_{in}) = ${texNum(rf.beta)}^2\\,(1-${texNum(rf.cos_in)}^2) = ${sin2} > 1 \\;\\Rightarrow\\; \\text{total internal reflection},\\ \\theta_{in} = ${texNum(rf.theta_in_deg)}^\\circ`
          : `n_{in}\\sin\\theta_{in} = n_{out}\\sin\\theta_{out}:\\ ${texNum(h.n_in)}\\sin ${texNum(rf.theta_in_deg)}^\\circ = ${texNum(h.n_out)}\\sin ${texNum(rf.theta_out_deg)}^\\circ;\\quad \\sin^2\\theta_{out} = \\beta^2(1-\\cos^2\\theta_{in}) = ${texNum(rf.beta)}^2\\,(1-${texNum(rf.cos_in)}^2) = ${sin2} \\le 1`;
        push({
          kind: rf.tir ? "tir" : "snell",
          nodeId: cid,
          line: 14,
          title: rf.tir
            ? "TIR check: sin²θout > 1, no transmitted ray"
            : "Snell's law: the transmitted direction exists",
          tex: snell,
          text: rf.tir
            ? `β = ${num(rf.beta)}, θin = ${num(rf.theta_in_deg)}°: sin²θout = ${numAgainst(rf.sin2_out, 1)} > 1, so there is no transmitted ray (total internal reflection).`
            : `Snell's law with β = n_in/n_out = ${num(rf.beta)}: θin = ${num(rf.theta_in_deg)}° bends to θout = ${num(rf.theta_out_deg)}°; sin²θout = ${numAgainst(rf.sin2_out, 1)} ≤ 1, so the ray is transmitted.`,
        });
        if (c.pruned === "total_internal_reflection") continue;
      } else if (c.pruned === "total_internal_reflection") {
        push({
          kind: "tir",
          nodeId: cid,
          line: 14,
          title: "Total internal reflection",
          tex: `\\sin^2\\theta_{out} > 1 \\;\\Rightarrow\\; \\text{no transmitted ray}`,
          text: "Total internal reflection: there is no transmitted ray.",
        });
        continue;
      }
      if (c.pruned === "ray_budget") {
        push({
          kind: "prune",
          nodeId: cid,
          line: pruneLine,
          title: `Pruned: ray budget spent (${c.kind} ray not cast)`,
          tex: `\\text{rays cast} = \\text{max\\_rays\\_per\\_pixel} = ${texNum(settings.max_rays_per_pixel ?? 0)} \\;\\Rightarrow\\; \\text{stop: } ${k}\\cdot\\text{getColor}(\\ldots)\\ \\text{is not added}`,
          text: `The ${c.kind} ray is not cast: this pixel has already cast its budget of ${num(settings.max_rays_per_pixel ?? 0)} rays (render.max_rays_per_pixel). This scene's rays double at every bounce (its weights do not decay), so the tree would never finish; the pixel keeps the colour it has.`,
        });
        continue;
      }
      if (c.pruned === "max_depth") {
        push({
          kind: "prune",
          nodeId: cid,
          line: pruneLine,
          title: `Pruned: max depth (${c.kind} ray not cast)`,
          tex: `\\text{rDepth} = \\text{max\\_depth} - \\text{depth} = ${maxDepth} - ${n.depth} = ${frame.rDepth} \\;\\Rightarrow\\; \\text{stop: } ${k}\\cdot\\text{getColor}(\\ldots)\\ \\text{is not added}`,
          text: `The ${c.kind} ray is not cast: this hit is at tree depth ${n.depth} = max_depth ${maxDepth}, so the remaining depth rDepth is 0.`,
        });
        continue;
      }
      if (c.pruned === "min_contribution") {
        const w = maxComponent(c.weight);
        push({
          kind: "prune",
          nodeId: cid,
          line: pruneLine,
          title: `Pruned: contribution too small (${c.kind} ray not cast)`,
          tex: `\\max(w\\cdot ${k}) = ${texAgainst(w, settings.min_contribution, 4)} < \\text{min\\_contribution} = ${texNum(settings.min_contribution, 3)} \\;\\Rightarrow\\; \\text{stop}`,
          text: `The ${c.kind} ray is not cast: its weight ${numAgainst(w, settings.min_contribution, 4)} is below min_contribution ${num(settings.min_contribution, 3)}.`,
        });
        continue;
      }
      // A recursive call, made by cast_child: the remaining depth goes down by one, the weight is scaled.
      push({
        kind: "call",
        phase: "cast_child",
        nodeId: cid,
        line: callLine,
        title: `Recursive call: getColor(${refl ? "R'" : "T'"}, rDepth − 1 = ${frame.rDepth - 1}, w·${kPlain}) for the depth-${c.depth} ${c.kind} ray`,
        tex: `\\text{getColor}\\big(${rayName(c, cid)},\\ \\text{rDepth}-1 = ${frame.rDepth} - 1 = ${frame.rDepth - 1},\\ w\\cdot ${k} = ${texColour(n.weight)}\\cdot ${kTex} = ${texColour(c.weight)}\\big)`,
        text: `Recursive call for the ${c.kind} ray (tree depth ${c.depth}) with the remaining depth rDepth ${frame.rDepth - 1} and weight ${plainColour(c.weight)} = ${plainColour(n.weight)} × ${kPlain} ${plainColour(kv, 3)}.`,
      });
      visit(c, cid);
      const add = t ? (refl ? t.reflected : t.transmitted) : ([0, 0, 0] as Vec3);
      push({
        kind: "accumulate",
        nodeId: cid,
        line: callLine,
        title: `Back from the ${c.kind} ray: scale by ${kPlain} and add`,
        tex: `\\text{color} \\mathrel{+}= ${k}\\cdot\\text{getColor}(${rayName(c, cid)}) = ${kTex}\\cdot ${texColour(c.color)} = ${texColour(add)}`,
        text: `The ${c.kind} ray returned ${plainColour(c.color)}; scaled by ${kPlain} = ${plainColour(kv, 3)} it adds ${plainColour(add)}.`,
      });
    }
    if (t) {
      const parts: [string, Vec3][] = [
        ["I_e", t.emission],
        ["I_a", t.ambient],
        ["I_d", t.diffuse],
        ["I_s", t.specular],
        ["k_s I_{R'}", t.reflected],
        ["k_t I_{T'}", t.transmitted],
      ];
      // Terms below 10⁻⁶ in every channel are left out of the printed sum (TINY_NOTE).
      const shown = parts.filter(([, v]) => !isZero(v) && !allTiny(v));
      const left = parts.some(([, v]) => !isZero(v) && allTiny(v));
      // One term is the colour itself: print it once, not as a sum equal to itself.
      const sum = shown.length > 1 ? `${shown.map(([, v]) => texColour(v, 3)).join(" + ")} = ` : "";
      push({
        kind: "return",
        nodeId: id,
        line: 17,
        title: n.kind === "primary" ? "Return the pixel's colour" : `Return the ${n.kind} ray's colour`,
        tex: `\\text{color} = I_e + I_a + I_d + I_s + k_s I_{R'} + k_t I_{T'} = ${sum}${texColour(n.color)}${n.kind === "primary" ? `\\;\\to\\; \\text{rgb8 } (${tree.rgb8.join(",")})` : ""}`,
        text: `getColor returns the sum of the terms, ${plainColour(n.color)}${n.kind === "primary" ? `: the pixel, rgb8 (${tree.rgb8.join(", ")})` : ""}${left ? ` (${TINY_NOTE})` : ""}.`,
      });
    }
    stack.pop();
  };

  // The outermost call.
  push(
    {
      kind: "call",
      nodeId: "0",
      line: 1,
      title: `getColor(R, ${maxDepth}, 1) for pixel ${tree.pixel.join(",")}: rDepth ${maxDepth} is the remaining depth`,
      tex: `\\text{getColor}\\big(R,\\ \\text{rDepth} = \\text{max\\_depth} = ${maxDepth},\\ w = ${texColour(tree.weight)}\\big)`,
      text: `The pixel's colour is getColor of the primary ray with rDepth = max_depth = ${maxDepth} and weight 1. rDepth is the depth that remains: each recursive call passes rDepth − 1, while the tree's depth of that child is one more (rDepth = max_depth − depth).`,
    },
    [],
  );
  visit(tree, "0");

  const firstStep = new Map<string, number>();
  for (const s of steps) if (!firstStep.has(s.nodeId)) firstStep.set(s.nodeId, s.index);
  return { steps, flat, firstStep };
}

function plainVec(v: Vec3 | null): string {
  return v ? `(${v.map((x) => num(x, 4)).join(", ")})` : "—";
}

// ---------------------------------------------------------------------------------------------- navigation

const stackDepth = (s: Step | undefined): number => s?.frames.length ?? 0;

export function clampStep(script: StepScript, k: number): number {
  return Math.max(0, Math.min(script.steps.length - 1, Math.floor(k)));
}

/** Next step that is not inside a call started at step k (skips the subtree of a call). */
export function stepOver(script: StepScript, k: number): number {
  const d = stackDepth(script.steps[k]);
  for (let j = k + 1; j < script.steps.length; j++) if (stackDepth(script.steps[j]) <= d) return j;
  return script.steps.length - 1;
}

/** First step after the current getColor frame returns (the caller's accumulation), or the end. */
export function stepOut(script: StepScript, k: number): number {
  const d = stackDepth(script.steps[k]);
  for (let j = k + 1; j < script.steps.length; j++) if (stackDepth(script.steps[j]) < d) return j;
  return script.steps.length - 1;
}

/** Node ids not yet reached at step k (dimmed in the views and the tree). */
export function pendingAt(script: StepScript, k: number): Set<string> {
  const out = new Set<string>();
  for (const f of script.flat)
    if ((script.firstStep.get(f.id) ?? Number.POSITIVE_INFINITY) > k) out.add(f.id);
  return out;
}

/** The order in which nodes are first reached (equals the depth-first order of the tree). */
export function nodeOrder(script: StepScript): string[] {
  return [...script.firstStep.entries()].sort((a, b) => a[1] - b[1]).map(([id]) => id);
}
