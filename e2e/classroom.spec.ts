// The overlay a class reads without the panel (issue 12): on every lesson's pixel the labels drawn
// over the image never overlap each other nor the selected ray's hit point, with focus mode's
// default and with every ray shown; focus mode draws the path to the selected node and its
// children (the default above 15 rays), F shows all, D filters by depth.
import { readFileSync } from "node:fs";
import { join } from "node:path";
import type { Page } from "@playwright/test";
import { expect, test, waitRendered, waitTree } from "./fixtures";
import { repo } from "./helpers";

type Box = [number, number, number, number];
const index = JSON.parse(readFileSync(join(repo, "lessons", "index.json"), "utf8")) as { order: string[] };
const lessonPixel = (id: string) =>
  (JSON.parse(readFileSync(join(repo, "lessons", id, "lesson.json"), "utf8")) as { pixel: [number, number] })
    .pixel;

const overlapping = (a: Box, b: Box) =>
  a[0] < b[0] + b[2] && a[0] + a[2] > b[0] && a[1] < b[1] + b[3] && a[1] + a[3] > b[1];

/** What the overlay published for its last drawing. */
async function drawing(page: Page): Promise<{ labels: Box[]; hit: Box | null; focus: string; rays: number }> {
  return page.locator("#overlay").evaluate((o) => ({
    labels: JSON.parse(o.dataset.labelBoxes ?? "null"),
    hit: o.dataset.hitBox ? JSON.parse(o.dataset.hitBox) : null,
    focus: o.dataset.focus ?? "",
    rays: Number(o.dataset.rays),
  }));
}

/** Every overlap among the labels and with the hit point's box, and every label outside the overlay. */
async function labelProblems(page: Page, where: string): Promise<{ problems: string[]; labels: number }> {
  const d = await drawing(page);
  const frame = await page.locator("#overlay").evaluate((o) => {
    const r = o.getBoundingClientRect();
    return [r.left + window.scrollX, r.top + window.scrollY, r.width, r.height] as Box;
  });
  const problems: string[] = [];
  expect(Array.isArray(d.labels), `${where}: data-label-boxes is a JSON array`).toBe(true);
  d.labels.forEach((a, i) => {
    expect(a, `${where}: a label box is [x, y, width, height]`).toHaveLength(4);
    if (a[0] < frame[0] - 0.5 || a[1] < frame[1] - 0.5 || a[0] + a[2] > frame[0] + frame[2] + 0.5)
      problems.push(`${where}: label ${i} ${JSON.stringify(a)} leaves the overlay ${JSON.stringify(frame)}`);
    if (a[1] + a[3] > frame[1] + frame[3] + 0.5)
      problems.push(`${where}: label ${i} ${JSON.stringify(a)} leaves the overlay at the bottom`);
    d.labels.slice(i + 1).forEach((b, j) => {
      if (overlapping(a, b))
        problems.push(
          `${where}: labels ${i} and ${i + 1 + j} overlap: ${JSON.stringify(a)} ${JSON.stringify(b)}`,
        );
    });
    if (d.hit && overlapping(a, d.hit))
      problems.push(
        `${where}: label ${i} ${JSON.stringify(a)} covers the hit point ${JSON.stringify(d.hit)}`,
      );
  });
  return { problems, labels: d.labels.length };
}

test("no label overlaps another or the hit point, on every lesson's pixel, focused and with all rays", async ({
  page,
}) => {
  test.setTimeout(240_000);
  const problems: string[] = [];
  let labels = 0;
  let hitBoxes = 0;
  for (const id of index.order) {
    const pixel = lessonPixel(id);
    await page.goto(`./?lesson=${id}`);
    await waitTree(page, pixel);
    await waitRendered(page);
    const tree = await page.evaluate(() =>
      (window as unknown as { rayTreeLab: { tree(): unknown } }).rayTreeLab.tree(),
    );
    expect(tree, `${id}: a tree`).not.toBeNull();
    const first = await drawing(page);
    if (first.hit) hitBoxes++;
    const a = await labelProblems(page, `${id} (focus ${first.focus})`);
    problems.push(...a.problems);
    labels += a.labels;
    // the other mode: F toggles focus mode / all rays
    await page.locator("body").click({ position: { x: 2, y: 2 } });
    await page.keyboard.press("f");
    await expect(page.locator("#overlay")).toHaveAttribute("data-focus", first.focus === "on" ? "off" : "on");
    const b = await labelProblems(page, `${id} (focus ${first.focus === "on" ? "off" : "on"})`);
    problems.push(...b.problems);
    labels += b.labels;
    // and while stepping (the step's ray is the selected one; its labels are placed first)
    await page.keyboard.press("e");
    await expect(page.getByTestId("stepper")).not.toHaveAttribute("data-step", "");
    const c = await labelProblems(page, `${id} (at the last step)`);
    problems.push(...c.problems);
    labels += c.labels;
  }
  expect(problems).toEqual([]);
  // the check measured something: labels were drawn, and the primary rays' hit points exposed
  expect(labels, "labels checked over all lessons").toBeGreaterThan(20);
  expect(hitBoxes, "lessons whose selected ray has a hit box").toBeGreaterThan(index.order.length / 2);
});

test("focus mode: the default above 15 rays, F shows all, D filters by depth, the path follows the stepper", async ({
  page,
}) => {
  const pixel = lessonPixel("classroom");
  await page.goto("./?lesson=classroom");
  await waitTree(page, pixel);
  const flat = await page.evaluate(() => {
    const t = (window as unknown as { rayTreeLab: { tree(): unknown } }).rayTreeLab.tree() as {
      depth: number;
      children: unknown[];
    };
    const out: { id: string; depth: number }[] = [];
    const walk = (n: { depth: number; children: unknown[] }, id: string) => {
      out.push({ id, depth: n.depth });
      n.children.forEach((c, i) => {
        walk(c as { depth: number; children: unknown[] }, `${id}.${i}`);
      });
    };
    walk(t, "0");
    return out;
  });
  expect(flat.length).toBeGreaterThan(15);
  const overlay = page.locator("#overlay");
  await expect(overlay).toHaveAttribute("data-focus", "on");
  // the primary ray and its children
  const rootChildren = flat.filter((f) => /^0\.\d+$/.test(f.id)).length;
  await expect(overlay).toHaveAttribute("data-rays", String(1 + rootChildren));
  await expect(page.getByTestId("focus-toggle")).toHaveAttribute("aria-pressed", "true");
  await page.locator("body").click({ position: { x: 2, y: 2 } });
  await page.keyboard.press("f");
  await expect(overlay).toHaveAttribute("data-focus", "off");
  await expect(overlay).toHaveAttribute("data-rays", String(flat.length));
  // D: depth ≤ 0, then ≤ 1
  await page.keyboard.press("d");
  // (a hit's shadow rays have the depth of the ray that hit)
  await expect(overlay).toHaveAttribute("data-rays", String(flat.filter((f) => f.depth <= 0).length));
  await page.keyboard.press("d");
  await expect(overlay).toHaveAttribute("data-rays", String(flat.filter((f) => f.depth <= 1).length));
  await expect(page.getByTestId("depth-filter")).toHaveValue("1");
  // the menu sets it too; "all depths" is back to every ray
  await page.getByTestId("depth-filter").selectOption("");
  await expect(overlay).toHaveAttribute("data-rays", String(flat.length));
  // focus again, and step: the selected node is the step's, the path to it and its children drawn
  await page.getByTestId("focus-toggle").click();
  await expect(overlay).toHaveAttribute("data-focus", "on");
  await page.locator("body").click({ position: { x: 2, y: 2 } });
  await page.keyboard.press("e");
  const current = await page.getByTestId("stepper").getAttribute("data-node-id");
  expect(current).toBeTruthy();
  const id = current as string;
  const path = flat.filter((f) => f.id === id || id.startsWith(`${f.id}.`)).length;
  const children = flat.filter(
    (f) => f.id.startsWith(`${id}.`) && !f.id.slice(id.length + 1).includes("."),
  ).length;
  await expect(overlay).toHaveAttribute("data-rays", String(path + children));
  // a small tree opens with every ray
  const small = lessonPixel("ray-casting");
  await page.goto("./?lesson=ray-casting");
  await waitTree(page, small);
  const n = await page.locator("[data-testid=ray-tree] [data-testid=ray-node]").count();
  expect(n).toBeLessThanOrEqual(15);
  await expect(overlay).toHaveAttribute("data-focus", "off");
  await expect(overlay).toHaveAttribute("data-rays", String(n));
  await waitRendered(page);
});

test("the depth menu lists the tree's depths, and is not offered for a tree of one depth", async ({
  page,
}) => {
  await page.goto("./?lesson=classroom");
  await waitRendered(page);
  const menu = page.getByTestId("depth-filter");
  await expect(menu).toBeVisible();
  expect((await menu.locator("option").allTextContents())[0]).toBe("all depths");
  // the shadows lesson's pixel: a primary ray and its shadow rays, all of depth 0 (the menu was an
  // empty list)
  await page.goto("./?lesson=shadows");
  await waitRendered(page);
  await expect(page.getByTestId("ray-tree")).toHaveAttribute("data-tree-state", "ready");
  await expect(menu).toBeHidden();
  await expect(menu.locator("option")).toHaveCount(1);
});
