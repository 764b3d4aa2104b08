import { readFileSync } from "node:fs";
import { describe, expect, it } from "vitest";
import type { RayTree } from "../core/types";
import { flatten } from "../inspect/treeText";
import tirTree from "./fixtures/tir-tree.json";
import { sceneCoefficients } from "./materials";
import {
  clampStep,
  deriveSteps,
  nodeOrder,
  PHASES,
  PSEUDO_CODE,
  pendingAt,
  stepOut,
  stepOver,
  texAgainst,
  texNum,
} from "./steps";

// `raytree tree lessons/total-internal-reflection/scene.json --pixel 230,150 --max-depth 2`:
// a prism with a TIR-pruned transmitted child, max_depth stubs, blocked and light-behind shadows.
const tree = tirTree as unknown as RayTree;

describe("deriveSteps", () => {
  const script = deriveSteps(tree);
  const { steps } = script;

  it("reaches every node, in the tree's depth-first order", () => {
    expect(nodeOrder(script)).toEqual(flatten(tree).map((f) => f.id));
  });

  it("starts with the outer call and ends with the primary ray's return", () => {
    expect(steps[0]).toMatchObject({ kind: "call", nodeId: "0", line: 1, frames: [] });
    expect(steps[1]).toMatchObject({ kind: "cast", nodeId: "0", line: 2 });
    expect(steps.at(-1)).toMatchObject({ kind: "return", nodeId: "0", line: 17 });
    expect(steps.map((s) => s.index)).toEqual(steps.map((_, i) => i));
    for (const s of steps) {
      expect(s.line).toBeGreaterThanOrEqual(1);
      expect(s.line).toBeLessThanOrEqual(PSEUDO_CODE.length);
    }
  });

  it("a hit's steps come in the recursion's order", () => {
    const kinds = steps.filter((s) => s.frames.length === 1).map((s) => s.kind);
    // primary frame: cast, hit, normal, emission, ambient, shadow(s), diffuse, specular, then children
    expect(kinds.slice(0, 5)).toEqual(["cast", "hit", "normal", "emission", "ambient"]);
    expect(kinds.indexOf("diffuse")).toBeGreaterThan(kinds.indexOf("shadow"));
    expect(kinds.indexOf("specular")).toBe(kinds.indexOf("diffuse") + 1);
    expect(kinds.at(-1)).toBe("return");
  });

  it("call stack frames carry depth, rDepth and the tree's weights", () => {
    const deepest = steps.reduce((a, s) => (s.frames.length > a.frames.length ? s : a));
    expect(deepest.frames.map((f) => f.depth)).toEqual([0, 1, 2]);
    expect(deepest.frames.map((f) => f.rDepth)).toEqual([2, 1, 0]);
    const t = tree.children.find((c) => c.kind === "transmitted");
    expect(deepest.frames[1]?.weight).toEqual(t?.weight);
  });

  it("shows Snell's law with both angles, and sin²θout against 1 at the TIR check", () => {
    const snell = steps.find((s) => s.kind === "snell");
    const rf = tree.hit?.refraction;
    expect(snell?.tex).toContain(texNum(rf?.theta_in_deg));
    expect(snell?.tex).toContain(texNum(rf?.theta_out_deg));
    expect(snell?.tex).toContain("\\le 1");
    const tir = steps.find((s) => s.kind === "tir");
    expect(tir?.tex).toContain("> 1");
    expect(tir?.line).toBe(14);
    const tirNode = flatten(tree).find((f) => f.node.pruned === "total_internal_reflection");
    expect(tir?.nodeId).toBe(tirNode?.id);
  });

  it("prunes at max depth with the numbers of the tree, and shows light-behind shadows", () => {
    const prune = steps.filter((s) => s.kind === "prune");
    expect(prune.length).toBeGreaterThan(0);
    for (const p of prune) expect(p.tex).toContain("2 - 2 = 0");
    const blocked = steps.find((s) => s.kind === "shadow" && s.title.includes("blocked"));
    expect(blocked?.line).toBe(8);
    // a light behind the surface: no shadow ray (line 7)
    const shadow = tree.children[0];
    if (!shadow) throw new Error("fixture has no shadow child");
    const behind: RayTree = {
      ...tree,
      children: [{ ...shadow, pruned: "light_behind_surface", direction: shadow.direction }],
    };
    const s2 = deriveSteps(behind).steps.find((s) => s.kind === "light-behind");
    expect(s2).toMatchObject({ nodeId: "0.0", line: 7 });
  });

  it("the return step sums the terms to the node's colour", () => {
    const ret = steps.at(-1);
    expect(ret?.tex).toContain(texNum(tree.color[0]));
    expect(ret?.tex).toContain(`(${tree.rgb8.join(",")})`);
  });

  it("accumulation follows each call, in the same frame as the call", () => {
    steps.forEach((s, i) => {
      if (s.kind !== "call" || i === 0) return;
      const back = steps[stepOver(script, i)];
      expect(back).toMatchObject({ kind: "accumulate", nodeId: s.nodeId });
      expect(back?.frames.length).toBe(s.frames.length);
    });
  });
});

describe("what the steps show", () => {
  const scene = readFileSync(
    new URL("../../../lessons/total-internal-reflection/scene.json", import.meta.url),
    "utf8",
  );
  const coefficients = sceneCoefficients(scene);
  const { steps } = deriveSteps(tree, coefficients);
  const flat = flatten(tree);
  const byId = new Map(flat.map((f) => [f.id, f.node]));
  const dot = (a: number[], b: number[]) => a.reduce((s, x, i) => s + x * (b[i] ?? 0), 0);

  it("the normal step shows the sign of d·N_front, which decides entering, then the flip of N", () => {
    const normals = steps.filter((s) => s.kind === "normal");
    expect(normals.some((s) => s.tex.includes("\\text{entering} = \\text{true}"))).toBe(true);
    expect(normals.some((s) => s.tex.includes("\\text{entering} = \\text{false}"))).toBe(true);
    for (const s of normals) {
      const n = byId.get(s.nodeId);
      if (!n?.hit || !n.direction) throw new Error("a normal step without a hit");
      const dN = dot(n.direction, n.hit.normal);
      // d·N ≤ 0 (N faces the ray's start); d·N_front is −d·N when leaving
      expect(dN).toBeLessThanOrEqual(0);
      const front = n.hit.entering ? dN : -dN;
      expect(s.tex).toContain(
        `\\mathbf d\\cdot\\mathbf N_{front} = ${texNum(front, 4)} ${n.hit.entering ? "<" : ">"} 0`,
      );
      if (!n.hit.entering) expect(s.tex).toContain("\\mathbf N = -\\mathbf N_{front}");
      expect(s.text).toMatch(n.hit.entering ? /d·N_front = -[\d.]+ < 0/ : /d·N_front = [\d.]+ > 0/);
    }
  });

  it("diffuse and specular show k_d, k_s, n, and N·L and R·V per lit light from the reported vectors", () => {
    const diffuse = steps.find((s) => s.kind === "diffuse" && s.nodeId === "0.1");
    const specular = steps.find((s) => s.kind === "specular" && s.nodeId === "0.1");
    const n = byId.get("0.1");
    const lit = n?.children.find((c) => c.kind === "shadow" && !c.pruned && !c.blocked);
    if (!n?.hit || !n.direction || !lit?.direction || !n.terms) throw new Error("fixture: no lit hit at 0.1");
    const mat = coefficients?.materials[n.hit.material];
    expect(diffuse?.tex).toContain(`k_d = ${texNum(mat?.diffuse[0])}`);
    expect(diffuse?.tex).toContain(
      `\\mathbf N\\cdot\\mathbf L_{${lit.light}} = ${texNum(dot(n.hit.normal, lit.direction), 3)}`,
    );
    expect(specular?.tex).toContain(`n = ${texNum(mat?.shininess)}`);
    const nv = -dot(n.hit.normal, n.direction);
    const rv = 2 * dot(n.hit.normal, lit.direction) * nv + dot(lit.direction, n.direction);
    expect(specular?.tex).toContain(`= ${texNum(rv, 4)}`);
  });

  it("the coefficients of a recursive call and its accumulation are numbers, not symbols alone", () => {
    const call = steps.find((s) => s.kind === "call" && s.nodeId === "0.1");
    expect(call?.tex).toMatch(/w\\cdot k_s = 1\\cdot 0\.\d+ = /);
    const acc = steps.find((s) => s.kind === "accumulate" && s.nodeId === "0.1");
    expect(acc?.tex).toMatch(/k_s\\cdot\\text\{getColor\}\(R'_\{1\}\) = 0\.\d+\\cdot /);
  });

  it("names remaining depth and tree depth apart", () => {
    const call = steps.find((s) => s.kind === "call" && s.frames.length === 1);
    expect(call?.title).toMatch(/rDepth − 1 = \d+/);
    expect(call?.text).toMatch(/tree depth 1\) with the remaining depth rDepth \d+/);
  });

  it("no step prints a colour equal to itself as its own sum", () => {
    for (const s of steps.filter((x) => x.kind === "return")) {
      const m = /= (.*) = (.*?)(\\;|$)/.exec(s.tex.split("k_t I_{T'} = ")[1] ?? "");
      if (m) expect(m[1]).not.toBe(m[2]);
    }
  });

  it("prints the digits a comparison needs, and tiny amounts as ≈0", () => {
    expect(texAgainst(1.00037, 1)).toBe("1.0004");
    expect(texAgainst(1.0000001, 1)).toBe("1.0000001");
    expect(texAgainst(0.04999, 0.05, 2)).toBe("0.04999");
    const tiny: RayTree = {
      ...tree,
      terms: tree.terms ? { ...tree.terms, specular: [9.99e-42, 9.99e-42, 9.99e-42] } : null,
    };
    const sp = deriveSteps(tiny).steps.find((s) => s.kind === "specular" && s.nodeId === "0");
    expect(sp?.tex).toContain("I_{specular} = {\\approx}0");
    expect(sp?.text).toContain("below 10⁻⁶");
  });
});

describe("navigation", () => {
  const script = deriveSteps(tree);
  const n = script.steps.length;

  it("step over a plain step is the next step", () => {
    expect(stepOver(script, 1)).toBe(2);
  });

  it("step out leaves the current frame", () => {
    const inside = script.steps.findIndex((s) => s.frames.length === 3);
    const out = stepOut(script, inside);
    expect(script.steps[out]?.frames.length).toBe(2);
    expect(script.steps[out]?.kind).toBe("accumulate");
    // from the outermost frame, step out runs to the end
    expect(stepOut(script, 1)).toBe(n - 1);
  });

  it("pending nodes shrink as the steps advance", () => {
    expect(pendingAt(script, 0).size).toBe(flatten(tree).length - 1);
    expect(pendingAt(script, n - 1).size).toBe(0);
    expect(clampStep(script, 1e9)).toBe(n - 1);
    expect(clampStep(script, -3)).toBe(0);
  });

  it("a miss is two steps after the call", () => {
    const miss: RayTree = { ...tree, hit: null, terms: null, children: [], color: [0.1, 0.2, 0.3] };
    const s = deriveSteps(miss).steps;
    expect(s.map((x) => x.kind)).toEqual(["call", "cast", "miss"]);
  });
});

describe("texNum", () => {
  it("writes exponents as powers of ten", () => {
    expect(texNum(2.5e-6, 3)).toBe("2.5\\times10^{-6}");
    expect(texNum(0.5)).toBe("0.5");
    expect(texNum(null)).toBe("\\text{—}");
  });
});

describe("phases", () => {
  it("every step names a phase, and every phase is a function of the core's tracer.rs", () => {
    const tracer = readFileSync(new URL("../../../wasm-core/src/tracer.rs", import.meta.url), "utf8");
    for (const p of PHASES) expect(tracer, `fn ${p} in tracer.rs`).toMatch(new RegExp(`\\bfn ${p}\\b`));
    const script = deriveSteps(tirTree as unknown as RayTree);
    const used = new Set(script.steps.map((s) => s.phase));
    for (const s of script.steps) expect(PHASES).toContain(s.phase);
    // the TIR pixel's script goes through every phase
    expect([...used].sort()).toEqual([...PHASES].sort());
    // the recursive calls are made by cast_child, the outermost call is get_color itself
    const calls = script.steps.filter((s) => s.kind === "call");
    expect(calls[0]?.phase).toBe("get_color");
    for (const c of calls.slice(1)) expect(c.phase).toBe("cast_child");
  });
});

describe("a pixel past its ray budget", () => {
  // The TIR tree with its first reflected child and one shadow ray turned into `ray_budget` stubs,
  // as the core records the rays a pixel no longer casts.
  const t = structuredClone(tree) as RayTree;
  t.settings = { ...t.settings, max_rays_per_pixel: 5000 };
  const flat = flatten(t);
  const child = flat.find((f) => f.node.kind === "reflected" && !f.node.pruned)?.node;
  const shadow = flat.find((f) => f.node.kind === "shadow" && !f.node.pruned)?.node;
  if (!child || !shadow) throw new Error("fixture: no reflected child or cast shadow ray");
  Object.assign(child, { pruned: "ray_budget", children: [], hit: null, terms: null, color: [0, 0, 0] });
  Object.assign(shadow, { pruned: "ray_budget", blocked: false, hit: null, color: [0, 0, 0] });
  const { steps } = deriveSteps(t);

  it("says the child was not cast because the budget was spent, not that it was called", () => {
    const s = steps.filter((x) => x.title.startsWith("Pruned: ray budget spent"));
    expect(s).toHaveLength(1);
    expect(s[0]?.kind).toBe("prune");
    expect(s[0]?.text).toMatch(/budget of 5000 rays \(render\.max_rays_per_pixel\).*double at every bounce/);
    expect(nodeOrder(deriveSteps(t))).toEqual(flatten(t).map((f) => f.id));
  });

  it("says the light adds nothing, without calling the shadow ray blocked or lit", () => {
    const s = steps.filter((x) => x.title.startsWith("Ray budget spent: no shadow ray"));
    expect(s).toHaveLength(1);
    expect(steps.some((x) => x.nodeId === s[0]?.nodeId && /blocked by|: lit$/.test(x.title))).toBe(false);
  });
});
