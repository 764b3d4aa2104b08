// Regenerates docs/screenshot.png for the README: npm run screenshots (every @screenshot test)
import { test, waitRendered, waitTree } from "./fixtures";
import { clickPixel, glassSpherePixel, repo, sceneInfo } from "./helpers";

test("@screenshot README screenshot", async ({ page }) => {
  test.skip(!process.env.UPDATE_SCREENSHOT, "set UPDATE_SCREENSHOT=1 to regenerate docs/screenshot.png");
  await page.setViewportSize({ width: 1360, height: 860 });
  await page.emulateMedia({ colorScheme: "dark" });
  await page.goto("./");
  await waitRendered(page);
  const { pixel } = glassSpherePixel(await sceneInfo(page), "classroom");
  await clickPixel(page, pixel[0] + 18, pixel[1] - 30);
  await waitTree(page, [pixel[0] + 18, pixel[1] - 30]);
  await page.waitForFunction(() => document.getElementById("inspect-stack")?.dataset.renderState === "done");
  // the first transmitted ray focused in the tree (highlighted in both views), the page at its top
  await page.locator("[data-testid=ray-node][data-kind=transmitted]").first().focus();
  await page.evaluate(() => window.scrollTo(0, 0));
  await page.screenshot({ path: `${repo}/docs/screenshot.png` });
});
