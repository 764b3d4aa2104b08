// The step-through debugger's script: the inspected pixel's computation as a list of steps, in the
// order the recursion (wasm-core/src/tracer.rs, docs/ray-tree.md) evaluates it. Derived only from the
// tree JSON the core returns: the tree's depth-first order is the evaluation order (shadow children
// first, then the reflected child, then the transmitted child). Nothing here traces or does optics;
// every number shown is a field of the tree (the only arithmetic is rDepth = max_depth − depth).

import type { RayNode, RayTree, RenderSettings, Vec3 } from "../core/types";
import { type FlatNode, flatten, maxComponent, num } from "../inspect/treeText";

/** The pseudo-code of getColor shown beside the stepper; `line` in a step is an index into it (1-based). */
export const PSEUDO_CODE: readonly string[] = [
  "getColor(R, rDepth, w):",
  "  hit ← closest intersection of R",
  "  if no hit: return background",
  "  N ← normal toward R's start; entering ← d·N_out < 0",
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
  /** Tree depth (primary 0). */
  depth: number;
  /** The lecture's remaining depth, max_depth − depth. */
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

/** A number for TeX: `num` with the exponent written as ×10^{…}. */
export function texNum(v: number | null | undefined, digits = 4): string {
  const s = num(v, digits);
  if (s === "—") return "\\text{—}";
  const m = /^(-?[\d.]+)e([+-]?)(\d+)$/.exec(s);
  if (!m) return s;
  return `${m[1]}\\times10^{${m[2] === "-" ? "-" : ""}${m[3]}}`;
}

/** A colour (or weight) for TeX: one number when the channels agree, else (r, g, b). */
export function texColour(v: Vec3 | null | undefined, digits = 4): string {
  if (!v) return "\\text{—}";
  if (grey(v)) return texNum(v[0], digits);
  return `(${v.map((x) => texNum(x, digits)).join(",\\ ")})`;
}

export const texVec = (v: Vec3 | null | undefined, digits = 4): string =>
  v ? `(${v.map((x) => texNum(x, digits)).join(",\\ ")})` : "\\text{—}";

const plainColour = (v: Vec3 | null | undefined, digits = 4): string =>
  v ? (grey(v) ? num(v[0], digits) : `(${v.map((x) => num(x, digits)).join(", ")})`) : "—";

const isZero = (v: Vec3) => v[0] === 0 && v[1] === 0 && v[2] === 0;

const rayName = (n: RayNode, id: string): string => {
  if (n.kind === "primary") return "R";
  const sub = id.split(".").length - 1;
  return n.kind === "reflected" ? `R'_{${sub}}` : n.kind === "transmitted" ? `T'_{${sub}}` : "S";
};

// ---------------------------------------------------------------------------------------------- derivation

/** Derives the step list of a tree. */
export function deriveSteps(tree: RayTree): StepScript {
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

  const selfHit = (n: RayNode): boolean => !!(n.hit as { self_hit?: boolean } | null)?.self_hit;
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
        text: `The ${n.kind} ray starts at the surface point moved by the ε offset (${method}, length ${num(n.offset_length, 3)}) so it does not find P again; direction ${plainVec(n.direction)}.`,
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
    push({
      kind: "hit",
      nodeId: id,
      line: 2,
      title: `Closest hit: ${h.material} ${h.object_type} #${h.object}`,
      tex: `t_{\\min} = ${texNum(h.t, 5)},\\quad \\mathbf P = \\mathbf O + t_{\\min}\\mathbf d = ${texVec(h.point)}\\quad(\\text{object } ${h.object},\\ \\text{${h.object_type}}${h.triangle !== null ? `,\\ \\text{triangle } ${h.triangle}` : ""})`,
      text: `Of all intersections the closest is object #${h.object} (${h.object_type}, material ${h.material}) at t = ${num(h.t, 5)}.`,
    });
    push({
      kind: "normal",
      nodeId: id,
      line: 4,
      title: `Normal toward the ray's start; ${h.entering ? "entering" : "leaving"}`,
      tex: `\\mathbf N = ${texVec(h.normal)},\\ \\mathbf N\\cdot\\mathbf d \\le 0;\\quad \\text{entering} = ${h.entering ? "\\text{true}" : "\\text{false}"},\\quad n_{in} = ${texNum(h.n_in)},\\ n_{out} = ${texNum(h.n_out)}`,
      text: `The normal is turned toward the ray's start; the ray is ${h.entering ? "entering" : "leaving"} the object, so n_in = ${num(h.n_in)} and n_out = ${num(h.n_out)}.`,
    });
    const t = n.terms;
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
        tex: `I_{ambient} = k_a\\,I_a = ${texColour(t.ambient)}`,
        text: `Ambient: k_a·I_a = ${plainColour(t.ambient)}.`,
      });
    }
    const shadows = n.children.filter((c) => c.kind === "shadow");
    for (const s of shadows) {
      const sid = idOf.get(s) ?? "";
      const L = `\\mathbf L_{${s.light ?? "?"}}`;
      if (s.pruned === "light_behind_surface") {
        push({
          kind: "light-behind",
          nodeId: sid,
          line: 7,
          title: `Light ${s.light ?? "?"} is behind the surface`,
          tex: `\\mathbf N\\cdot${L} \\le 0 \\;\\Rightarrow\\; \\text{no shadow ray, light ${s.light ?? "?"} adds } 0`,
          text: `Light ${s.light ?? "?"} is behind the surface (N·L ≤ 0): no shadow ray is cast and it adds nothing.`,
        });
        continue;
      }
      if (s.blocked) {
        push({
          kind: "shadow",
          nodeId: sid,
          line: 8,
          title: `Shadow ray to light ${s.light ?? "?"}: blocked`,
          tex: `t_{blocker} = ${texNum(s.hit?.t, 4)} < d_{light} = ${texNum(s.light_distance, 4)} \\;\\Rightarrow\\; \\text{blocked by object } ${s.hit?.object ?? "?"}${selfHit(s) ? "\\ (\\text{self-hit: shadow acne})" : ""},\\ I_{${s.light ?? "?"}} \\to 0`,
          text: `The shadow ray toward light ${s.light ?? "?"} (distance ${num(s.light_distance, 4)}) is blocked by object #${s.hit?.object ?? "?"} at t = ${num(s.hit?.t, 4)}${selfHit(s) ? " — the surface it left (shadow acne)" : ""}: that light's diffuse and specular terms are not added.`,
        });
      } else {
        push({
          kind: "shadow",
          nodeId: sid,
          line: 8,
          title: `Shadow ray to light ${s.light ?? "?"}: lit`,
          tex: `\\text{no hit with } t < d_{light} = ${texNum(s.light_distance, 4)} \\;\\Rightarrow\\; I_{${s.light ?? "?"}} = ${texColour(s.color)}\\ \\text{arrives}`,
          text: `The shadow ray reaches light ${s.light ?? "?"} (distance ${num(s.light_distance, 4)}): its light ${plainColour(s.color)} arrives, so its diffuse and specular terms count.`,
        });
      }
    }
    if (t) {
      push({
        kind: "diffuse",
        nodeId: id,
        line: 9,
        title: "Local term: diffuse (lit lights)",
        tex: `I_{diffuse} = \\sum_{i\\ \\text{lit}} k_d\\, I_i\\,(\\mathbf N\\cdot\\mathbf L_i) = ${texColour(t.diffuse)}`,
        text: `Diffuse, summed over the lights whose shadow ray got through: ${plainColour(t.diffuse)}.`,
      });
      push({
        kind: "specular",
        nodeId: id,
        line: 9,
        title: "Local term: specular (Phong, lit lights)",
        tex: `I_{specular} = \\sum_{i\\ \\text{lit}} k_s\\, I_i\\,(\\mathbf R_i\\cdot\\mathbf V)^{n} = ${texColour(t.specular)}`,
        text: `Specular (Phong highlight), summed over the lit lights: ${plainColour(t.specular)}.`,
      });
    }
    for (const c of n.children) {
      if (c.kind === "shadow") continue;
      const cid = idOf.get(c) ?? "";
      const refl = c.kind === "reflected";
      const k = refl ? "k_s" : "k_t";
      const callLine = refl ? 12 : 16;
      const pruneLine = refl ? 11 : 15;
      const rf = h.refraction;
      if (!refl && rf) {
        const snell = rf.tir
          ? `\\sin^2\\theta_{out} = \\beta^2(1-\\cos^2\\theta_{in}) = ${texNum(rf.beta)}^2\\,(1-${texNum(rf.cos_in)}^2) = ${texNum(rf.sin2_out)} > 1 \\;\\Rightarrow\\; \\text{total internal reflection},\\ \\theta_{in} = ${texNum(rf.theta_in_deg)}^\\circ`
          : `n_{in}\\sin\\theta_{in} = n_{out}\\sin\\theta_{out}:\\ ${texNum(h.n_in)}\\sin ${texNum(rf.theta_in_deg)}^\\circ = ${texNum(h.n_out)}\\sin ${texNum(rf.theta_out_deg)}^\\circ;\\quad \\sin^2\\theta_{out} = \\beta^2(1-\\cos^2\\theta_{in}) = ${texNum(rf.beta)}^2\\,(1-${texNum(rf.cos_in)}^2) = ${texNum(rf.sin2_out)} \\le 1`;
        push({
          kind: rf.tir ? "tir" : "snell",
          nodeId: cid,
          line: 14,
          title: rf.tir
            ? "TIR check: sin²θout > 1, no transmitted ray"
            : "Snell's law: the transmitted direction exists",
          tex: snell,
          text: rf.tir
            ? `β = ${num(rf.beta)}, θin = ${num(rf.theta_in_deg)}°: sin²θout = ${num(rf.sin2_out)} > 1, so there is no transmitted ray (total internal reflection).`
            : `Snell's law with β = n_in/n_out = ${num(rf.beta)}: θin = ${num(rf.theta_in_deg)}° bends to θout = ${num(rf.theta_out_deg)}°; sin²θout = ${num(rf.sin2_out)} ≤ 1, so the ray is transmitted.`,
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
      if (c.pruned === "max_depth") {
        push({
          kind: "prune",
          nodeId: cid,
          line: pruneLine,
          title: `Pruned: max depth (${c.kind} ray not cast)`,
          tex: `\\text{rDepth} = \\text{max\\_depth} - \\text{depth} = ${maxDepth} - ${n.depth} = ${frame.rDepth} \\;\\Rightarrow\\; \\text{stop: } ${k}\\cdot\\text{getColor}(\\ldots)\\ \\text{is not added}`,
          text: `The ${c.kind} ray is not cast: this hit is at depth ${n.depth} = max_depth ${maxDepth} (rDepth 0).`,
        });
        continue;
      }
      if (c.pruned === "min_contribution") {
        push({
          kind: "prune",
          nodeId: cid,
          line: pruneLine,
          title: `Pruned: contribution too small (${c.kind} ray not cast)`,
          tex: `\\max(w\\cdot ${k}) = ${texNum(maxComponent(c.weight), 4)} < \\text{min\\_contribution} = ${texNum(settings.min_contribution, 3)} \\;\\Rightarrow\\; \\text{stop}`,
          text: `The ${c.kind} ray is not cast: its weight ${num(maxComponent(c.weight), 4)} is below min_contribution ${num(settings.min_contribution, 3)}.`,
        });
        continue;
      }
      // A recursive call, made by cast_child.
      push({
        kind: "call",
        phase: "cast_child",
        nodeId: cid,
        line: callLine,
        title: `Recursive call: getColor(${refl ? "R'" : "T'"}, ${frame.rDepth - 1}, w·${refl ? "k_s" : "k_t"})`,
        tex: `\\text{getColor}\\big(${rayName(c, cid)},\\ \\text{rDepth}-1 = ${frame.rDepth - 1},\\ w\\cdot ${k} = ${texColour(n.weight)}\\cdot ${k} = ${texColour(c.weight)}\\big)`,
        text: `Recursive call for the ${c.kind} ray with rDepth ${frame.rDepth - 1} and weight ${plainColour(c.weight)} (= ${plainColour(n.weight)} × ${refl ? "k_s" : "k_t"}).`,
      });
      visit(c, cid);
      const add = t ? (refl ? t.reflected : t.transmitted) : ([0, 0, 0] as Vec3);
      push({
        kind: "accumulate",
        nodeId: cid,
        line: callLine,
        title: `Back from the ${c.kind} ray: scale by ${refl ? "k_s" : "k_t"} and add`,
        tex: `\\text{color} \\mathrel{+}= ${k}\\cdot\\text{getColor}(${rayName(c, cid)}) = ${k}\\cdot ${texColour(c.color)} = ${texColour(add)}`,
        text: `The ${c.kind} ray returned ${plainColour(c.color)}; scaled by ${refl ? "k_s" : "k_t"} it adds ${plainColour(add)}.`,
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
      const shown = parts.filter(([, v]) => !isZero(v));
      const sum = shown.length ? shown.map(([, v]) => texColour(v, 3)).join(" + ") : "0";
      push({
        kind: "return",
        nodeId: id,
        line: 17,
        title: n.kind === "primary" ? "Return the pixel's colour" : `Return the ${n.kind} ray's colour`,
        tex: `\\text{color} = I_e + I_a + I_d + I_s + k_s I_{R'} + k_t I_{T'} = ${sum} = ${texColour(n.color)}${n.kind === "primary" ? `\\;\\to\\; \\text{rgb8 } (${tree.rgb8.join(",")})` : ""}`,
        text: `getColor returns the sum of the terms, ${plainColour(n.color)}${n.kind === "primary" ? `: the pixel, rgb8 (${tree.rgb8.join(", ")})` : ""}.`,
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
      title: `getColor(R, ${maxDepth}, 1) for pixel ${tree.pixel.join(",")}`,
      tex: `\\text{getColor}\\big(R,\\ \\text{rDepth} = \\text{max\\_depth} = ${maxDepth},\\ w = ${texColour(tree.weight)}\\big)`,
      text: `The pixel's colour is getColor of the primary ray with rDepth = max_depth = ${maxDepth} and weight 1.`,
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
