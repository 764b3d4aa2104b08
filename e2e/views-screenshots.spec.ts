// Regenerates the screenshots of the whole-image views in docs/views/ (referenced from the README
// and docs/aov.md): UPDATE_SCREENSHOT=1 npx playwright test --grep @screenshot
import { expect, test, waitRendered } from "./fixtures";
import { repo } from "./helpers";

/** Each view on the lesson where it teaches. */
const SHOTS: { file: string; link: string }[] = [
  { file: "rays", link: "?lesson=optimizations&view=rays" },
  { file: "depth", link: "?lesson=stopping&view=depth" },
  { file: "nodes", link: "?lesson=classroom&view=nodes" },
  { file: "stop", link: "?lesson=total-internal-reflection&view=stop" },
  { file: "shadow", link: "?lesson=shadows&view=shadow" },
  { file: "selfhit", link: "?lesson=epsilon&view=selfhit" },
  { file: "ab-diff", link: "?lesson=stopping&view=stop&ab=min_contribution:0&abmode=diff" },
];

for (const shot of SHOTS) {
  test(`@screenshot docs/views/${shot.file}.png`, async ({ page }) => {
    test.skip(!process.env.UPDATE_SCREENSHOT, "set UPDATE_SCREENSHOT=1 to regenerate docs/views/*.png");
    await page.setViewportSize({ width: 1360, height: 1000 });
    await page.emulateMedia({ colorScheme: "dark" });
    await page.goto(`./${shot.link}`);
    await waitRendered(page);
    const q = new URLSearchParams(shot.link.slice(1));
    await expect(page.getByTestId("views-panel")).toHaveAttribute("data-state", "done", { timeout: 60_000 });
    if (q.get("ab")) await expect(page.getByTestId("ab-panel")).toHaveAttribute("data-state", "done");
    await page.getByTestId("overlay-toggle").click();
    // The image with its map, down to the legend, histogram and totals (or the A/B panel).
    const top = await page.locator(".image-panel").boundingBox();
    const bottom = await page.getByTestId(q.get("ab") ? "ab-panel" : "views-panel").boundingBox();
    if (!top || !bottom) throw new Error("no panel box");
    await page.screenshot({
      path: `${repo}/docs/views/${shot.file}.png`,
      fullPage: true,
      clip: { x: top.x, y: top.y, width: top.width, height: bottom.y + bottom.height - top.y + 4 },
    });
  });
}
