import { test, waitRendered } from "./fixtures";

test("smoke", async ({ page }) => {
  await page.goto("./");
  await waitRendered(page);
  await page.waitForTimeout(500);
  await page.screenshot({ path: "test-results/smoke.png", fullPage: true });
});
