import { expect, test, treeNodes, waitRendered, waitTree } from "./fixtures";
import {
  clickPixel,
  decodeDataUrl,
  glassSpherePixel,
  openSceneEditor,
  renderWithCli,
  repo,
  sceneInfo,
  sceneText,
  setSceneText,
} from "./helpers";

const DEFAULT_LESSON = "classroom";

test("the default lesson renders and matches the CLI's PNG", async ({ page }) => {
  await page.goto("./");
  await waitRendered(page);
  await expect(page.getByTestId("lesson-title")).not.toHaveText("Loading…");
  const info = await sceneInfo(page);
  const canvas = page.getByTestId("image");
  expect(await canvas.evaluate((c: HTMLCanvasElement) => [c.width, c.height])).toEqual([
    info.camera.width,
    info.camera.height,
  ]);
  const stats = page.getByTestId("render-stats");
  await expect(stats).toContainText("rays/s");
  const web = decodeDataUrl(await canvas.evaluate((c: HTMLCanvasElement) => c.toDataURL("image/png")));
  const cli = renderWithCli(
    `${repo}/lessons/${DEFAULT_LESSON}/scene.json`,
    `${repo}/test-results/cli-${DEFAULT_LESSON}.png`,
  );
  expect([web.width, web.height]).toEqual([cli.width, cli.height]);
  let close = 0;
  let maxDiff = 0;
  const n = web.width * web.height;
  for (let i = 0; i < n; i++) {
    let ok = true;
    for (let ch = 0; ch < 3; ch++) {
      const d = Math.abs((web.data[i * 4 + ch] ?? 0) - (cli.data[i * 4 + ch] ?? 0));
      maxDiff = Math.max(maxDiff, d);
      if (d > 1) ok = false;
    }
    if (ok) close++;
  }
  console.log(`canvas vs CLI: ${close}/${n} pixels within 1 level, max channel difference ${maxDiff}`);
  expect(close / n).toBeGreaterThanOrEqual(0.999);
  // Not a trivially blank image: the CLI image has many distinct colours.
  const colours = new Set<number>();
  for (let i = 0; i < n; i += 97)
    colours.add(
      ((cli.data[i * 4] ?? 0) << 16) | ((cli.data[i * 4 + 1] ?? 0) << 8) | (cli.data[i * 4 + 2] ?? 0),
    );
  expect(colours.size).toBeGreaterThan(50);
});

test("a click on the glass sphere shows entering and leaving transmitted rays and shadow rays", async ({
  page,
}) => {
  await page.goto("./");
  await waitRendered(page);
  const info = await sceneInfo(page);
  const { pixel, object } = glassSpherePixel(info, DEFAULT_LESSON);
  await clickPixel(page, pixel[0], pixel[1]);
  await waitTree(page, pixel);
  await expect(page.getByTestId("selected-pixel")).toHaveText(`${pixel[0]},${pixel[1]}`);
  const nodes = await treeNodes(page);
  const byId = new Map(nodes.map((n) => [n.id, n]));
  const parentOf = (id: string) => byId.get(id.split(".").slice(0, -1).join("."));
  // The primary ray hits the glass sphere from outside: entering.
  expect(nodes[0]).toMatchObject({ kind: "primary", depth: 0, entering: "true" });
  // The transmitted ray that entered the glass (its parent's hit is entering) crosses it and hits the
  // sphere again from inside (leaving); under it, a transmitted ray continues out of the glass.
  const inside = nodes.find(
    (n) =>
      n.kind === "transmitted" &&
      n.pruned === null &&
      parentOf(n.id)?.entering === "true" &&
      n.entering === "false",
  );
  expect(inside, "a transmitted ray entering the glass whose hit is leaving").toBeDefined();
  const out = nodes.find((n) => n.kind === "transmitted" && parentOf(n.id) === inside);
  expect(out, "under it, the transmitted ray leaving the glass").toBeDefined();
  const tree = await page.evaluate(() =>
    (
      window as unknown as {
        rayTreeLab: {
          tree(): { hit: { object: number }; children: { kind: string; hit: { object: number } }[] };
        };
      }
    ).rayTreeLab.tree(),
  );
  expect(tree.hit.object).toBe(object);
  expect(tree.children.find((c) => c.kind === "transmitted")?.hit.object).toBe(object);
  expect(nodes.filter((n) => n.kind === "shadow").length).toBeGreaterThan(0);
  // every node whose ray hit something carries data-entering
  const withHit = await page.evaluate(() => {
    const t = (window as unknown as { rayTreeLab: { tree(): unknown } }).rayTreeLab.tree() as {
      hit: unknown;
      children: unknown[];
    };
    const out: boolean[] = [];
    const walk = (n: { hit: unknown; children: unknown[] }) => {
      out.push(n.hit !== null);
      for (const c of n.children) walk(c as { hit: unknown; children: unknown[] });
    };
    walk(t);
    return out;
  });
  expect(nodes.map((n) => n.entering !== null)).toEqual(withHit);
});

test("a click on the background gives a single primary node that misses", async ({ page }) => {
  await page.goto("./");
  await waitRendered(page);
  const info = await sceneInfo(page);
  // The top row's centre looks above the horizon in every lesson camera we ship; confirm via the tree.
  const pixel: [number, number] = [Math.floor(info.camera.width / 2), 1];
  await clickPixel(page, pixel[0], pixel[1]);
  await waitTree(page, pixel);
  const nodes = await treeNodes(page);
  expect(nodes).toEqual([
    { kind: "primary", depth: 0, entering: null, pruned: null, blocked: null, id: "0" },
  ]);
  const hit = await page.evaluate(
    () => (window as unknown as { rayTreeLab: { tree(): { hit: unknown } } }).rayTreeLab.tree().hit,
  );
  expect(hit).toBeNull();
});

test("max_depth 0 leaves only pruned reflected/transmitted nodes; shadows off removes shadow rays", async ({
  page,
}) => {
  await page.goto("./");
  await waitRendered(page);
  const info = await sceneInfo(page);
  const { pixel } = glassSpherePixel(info, DEFAULT_LESSON);
  await clickPixel(page, pixel[0], pixel[1]);
  await waitTree(page, pixel);
  expect((await treeNodes(page)).some((n) => n.kind === "transmitted" && n.pruned === null)).toBe(true);

  await page.getByTestId("max-depth").fill("0");
  await page.getByTestId("max-depth").press("Enter");
  await waitTree(page, pixel, '"max_depth":0');
  await waitRendered(page);
  await expect(page).toHaveURL(/max_depth=0/);
  const shallow = await treeNodes(page);
  const secondary = shallow.filter((n) => n.kind === "reflected" || n.kind === "transmitted");
  expect(secondary.length).toBeGreaterThan(0);
  for (const n of secondary) expect(n.pruned).toBe("max_depth");
  await expect(page.getByTestId("ray-tree")).toContainText("max depth");

  await page.getByTestId("max-depth").fill("5");
  await page.getByTestId("max-depth").press("Enter");
  await page.getByTestId("term-shadows").uncheck();
  await waitTree(page, pixel, '"shadows":false');
  await waitRendered(page);
  await expect(page).toHaveURL(/shadows=off/);
  const noShadows = await treeNodes(page);
  expect(noShadows.length).toBeGreaterThan(1);
  expect(noShadows.filter((n) => n.kind === "shadow")).toEqual([]);
});

test("a link with pixel= reopens the same tree and settings", async ({ page, context }) => {
  await page.goto("./");
  await waitRendered(page);
  const info = await sceneInfo(page);
  const { pixel } = glassSpherePixel(info, DEFAULT_LESSON);
  await page.getByTestId("epsilon").fill("0.001");
  await page.getByTestId("epsilon").press("Enter");
  await page.getByTestId("offset").selectOption("fixed");
  await clickPixel(page, pixel[0], pixel[1]);
  await waitTree(page, pixel, '"offset":"fixed"');
  const first = await treeNodes(page);
  const firstRgb = await page.evaluate(
    () => (window as unknown as { rayTreeLab: { tree(): { rgb8: number[] } } }).rayTreeLab.tree().rgb8,
  );
  const url = page.url();
  expect(url).toContain(`pixel=${pixel[0]},${pixel[1]}`);
  expect(url).toContain("lesson=");

  const again = await context.newPage();
  await again.goto(url);
  await waitTree(again, pixel, '"offset":"fixed"');
  await expect(again.getByTestId("selected-pixel")).toHaveText(`${pixel[0]},${pixel[1]}`);
  await expect(again.getByTestId("epsilon")).toHaveValue("0.001");
  expect(await treeNodes(again)).toEqual(first);
  const rgb = await again.evaluate(
    () => (window as unknown as { rayTreeLab: { tree(): { rgb8: number[] } } }).rayTreeLab.tree().rgb8,
  );
  expect(rgb).toEqual(firstRgb);
  await waitRendered(again);
  await again.close();
});

test("an invalid scene shows its errors in the page", async ({ page }) => {
  await page.goto("./");
  await waitRendered(page);
  await openSceneEditor(page);
  const scene = JSON.parse(await sceneText(page));
  scene.objects[0].radius = -1;
  await setSceneText(page, JSON.stringify(scene, null, 2));
  await page.getByTestId("scene-apply").click();
  const errors = page.getByTestId("scene-errors");
  await expect(errors).toBeVisible();
  await expect(errors).toContainText("radius");
  await expect(errors).toHaveAttribute("data-state", "error");
  // (issue 5) a bad scene never blanks the view: the last good render stays
  await expect(page.getByTestId("image")).toHaveAttribute("data-render-state", "done");

  // a JSON syntax error shows where it is
  await setSceneText(page, '{ "camera": { "eye": [0, 0, 5], }');
  await page.getByTestId("scene-apply").click();
  await expect(errors).toContainText("line");
  await expect(page.getByTestId("image")).toHaveAttribute("data-render-state", "done");

  // and resetting brings the lesson back
  await page.getByRole("button", { name: "Reset to the lesson's scene" }).click();
  await waitRendered(page);
  await expect(errors).toBeHidden();
});

test("keyboard: arrow keys move the pixel, the tree is navigable, inspection view orbits", async ({
  page,
}) => {
  await page.goto("./");
  await waitRendered(page);
  const info = await sceneInfo(page);
  const { pixel } = glassSpherePixel(info, DEFAULT_LESSON);
  await clickPixel(page, pixel[0], pixel[1]);
  await waitTree(page, pixel);
  await page.getByTestId("image").press("ArrowRight");
  await waitTree(page, [pixel[0] + 1, pixel[1]]);
  await page.keyboard.press("Shift+ArrowDown");
  await waitTree(page, [pixel[0] + 1, pixel[1] + 10]);

  // The tree may sit below the image (layout.css): focusing it scrolls the page, and a mouse left
  // over the image or a row would then hover whatever comes under it. Park it in the page's margin.
  await page.mouse.move(1, 1);
  const root = page.locator("[data-testid=ray-node][data-node-id='0']");
  await root.focus();
  await page.keyboard.press("ArrowDown");
  await expect(page.locator("[data-testid=ray-node][data-node-id='0.0']")).toBeFocused();
  await expect(page.locator("[data-testid=ray-node][data-node-id='0.0']")).toHaveClass(/hl/);
  await page.keyboard.press("ArrowLeft");
  await expect(root).toBeFocused();
  await page.keyboard.press("ArrowLeft");
  await expect(root).toHaveAttribute("aria-expanded", "false");
  await page.keyboard.press("ArrowRight");
  await expect(root).toHaveAttribute("aria-expanded", "true");

  const inspect = page.getByTestId("inspect");
  // the inspection view may sit below the fold (layout.css): bring it on screen before dragging
  await inspect.scrollIntoViewIfNeeded();
  const box = await inspect.boundingBox();
  if (!box) throw new Error("no inspection canvas");
  await page.mouse.move(box.x + box.width / 2, box.y + box.height / 2);
  await page.mouse.down();
  await page.mouse.move(box.x + box.width / 2 + 60, box.y + box.height / 2 + 20, { steps: 5 });
  await page.mouse.up();
  await expect(page).toHaveURL(/orbit=/);
  await expect(page.locator("#inspect-stack")).toHaveAttribute("data-coarse", "false");
  await expect(page.locator("#inspect-stack")).toHaveAttribute("data-render-state", "done");
  await page.locator("#inspect-stack").press("ArrowLeft");
  await expect(page.locator("#inspect-stack")).toHaveAttribute("data-render-state", "done");
});

test("every lesson loads and renders", async ({ page }) => {
  await page.goto("./");
  await waitRendered(page);
  const ids = await page
    .getByTestId("lesson-select")
    .locator("option")
    .evaluateAll((os) => os.map((o) => (o as HTMLOptionElement).value));
  expect(ids.length).toBeGreaterThan(0);
  for (const id of ids) {
    await page.goto(`./?lesson=${id}`);
    await waitRendered(page);
    await expect(page.getByTestId("scene-errors")).not.toHaveAttribute("data-state", "error");
  }
});

test("screenshot of the inspected state (artifact)", async ({ page }) => {
  await page.goto("./");
  await waitRendered(page);
  const info = await sceneInfo(page);
  const { pixel } = glassSpherePixel(info, DEFAULT_LESSON);
  await clickPixel(page, pixel[0], pixel[1]);
  await waitTree(page, pixel);
  await expect(page.locator("#inspect-stack")).toHaveAttribute("data-render-state", "done");
  // highlight the transmitted ray in both views
  const t = page.locator("[data-testid=ray-node][data-kind=transmitted]").first();
  await t.locator(".node-row").first().hover();
  await expect(t).toHaveClass(/hl/);
  await page.screenshot({ path: "test-results/inspected.png", fullPage: true });
});
