// The A/B comparison (issue 14): max_depth 1 against 5 on the reflection lesson differs in exactly
// the pixels two CLI renders differ in; the selected pixel's trees are diffed; a link with view=
// and ab= reopens the same state; embed mode shows the difference.
import { execFileSync } from "node:child_process";
import { mkdirSync, readFileSync } from "node:fs";
import { PNG } from "pngjs";
import { expect, test, waitRendered } from "./fixtures";
import { differingPixels, ensureCli, expectLayerOverImage, repo } from "./helpers";

/** Pixels of two CLI renders (--max-depth a and b) differing by more than one level in any channel. */
function cliDifference(lesson: string, a: number, b: number): number {
  const dir = `${repo}/test-results/ab`;
  mkdirSync(dir, { recursive: true });
  const render = (d: number) => {
    const out = `${dir}/${lesson}-max-depth-${d}.png`;
    execFileSync(ensureCli(), [
      "render",
      `${repo}/lessons/${lesson}/scene.json`,
      "-o",
      out,
      "--max-depth",
      String(d),
    ]);
    return PNG.sync.read(readFileSync(out));
  };
  const pa = render(a);
  const pb = render(b);
  return differingPixels(pa, pb);
}

test("A/B max_depth 5 vs 1 on the reflection lesson counts the pixels two CLI renders differ in", async ({
  page,
}) => {
  const want = cliDifference("reflection", 5, 1);
  expect(want).toBeGreaterThan(0);
  await page.goto("./?lesson=reflection&max_depth=5");
  await waitRendered(page);
  await page.getByTestId("ab-setting").fill("max_depth:1");
  const panel = page.getByTestId("ab-panel");
  await expect(panel).toHaveAttribute("data-state", "done", { timeout: 60_000 });
  await expect(page.getByTestId("ab-diff-count")).toHaveText(String(want));
  expect(page.url()).toContain("ab=max_depth:1");
  // Side by side, swipe, difference.
  await expect(page.getByTestId("ab-image-a")).toBeVisible();
  await expect(page.getByTestId("ab-image-b")).toBeVisible();
  await page.getByTestId("ab-mode").selectOption("swipe");
  await expect(page.getByTestId("ab-swipe")).toBeVisible();
  await page.getByTestId("ab-mode").selectOption("diff");
  await expect(page.getByTestId("ab-image-diff")).toBeVisible();
  expect(page.url()).toContain("abmode=diff");
  // The difference view marks exactly the differing pixels.
  const magenta = await page.getByTestId("ab-image-diff").evaluate((c: HTMLCanvasElement) => {
    const d = c.getContext("2d")?.getImageData(0, 0, c.width, c.height).data ?? new Uint8ClampedArray();
    let n = 0;
    for (let i = 0; i < d.length; i += 4) if (d[i] === 255 && d[i + 1] === 0 && d[i + 2] === 255) n++;
    return n;
  });
  expect(magenta).toBe(want);
});

test("the selected pixel's A and B trees are diffed, and a link with view= and ab= reopens the state", async ({
  page,
}) => {
  await page.goto("./?lesson=reflection&max_depth=5&view=depth&ab=max_depth:1&abmode=swipe");
  await waitRendered(page);
  await expect(page.getByTestId("view-select")).toHaveValue("depth");
  await expect(page.getByTestId("views-panel")).toHaveAttribute("data-state", "done", { timeout: 60_000 });
  await expect(page.getByTestId("ab-setting")).toHaveValue("max_depth:1");
  await expect(page.getByTestId("ab-mode")).toHaveValue("swipe");
  await expect(page.getByTestId("ab-panel")).toHaveAttribute("data-state", "done", { timeout: 60_000 });
  await expect(page.getByTestId("ab-diff-count")).toHaveText(String(cliDifference("reflection", 5, 1)));
  // The lesson's pixel is on a mirror: A (max_depth 5) has rays below depth 1 that B does not.
  await expect(page.getByTestId("ray-tree")).toHaveAttribute("data-tree-state", "ready");
  await expect(page.getByTestId("ab-panel")).toHaveAttribute("data-tree-diff", "done");
  const a = await page
    .locator("[data-testid=ray-tree] [data-testid=ray-node]")
    .evaluateAll((els) =>
      els.map((e) => [
        Number(e.getAttribute("data-depth")),
        e.getAttribute("data-diff"),
        e.getAttribute("data-pruned"),
      ]),
    );
  const b = await page
    .locator("[data-testid=ab-tree-b] [data-testid=ray-node]")
    .evaluateAll((els) =>
      els.map((e) => [
        Number(e.getAttribute("data-depth")),
        e.getAttribute("data-diff"),
        e.getAttribute("data-pruned"),
      ]),
    );
  // Every ray of A deeper than B's stubs exists only in A; B's max_depth stubs at depth 2 changed.
  for (const [depth, diff] of a) if ((depth as number) > 2) expect(diff).toBe("only-a");
  expect(a.some(([, diff]) => diff === "only-a")).toBe(true);
  expect(b.some(([, diff, pruned]) => diff === "changed" && pruned === "max_depth")).toBe(true);
  expect(b.every(([, diff]) => diff !== "only-a")).toBe(true);
});

test("embed mode shows the A/B difference", async ({ page }) => {
  const want = cliDifference("reflection", 5, 1);
  await page.goto("./embed.html?lesson=reflection&max_depth=5&ab=max_depth:1");
  await waitRendered(page);
  await expect(page.getByTestId("ab-diff-count")).toHaveText(String(want), { timeout: 60_000 });
  await expectLayerOverImage(page, "ab-image-diff");
});
