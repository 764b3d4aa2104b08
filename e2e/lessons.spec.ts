// What a lesson author needs so a lesson reads right in the page, checked for every lesson:
//  - every typeset formula and table fits the lesson column at 1440×1000 and 1280×720: no sideways
//    scrolling of a formula or table, and nothing (formula, table, code) past the column's edge;
//  - every field name the lesson text writes in code font is one the page shows: a field of the ray
//    details (FIELDS in web/src/inspect/treeText.ts, the list the details are labelled from), a
//    setting of the settings panel, or a name in the lesson's scene file (the scene editor shows it);
//  - one depth notation: getColor's depth argument is the remaining depth, rDepth − 1 as the lecture
//    writes it, never the tree's d + 1;
//  - the question is asked once, in the question card, not again in the text.
// A failure names the lesson, the piece and what to change.
import { readFileSync } from "node:fs";
import { join } from "node:path";
import type { Page } from "@playwright/test";
import { FIELD_VALUES, FIELDS } from "../web/src/inspect/treeText";
import { PSEUDO_CODE } from "../web/src/teach/steps";
import { expect, test, waitRendered, waitTree } from "./fixtures";
import { repo } from "./helpers";

const index = JSON.parse(readFileSync(join(repo, "lessons", "index.json"), "utf8")) as { order: string[] };
const lessonFile = (id: string, f: string) => readFileSync(join(repo, "lessons", id, f), "utf8");

/** Opens a lesson and waits for its text (typeset) to be in the page. */
async function openLesson(page: Page, id: string): Promise<void> {
  await page.goto(`./?lesson=${id}`);
  await expect(page.getByTestId("lesson-body").locator("h1")).toBeVisible();
}

/** Every formula, table and code piece of the lesson text that does not fit its column. */
function overflows(page: Page): Promise<string[]> {
  return page.evaluate(() => {
    const body = document.querySelector<HTMLElement>("[data-testid=lesson-body]");
    if (!body) return ["no lesson body"];
    const r = body.getBoundingClientRect();
    const left = r.left + body.clientLeft;
    const right = left + body.clientWidth;
    const out: string[] = [];
    const what = (e: Element) =>
      (e.querySelector("annotation")?.textContent ?? e.textContent ?? "").replace(/\s+/g, " ").slice(0, 70);
    const sideways = (e: HTMLElement, kind: string) => {
      if (e.scrollWidth > e.clientWidth + 1)
        out.push(`${kind} "${what(e)}" scrolls sideways: ${e.scrollWidth} px wide in ${e.clientWidth} px`);
    };
    const inside = (e: Element, kind: string) => {
      for (const b of e.getClientRects())
        if (b.right > right + 1 || b.left < left - 1)
          out.push(
            `${kind} "${what(e)}" reaches ${Math.round(b.left - left)}…${Math.round(b.right - left)} px of a ${Math.round(right - left)} px column`,
          );
    };
    if (body.scrollWidth > body.clientWidth + 1)
      out.push(`the lesson text scrolls sideways: ${body.scrollWidth} px in ${body.clientWidth} px`);
    for (const e of body.querySelectorAll<HTMLElement>(".katex-display")) {
      sideways(e, "formula");
      const k = e.querySelector(".katex-html");
      if (k) inside(k, "formula");
    }
    for (const e of body.querySelectorAll<HTMLElement>("table")) {
      sideways(e, "table");
      inside(e, "table");
    }
    for (const e of body.querySelectorAll(":not(.katex-display) > .katex")) inside(e, "inline formula");
    for (const e of body.querySelectorAll("code, pre")) inside(e, "code");
    return out;
  });
}

for (const [w, h] of [
  [1440, 1000],
  [1280, 720],
] as const) {
  test(`every lesson's formulas and tables fit the lesson column at ${w}×${h}`, async ({ page }) => {
    test.setTimeout(180_000);
    await page.setViewportSize({ width: w, height: h });
    const problems: string[] = [];
    let formulas = 0;
    for (const id of index.order) {
      await openLesson(page, id);
      formulas += await page.getByTestId("lesson-body").locator(".katex-display, table").count();
      for (const p of await overflows(page)) problems.push(`lessons/${id}/lesson.md: ${p}`);
    }
    // The column is the lesson text's, spanning two of the layout's columns at these widths.
    const col = await page.getByTestId("lesson-body").evaluate((b) => b.clientWidth);
    expect(col, "the lesson column's width").toBeGreaterThan(w * 0.45);
    expect(formulas, "display formulas and tables checked").toBeGreaterThan(10);
    expect(
      problems,
      "split a long formula over lines (\\begin{aligned} … \\\\ … \\end{aligned}) or narrow the table",
    ).toEqual([]);
    await waitRendered(page);
  });
}

/** A code-font piece that names a field, as `name`, `name: value` or `objects[0]`; null otherwise. */
function fieldName(code: string): string | null {
  const m = /^([A-Za-z_][\w]*(?:\.[A-Za-z_]\w*)*)(?:\[\d+\])?(?::\s*\S+)?$/.exec(code.trim());
  return m?.[1] ?? null;
}

/** Every key and string value of a scene file: the names the scene editor shows. */
function sceneNames(v: unknown, out = new Set<string>()): Set<string> {
  if (typeof v === "string") out.add(v);
  else if (Array.isArray(v)) for (const x of v) sceneNames(x, out);
  else if (v && typeof v === "object")
    for (const [k, x] of Object.entries(v)) {
      out.add(k);
      sceneNames(x, out);
    }
  return out;
}

test("every field name a lesson text writes in code font is one the page shows", async ({ page }) => {
  test.setTimeout(120_000);
  const fields = new Set<string>([...Object.keys(FIELDS), ...FIELD_VALUES]);
  const problems: string[] = [];
  let checked = 0;
  for (const id of index.order) {
    await openLesson(page, id);
    // the settings panel's names: its labels and the offset's choices
    const settings = new Set(
      (
        await page
          .locator("#controls")
          .evaluate((f) => [
            ...[...f.querySelectorAll("label")].map((l) => l.childNodes[0]?.textContent?.trim() ?? ""),
            ...[...f.querySelectorAll("label")].map((l) => l.textContent?.trim() ?? ""),
            ...[...f.querySelectorAll("option")].map((o) => (o as HTMLOptionElement).value),
          ])
      ).filter(Boolean),
    );
    const scene = sceneNames(JSON.parse(lessonFile(id, "scene.json")));
    const codes = await page
      .getByTestId("lesson-body")
      .locator("code")
      .evaluateAll((cs) => cs.map((c) => c.textContent ?? ""));
    for (const c of codes) {
      const name = fieldName(c);
      if (name === null) continue;
      checked++;
      const value = /:\s*(\S+)$/.exec(c)?.[1];
      if (value !== undefined && !fields.has(value) && !/^[-\d.e]+$/.test(value))
        problems.push(`lessons/${id}/lesson.md: \`${c}\`: the value ${value} is not one the page prints`);
      if (fields.has(name) || settings.has(name) || scene.has(name)) continue;
      problems.push(
        `lessons/${id}/lesson.md: \`${c}\` is not a name the page shows (the ray details' fields: FIELDS in web/src/inspect/treeText.ts; the settings; the scene file)`,
      );
    }
  }
  expect(checked, "code-font field names checked").toBeGreaterThan(40);
  expect(problems).toEqual([]);

  // and the ray details show exactly names of that list
  await page.goto("./?lesson=transmission");
  const l = JSON.parse(lessonFile("transmission", "lesson.json")) as { pixel: [number, number] };
  await waitTree(page, l.pixel);
  for (const kind of ["primary", "shadow", "transmitted"]) {
    await page.locator(`[data-testid=ray-node][data-kind=${kind}] > .node-row`).first().hover();
    const labels = await page.locator("#node-details dt code").allTextContents();
    expect(labels.length).toBeGreaterThan(5);
    for (const name of labels) expect(fields, `the details' label ${name}`).toContain(name);
  }
  await waitRendered(page);
});

/** The arguments of every getColor( … ) call in a text (TeX's \big( and \text{getColor} included). */
function getColorCalls(text: string): string[][] {
  const calls: string[][] = [];
  const re = /getColor\}?\s*(?:\\big|\\Big|\\left)?\(/g;
  for (let m = re.exec(text); m; m = re.exec(text)) {
    let depth = 1;
    let i = m.index + m[0].length;
    const start = i;
    for (; i < text.length && depth > 0; i++) {
      if (text[i] === "(") depth++;
      else if (text[i] === ")") depth--;
    }
    const inner = text.slice(start, i - 1);
    const args: string[] = [];
    let level = 0;
    let cur = "";
    for (const ch of inner) {
      if (ch === "(" || ch === "{") level++;
      if (ch === ")" || ch === "}") level--;
      if (ch === "," && level === 0) {
        args.push(cur.trim());
        cur = "";
      } else cur += ch;
    }
    args.push(cur.trim());
    calls.push(args);
  }
  return calls;
}

test("one depth notation: getColor is passed the remaining depth, rDepth − 1, never d + 1", async () => {
  const problems: string[] = [];
  let calls = 0;
  const check = (where: string, text: string) => {
    for (const args of getColorCalls(text)) {
      if (args.length < 2) continue;
      calls++;
      const depth = args[1] ?? "";
      if (/\+\s*1/.test(depth) || !/rDepth|^\d+$|^\\ldots$|^…$/.test(depth))
        problems.push(
          `${where}: getColor(${args.join(", ")}): write the depth as rDepth − 1 (the remaining depth)`,
        );
    }
    for (const m of text.matchAll(/getColor[^\n]{0,40}\b(d|depth)\s*\+\s*1/g))
      problems.push(`${where}: "${m[0]}": the lecture passes rDepth − 1`);
  };
  for (const id of index.order) {
    check(`lessons/${id}/lesson.md`, lessonFile(id, "lesson.md"));
    check(`lessons/${id}/lesson.json`, lessonFile(id, "lesson.json"));
  }
  check("the stepper's pseudo-code", PSEUDO_CODE.join("\n"));
  expect(calls, "getColor calls checked").toBeGreaterThan(3);
  expect(problems).toEqual([]);
});

test("each lesson asks its question once: in the question card, not again in the text", async () => {
  for (const id of index.order) {
    const md = lessonFile(id, "lesson.md");
    expect(md, `lessons/${id}/lesson.md repeats the question card (lesson.json)`).not.toMatch(
      /^#+\s*Question/im,
    );
  }
});
