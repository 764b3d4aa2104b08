// The whole-image views (issue 14): each map renders for a lesson, its legend's range and its
// pixels equal the CLI's `--aov-json` / `--aov` output, the hover readout shows the pixel's figures,
// a link with view= reopens it, and embed mode shows a view.
import { execFileSync } from "node:child_process";
import { mkdirSync, readFileSync } from "node:fs";
import { PNG } from "pngjs";
import { expect, test, waitRendered } from "./fixtures";
import { ensureCli, expectLayerOverImage, repo } from "./helpers";

const LESSON = "total-internal-reflection";
const MAPS = ["rays", "depth", "nodes", "stop", "shadow", "selfhit"] as const;

interface AovJson {
  width: number;
  height: number;
  rays: number[];
  depth: number[];
  nodes: number[];
  stop: string[][];
  histogram: Record<string, { min: number; max: number }>;
  stop_classes: Record<string, number>;
}

/** The CLI's `--aov-json` of a lesson (and its `--aov MAP` PNG when `map` is given). */
function cliAov(
  lesson: string,
  map: string | null,
  extra: string[] = [],
): { json: AovJson; png: PNG | null } {
  const dir = `${repo}/test-results/aov`;
  mkdirSync(dir, { recursive: true });
  const json = `${dir}/${lesson}-${map ?? "image"}.json`;
  const out = `${dir}/${lesson}-${map ?? "image"}.png`;
  const args = ["render", `${repo}/lessons/${lesson}/scene.json`, "-o", out, "--aov-json", json, ...extra];
  if (map) args.push("--aov", map);
  execFileSync(ensureCli(), args, { stdio: "pipe" });
  return {
    json: JSON.parse(readFileSync(json, "utf8")) as AovJson,
    png: map ? PNG.sync.read(readFileSync(out)) : null,
  };
}

async function waitView(page: import("@playwright/test").Page, view: string): Promise<void> {
  const panel = page.getByTestId("views-panel");
  await expect(panel).toHaveAttribute("data-view", view);
  await expect(panel).toHaveAttribute("data-state", "done", { timeout: 60_000 });
}

test("each view renders for a lesson; its legend's range and its pixels equal the CLI's --aov output", async ({
  page,
}) => {
  // Six maps, each with a CLI render and a statistics render in the page.
  test.setTimeout(300_000);
  await page.goto(`./?lesson=${LESSON}`);
  await waitRendered(page);
  const select = page.getByTestId("view-select");
  expect(
    await select.locator("option").evaluateAll((os) => os.map((o) => (o as HTMLOptionElement).value)),
  ).toEqual(["colour", ...MAPS]);
  for (const map of MAPS) {
    const { json, png } = cliAov(LESSON, map);
    await select.selectOption(map);
    await waitView(page, map);
    const legend = page.getByTestId("view-legend");
    await expect(legend).toHaveAttribute("data-min", String(json.histogram[map]?.min));
    await expect(legend).toHaveAttribute("data-max", String(json.histogram[map]?.max));
    expect(page.url()).toContain(`view=${map}`);
    // The map layer is the CLI's PNG, pixel for pixel.
    const layer = await page
      .getByTestId("view-layer")
      .evaluate((c: HTMLCanvasElement) => [
        c.width,
        c.height,
        Array.from(c.getContext("2d")?.getImageData(0, 0, c.width, c.height).data ?? []),
      ]);
    const [w, h, data] = layer as [number, number, number[]];
    expect([w, h]).toEqual([json.width, json.height]);
    let differ = 0;
    for (let i = 0; i < w * h * 4; i++) if (Math.abs((data[i] ?? 0) - (png?.data[i] ?? 0)) > 0) differ++;
    expect(differ, `${map}: map pixels that differ from raytree --aov ${map}`).toBe(0);
    if (map === "stop") {
      for (const [c, n] of Object.entries(json.stop_classes))
        await expect(legend.locator(`[data-class=${c}]`)).toHaveAttribute("data-count", String(n));
    }
    // The histogram covers every pixel.
    const binned = await page
      .locator("[data-testid=view-histogram] [data-count]")
      .evaluateAll((bs) => bs.reduce((a, b) => a + Number(b.getAttribute("data-count")), 0));
    expect(binned).toBe(w * h);
  }
  // The totals are the CLI's.
  const { json } = cliAov(LESSON, null);
  const rays = json.rays.reduce((a, b) => a + b, 0);
  await expect(page.getByTestId("view-totals")).toHaveAttribute("data-rays", String(rays));
});

test("hovering shows the pixel's figures, a click selects its tree, and view= reopens the map", async ({
  page,
}) => {
  const { json } = cliAov(LESSON, null);
  await page.goto(`./?lesson=${LESSON}&view=depth`);
  await waitRendered(page);
  await waitView(page, "depth");
  await expect(page.getByTestId("view-select")).toHaveValue("depth");
  const canvas = page.getByTestId("image");
  const box = await canvas.boundingBox();
  if (!box) throw new Error("no image box");
  const [x, y] = [Math.floor(json.width / 2), Math.floor(json.height / 2)];
  const at = {
    x: box.x + ((x + 0.5) / json.width) * box.width,
    y: box.y + ((y + 0.5) / json.height) * box.height,
  };
  await page.mouse.move(at.x, at.y);
  const hover = page.getByTestId("view-hover");
  await expect(hover).toHaveAttribute("data-pixel", `${x},${y}`);
  const k = y * json.width + x;
  await expect(hover).toContainText(`${json.rays[k]} rays`);
  await expect(hover).toContainText(`depth ${json.depth[k]}`);
  await expect(hover).toContainText(`${json.nodes[k]} nodes`);
  await page.mouse.click(at.x, at.y);
  await expect(page.getByTestId("ray-tree")).toHaveAttribute("data-pixel", `${x},${y}`);
  await expect(page.getByTestId("ray-tree")).toHaveAttribute("data-tree-state", "ready");
  const nodes = await page.locator("[data-testid=ray-tree] [data-testid=ray-node]").count();
  expect(nodes).toBe(json.nodes[k]);
  // Back to the colour image: the layer goes.
  await page.getByTestId("view-select").selectOption("colour");
  await expect(page.getByTestId("view-layer")).toBeHidden();
  expect(page.url()).not.toContain("view=");
});

test("embed mode shows a view with its legend", async ({ page }) => {
  const { json } = cliAov(LESSON, null);
  await page.goto(`./embed.html?lesson=${LESSON}&view=rays`);
  await waitRendered(page);
  const legend = page.getByTestId("view-legend");
  await expect(legend).toHaveAttribute("data-min", String(json.histogram.rays?.min));
  await expect(legend).toHaveAttribute("data-max", String(json.histogram.rays?.max));
  await expectLayerOverImage(page, "view-layer");
  expect(page.url()).toContain("view=rays");
});

test("the tree shows each ray's contribution, sorts by it and hides rays below a share", async ({ page }) => {
  await page.goto("./?lesson=total-internal-reflection");
  await waitRendered(page);
  await expect(page.getByTestId("ray-tree")).toHaveAttribute("data-tree-state", "ready");
  const nodes = page.locator("[data-testid=ray-tree] [data-testid=ray-node]");
  const shares = await nodes.evaluateAll((els) => els.map((e) => e.getAttribute("data-contribution")));
  expect(shares.length).toBeGreaterThan(3);
  expect(shares.every((s) => s !== null && Number(s) >= 0)).toBe(true);
  expect(Number(shares[0])).toBeCloseTo(1, 9);
  // Sorting: each node's children in decreasing contribution.
  await page.getByTestId("tree-sort-contribution").check();
  const sorted = await page.locator("[data-testid=ray-tree] ul[role=group]").evaluateAll((uls) =>
    uls.every((ul) => {
      const v = [...ul.children].map((li) => Number(li.getAttribute("data-contribution")));
      return v.every((x, i) => i === 0 || (v[i - 1] ?? 0) >= x);
    }),
  );
  expect(sorted).toBe(true);
  // Hiding below 10 %: exactly the rays whose subtree stays below it are hidden.
  await page.getByTestId("tree-hide-below").fill("10");
  const hidden = await nodes.evaluateAll((els) =>
    els.map((e) => {
      const sub = [e, ...e.querySelectorAll("[data-testid=ray-node]")].map((x) =>
        Number(x.getAttribute("data-contribution")),
      );
      return [(e as HTMLElement).hidden, e.getAttribute("data-node-id") !== "0" && Math.max(...sub) < 0.1];
    }),
  );
  expect(hidden.some(([h]) => h)).toBe(true);
  for (const [h, want] of hidden) expect(h).toBe(want);
});

test("the lessons' links to the views open them", async ({ page }) => {
  test.setTimeout(240_000);
  const links: string[] = [];
  for (const id of ["stopping", "optimizations", "epsilon", "transmission", "total-internal-reflection"]) {
    const md = readFileSync(`${repo}/lessons/${id}/lesson.md`, "utf8");
    for (const m of md.matchAll(/\]\((\?lesson=[^)\s]+)\)/g)) if (m[1]) links.push(m[1]);
  }
  expect(links.length).toBeGreaterThanOrEqual(10);
  for (const link of links) {
    await page.goto(`./${link}`);
    await waitRendered(page);
    const q = new URLSearchParams(link.slice(1));
    const view = q.get("view");
    if (view && view !== "colour") await waitView(page, view);
    if (q.get("ab")) {
      await expect(page.getByTestId("ab-panel"), link).toHaveAttribute("data-state", "done", {
        timeout: 60_000,
      });
      await expect(page.getByTestId("ab-diff-count")).toHaveText(/^\d+$/);
    }
  }
});
