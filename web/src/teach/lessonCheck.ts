// The rules a lesson must satisfy, written once for both places that check them: the page (a lesson
// pack's lessons, checked in a tracer worker before they are listed: pack.ts, packCheck.ts) and
// `npm run lesson:check DIR` (scripts/lesson-check.mjs, on the native CLI's trees). Two kinds of
// check: lesson.json's fields on their own (checkMeta), then what its pixel's ray tree must show
// (checkTree: `expect`, and the question's answer where `question.from_tree` says what it is in the
// tree), and, for a question answered from a whole-image view (`question.from_view`: an A/B figure,
// docs/authoring.md), its answer against the two images the core rendered (checkViewAnswer; only
// `npm run lesson:check` renders them: a page opening a pack checks trees, not whole images). The
// trees and images always come from the core; nothing here traces. Every problem names its file
// and field, so an author knows what to change.

import { inRange, rangeText } from "../core/settingRanges";
import type { PruneReason, RayKind, RayNode } from "../core/types";
import { TERM_NAMES } from "../core/types";
import type { AbDifference } from "../views/abDiff";
import { type AbSetting, abText, isSceneAb, parseAb } from "../views/viewState";
import { parseQuestion, type Question } from "./question";

/** One thing wrong with a lesson: its file, the field (a JSON path) and what is wrong. */
export interface LessonProblem {
  file: string;
  field: string;
  message: string;
  /** Warnings do not stop a lesson from being shown. */
  warning?: boolean;
}

export const problemText = (where: string, p: LessonProblem): string =>
  `${p.warning ? "warning: " : ""}${where}/${p.file}: ${p.field ? `${p.field}: ` : ""}${p.message}`;

export const RAY_KINDS: readonly RayKind[] = ["primary", "reflected", "transmitted", "shadow"];
export const PRUNE_REASONS: readonly PruneReason[] = [
  "max_depth",
  "min_contribution",
  "total_internal_reflection",
  "light_behind_surface",
  "ray_budget",
];

/** What lesson.json's `expect` promises of the pixel's tree (every list: "at least one node with"). */
export interface LessonExpect {
  /** A node of each kind (pruned stubs count: they are in the tree panel too). */
  kinds: RayKind[];
  /** A node pruned for each reason. */
  pruned: PruneReason[];
  /** A hit with each `entering` value. */
  entering: boolean[];
  /** The object the primary ray hits (its index in the scene's objects); null: it misses. */
  hit_object: number | null | undefined;
}

/** A node of the tree: its path of child indices ("0", "0.2", "0.2.1"), or the first node matching. */
export type NodeRef = string | { kind?: RayKind; depth?: number; pruned?: PruneReason | null; nth?: number };

/** Where a question's answer is in the tree: a number of nodes, or one node's field. */
export type FromTree =
  | {
      count: {
        kind?: RayKind;
        depth?: number;
        pruned?: PruneReason | null;
        blocked?: boolean;
        entering?: boolean;
      };
    }
  | { node: NodeRef; field: string };

/** The A/B figures a question may be answered from (the difference view's, `ab-diff-count`). */
export const VIEW_FIGURES = ["count", "percent", "largest"] as const;
export type ViewFigure = (typeof VIEW_FIGURES)[number];

/**
 * Where a number question's answer is in a whole-image view: a figure of the A/B comparison of the
 * lesson's settings (A) against B = A with `ab` (ab=OPTION:VALUE, as in a link): the pixels that
 * differ by more than one 8-bit level (`count`), their share of the image in % (`percent`), or the
 * largest difference in levels (`largest`).
 */
export interface FromView {
  ab: AbSetting;
  figure: ViewFigure;
}

export interface CheckedMeta {
  title: string | null;
  pixel: [number, number] | null;
  expect: LessonExpect | null;
  question: Question | null;
  fromTree: FromTree | null;
  fromView: FromView | null;
  /** For a choice question with `from_tree`: the tree value each choice stands for. */
  choiceValues: unknown[] | null;
}

const KNOWN_KEYS = ["title", "summary", "pixel", "question", "expect", "settings", "scenes"];
/** A lesson's title and summary, characters (a pack's index title is cut at 120 too: pack.ts). */
export const MAX_TITLE_CHARS = 120;
export const MAX_SUMMARY_CHARS = 400;
const SCENE_FILE = /^scene-[A-Za-z0-9_-]+\.json$/;
const isObject = (v: unknown): v is Record<string, unknown> =>
  v !== null && typeof v === "object" && !Array.isArray(v);
const isInt = (v: unknown): v is number => typeof v === "number" && Number.isInteger(v);

/** Checks lesson.json's fields on their own (no tree needed). */
export function checkMeta(
  meta: unknown,
  file = "lesson.json",
): { checked: CheckedMeta; problems: LessonProblem[] } {
  const problems: LessonProblem[] = [];
  const bad = (field: string, message: string, warning = false) =>
    problems.push({ file, field, message, ...(warning ? { warning } : {}) });
  const checked: CheckedMeta = {
    title: null,
    pixel: null,
    expect: null,
    question: null,
    fromTree: null,
    fromView: null,
    choiceValues: null,
  };
  if (!isObject(meta)) {
    bad("", "must be a JSON object");
    return { checked, problems };
  }
  for (const k of Object.keys(meta))
    if (!KNOWN_KEYS.includes(k)) bad(k, `unknown field (lesson.json has ${KNOWN_KEYS.join(", ")})`, true);

  if (typeof meta.title === "string" && meta.title.trim()) {
    checked.title = meta.title;
    if (meta.title.length > MAX_TITLE_CHARS)
      bad(
        "title",
        `${meta.title.length} characters; at most ${MAX_TITLE_CHARS} (the page's header and lesson menu show it)`,
      );
  } else bad("title", "required: the lesson's title, a non-empty string");
  if (meta.summary !== undefined && typeof meta.summary !== "string") bad("summary", "must be a string");
  else if (typeof meta.summary === "string" && meta.summary.length > MAX_SUMMARY_CHARS)
    bad(
      "summary",
      `${meta.summary.length} characters; at most ${MAX_SUMMARY_CHARS} (the header shows it under the title)`,
    );

  const p = meta.pixel;
  if (Array.isArray(p) && p.length === 2 && p.every((v) => isInt(v) && v >= 0))
    checked.pixel = [p[0] as number, p[1] as number];
  else bad("pixel", "required: [x, y], whole numbers ≥ 0 counted from the image's top-left corner");

  checkSettings(meta.settings, bad);
  checkScenes(meta.scenes, bad);
  checked.expect = checkExpectField(meta.expect, bad);
  if (meta.expect === undefined) bad("expect", "absent: the pixel's tree is not checked", true);
  if (meta.question !== undefined) {
    const q = checkQuestionField(meta.question, bad);
    if (q) {
      checked.question = q.question;
      checked.fromTree = q.fromTree;
      checked.fromView = q.fromView;
      checked.choiceValues = q.choiceValues;
    }
  }
  return { checked, problems };
}

type Bad = (field: string, message: string, warning?: boolean) => void;

function checkSettings(s: unknown, bad: Bad): void {
  if (s === undefined) return;
  if (!isObject(s)) {
    bad("settings", "must be an object");
    return;
  }
  for (const [k, v] of Object.entries(s)) {
    const f = `settings.${k}`;
    if (k === "max_depth" || k === "min_contribution" || k === "epsilon") {
      if (!inRange(k, v)) bad(f, rangeText(k));
    } else if (k === "offset") {
      if (v !== "robust" && v !== "fixed" && v !== "none") bad(f, "one of robust, fixed, none");
    } else if (k === "terms") {
      if (!isObject(v)) bad(f, `an object of switches (${TERM_NAMES.join(", ")}) set to true or false`);
      else
        for (const [t, on] of Object.entries(v)) {
          if (!(TERM_NAMES as readonly string[]).includes(t))
            bad(`${f}.${t}`, `not a term switch (${TERM_NAMES.join(", ")})`);
          else if (typeof on !== "boolean") bad(`${f}.${t}`, "true or false");
        }
    } else bad(f, "unknown setting (max_depth, min_contribution, epsilon, offset, terms)", true);
  }
}

function checkScenes(s: unknown, bad: Bad): void {
  if (s === undefined) return;
  if (!isObject(s)) {
    bad("scenes", 'must be an object: {"scene-<name>.json": {"title": …, "summary": …}}');
    return;
  }
  for (const [file, d] of Object.entries(s)) {
    const f = `scenes.${file}`;
    if (!SCENE_FILE.test(file))
      bad(f, "a lesson's other scene is named scene-<name>.json (letters, digits, - and _)");
    if (!isObject(d)) bad(f, "must be an object with a title and a summary");
    else {
      if (typeof d.title !== "string") bad(`${f}.title`, "required: a string");
      if (d.summary !== undefined && typeof d.summary !== "string") bad(`${f}.summary`, "must be a string");
    }
  }
}

function checkExpectField(e: unknown, bad: Bad): LessonExpect | null {
  if (e === undefined) return null;
  if (!isObject(e)) {
    bad("expect", "must be an object: {kinds, pruned, entering, hit_object}");
    return null;
  }
  let ok = true;
  const list = <T>(key: string, valid: (v: unknown) => v is T, what: string): T[] => {
    const v = e[key];
    if (v === undefined) return [];
    if (!Array.isArray(v)) {
      bad(`expect.${key}`, `must be a list of ${what}`);
      ok = false;
      return [];
    }
    const out: T[] = [];
    v.forEach((x, i) => {
      if (valid(x)) out.push(x);
      else {
        bad(`expect.${key}[${i}]`, `${JSON.stringify(x)} is not one of ${what}`);
        ok = false;
      }
    });
    return out;
  };
  const kinds = list("kinds", (x): x is RayKind => RAY_KINDS.includes(x as RayKind), RAY_KINDS.join(", "));
  const pruned = list(
    "pruned",
    (x): x is PruneReason => PRUNE_REASONS.includes(x as PruneReason),
    PRUNE_REASONS.join(", "),
  );
  const entering = list("entering", (x): x is boolean => typeof x === "boolean", "true, false");
  const h = e.hit_object;
  if (!(h === undefined || h === null || (isInt(h) && h >= 0))) {
    bad(
      "expect.hit_object",
      "the index of the object the primary ray hits (a whole number ≥ 0), or null for a miss",
    );
    ok = false;
  }
  for (const k of Object.keys(e))
    if (!["kinds", "pruned", "entering", "hit_object"].includes(k))
      bad(`expect.${k}`, "unknown field (expect has kinds, pruned, entering, hit_object)", true);
  return ok ? { kinds, pruned, entering, hit_object: h as number | null | undefined } : null;
}

function checkQuestionField(
  v: unknown,
  bad: Bad,
): {
  question: Question;
  fromTree: FromTree | null;
  fromView: FromView | null;
  choiceValues: unknown[] | null;
} | null {
  if (!isObject(v)) {
    bad("question", "must be an object");
    return null;
  }
  // name the field that makes parseQuestion (what the page uses) refuse it
  const before = parseQuestion(v);
  if (!before) {
    if (typeof v.prompt !== "string") bad("question.prompt", "required: a string");
    if (v.kind !== "choice" && v.kind !== "number") bad("question.kind", 'required: "choice" or "number"');
    if (typeof v.answer !== "number") bad("question.answer", "required: a number");
    if (v.kind === "choice") {
      if (!Array.isArray(v.choices) || !v.choices.every((c) => typeof c === "string"))
        bad("question.choices", "required for a choice question: a list of strings");
      else if (
        typeof v.answer === "number" &&
        !(isInt(v.answer) && v.answer >= 0 && v.answer < v.choices.length)
      )
        bad("question.answer", `the index (from 0) of the right choice: 0 … ${v.choices.length - 1}`);
    }
    return null;
  }
  if (before.kind === "choice" && before.choices.length < 2)
    bad("question.choices", "a choice question needs two choices or more");
  if (before.kind === "number" && !Number.isFinite(before.answer)) bad("question.answer", "must be finite");
  if (v.tolerance !== undefined && !(typeof v.tolerance === "number" && v.tolerance >= 0))
    bad("question.tolerance", "a number ≥ 0");
  let fromTree: FromTree | null = null;
  let choiceValues: unknown[] | null = null;
  if (v.from_tree !== undefined) {
    const f = v.from_tree;
    if (isObject(f) && isObject(f.count)) fromTree = { count: f.count as never };
    else if (isObject(f) && (typeof f.node === "string" || isObject(f.node)) && typeof f.field === "string")
      fromTree = { node: f.node as NodeRef, field: f.field };
    else
      bad(
        "question.from_tree",
        'either {"count": {kind?, depth?, pruned?, blocked?, entering?}} or {"node": "0.2" | {kind?, depth?, nth?}, "field": "hit.n_in"}',
      );
    if (fromTree && before.kind === "choice") {
      if (Array.isArray(v.choice_values) && v.choice_values.length === before.choices.length)
        choiceValues = v.choice_values;
      else
        bad(
          "question.choice_values",
          "a choice question with from_tree lists the tree value each choice stands for, one per choice",
        );
    }
  } else if (v.choice_values !== undefined) bad("question.choice_values", "only used with from_tree", true);
  const fromView = v.from_view === undefined ? null : checkFromView(v.from_view, before, fromTree, bad);
  return { question: before, fromTree, fromView, choiceValues };
}

function checkFromView(f: unknown, q: Question, fromTree: FromTree | null, bad: Bad): FromView | null {
  const shape = `{"ab": "OPTION:VALUE", "figure": ${VIEW_FIGURES.map((x) => `"${x}"`).join(" | ")}}`;
  if (!isObject(f)) {
    bad("question.from_view", `must be ${shape}`);
    return null;
  }
  let ok = true;
  if (q.kind !== "number") {
    bad("question.from_view", "only a number question is answered from a view");
    ok = false;
  }
  if (fromTree) {
    bad("question.from_view", "a question is answered from the tree (from_tree) or from a view, not both");
    ok = false;
  }
  let ab: AbSetting | null = null;
  if (typeof f.ab !== "string")
    bad("question.from_view.ab", `required: B's setting as a link writes it, ${shape}`);
  else {
    const r = parseAb(f.ab);
    if (!r.ab) bad("question.from_view.ab", r.problem ?? "not a setting B can take");
    else if (isSceneAb(r.ab))
      bad(
        "question.from_view.ab",
        "a question compares the lesson's scene under two settings, not two scene revisions",
      );
    else ab = r.ab;
  }
  const figure = f.figure;
  if (!(VIEW_FIGURES as readonly unknown[]).includes(figure))
    bad("question.from_view.figure", `required: one of ${VIEW_FIGURES.join(", ")}`);
  for (const k of Object.keys(f))
    if (k !== "ab" && k !== "figure")
      bad(`question.from_view.${k}`, "unknown field (from_view has ab, figure)", true);
  return ok && ab && (VIEW_FIGURES as readonly unknown[]).includes(figure)
    ? { ab, figure: figure as ViewFigure }
    : null;
}

/** The figure of an A/B difference a question's `from_view` names. */
export function viewFigure(d: AbDifference, figure: ViewFigure): number {
  if (figure === "count") return d.count;
  if (figure === "largest") return d.largest;
  return d.pixels ? (100 * d.count) / d.pixels : 0;
}

/**
 * The question's answer against the A/B difference the core's two images give (`d`: A with the
 * lesson's settings, B with `from_view.ab`): a problem when it is off by more than the tolerance.
 */
export function checkViewAnswer(meta: CheckedMeta, d: AbDifference, file = "lesson.json"): LessonProblem[] {
  const q = meta.question;
  const f = meta.fromView;
  if (q?.kind !== "number" || !f) return [];
  const value = viewFigure(d, f.figure);
  if (Math.abs(value - q.answer) <= q.tolerance + 1e-9 * Math.max(1, Math.abs(q.answer))) return [];
  const what = {
    count: "pixels differ by more than one 8-bit level",
    percent: `% of the ${d.pixels.toLocaleString("en")} pixels differ by more than one 8-bit level`,
    largest: "levels is the largest difference",
  }[f.figure];
  const shown = f.figure === "percent" ? String(Math.round(value * 1000) / 1000) : String(value);
  return [
    {
      file,
      field: "question.answer",
      message: `${q.answer} (± ${q.tolerance}), but in the A/B against ${abText(f.ab)} ${shown} ${what} (${d.count.toLocaleString("en")} of ${d.pixels.toLocaleString("en")}, largest ${d.largest} levels)`,
    },
  ];
}

/** Every node of a tree, depth first, with its path id ("0", "0.1", …). */
export function nodesOf(root: RayNode): { id: string; node: RayNode }[] {
  const out: { id: string; node: RayNode }[] = [];
  const walk = (n: RayNode, id: string) => {
    out.push({ id, node: n });
    n.children.forEach((c, i) => {
      walk(c, `${id}.${i}`);
    });
  };
  walk(root, "0");
  return out;
}

const list = (xs: Iterable<unknown>) => [...new Set([...xs].map(String))].join(", ") || "none";

/** What the pixel's tree must show: lesson.json's `expect` and the question's `from_tree` answer. */
export function checkTree(meta: CheckedMeta, tree: RayNode, file = "lesson.json"): LessonProblem[] {
  const problems: LessonProblem[] = [];
  const bad = (field: string, message: string) => problems.push({ file, field, message });
  const nodes = nodesOf(tree).map((x) => x.node);
  const at = meta.pixel ? `the tree of pixel ${meta.pixel.join(",")}` : "the tree";
  const e = meta.expect;
  if (e) {
    const kinds = new Set(nodes.map((n) => n.kind));
    for (const k of e.kinds)
      if (!kinds.has(k)) bad("expect.kinds", `no ${k} ray in ${at} (it has ${list(kinds)})`);
    const pruned = new Set(nodes.map((n) => n.pruned).filter((p) => p !== null));
    for (const p of e.pruned)
      if (!pruned.has(p)) bad("expect.pruned", `no ray pruned ${p} in ${at} (pruned there: ${list(pruned)})`);
    const entering = new Set(nodes.flatMap((n) => (n.hit ? [n.hit.entering] : [])));
    for (const v of e.entering)
      if (!entering.has(v))
        bad("expect.entering", `no hit with entering ${v} in ${at} (its hits: ${list(entering)})`);
    if (e.hit_object !== undefined) {
      const hit = tree.hit?.object ?? null;
      if (hit !== e.hit_object)
        bad(
          "expect.hit_object",
          `the primary ray ${hit === null ? "misses" : `hits object ${hit}`}, not ${e.hit_object === null ? "nothing" : `object ${e.hit_object}`}`,
        );
    }
  }
  const q = meta.question;
  if (q && meta.fromTree) {
    const r = valueFromTree(tree, meta.fromTree);
    if ("error" in r) bad("question.from_tree", r.error);
    else if (q.kind === "number") {
      if (typeof r.value !== "number")
        bad("question.from_tree", `${r.what} is ${JSON.stringify(r.value)}, not a number`);
      else if (!(Math.abs(r.value - q.answer) <= q.tolerance + 1e-9 * Math.max(1, Math.abs(q.answer))))
        bad("question.answer", `${q.answer} (± ${q.tolerance}), but ${r.what} in ${at} is ${round(r.value)}`);
    } else if (meta.choiceValues) {
      const same = (a: unknown) =>
        typeof a === "number" && typeof r.value === "number"
          ? Math.abs(a - r.value) <= 1e-6 * Math.max(1, Math.abs(r.value))
          : a === r.value;
      const right = meta.choiceValues.map((v, i) => (same(v) ? i : -1)).filter((i) => i >= 0);
      if (!right.includes(q.answer))
        bad(
          "question.answer",
          `choice ${q.answer} stands for ${JSON.stringify(meta.choiceValues[q.answer])}, but ${r.what} in ${at} is ${JSON.stringify(r.value)}${right.length ? ` (choice ${right.join(", ")})` : ""}`,
        );
      else if (right.length > 1)
        bad(
          "question.choice_values",
          `choices ${right.join(" and ")} both stand for ${JSON.stringify(r.value)}`,
        );
    }
  }
  return problems;
}

const round = (v: number) => Number(v.toPrecision(6));

/** The number of nodes or the field a question's `from_tree` points at, or why there is none. */
export function valueFromTree(
  tree: RayNode,
  f: FromTree,
): { value: unknown; what: string } | { error: string } {
  const all = nodesOf(tree);
  if ("count" in f) {
    const c = f.count;
    const n = all.filter(({ node }) => {
      if (c.kind !== undefined && node.kind !== c.kind) return false;
      if (c.depth !== undefined && node.depth !== c.depth) return false;
      if (c.pruned !== undefined && node.pruned !== c.pruned) return false;
      if (c.blocked !== undefined && (node.kind !== "shadow" || !!node.blocked !== c.blocked)) return false;
      if (c.entering !== undefined && node.hit?.entering !== c.entering) return false;
      return true;
    }).length;
    return { value: n, what: `the number of nodes matching ${JSON.stringify(c)}` };
  }
  let found: { id: string; node: RayNode } | undefined;
  if (typeof f.node === "string") found = all.find((x) => x.id === f.node);
  else {
    const s = f.node;
    const matches = all.filter(
      ({ node }) =>
        (s.kind === undefined || node.kind === s.kind) &&
        (s.depth === undefined || node.depth === s.depth) &&
        (s.pruned === undefined || node.pruned === s.pruned),
    );
    found = matches[s.nth ?? 0];
  }
  if (!found) return { error: `no node ${JSON.stringify(f.node)} in the tree` };
  let v: unknown = found.node;
  for (const part of f.field.split(".")) {
    // a vector's channel by its index: "weight.0"
    if (Array.isArray(v) && /^\d+$/.test(part) && Number(part) < v.length) {
      v = v[Number(part)];
      continue;
    }
    if (!isObject(v) || !(part in v))
      return {
        error: `node ${found.id} (${found.node.kind}, depth ${found.node.depth}) has no field ${f.field}`,
      };
    v = v[part];
  }
  return { value: v, what: `${f.field} of node ${found.id} (${found.node.kind}, depth ${found.node.depth})` };
}
