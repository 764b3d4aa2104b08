// The speed-vs-error panel (issue 4): a reduced sweep (?sweep=small) runs in the workers, marks the
// Pareto front, and a click on a point applies its setting to the main view.
import { expect, test, waitRendered } from "./fixtures";

test("a reduced sweep completes, marks the Pareto front, and a click applies a setting", async ({ page }) => {
  await page.goto("./?lesson=transmission&lab=speed&sweep=small");
  await waitRendered(page);
  const panel = page.getByTestId("speed-panel");
  await expect(panel).toHaveAttribute("open", "");
  await page.getByTestId("speed-run").click();
  const status = page.getByTestId("speed-status");
  await expect(status).toHaveAttribute("data-state", "done", { timeout: 80_000 });
  console.log(await status.textContent());
  console.log(await page.getByTestId("speed-summary").textContent());
  const points = page.getByTestId("speed-point");
  await expect(points).toHaveCount(24);
  const pareto = page.locator("[data-testid=speed-point][data-pareto=true]");
  expect(await pareto.count()).toBeGreaterThanOrEqual(1);
  await expect(page.getByTestId("speed-pareto").locator("tbody tr")).toHaveCount(await pareto.count());
  // a point whose max_depth differs from the view's, as far from every other point as can be: points
  // can overlap, and a hovered neighbour grows its stroke over a close one. The mouse leaves the plot
  // first, so no point is hovered while the target is chosen.
  const current = await page.getByTestId("max-depth").inputValue();
  await page.getByTestId("speed-plot").scrollIntoViewIfNeeded();
  await page.mouse.move(0, 0);
  const index = await page.getByTestId("speed-plot").evaluate((svg, cur) => {
    const all = [...svg.querySelectorAll<SVGCircleElement>("circle[data-testid=speed-point]")];
    const centre = (c: Element) => {
      const b = c.getBoundingClientRect();
      return { x: b.x + b.width / 2, y: b.y + b.height / 2 };
    };
    let best: string | null = null;
    let bestGap = -1;
    for (const c of all) {
      if (c.dataset.maxDepth === cur) continue;
      const p = centre(c);
      if (document.elementFromPoint(p.x, p.y) !== c) continue;
      let gap = Number.POSITIVE_INFINITY;
      for (const o of all) {
        if (o === c) continue;
        const q = centre(o);
        gap = Math.min(gap, Math.hypot(p.x - q.x, p.y - q.y));
      }
      if (gap > bestGap) {
        bestGap = gap;
        best = c.dataset.index ?? null;
      }
    }
    return best;
  }, current);
  expect(index, "a visible point with another max_depth").not.toBeNull();
  const target = page.locator(`[data-testid=speed-point][data-index="${index}"]`);
  const depth = await target.getAttribute("data-max-depth");
  await target.hover();
  await expect(page.getByTestId("speed-tip")).toBeVisible();
  await expect(page.getByTestId("speed-tip")).toContainText(`max_depth ${depth}`);
  await target.click();
  await expect(page.getByTestId("max-depth")).toHaveValue(String(depth));
  await expect(page).toHaveURL(new RegExp(`max_depth=${depth}`));
  await expect(page.getByTestId("image")).toHaveAttribute("data-render-state", "done");
  await panel.screenshot({ path: "test-results/speed-panel.png" });
});

test("the plot is keyboard usable and a sweep can be cancelled", async ({ page }) => {
  // the full grid on the classroom scene takes a while: cancel it
  await page.goto("./?lesson=classroom&lab=speed");
  await waitRendered(page);
  await page.getByTestId("speed-run").click();
  await expect(page.getByTestId("speed-cancel")).toBeEnabled();
  await page.getByTestId("speed-cancel").click();
  await expect(page.getByTestId("speed-status")).toHaveAttribute("data-state", "cancelled");
  await expect(page.getByTestId("speed-run")).toBeEnabled();
  await expect(page.getByTestId("speed-cancel")).toBeDisabled();
  await page.goto("./?lesson=reflection&lab=speed&sweep=small");
  await waitRendered(page);
  await page.getByTestId("speed-run").click();
  await expect(page.getByTestId("speed-status")).toHaveAttribute("data-state", "done", { timeout: 80_000 });
  const plot = page.getByTestId("speed-plot");
  await plot.focus();
  await page.keyboard.press("End"); // the slowest setting
  await expect(page.getByTestId("speed-tip")).toBeVisible();
  const text = (await page.getByTestId("speed-tip").textContent()) ?? "";
  const depth = /max_depth (\d+)/.exec(text)?.[1];
  expect(depth).toBeDefined();
  await page.keyboard.press("Enter");
  await expect(page.getByTestId("max-depth")).toHaveValue(String(depth));
});
