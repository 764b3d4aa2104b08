// The epsilon lab (issue 4): presets, offset method, log epsilon slider, the self-intersection
// highlight (self_hit_mask in the workers) and its link.
import type { Page } from "@playwright/test";
import { expect, test, treeNodes, waitRendered, waitTree } from "./fixtures";

/** Waits for the highlight's count for options containing `fragment`; returns [count, total]. */
async function selfHits(page: Page, fragment: string): Promise<[number, number]> {
  const out = page.getByTestId("self-hit-count");
  await expect(out).toHaveAttribute("data-state", "done");
  await expect(out).toHaveAttribute(
    "data-options",
    new RegExp(fragment.replace(/[.*+?^${}()|[\]\\]/g, "\\$&")),
  );
  return [Number(await out.getAttribute("data-count")), Number(await out.getAttribute("data-total"))];
}

test("acne preset: offset none highlights self-intersections, robust none", async ({ page }) => {
  await page.goto("./?lab=epsilon&preset=acne&highlight=1&offset=none");
  await waitRendered(page);
  await expect(page.getByTestId("epsilon-lab")).toHaveAttribute("open", "");
  await expect(page.getByTestId("eps-method-none")).toBeChecked();
  const [none, total] = await selfHits(page, '"offset":"none"');
  console.log(`acne, none: ${none} of ${total} pixels have a self-intersection`);
  expect(none).toBeGreaterThan(0.01 * total);
  await expect(page.getByTestId("self-hit-count")).toContainText("self-intersections:");
  // the layer is painted: some magenta pixels on the mask canvas
  const painted = await page.getByTestId("mask-layer").evaluate((c: HTMLCanvasElement) => {
    const d = c.getContext("2d")?.getImageData(0, 0, c.width, c.height).data ?? new Uint8ClampedArray();
    let n = 0;
    for (let i = 3; i < d.length; i += 4) if ((d[i] ?? 0) > 0) n++;
    return n;
  });
  expect(painted).toBe(none);
  // the tree of the lesson's pixel marks its shadow ray as a self-intersection
  await waitTree(page, [195, 125], '"offset":"none"');
  await expect(page.locator("[data-testid=ray-node][data-self-hit=true]").first()).toBeVisible();

  await page.getByTestId("eps-method-robust").check();
  const [robust] = await selfHits(page, '"offset":"robust"');
  console.log(`acne, robust: ${robust} of ${total}`);
  expect(robust).toBe(0);
  await expect(page).toHaveURL(/offset=robust/);
  await expect(page).toHaveURL(/highlight=1/);
  await expect(page).toHaveURL(/preset=acne/);
});

test("contact preset: fixed ε too large lets light leak where robust is in shadow", async ({ page }) => {
  await page.goto("./?lab=epsilon");
  await waitRendered(page);
  await page.getByTestId("eps-preset").selectOption("contact");
  await expect(page).toHaveURL(/preset=contact/);
  await expect(page).toHaveURL(/epsilon=0\.3/);
  await waitRendered(page);
  const pixel: [number, number] = [226, 195];
  await waitTree(page, pixel, '"epsilon":0.3');
  const fixed = (await treeNodes(page)).find((n) => n.kind === "shadow");
  expect(fixed?.blocked, "with fixed ε = 0.3 the floor point is lit (light leaks under the tile)").toBe(
    "false",
  );
  await page.getByTestId("eps-method-robust").check();
  // robust is the preset scene's own method, so the options no longer name an offset
  await expect(page.getByTestId("ray-tree")).not.toHaveAttribute("data-options", /"offset":"fixed"/);
  await waitTree(page, pixel);
  const robust = (await treeNodes(page)).find((n) => n.kind === "shadow");
  expect(robust?.blocked, "with robust offsets the tile shadows it").toBe("true");
});

test("the log slider moves epsilon over decades and the link reopens the lab", async ({ page }) => {
  await page.goto("./?lab=epsilon&preset=far-away&offset=fixed&epsilon=0.0001&highlight=1");
  await waitRendered(page);
  const [small, total] = await selfHits(page, '"epsilon":0.0001');
  console.log(`far-away, fixed 1e-4: ${small} of ${total}`);
  expect(small).toBeGreaterThan(0);
  const slider = page.getByTestId("eps-slider");
  await expect(slider).toHaveValue("60");
  await slider.focus();
  // 40 steps right = two decades: 1e-4 → 1e-2
  for (let i = 0; i < 40; i++) await page.keyboard.press("ArrowRight");
  await expect(page.getByTestId("eps-number")).toHaveValue("0.01");
  await expect(page).toHaveURL(/epsilon=0\.01/);
  const [large] = await selfHits(page, '"epsilon":0.01');
  console.log(`far-away, fixed 1e-2: ${large} of ${total}`);
  expect(large).toBeLessThan(small);
  // the numeric input takes any value; the slider follows
  await page.getByTestId("eps-number").fill("1e-6");
  await page.getByTestId("eps-number").press("Enter");
  await expect(slider).toHaveValue("20");
  await expect(page).toHaveURL(/epsilon=0\.000001|epsilon=1e-6/);
  // reopening the link gives the same lab, preset, method and highlight
  await page.goto(page.url());
  await waitRendered(page);
  await expect(page.getByTestId("epsilon-lab")).toHaveAttribute("open", "");
  await expect(page.getByTestId("eps-preset")).toHaveValue("far-away");
  await expect(page.getByTestId("eps-method-fixed")).toBeChecked();
  await expect(page.getByTestId("eps-highlight")).toBeChecked();
  await expect(page.getByTestId("lesson-title")).toContainText("Far away");
});

test("self-intersection counts per preset and offset method", async ({ page }) => {
  const lines: string[] = [];
  for (const [preset, fixedEps] of [
    ["acne", 0.0001],
    ["contact", 0.3],
    ["thin-plate", 0.01],
    ["far-away", 0.0001],
  ] as const) {
    for (const [offset, eps] of [
      ["robust", fixedEps],
      ["fixed", fixedEps],
      ["none", fixedEps],
    ] as const) {
      await page.goto(`./?lab=epsilon&preset=${preset}&highlight=1&offset=${offset}&epsilon=${eps}`);
      const [n, total] = await selfHits(page, `"offset":"${offset}"`);
      lines.push(`${preset.padEnd(10)} ${offset.padEnd(6)} ε ${String(eps).padEnd(6)} ${n} / ${total}`);
      if (offset === "robust") expect(n, `${preset}: robust has no self-intersections`).toBe(0);
    }
  }
  console.log(`self-intersection pixels (preset, method, ε, count / pixels):\n${lines.join("\n")}`);
});
