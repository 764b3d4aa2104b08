// Measurements (printed, and written to test-results/measurements.json; nothing is asserted on time):
// full render of the default lesson with 1 and with 2 workers, and click → tree drawn.
import { writeFileSync } from "node:fs";
import { test, waitRendered } from "./fixtures";
import { glassSpherePixel, repo, sceneInfo } from "./helpers";

const RUNS = 3;

test("measure render and click times", async ({ page }) => {
  test.setTimeout(180_000);
  const results: Record<string, unknown> = {};
  for (const workers of [1, 2]) {
    const times: number[] = [];
    let rays = 0;
    for (let i = 0; i < RUNS; i++) {
      await page.goto(`./?workers=${workers}`);
      await waitRendered(page);
      const stats = page.getByTestId("render-stats");
      times.push(Number(await stats.getAttribute("data-ms")));
      rays = Number(await stats.getAttribute("data-rays"));
    }
    // Warm re-renders in the same page (wasm compiled and tiered up): re-apply the same max_depth.
    const warm: number[] = [];
    for (let i = 0; i < RUNS; i++) {
      // let the inspection view (rendered after the image) finish first, so it does not compete
      await page.waitForFunction(
        () => document.getElementById("inspect-stack")?.getAttribute("data-render-state") === "done",
      );
      const before = await page.getByTestId("render-stats").getAttribute("data-ms");
      await page.getByTestId("max-depth").dispatchEvent("change");
      await page.waitForFunction((b) => {
        const img = document.querySelector("[data-testid=image]");
        const st = document.querySelector<HTMLElement>("[data-testid=render-stats]");
        return img?.getAttribute("data-render-state") === "done" && st?.dataset.ms !== b;
      }, before);
      warm.push(Number(await page.getByTestId("render-stats").getAttribute("data-ms")));
    }
    results[`render_${workers}_worker_warm_ms`] = warm.map((t) => Math.round(t));
    console.log(`warm re-render, ${workers} worker(s): ${warm.map((t) => t.toFixed(0)).join(", ")} ms`);
    const best = Math.min(...times, ...warm);
    results[`render_${workers}_worker_ms`] = times.map((t) => Math.round(t));
    results[`render_${workers}_worker_mrays_per_s`] = Number((rays / (best / 1000) / 1e6).toFixed(2));
    console.log(
      `full render, ${workers} worker(s): ${times.map((t) => t.toFixed(0)).join(", ")} ms (${rays} rays)`,
    );
  }

  await page.goto("./");
  await waitRendered(page);
  const info = await sceneInfo(page);
  const { pixel } = glassSpherePixel(info, "classroom");
  const clicks: number[] = [];
  for (let i = 0; i < 5; i++) {
    const x = pixel[0] + i; // a different pixel each time, so the tree really changes
    const ms = await page.evaluate(
      ([px, py]) =>
        new Promise<number>((resolve) => {
          const canvas = document.querySelector<HTMLCanvasElement>("[data-testid=image]");
          const tree = document.querySelector<HTMLElement>("[data-testid=ray-tree]");
          if (!canvas || !tree) throw new Error("missing elements");
          const r = canvas.getBoundingClientRect();
          const cx = r.left + ((px + 0.5) * r.width) / canvas.width;
          const cy = r.top + ((py + 0.5) * r.height) / canvas.height;
          const t0 = performance.now();
          const obs = new MutationObserver(() => {
            if (tree.dataset.treeState === "ready" && tree.dataset.pixel === `${px},${py}`) {
              obs.disconnect();
              // the overlay is drawn synchronously with the tree; wait for the frame that shows it
              requestAnimationFrame(() => resolve(performance.now() - t0));
            }
          });
          obs.observe(tree, { attributes: true });
          canvas.parentElement?.dispatchEvent(
            new PointerEvent("pointerdown", { clientX: cx, clientY: cy, bubbles: true, pointerId: 1 }),
          );
        }),
      [x, pixel[1]] as [number, number],
    );
    clicks.push(ms);
  }
  results.click_to_tree_drawn_ms = clicks.map((c) => Number(c.toFixed(1)));
  console.log(`click → tree drawn: ${clicks.map((c) => c.toFixed(1)).join(", ")} ms`);
  console.log(`MEASUREMENTS ${JSON.stringify(results)}`);
  writeFileSync(`${repo}/test-results/measurements.json`, `${JSON.stringify(results, null, 2)}\n`);
});
