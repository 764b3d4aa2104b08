// One image on every platform (ARCHITECTURE.md invariant 9): the plain and SIMD wasm builds render
// what the native CLI renders, pixel for pixel — every lesson in the app (?simd=0 forces plain; by
// default Chromium picks SIMD), and the bunny mesh scene (a BVH over 3,674 triangles, triangle
// packs in the SIMD build) on the bench page with both builds.
import { existsSync, readdirSync, readFileSync } from "node:fs";
import { join } from "node:path";
import type { Page } from "@playwright/test";
import type { PNG } from "pngjs";
import { expect, test, waitRendered } from "./fixtures";
import { decodeDataUrl, renderWithCli, repo } from "./helpers";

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

test("the SIMD build renders the default lesson as the plain build does, pixel for pixel", async ({
  page,
}) => {
  const plain = await appImage(page, "?simd=0", "plain");
  expect(page.url()).toContain("simd=0"); // the link keeps the choice
  const simd = await appImage(page, "", "simd");
  const d = maxDiff(plain, simd);
  console.log(`default lesson, plain vs SIMD: max channel difference ${d}`);
  expect(d).toBe(0);
});

const lessons = readdirSync(join(repo, "lessons")).filter((id) =>
  existsSync(join(repo, "lessons", id, "scene.json")),
);

test("every lesson's image in the page (SIMD build) is the native CLI's, pixel for pixel", async ({
  page,
}) => {
  test.setTimeout(180_000);
  expect(lessons.length).toBeGreaterThan(5);
  for (const id of lessons) {
    const cli = renderWithCli(
      join(repo, "lessons", id, "scene.json"),
      join(repo, "test-results", `cli-${id}.png`),
    );
    const web = await appImage(page, `?lesson=${id}`, "simd");
    const d = maxDiff(cli, web);
    console.log(`${id}: max channel difference from the CLI's image ${d}`);
    expect(d, id).toBe(0);
  }
});

test("both wasm builds render the bunny (BVH) as the native CLI does, pixel for pixel", async ({ page }) => {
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
  expect(d).toBe(0);
  const cli = renderWithCli(`${repo}/bench/bunny.json`, `${repo}/test-results/cli-bunny.png`);
  expect(maxDiff(cli, simd)).toBe(0);
});
