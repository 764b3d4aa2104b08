// The lesson rules (lessonCheck.ts) on their own, and `npm run lesson:check` (scripts/lesson-check.mjs)
// run on the example pack (passes), the built-in lessons (pass) and the hostile pack (fails, each
// message naming the lesson folder, the file and the field). The CLI runs the native core
// (wasm-core/target/release/raytree; scripts/test.sh builds it before the unit tests).
import { spawnSync } from "node:child_process";
import { existsSync, readFileSync } from "node:fs";
import { resolve } from "node:path";
import { describe, expect, it } from "vitest";
import type { RayTree } from "../core/types";
import { checkMeta, checkTree, checkViewAnswer, valueFromTree, viewFigure } from "./lessonCheck";

const tree = JSON.parse(readFileSync(resolve("web/src/teach/fixtures/tir-tree.json"), "utf8")) as RayTree;

describe("checkMeta", () => {
  it("names every bad field", () => {
    const { problems } = checkMeta({
      title: "",
      pixel: [1.5, -2],
      settings: { max_depth: 99, offset: "far", terms: { glow: false } },
      scenes: { "other.json": {} },
      expect: { kinds: ["laser"], hit_object: -1 },
      question: { prompt: "?", kind: "choice", choices: ["a", "b"], answer: 5 },
      colour: 1,
    });
    const fields = problems.map((p) => p.field);
    for (const f of [
      "title",
      "pixel",
      "settings.max_depth",
      "settings.offset",
      "settings.terms.glow",
      "scenes.other.json",
      "expect.kinds[0]",
      "expect.hit_object",
      "question.answer",
      "colour",
    ])
      expect(fields, f).toContain(f);
    expect(problems.find((p) => p.field === "colour")?.warning).toBe(true);
  });

  it("caps the title and the summary (a 60,000-character title overflowed the header)", () => {
    const long = checkMeta({ title: "t".repeat(121), summary: "s".repeat(401), pixel: [1, 2] }).problems;
    const capped = (ps: typeof long) => ps.filter((p) => p.field === "title" || p.field === "summary");
    expect(capped(long).map((p) => [p.field, p.message])).toEqual([
      ["title", "121 characters; at most 120 (the page's header and lesson menu show it)"],
      ["summary", "401 characters; at most 400 (the header shows it under the title)"],
    ]);
    expect(
      capped(checkMeta({ title: "t".repeat(120), summary: "s".repeat(400), pixel: [1, 2] }).problems),
    ).toEqual([]);
  });

  it("accepts every built-in lesson", () => {
    const index = JSON.parse(readFileSync(resolve("lessons/index.json"), "utf8")) as { order: string[] };
    for (const id of index.order) {
      const meta = JSON.parse(readFileSync(resolve(`lessons/${id}/lesson.json`), "utf8"));
      expect(
        checkMeta(meta).problems.filter((p) => !p.warning),
        id,
      ).toEqual([]);
    }
  });
});

describe("checkTree", () => {
  const meta = (m: object) => checkMeta({ title: "t", pixel: [1, 2], ...m }).checked;
  it("holds when the tree keeps the promises, and says what is missing when not", () => {
    const kinds = [...new Set(JSON.stringify(tree).match(/"kind":"(\w+)"/g) ?? [])];
    expect(kinds.length).toBeGreaterThan(0);
    const ok = meta({
      expect: { kinds: ["primary"], pruned: [], entering: [], hit_object: tree.hit?.object ?? null },
    });
    expect(checkTree(ok, tree)).toEqual([]);
    const bad = meta({ expect: { kinds: ["primary"], pruned: ["ray_budget"], entering: [], hit_object: 9 } });
    const p = checkTree(bad, tree);
    expect(p.map((x) => x.field)).toEqual(["expect.pruned", "expect.hit_object"]);
    expect(p[0]?.message).toMatch(/no ray pruned ray_budget in the tree of pixel 1,2/);
  });
  it("checks a question's answer against the tree where from_tree says where it is", () => {
    const n = valueFromTree(tree, { count: { kind: "primary" } });
    expect(n).toEqual({ value: 1, what: expect.stringContaining("number of nodes") });
    const right = meta({
      question: { prompt: "?", kind: "number", answer: 1, from_tree: { count: { kind: "primary" } } },
    });
    expect(checkTree(right, tree)).toEqual([]);
    const wrong = meta({
      question: { prompt: "?", kind: "number", answer: 3, from_tree: { count: { kind: "primary" } } },
    });
    expect(checkTree(wrong, tree)[0]?.field).toBe("question.answer");
    const choice = meta({
      question: {
        prompt: "?",
        kind: "choice",
        choices: ["one", "two"],
        answer: 1,
        choice_values: [1, 2],
        from_tree: { count: { kind: "primary" } },
      },
    });
    expect(checkTree(choice, tree)[0]?.message).toMatch(/choice 1 stands for 2, but .* is 1 \(choice 0\)/);
    const missing = meta({
      question: { prompt: "?", kind: "number", answer: 3, from_tree: { node: "0.9.9", field: "hit.t" } },
    });
    expect(checkTree(missing, tree)[0]?.message).toMatch(/no node "0\.9\.9"/);
  });
});

describe("a question answered from a view (from_view)", () => {
  const base = { title: "t", pixel: [1, 1], expect: { kinds: ["primary"] } };
  const q = (from_view: unknown, extra: Record<string, unknown> = {}) => ({
    ...base,
    question: { prompt: "?", kind: "number", answer: 1, tolerance: 0.05, from_view, ...extra },
  });

  it("reads B's setting as a link writes it and names what is wrong", () => {
    const ok = checkMeta(q({ ab: "min_contribution:0", figure: "percent" }));
    expect(ok.problems).toEqual([]);
    expect(ok.checked.fromView).toEqual({ ab: { option: "min_contribution", value: 0 }, figure: "percent" });
    const fields = (m: unknown) => checkMeta(m).problems.map((p) => `${p.field}: ${p.message}`);
    expect(fields(q({ ab: "max_depth:99", figure: "count" }))).toEqual([
      "question.from_view.ab: ab=max_depth:99: max_depth must be a whole number from 0 to 64",
    ]);
    expect(fields(q({ ab: "scene:original", figure: "count" }))[0]).toContain("not two scene revisions");
    expect(fields(q({ ab: "shadows:off", figure: "share" }))).toEqual([
      "question.from_view.figure: required: one of count, percent, largest",
    ]);
    expect(fields(q("count"))[0]).toContain('question.from_view: must be {"ab": "OPTION:VALUE"');
    expect(
      fields(q({ ab: "shadows:off", figure: "count" }, { from_tree: { count: { kind: "shadow" } } })),
    ).toEqual([
      "question.from_view: a question is answered from the tree (from_tree) or from a view, not both",
    ]);
    const choice = checkMeta({
      ...base,
      question: {
        prompt: "?",
        kind: "choice",
        choices: ["a", "b"],
        answer: 0,
        from_view: { ab: "shadows:off", figure: "count" },
      },
    });
    expect(choice.problems.map((p) => p.message)).toEqual(["only a number question is answered from a view"]);
    expect(choice.checked.fromView).toBeNull();
  });

  it("checks the answer against the A/B figure within the tolerance", () => {
    const { checked } = checkMeta(q({ ab: "min_contribution:0", figure: "percent" }));
    const d = { count: 1_202, pixels: 120_000, largest: 6 };
    expect(viewFigure(d, "percent")).toBeCloseTo(1.0017, 4);
    expect(viewFigure(d, "count")).toBe(1_202);
    expect(viewFigure(d, "largest")).toBe(6);
    expect(checkViewAnswer(checked, d)).toEqual([]);
    const off = checkViewAnswer(checked, { ...d, count: 2_400 });
    expect(off).toHaveLength(1);
    expect(off[0]?.field).toBe("question.answer");
    expect(off[0]?.message).toBe(
      "1 (± 0.05), but in the A/B against min_contribution:0 2 % of the 120,000 pixels differ by more than one 8-bit level (2,400 of 120,000, largest 6 levels)",
    );
  });
});

describe("npm run lesson:check", () => {
  const cli = resolve("wasm-core/target/release/raytree");
  const run = (...dirs: string[]) =>
    spawnSync(process.execPath, ["scripts/lesson-check.mjs", ...dirs], { encoding: "utf8" });
  it("needs the native CLI (cargo build --release --bin raytree)", () => {
    expect(existsSync(cli), cli).toBe(true);
  });
  it("passes the example pack and the built-in lessons", () => {
    const r = run("examples/lesson-pack", "lessons");
    expect(r.stdout).toMatch(/lesson:check: 14 lessons .*: 0 errors/);
    expect(r.status, r.stdout + r.stderr).toBe(0);
  }, 60_000);
  it("fails the hostile pack, naming the lesson, the file and the field", () => {
    const r = run("e2e/packs/hostile");
    expect(r.status).toBe(1);
    const out = r.stdout;
    for (const line of [
      "e2e/packs/hostile/bad-expect/lesson.json: expect.kinds: no transmitted ray in the tree of pixel 80,160",
      "e2e/packs/hostile/bad-expect/lesson.json: expect.hit_object: the primary ray hits object 1, not object 0",
      "e2e/packs/hostile/wrong-answer/lesson.json: question.answer: 7 (± 0), but",
      "e2e/packs/hostile/broken-scene/scene.json: objects[0].radius: must be > 0 (line ",
      'e2e/packs/hostile/broken-scene/scene.json: objects[1].material: no material named "chrome"',
      "e2e/packs/hostile/outside-pixel/lesson.json: pixel: 5000,10 is outside the 320x240 image",
      'e2e/packs/hostile/index.json: order[5]: "../escape" is not a lesson folder name',
      "e2e/packs/hostile/script-text/lesson.md: fake.png is not a PNG, JPEG, GIF or WebP image",
    ])
      expect(out).toContain(line);
  }, 60_000);
});
