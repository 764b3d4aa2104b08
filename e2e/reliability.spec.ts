// The page survives what the tracer cannot: a scene whose every pixel runs for ever, and then
// another scene in the same tab, without a reload.
import { expect, test, waitRendered } from "./fixtures";
import { openSceneEditor, sceneEditorContent, sceneText, setSceneText } from "./helpers";

/**
 * A closed mirror box around a sphere that both reflects and transmits everything (specular 1,
 * transmission 1, ior 1): every hit on the sphere casts two children of full weight, the box lets
 * none escape, so without a ray budget each pixel's tree grows as 2^depth up to max_depth 64 (the
 * native CLI needed 1.5 s for one pixel at depth 28; at 64 it never finished). With the budget a
 * pixel stops at 5,000 rays, and the whole image still takes minutes in wasm.
 */
const RUNAWAY_SCENE = {
  camera: { eye: [0, 0, 2.5], target: [0, 0, 0], up: [0, 1, 0], fov_y_deg: 60, width: 256, height: 256 },
  materials: {
    mirror: { specular: 1 },
    split: { specular: 1, transmission: 1, ior: 1 },
  },
  objects: [
    { type: "box", min: [-3, -3, -3], max: [3, 3, 3], material: "mirror" },
    { type: "sphere", center: [0, 0, 0], radius: 1.5, material: "split" },
  ],
  render: { max_depth: 64, min_contribution: 0 },
};

test("a runaway scene does not stop the tab: the default lesson renders right after it", async ({ page }) => {
  // A lesson without settings overrides (they would cap max_depth), and not the default one (the
  // edit is kept per lesson, and the default lesson must come back as itself).
  await page.goto("./?lesson=five-terms");
  await waitRendered(page);
  const image = page.getByTestId("image");
  await setSceneText(page, JSON.stringify(RUNAWAY_SCENE, null, 2));
  await expect(page.getByTestId("editor-status")).toHaveAttribute("data-state", "valid");
  await expect(page.getByTestId("lesson-title")).toContainText("edited scene");
  await expect(image).toHaveAttribute("data-render-state", "rendering");
  // The selected pixel's tree arrives, bounded by the core's ray budget (render.max_rays_per_pixel,
  // 5,000 by default): its branches past the budget are `ray_budget` stubs, labelled and explained.
  const tree = page.getByTestId("ray-tree");
  await expect(tree).toHaveAttribute("data-tree-state", "ready", { timeout: 40_000 });
  const stubs = tree.locator("[data-testid=ray-node][data-pruned=ray_budget]");
  expect(await stubs.count()).toBeGreaterThan(0);
  await expect(stubs.first().locator(".node-row").first()).toContainText("ray budget spent (5,000 rays)");
  await expect(page.locator("#tree-status")).toContainText("5000 rays cast");
  // A tree this large opens partly collapsed (a few hundred rows), and says so.
  await expect(tree).toHaveAttribute("data-collapsed-from", /^\d+$/);
  await expect(page.locator("#tree-status")).toContainText("start collapsed (open one to see below it");
  expect(await tree.locator("[data-testid=ray-node] > .node-row:visible").count()).toBeLessThanOrEqual(300);
  console.log(`the runaway pixel's tree: ${await page.locator("#tree-status").textContent()}`);
  // The image really runs away: still rendering.
  await expect(image).toHaveAttribute("data-render-state", "rendering");

  const t0 = Date.now();
  await page.getByTestId("lesson-select").selectOption("classroom");
  await expect(page.getByTestId("lesson-title")).not.toContainText("edited scene");
  await waitRendered(page);
  const renderedMs = Date.now() - t0;
  // The lesson's pixel is traced on the inspection worker too.
  await expect(tree).toHaveAttribute("data-tree-state", "ready");
  const treeMs = Date.now() - t0;
  console.log(`runaway scene → default lesson: rendered after ${renderedMs} ms, its tree after ${treeMs} ms`);
  expect(renderedMs).toBeLessThan(15_000);
  await expect(page.getByTestId("scene-errors")).not.toHaveAttribute("data-state", "error");
});

test("the editor checks the scene in a worker and refuses files over its limits before reading them", async ({
  page,
}) => {
  await page.goto("./?lesson=five-terms");
  await waitRendered(page);
  await openSceneEditor(page);
  const status = page.getByTestId("editor-status");
  const scene = JSON.parse(await sceneText(page));
  scene.background = [0.5, 0.1, 0.1];
  await setSceneText(page, JSON.stringify(scene, null, 2));
  await expect(status).toHaveAttribute("data-state", "valid");
  // validate() ran off the page's thread, in the validation worker.
  expect(page.workers().some((w) => /validateWorker/.test(w.url()))).toBe(true);
  const before = await sceneText(page);

  await page.getByTestId("scene-open-file").setInputFiles({
    name: "huge.scene.json",
    mimeType: "application/json",
    buffer: Buffer.alloc(8 * 1024 * 1024 + 1, " "),
  });
  await expect(status).toHaveText("Could not open huge.scene.json:");
  await expect(page.getByTestId("editor-errors")).toContainText(
    "huge.scene.json is 8 MB; scene files of up to 8 MB can be opened.",
  );
  expect(await sceneText(page)).toBe(before);

  const faces = "f 1 2 3\n".repeat(100_001);
  await page.getByTestId("obj-file").setInputFiles({
    name: "dense.obj",
    mimeType: "text/plain",
    buffer: Buffer.from(`v 0 0 0\nv 1 0 0\nv 0 1 0\n${faces}`),
  });
  await expect(status).toHaveText("Could not import dense.obj:");
  await expect(page.getByTestId("editor-errors")).toContainText(
    "dense.obj has more than 100,000 triangles; meshes of up to that many can be imported.",
  );
  expect(await sceneText(page)).toBe(before);
  await expect(page.getByTestId("image")).toHaveAttribute("data-render-state", "done");
});

/** Records CSP violations: the page's own events, and console reports from the page and its workers. */
async function watchCsp(page: import("@playwright/test").Page): Promise<() => Promise<string[]>> {
  const reports: string[] = [];
  const fromConsole = (where: string) => (msg: import("@playwright/test").ConsoleMessage) => {
    if (/Content.Security.Policy|Refused to/i.test(msg.text())) reports.push(`${where}: ${msg.text()}`);
  };
  page.on("console", fromConsole("page console"));
  page.on("worker", (w) => w.on("console", fromConsole(`worker ${w.url()}`)));
  await page.addInitScript(() => {
    const seen: string[] = [];
    (window as unknown as { cspViolations: string[] }).cspViolations = seen;
    document.addEventListener("securitypolicyviolation", (e) =>
      seen.push(
        `${e.effectiveDirective} blocked ${e.blockedURI || "inline"} (${e.sourceFile}:${e.lineNumber})`,
      ),
    );
  });
  return async () => [
    ...reports,
    ...(await page.evaluate(() => (window as unknown as { cspViolations: string[] }).cspViolations)),
  ];
}

test("every page runs under its Content-Security-Policy without a violation", async ({ page }) => {
  const violations = await watchCsp(page);
  const policies = new Set<string>();
  page.on("response", (r) => {
    const p = r.headers()["content-security-policy"];
    if (p && /\.(html|js)$/.test(new URL(r.url()).pathname)) policies.add(p);
  });

  // The app: the lesson text (marked, KaTeX, DOMPurify), the image, the tree, the stepper's
  // formulas, the inspection view, the editor's validation worker.
  await page.goto("./");
  await waitRendered(page);
  await expect(page.getByTestId("lesson-body").locator(".katex").first()).toBeVisible();
  await expect(page.getByTestId("ray-tree")).toHaveAttribute("data-tree-state", "ready");
  await expect(page.locator("#inspect-stack")).toHaveAttribute("data-render-state", "done");
  await openSceneEditor(page);
  await sceneEditorContent(page).press("ControlOrMeta+End");
  await page.keyboard.type(" ");
  await expect(page.getByTestId("editor-status")).toHaveAttribute("data-state", "valid");
  // The epsilon lab's workers and its highlight layer.
  await page.goto("./?lab=epsilon&preset=acne&highlight=1&offset=none");
  await waitRendered(page);
  await expect(page.locator("#self-hit-count")).toHaveAttribute("data-state", "done");
  expect(await violations()).toEqual([]);

  await page.goto("./embed.html?lesson=classroom");
  await waitRendered(page);
  expect(await violations()).toEqual([]);

  await page.goto("./bench.html?workers=1&runs=1");
  await expect(page.getByTestId("bench-result")).toContainText("ms", { timeout: 60_000 });
  expect(await violations()).toEqual([]);

  // The policy is in force: an inline script is refused (on a page of its own, since the refusal is
  // logged as a console error, which fails a test's own page).
  const control = await page.context().newPage();
  await control.goto("./bench.html");
  const ran = await control.evaluate(async () => {
    const refused = new Promise<string>((resolve) =>
      document.addEventListener("securitypolicyviolation", (e) => resolve(e.effectiveDirective)),
    );
    const s = document.createElement("script");
    s.textContent = "window.inlineRan = true";
    document.head.append(s);
    return { ran: (window as unknown as { inlineRan?: boolean }).inlineRan === true, refused: await refused };
  });
  expect(ran).toEqual({ ran: false, refused: "script-src-elem" });
  await control.close();
  // The server sent the same policy with the pages and the workers' scripts.
  expect(policies.size).toBe(1);
  expect([...policies][0]).toContain("'wasm-unsafe-eval'");
});
