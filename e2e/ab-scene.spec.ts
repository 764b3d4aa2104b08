// A/B of two scene revisions (issue 14, "a second scene revision"): the edited scene (A) against
// the lesson's original (ab=scene:original) and against a revision pinned as B (ab=scene:pinned)
// count exactly the pixels two CLI renders of the two texts differ in; the selected pixel's two
// trees are diffed; a copied link (#scene= and #sceneb=) and its embed reopen the same A/B in a
// fresh browser; a hostile #sceneb= is refused with its reason; revisions whose images differ in
// size are shown but not compared.
import { execFileSync } from "node:child_process";
import { mkdirSync, readFileSync, writeFileSync } from "node:fs";
import type { Page } from "@playwright/test";
import { PNG } from "pngjs";
import { expect, test, waitRendered } from "./fixtures";
import {
  copyEmbedCode,
  differingPixels,
  ensureCli,
  freshPage,
  linkData,
  repo,
  setSceneText,
} from "./helpers";

const LESSON = "transmission";
const original = readFileSync(`${repo}/lessons/${LESSON}/scene.json`, "utf8");
/** Edit 1: water instead of glass. */
const edit1 = original.replace('"ior": 1.5', '"ior": 1.33');
/** Edit 2 (after pinning edit 1): the glass ball moved to the right. */
const edit2 = edit1.replace('"center": [0, 0, 0]', '"center": [0.35, 0, 0]');

/** Pixels of the CLI renders of two scene texts differing by more than one level in any channel. */
function cliDifference(name: string, a: string, b: string): number {
  const dir = `${repo}/test-results/ab-scene`;
  mkdirSync(dir, { recursive: true });
  const render = (tag: string, text: string) => {
    const scene = `${dir}/${name}-${tag}.json`;
    const out = `${dir}/${name}-${tag}.png`;
    writeFileSync(scene, text);
    execFileSync(ensureCli(), ["render", scene, "-o", out]);
    return PNG.sync.read(readFileSync(out));
  };
  const pa = render("a", a);
  const pb = render("b", b);
  expect([pa.width, pa.height]).toEqual([pb.width, pb.height]);
  return differingPixels(pa, pb);
}

async function applyScene(page: Page, text: string): Promise<void> {
  await setSceneText(page, text);
  await expect(page.getByTestId("editor-status")).toHaveAttribute("data-state", "valid");
  await expect
    .poll(() =>
      page.evaluate(() =>
        (window as unknown as { rayTreeLab: { editorText(): string } }).rayTreeLab.editorText(),
      ),
    )
    .toBe(text);
}

async function abDone(page: Page): Promise<void> {
  await expect(page.getByTestId("ab-panel")).toHaveAttribute("data-state", "done", { timeout: 90_000 });
}

/** Rays of a tree list with their data-diff marks. */
const marks = (page: Page, list: string) =>
  page
    .locator(`[data-testid=${list}] [data-testid=ray-node]`)
    .evaluateAll((els) => els.map((e) => e.getAttribute("data-diff")));

test("an edit against the lesson's original, then against a pinned revision, counts what the CLI counts; the link reopens it", async ({
  page,
  browser,
}) => {
  test.setTimeout(240_000);
  const wantOriginal = cliDifference("original", edit1, original);
  const wantPinned = cliDifference("pinned", edit2, edit1);
  expect(wantOriginal).toBeGreaterThan(0);
  expect(wantPinned).toBeGreaterThan(0);
  expect(wantPinned).not.toBe(wantOriginal);

  await page.goto(`./?lesson=${LESSON}`);
  await waitRendered(page);
  await applyScene(page, edit1);
  await waitRendered(page);
  await expect(page.getByTestId("lesson-title")).toContainText("edited scene");

  // B = the lesson's original scene.
  await page.getByTestId("ab-setting").fill("scene:original");
  await page.getByTestId("ab-setting").press("Enter");
  await abDone(page);
  await expect(page.getByTestId("ab-diff-count")).toHaveText(String(wantOriginal));
  await expect(page.getByTestId("ab-summary")).toContainText(
    "A: the edited scene · B: the lesson's original scene",
  );
  expect(page.url()).toContain("ab=scene:original");
  await expect(page.getByTestId("ab-image-a")).toBeVisible();
  await expect(page.getByTestId("ab-image-b")).toBeVisible();
  // The difference view marks exactly the differing pixels.
  await page.getByTestId("ab-mode").selectOption("diff");
  const magenta = await page.getByTestId("ab-image-diff").evaluate((c: HTMLCanvasElement) => {
    const d = c.getContext("2d")?.getImageData(0, 0, c.width, c.height).data ?? new Uint8ClampedArray();
    let n = 0;
    for (let i = 0; i < d.length; i += 4) if (d[i] === 255 && d[i + 1] === 0 && d[i + 2] === 255) n++;
    return n;
  });
  expect(magenta).toBe(wantOriginal);
  // The lesson's pixel looks through the glass ball: its transmitted rays changed colour in B's tree.
  await expect(page.getByTestId("ray-tree")).toHaveAttribute("data-tree-state", "ready");
  await expect(page.getByTestId("ab-panel")).toHaveAttribute("data-tree-diff", "done");
  expect(await marks(page, "ab-tree-b")).toContain("changed");
  expect(await marks(page, "ray-tree")).toContain("changed");

  // Pin edit 1 as B (from the editor's button), then edit further: A = edit 2, B = edit 1.
  await page.getByTestId("scene-pin").click();
  await expect(page.getByTestId("ab-setting")).toHaveValue("scene:pinned");
  await expect(page.getByTestId("ab-pin-status")).toContainText("pinned at");
  expect(page.url()).toContain("ab=scene:pinned");
  await abDone(page);
  await expect(page.getByTestId("ab-diff-count")).toHaveText("0");
  await applyScene(page, edit2);
  await waitRendered(page);
  await expect(page.getByTestId("ab-diff-count")).toHaveText(String(wantPinned), { timeout: 90_000 });
  await abDone(page);
  await expect(page.getByTestId("ab-summary")).toContainText("B: the revision pinned at");
  // The pin survives a reload (kept per lesson, like the edit).
  await page.reload();
  await waitRendered(page);
  await expect(page.getByTestId("ab-setting")).toHaveValue("scene:pinned");
  await abDone(page);
  await expect(page.getByTestId("ab-diff-count")).toHaveText(String(wantPinned));

  // The copied link carries A (#scene=) and the pinned B (#sceneb=); a fresh browser shows the same A/B.
  await page.getByTestId("copy-link").click();
  const field = page.getByTestId("share-link");
  await expect(field).toHaveValue(/#scene=[A-Za-z0-9_-]+&sceneb=[A-Za-z0-9_-]+$/);
  const link = await field.inputValue();
  expect(link).toContain("ab=scene:pinned");
  const b = await freshPage(browser);
  try {
    await b.page.goto(link);
    await waitRendered(b.page);
    await expect(b.page.getByTestId("ab-setting")).toHaveValue("scene:pinned");
    await expect(b.page.getByTestId("ab-mode")).toHaveValue("diff");
    await expect(b.page.getByTestId("ab-panel")).toHaveAttribute("data-state", "done", { timeout: 90_000 });
    await expect(b.page.getByTestId("ab-diff-count")).toHaveText(String(wantPinned));
    await expect(b.page.getByTestId("ab-summary")).toContainText("the revision pinned in the link");
    // The link's pin is shown, not stored over the receiver's own.
    expect(await b.page.evaluate((l) => localStorage.getItem(`raytreelab:pin:${l}`), LESSON)).toBeNull();
    // Editing A keeps the link's pin in the address bar (only #scene= is dropped).
    await applyScene(b.page, edit2.replace('"radius": 1,', '"radius": 0.9,'));
    await expect.poll(() => b.page.evaluate(() => location.hash)).toMatch(/^#sceneb=[A-Za-z0-9_-]+$/);
    expect(b.errors).toEqual([]);
  } finally {
    await b.done();
  }

  // Its embed code opens the difference in embed mode with the same count.
  const code = await copyEmbedCode(page);
  const src = /src="([^"]+)"/.exec(code)?.[1]?.replace(/&amp;/g, "&") ?? "";
  expect(src).toMatch(/embed\.html\?.*ab=scene:pinned.*#scene=[A-Za-z0-9_-]+&sceneb=[A-Za-z0-9_-]+$/);
  const e = await freshPage(browser);
  try {
    await e.page.goto(src);
    await expect(e.page.getByTestId("ab-diff-count")).toHaveText(String(wantPinned), { timeout: 90_000 });
    await expect(e.page.getByTestId("ab-image-diff")).toBeVisible();
    expect(e.errors).toEqual([]);
  } finally {
    await e.done();
  }
});

test("revisions whose images differ in size are shown side by side, not compared", async ({ page }) => {
  await page.goto(`./?lesson=${LESSON}&ab=scene:original`);
  await waitRendered(page);
  await abDone(page);
  await expect(page.getByTestId("ab-diff-count")).toHaveText("0");
  await expect(page.getByTestId("ab-summary")).toContainText("the same text as A");
  await applyScene(page, original.replace('"width": 400, "height": 300', '"width": 320, "height": 240'));
  await waitRendered(page);
  await expect(page.getByTestId("ab-camera-note")).toContainText(
    "A's image is 320×240 pixels and B's 400×300",
  );
  await abDone(page);
  await expect(page.getByTestId("ab-diff-count")).toHaveAttribute("data-comparable", "false");
  await expect(page.getByTestId("ab-diff-count")).toHaveText("");
  await expect(page.getByTestId("ab-image-b")).toBeVisible();
  expect(
    await page.getByTestId("ab-image-b").evaluate((c: HTMLCanvasElement) => [c.width, c.height]),
  ).toEqual([400, 300]);
  // The selected pixel's tree has no counterpart in B: said, not crashed.
  await page.getByTestId("image").click({ position: { x: 50, y: 50 } });
  await expect(page.getByTestId("ab-panel")).toContainText("images differ in size");
  // A moved camera of the same size is compared, and said to differ.
  await applyScene(page, original.replace('"eye": [0, 0.6, 6]', '"eye": [0.2, 0.6, 6]'));
  await waitRendered(page);
  await abDone(page);
  await expect(page.getByTestId("ab-camera-note")).toContainText("cameras differ (camera.eye)");
  expect(Number(await page.getByTestId("ab-diff-count").textContent())).toBeGreaterThan(0);
});

test.describe("a hostile pinned revision in a link", () => {
  test("is refused with its reason, and the lesson renders", async ({ page }) => {
    await page.goto(`./?lesson=${LESSON}&ab=scene:pinned#sceneb=AAAA`);
    await waitRendered(page);
    await expect(page.getByTestId("ab-panel")).toHaveAttribute("data-state", "error");
    await expect(page.getByTestId("ab-summary")).toContainText(
      "The pinned revision B in this link (#sceneb=) is not deflate data",
    );
    await expect(page.getByTestId("scene-errors")).toContainText("#sceneb=");
  });

  test("that is not a valid scene is refused with the core's errors", async ({ page }) => {
    // The lesson's scene with a wrong field on line 17.
    const bad = original.replace('"ior": 1.5', '"ior": "water"');
    const line = bad.split("\n").findIndex((l) => l.includes('"water"')) + 1;
    const data = linkData(bad);
    await page.goto(`./?lesson=${LESSON}&ab=scene:pinned#sceneb=${data}`);
    await waitRendered(page);
    await expect(page.getByTestId("ab-panel")).toHaveAttribute("data-state", "error");
    await expect(page.getByTestId("ab-summary")).toContainText(
      "The pinned revision B in this link (#sceneb=) is not a valid scene: materials.glass.ior:",
    );
    await expect(page.getByTestId("ab-summary")).toContainText(`(line ${line}, column`);
    await expect(page.getByTestId("scene-errors")).toContainText("#sceneb=");
  });
});

for (const [name, w, h] of [
  ["projector", 1280, 720],
  ["phone", 390, 844],
] as const) {
  test(`${name} ${w}×${h}: the A/B panel with a pinned revision fits its column`, async ({ page }) => {
    await page.setViewportSize({ width: w, height: h });
    await page.goto(`./?lesson=${LESSON}`);
    await waitRendered(page);
    await applyScene(page, edit1);
    await waitRendered(page);
    await page.getByTestId("ab-pin").click();
    await applyScene(page, edit2);
    await waitRendered(page);
    await abDone(page);
    await expect(page.getByTestId("ab-diff-count")).not.toHaveText("0");
    const s = await page.evaluate(() => ({
      scroll: document.documentElement.scrollWidth,
      inner: window.innerWidth,
    }));
    expect(s.scroll).toBeLessThanOrEqual(s.inner);
    const panel = await page.getByTestId("ab-panel").boundingBox();
    if (!panel) throw new Error("the A/B panel has no box");
    for (const id of [
      "ab-setting",
      "ab-mode",
      "ab-pin",
      "ab-pin-status",
      "ab-summary",
      "ab-image-a",
      "ab-image-b",
    ]) {
      const b = await page.getByTestId(id).boundingBox();
      expect(b, id).not.toBeNull();
      if (!b) continue;
      expect(b.x, `${id}: left edge`).toBeGreaterThanOrEqual(panel.x - 1);
      expect(b.x + b.width, `${id}: right edge`).toBeLessThanOrEqual(panel.x + panel.width + 1);
    }
    await page.getByTestId("ab-panel").screenshot({ path: `test-results/ab-scene/panel-${name}.png` });
  });
}

test("the stopping lesson's question is answered from the A/B view its link opens", async ({ page }) => {
  const meta = JSON.parse(readFileSync(`${repo}/lessons/stopping/lesson.json`, "utf8")) as {
    question: { answer: number; tolerance: number; from_view: { ab: string; figure: string } };
  };
  expect(meta.question.from_view).toEqual({ ab: "min_contribution:0", figure: "percent" });
  await page.goto("./?lesson=stopping");
  await waitRendered(page);
  await page.getByTestId("question-view").click();
  await waitRendered(page);
  await expect(page.getByTestId("ab-setting")).toHaveValue("min_contribution:0");
  await expect(page.getByTestId("ab-mode")).toHaveValue("diff");
  await abDone(page);
  // A is the lesson's settings (min_contribution 0.05), B the same with no cutoff.
  expect(page.url()).toContain("lesson=stopping");
  const share = Number(await page.getByTestId("ab-diff-count").getAttribute("data-share"));
  const percent = Math.round(share * 10_000) / 100;
  expect(Math.abs(percent - meta.question.answer)).toBeLessThanOrEqual(meta.question.tolerance);
  await expect(page.getByTestId("ab-diff-detail")).toContainText(`(${percent.toFixed(2)} % of 120,000)`);
  await page.getByTestId("question-number").fill(String(percent));
  await page.getByTestId("question-check").click();
  await expect(page.getByTestId("question-feedback")).toHaveAttribute("data-correct", "true");
});

test("embed mode compares a link's edited scene with the lesson's original (ab=scene:original)", async ({
  page,
}) => {
  const want = cliDifference("embed-original", edit1, original);
  expect(want).toBeGreaterThan(0);
  await page.goto(`./?lesson=${LESSON}`);
  const data = linkData(edit1);
  await page.goto(`./embed.html?lesson=${LESSON}&ab=scene:original#scene=${data}`);
  await expect(page.getByTestId("ab-diff-count")).toHaveText(String(want), { timeout: 90_000 });
  await expect(page.getByTestId("ab-image-diff")).toBeVisible();
});
