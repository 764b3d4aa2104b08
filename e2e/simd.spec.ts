// The SIMD wasm build (issue 6) gives the plain build's image within the golden tolerance (1 level):
// the default lesson in the app (?simd=0 forces plain; by default Chromium picks SIMD), and the
// bunny mesh scene (a BVH over 3,674 triangles) on the bench page with both builds.
import { readFileSync } from "node:fs";
import type { Page } from "@playwright/test";
import type { PNG } from "pngjs";
import { expect, test, waitRendered } from "./fixtures";
import { decodeDataUrl, repo } from "./helpers";

function maxDiff(a: PNG, b: PNG): number {
  expect([a.width, a.height]).toEqual([b.width, b.height]);
  let max = 0;
  for (let i = 0; i < a.width * a.height; i++)
    for (let c = 0; c < 3; c++)
      max = Math.max(max, Math.abs((a.data[i * 4 + c] ?? 0) - (b.data[i * 4 + c] ?? 0)));
  return max;
}

async function appImage(page: Page, query: string, build: "simd" | "plain"): Promise<PNG> {
  await page.goto(`./${query}`);
  await waitRendered(page);
  await expect(page.getByTestId("wasm-build")).toHaveAttribute("data-build", build);
  await expect(page.getByTestId("image")).toHaveAttribute("data-coarse", /^(done|skipped)$/);
  const canvas = page.getByTestId("image");
  return decodeDataUrl(await canvas.evaluate((c: HTMLCanvasElement) => c.toDataURL("image/png")));
}

test("the SIMD build renders the default lesson within 1 level of the plain build", async ({ page }) => {
  const plain = await appImage(page, "?simd=0", "plain");
  expect(page.url()).toContain("simd=0"); // the link keeps the choice
  const simd = await appImage(page, "", "simd");
  const d = maxDiff(plain, simd);
  console.log(`default lesson, plain vs SIMD: max channel difference ${d}`);
  expect(d).toBeLessThanOrEqual(1);
});

test("the SIMD build renders the bunny (BVH) within 1 level of the plain build", async ({ page }) => {
  await page.goto("./bench.html");
  await page.waitForFunction(
    () => (window as unknown as { rayTreeBench?: { ready: boolean } }).rayTreeBench?.ready,
  );
  const sceneJson = readFileSync(`${repo}/bench/bunny.json`, "utf8");
  const images: PNG[] = [];
  for (const simd of ["plain", "simd"] as const) {
    const r = await page.evaluate(
      (req) =>
        (
          window as unknown as {
            rayTreeBench: {
              run(q: unknown): Promise<{ build: string; image: string; runs: { rays: number }[] }>;
            };
          }
        ).rayTreeBench.run(req),
      { sceneJson, workers: 2, runs: 1, warmup: 0, simd, image: true },
    );
    expect(r.build).toBe(simd);
    expect(r.runs[0]?.rays).toBeGreaterThan(262144);
    images.push(decodeDataUrl(r.image));
  }
  const [plain, simd] = images as [PNG, PNG];
  const d = maxDiff(plain, simd);
  console.log(`bunny, plain vs SIMD: max channel difference ${d}`);
  expect(d).toBeLessThanOrEqual(1);
});
