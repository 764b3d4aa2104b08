// Scenes that travel (issue 12): an edited scene in the link itself (#scene=), opened in a fresh
// browser; the same scene in an embed iframe on another origin; ?scene=URL from a second origin that
// allows it (CORS), and clear errors when it refuses, 404s or serves invalid JSON; untrusted
// fragments (a deflate bomb, garbage, markup in names) refused or neutralised; an over-long link
// falls back to downloading the scene file.
import { readFileSync } from "node:fs";
import { createServer, type Server } from "node:http";
import { join } from "node:path";
import { deflateRawSync } from "node:zlib";
import type { Frame, Page } from "@playwright/test";
import { expect, test, waitRendered, waitTree } from "./fixtures";
import { b64url, copyEmbedCode, freshPage, openSceneEditor, repo, sceneText, setSceneText } from "./helpers";

/** The second origin: another port on this machine (PW_PORT + 1 unless PW_PORT2 says). */
const OTHER_PORT = Number(process.env.PW_PORT2 ?? Number(process.env.PW_PORT ?? 4319) + 1);
const OTHER = `http://127.0.0.1:${OTHER_PORT}`;

const LESSON = "reflection";
const lessonText = readFileSync(join(repo, "lessons", LESSON, "scene.json"), "utf8");
const lessonPixel = (
  JSON.parse(readFileSync(join(repo, "lessons", LESSON, "lesson.json"), "utf8")) as {
    pixel: [number, number];
  }
).pixel;

/** The lesson's scene with every material glowing a little: every hit's colour changes. */
function editedScene(): string {
  const s = JSON.parse(lessonText) as {
    materials: Record<string, Record<string, unknown>>;
    background: number[];
  };
  for (const m of Object.values(s.materials)) m.emission = [0.15, 0.05, 0.2];
  s.background = [0.6, 0.1, 0.1];
  return JSON.stringify(s, null, 2);
}

type Route = { status?: number; headers?: Record<string, string>; body: string };

/** A server on the second origin: each path answers as told. */
function serveOther(routes: Record<string, Route>): Promise<Server> {
  return new Promise((resolve, reject) => {
    const server = createServer((req, res) => {
      const r = routes[new URL(req.url ?? "/", OTHER).pathname];
      if (!r) {
        res.writeHead(404, { "access-control-allow-origin": "*" }).end("not found");
        return;
      }
      res.writeHead(r.status ?? 200, r.headers ?? {}).end(r.body);
    });
    server.on("error", reject);
    server.listen(OTHER_PORT, "127.0.0.1", () => resolve(server));
  });
}
const close = (s: Server) => new Promise<void>((r) => s.close(() => r()));

const hook = <T>(page: Page | Frame, name: string) =>
  page.evaluate(
    (n) => (window as unknown as Record<string, Record<string, () => unknown>>).rayTreeLab?.[n]?.(),
    name,
  ) as Promise<T>;
const snapshot = (page: Page | Frame) =>
  page.locator("#image").evaluate((c: HTMLCanvasElement) => c.toDataURL("image/png"));

/** Opens the lesson at its pixel and a setting of the link, edits the scene, steps the stepper. */
async function editAndStep(
  page: Page,
): Promise<{ edited: string; image: string; tree: unknown; step: number }> {
  await page.goto(`./?lesson=${LESSON}&pixel=${lessonPixel.join(",")}&max_depth=2`);
  await waitRendered(page);
  await waitTree(page, lessonPixel);
  const original = await snapshot(page);
  const edited = editedScene();
  await setSceneText(page, edited);
  await expect(page.getByTestId("editor-status")).toHaveAttribute("data-state", "valid");
  await expect(page.getByTestId("lesson-title")).toContainText("edited scene");
  await waitRendered(page);
  await waitTree(page, lessonPixel);
  await expect.poll(() => snapshot(page)).not.toBe(original);
  await page.locator("body").click({ position: { x: 5, y: 5 } });
  for (let i = 0; i < 3; i++) await page.keyboard.press("n");
  await expect(page.getByTestId("stepper")).toHaveAttribute("data-step", "2");
  return { edited, image: await snapshot(page), tree: await hook(page, "tree"), step: 2 };
}

test("an edited scene's copied link, opened in a fresh browser, shows the edited image and tree", async ({
  page,
  browser,
}) => {
  const a = await editAndStep(page);
  await page.getByTestId("copy-link").click();
  const field = page.getByTestId("share-link");
  await expect(field).toHaveValue(/#scene=[A-Za-z0-9_-]+$/);
  const link = await field.inputValue();
  expect(link).toContain(`lesson=${LESSON}`);
  expect(link).toContain(`pixel=${lessonPixel.join(",")}`);
  expect(link).toContain("max_depth=2");
  expect(link).toContain("step=2");
  expect(await field.getAttribute("readonly")).not.toBeNull();

  const b = await freshPage(browser);
  try {
    await b.page.goto(link);
    await waitRendered(b.page);
    await waitTree(b.page, lessonPixel, '"max_depth":2');
    expect(await snapshot(b.page)).toBe(a.image);
    expect(await hook(b.page, "tree")).toEqual(a.tree);
    await expect(b.page.getByTestId("stepper")).toHaveAttribute("data-step", String(a.step));
    await expect(b.page.getByTestId("lesson-title")).toContainText("edited scene");
    expect(await sceneText(b.page)).toBe(a.edited);
    // the receiver's own edit of the lesson is untouched: nothing was stored
    expect(await b.page.evaluate((l) => localStorage.getItem(`raytreelab:scene:${l}`), LESSON)).toBeNull();
    // editing it makes it the receiver's edit, and the address bar drops the link's scene
    await openSceneEditor(b.page);
    await setSceneText(b.page, a.edited.replace('"background": [\n    0.6,', '"background": [\n    0.5,'));
    await expect(b.page.getByTestId("editor-status")).toHaveAttribute("data-state", "valid");
    await expect.poll(() => b.page.evaluate(() => location.hash)).toBe("");
    expect(b.errors).toEqual([]);
  } finally {
    await b.done();
  }
});

test("the embed code of an edited scene shows exactly it in an iframe on another origin", async ({
  page,
  baseURL,
}) => {
  const a = await editAndStep(page);
  const code = await copyEmbedCode(page);
  expect(code).toMatch(/^<iframe src="[^"]*embed\.html\?lesson=reflection[^"]*#scene=[A-Za-z0-9_-]+"/);
  const server = await serveOther({
    "/slides.html": {
      headers: { "content-type": "text/html; charset=utf-8" },
      body: `<!doctype html><html><head><link rel="icon" href="data:,"></head><body style="margin:0"><h1>A slide</h1>${code}</body></html>`,
    },
  });
  try {
    await page.goto(`${OTHER}/slides.html`);
    expect(new URL(`${OTHER}/`).origin).not.toBe(new URL(baseURL ?? "").origin);
    const frame = page.frameLocator("iframe");
    await expect(frame.getByTestId("image")).toHaveAttribute("data-render-state", "done", {
      timeout: 60_000,
    });
    await expect(frame.locator("#image-stack")).toHaveAttribute("data-tree-state", "ready");
    await expect(frame.getByTestId("stepper")).toHaveAttribute("data-step", String(a.step));
    const f = page.frames().find((x) => x.url().includes("embed.html"));
    if (!f) throw new Error("no embed frame");
    expect(new URL(f.url()).hash).toMatch(/^#scene=/);
    expect(await snapshot(f)).toBe(a.image);
    expect(await hook(f, "tree")).toEqual(a.tree);
  } finally {
    await close(server);
  }
});

test("?scene=URL opens a scene from another origin that allows it; refused, missing and invalid ones say why", async ({
  page,
  consoleErrors,
}) => {
  const served = editedScene();
  const cors = { "access-control-allow-origin": "*", "content-type": "application/json" };
  const server = await serveOther({
    "/cors/scene.json": { headers: cors, body: served },
    "/nocors/scene.json": { headers: { "content-type": "application/json" }, body: served },
    "/cors/bad.json": { headers: cors, body: '{ "camera": { "eye": [0, 0, 5], }' },
  });
  const open = (url: string, page2 = "") =>
    page.goto(`./${page2}?lesson=${LESSON}&scene=${encodeURIComponent(url)}`);
  /** The console errors the browser itself logs for a failed request (expected), removed. */
  const expectBrowserErrors = (re: RegExp) => {
    const mine = consoleErrors.filter((e) => re.test(e));
    expect(mine.length, `expected console errors matching ${re}`).toBeGreaterThan(0);
    consoleErrors.splice(0, consoleErrors.length, ...consoleErrors.filter((e) => !re.test(e)));
  };
  try {
    // allowed: loads, renders, and the editor holds it
    await open(`${OTHER}/cors/scene.json`);
    await waitRendered(page);
    await expect(page.getByTestId("lesson-title")).toContainText("edited scene");
    expect(await sceneText(page)).toBe(served);
    const bg = (await hook<{ background: number[] }>(page, "sceneInfo")).background;
    for (const [i, v] of [0.6, 0.1, 0.1].entries()) expect(bg[i]).toBeCloseTo(v, 6);
    await expect(page.getByTestId("scene-errors")).toBeHidden();
    // …and a link copied from it keeps ?scene=URL (the scene is not edited here)
    await page.getByTestId("copy-link").click();
    await expect(page.getByTestId("share-link")).toHaveValue(/[?&]scene=/);
    const copied = new URL(await page.getByTestId("share-link").inputValue());
    expect(copied.searchParams.get("scene")).toBe(`${OTHER}/cors/scene.json`);
    // embed.html takes it too
    await open(`${OTHER}/cors/scene.json`, "embed.html");
    await waitRendered(page);
    await expect(page.locator("#image-stack")).toHaveAttribute("data-tree-state", "ready");
    expect(await snapshot(page)).not.toBe("");

    // refused (no Access-Control-Allow-Origin): a clear error, and the lesson's own scene renders
    await open(`${OTHER}/nocors/scene.json`);
    const errors = page.getByTestId("scene-errors");
    await expect(errors).toContainText(
      `Could not open the scene at ${OTHER}/nocors/scene.json: the request failed`,
    );
    await expect(errors).toContainText("Access-Control-Allow-Origin");
    await waitRendered(page);
    expect(await sceneText(page)).toBe(lessonText);
    expectBrowserErrors(/CORS policy|net::ERR_FAILED/);

    // missing: the server's answer
    await open(`${OTHER}/cors/missing.json`);
    await expect(errors).toContainText(`${OTHER}/cors/missing.json: the server answered 404`);
    await waitRendered(page);
    expectBrowserErrors(/status of 404/);
    await open(`${OTHER}/cors/missing.json`, "embed.html");
    await expect(page.getByTestId("scene-errors")).toContainText("the server answered 404");
    expectBrowserErrors(/status of 404/);

    // invalid JSON: the core's error at its line, in the editor as for a bad edit; the lesson renders
    await open(`${OTHER}/cors/bad.json`);
    await expect(errors).toContainText(/line 1/);
    await waitRendered(page);
    await openSceneEditor(page);
    await expect(page.getByTestId("editor-status")).toHaveAttribute("data-state", "invalid");
    await expect(page.getByTestId("error-line").first()).toHaveAttribute("data-line", "1");
    expect(await sceneText(page)).toBe('{ "camera": { "eye": [0, 0, 5], }');

    // not http(s): refused without a request
    await page.goto(`./?lesson=${LESSON}&scene=${encodeURIComponent("javascript:alert(1)")}`);
    await expect(errors).toContainText("only http and https URLs are opened");
    await waitRendered(page);
  } finally {
    await close(server);
  }
});

test("an untrusted #scene= is a scene like a file: a deflate bomb and garbage are refused, markup stays text", async ({
  page,
}) => {
  page.on("dialog", (d) => {
    throw new Error(`a dialog opened: ${d.message()}`);
  });
  // 40 MB of spaces deflates to ~40 KB of link: refused at the inflated-size cap
  const bomb = b64url(deflateRawSync(Buffer.alloc(40 * 1024 * 1024, 32)));
  await page.goto(`./?lesson=${LESSON}#scene=${bomb}`);
  const errors = page.getByTestId("scene-errors");
  await expect(errors).toContainText("The scene in this link (#scene=) inflates to more than 1,024 KB");
  await waitRendered(page);
  expect(await sceneText(page)).toBe(lessonText);

  await page.goto(`./?lesson=${LESSON}#scene=<img src=x onerror=alert(1)>`);
  await expect(errors).toContainText("is not base64url data");
  await waitRendered(page);

  // a valid scene whose names are markup: shown as text, never run
  const s = JSON.parse(lessonText) as { materials: Record<string, unknown>; objects: { material: string }[] };
  const evil = '<img src=x onerror="window.pwned=1">';
  s.materials[evil] = s.materials.red;
  for (const o of s.objects) if (o.material === "red") o.material = evil;
  const data = b64url(deflateRawSync(Buffer.from(JSON.stringify(s))));
  await page.goto(`./?lesson=${LESSON}#scene=${data}`);
  await waitRendered(page);
  await openSceneEditor(page);
  await expect(page.getByTestId("obj-material").locator("option", { hasText: evil })).toHaveCount(1);
  expect(await page.evaluate(() => (window as unknown as { pwned?: number }).pwned)).toBeUndefined();
  expect(await page.locator("img[src=x]").count()).toBe(0);
});

test("a scene too large for a link is downloaded instead, with a message", async ({ page }) => {
  await page.goto(`./?lesson=${LESSON}`);
  await waitRendered(page);
  // 400 small spheres at scattered places: about 30 KB of JSON that does not compress to 8 K characters
  const s = JSON.parse(lessonText) as { objects: unknown[] };
  let seed = 12345;
  const rnd = () => {
    seed = (seed * 1103515245 + 12345) % 2147483648;
    return Math.round((seed / 2147483648) * 1e6) / 1e6;
  };
  for (let i = 0; i < 400; i++)
    s.objects.push({
      type: "sphere",
      center: [rnd() * 4 - 2, rnd() * 2 - 0.7, rnd() * 3 - 3],
      radius: 0.02 + rnd() * 0.03,
      material: "red",
    });
  const big = JSON.stringify(s, null, 2);
  await setSceneText(page, big);
  await expect(page.getByTestId("editor-status")).toHaveAttribute("data-state", "valid");
  await expect(page.getByTestId("lesson-title")).toContainText("edited scene");
  const download = page.waitForEvent("download");
  await page.getByTestId("copy-link").click();
  const file = await download;
  expect(file.suggestedFilename()).toBe(`${LESSON}.scene.json`);
  expect(readFileSync(await file.path(), "utf8")).toBe(big);
  const note = page.getByTestId("share-message");
  await expect(note).toBeVisible();
  await expect(note).toContainText("The edited scene is too large for a link");
  await expect(note).toContainText("links carry up to 8,192");
  const link = await page.getByTestId("share-link").inputValue();
  expect(link).not.toContain("#scene=");
  expect(link).toContain(`lesson=${LESSON}`);
  // the message's button downloads it again; the embed code says the same
  const again = page.waitForEvent("download");
  await page.getByTestId("share-download").click();
  expect((await again).suggestedFilename()).toBe(`${LESSON}.scene.json`);
  const third = page.waitForEvent("download");
  expect(await copyEmbedCode(page)).not.toContain("#scene=");
  await third;
  await expect(note).toContainText("the embed code would be");
});
