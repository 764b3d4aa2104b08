// Helpers shared by the specs: scene data, the CLI reference image, pixel geometry.
import { execFileSync } from "node:child_process";
import { existsSync, mkdirSync, readFileSync } from "node:fs";
import { dirname, join, resolve } from "node:path";
import { fileURLToPath } from "node:url";
import { deflateRawSync } from "node:zlib";
import { type Browser, type ConsoleMessage, expect, type Page } from "@playwright/test";
import { PNG } from "pngjs";
import type { SceneInfo, Vec3 } from "../web/src/core/types";
import { pixelOf } from "../web/src/inspect/camera";

export const repo = resolve(dirname(fileURLToPath(import.meta.url)), "..");
export const cliPath = join(repo, "wasm-core", "target", "release", "raytree");

/** Builds the CLI when it is missing (npm test builds it beforehand). */
export function ensureCli(): string {
  if (!existsSync(cliPath)) {
    execFileSync(
      "cargo",
      ["build", "--release", "--manifest-path", join(repo, "wasm-core", "Cargo.toml"), "--bin", "raytree"],
      { stdio: "inherit" },
    );
  }
  return cliPath;
}

export function renderWithCli(scenePath: string, outPng: string): PNG {
  mkdirSync(dirname(outPng), { recursive: true });
  execFileSync(ensureCli(), ["render", scenePath, "-o", outPng], { stdio: "pipe" });
  return PNG.sync.read(readFileSync(outPng));
}

export function decodeDataUrl(url: string): PNG {
  const b64 = url.slice(url.indexOf(",") + 1);
  return PNG.sync.read(Buffer.from(b64, "base64"));
}

export function lessonScene(id: string): { materials: Record<string, { transmission?: number | number[] }> } {
  return JSON.parse(readFileSync(join(repo, "lessons", id, "scene.json"), "utf8"));
}

export async function sceneInfo(page: Page): Promise<SceneInfo> {
  const info = await page.evaluate(
    () =>
      (
        window as unknown as { rayTreeLab: { sceneInfo(): unknown } }
      ).rayTreeLab.sceneInfo() as SceneInfo | null,
  );
  if (!info) throw new Error("no scene info yet");
  return info;
}

const positive = (v: number | number[] | undefined) =>
  Array.isArray(v) ? v.some((x) => x > 0) : typeof v === "number" && v > 0;

/** The pixel at the centre of the first sphere made of a transmissive material, from the scene's data. */
export function glassSpherePixel(
  info: SceneInfo,
  lessonId: string,
): { pixel: [number, number]; object: number } {
  const scene = lessonScene(lessonId);
  const index = info.objects.findIndex(
    (o) => o.type === "sphere" && positive(scene.materials[o.material]?.transmission),
  );
  const o = info.objects[index];
  if (o?.type !== "sphere") throw new Error("the scene has no transmissive sphere");
  const p = pixelOf(info.camera, o.center as Vec3);
  if (!p) throw new Error("the glass sphere's centre is not in view");
  return { pixel: p, object: index };
}

/** Clicks the centre of image pixel (x, y) of the main canvas. */
export async function clickPixel(page: Page, x: number, y: number): Promise<void> {
  const canvas = page.getByTestId("image");
  // Let any tree in flight land first, so the layout is settled before measuring.
  await page.waitForFunction(() => document.getElementById("ray-tree")?.dataset.treeState !== "loading");
  // A focused input lower on the page (the settings) may have scrolled the image out of view.
  await canvas.scrollIntoViewIfNeeded();
  const box = await canvas.boundingBox();
  const size = await canvas.evaluate((c: HTMLCanvasElement) => [c.width, c.height]);
  if (!box || !size[0] || !size[1]) throw new Error("image canvas has no box");
  await page.mouse.click(
    box.x + ((x + 0.5) * box.width) / size[0],
    box.y + ((y + 0.5) * box.height) / size[1],
  );
}

// ---------------------------------------------------------------------------------------------- scene editor
// The scene editor is CodeMirror (web/src/edit/codeEditor.ts), loaded when "Scene JSON" is opened. It
// draws only the lines in view, so the whole text is read through the page's hook, and text is put
// in as a user pastes it.

/** The editor's editable element. */
export const sceneEditorContent = (page: Page) => page.locator("[data-testid=scene-editor] .cm-content");

/** Opens the "Scene JSON" box (if closed) and waits for the code editor. */
export async function openSceneEditor(page: Page): Promise<void> {
  const box = page.locator("#scene-box");
  if (!(await box.evaluate((d: HTMLDetailsElement) => d.open))) await page.getByText("Scene JSON").click();
  await page.locator("[data-testid=scene-editor][data-state=ready]").waitFor({ timeout: 30_000 });
  await sceneEditorContent(page).waitFor();
}

/** The editor's whole text. */
export function sceneText(page: Page): Promise<string> {
  return page.evaluate(() =>
    (window as unknown as { rayTreeLab: { editorText(): string } }).rayTreeLab.editorText(),
  );
}

/** Replaces the editor's text as a user would: select all (keys), then paste the new text (a paste
 * event carrying it, as the clipboard delivers it; typing 30 KB key by key would take minutes). */
export async function setSceneText(page: Page, text: string): Promise<void> {
  await openSceneEditor(page);
  const content = sceneEditorContent(page);
  await content.click();
  await page.keyboard.press("ControlOrMeta+a");
  if (text === "") {
    await page.keyboard.press("Delete");
    return;
  }
  await content.evaluate((el, t) => {
    const data = new DataTransfer();
    data.setData("text/plain", t);
    el.dispatchEvent(new ClipboardEvent("paste", { clipboardData: data, bubbles: true, cancelable: true }));
  }, text);
}

/**
 * Pixels of two images of one size that differ by more than one 8-bit level in any channel: the
 * page's A/B rule (views/abDiff.ts), applied to the CLI's renders.
 */
export function differingPixels(pa: PNG, pb: PNG): number {
  if (pa.width !== pb.width || pa.height !== pb.height) throw new Error("images of different sizes");
  let count = 0;
  for (let i = 0; i < pa.width * pa.height; i++) {
    let d = 0;
    for (let k = 0; k < 3; k++)
      d = Math.max(d, Math.abs((pa.data[i * 4 + k] ?? 0) - (pb.data[i * 4 + k] ?? 0)));
    if (d > 1) count++;
  }
  return count;
}

/** A page in a fresh browser context (no storage of the first), failing on its own console errors. */
export async function freshPage(
  browser: Browser,
): Promise<{ page: Page; errors: string[]; done(): Promise<void> }> {
  const context = await browser.newContext({ viewport: { width: 1440, height: 1000 } });
  const page = await context.newPage();
  const errors: string[] = [];
  page.on("console", (m: ConsoleMessage) => {
    if (m.type() === "error") errors.push(m.text());
  });
  page.on("pageerror", (e) => errors.push(e.message));
  return { page, errors, done: () => context.close() };
}

/** Bytes as base64url without padding, the encoding of a `#scene=` / `#sceneb=` link field. */
export const b64url = (b: Buffer) =>
  b.toString("base64").replace(/\+/g, "-").replace(/\//g, "_").replace(/=+$/, "");

/** A scene text as a link field (raw deflate, base64url), as the page's copied links carry it. */
export const linkData = (text: string) => b64url(deflateRawSync(Buffer.from(text)));

/**
 * Clicks "Copy embed code" and returns the code once it is written. The page writes it after the
 * edited scene and the pinned revision are deflated (asynchronously), so reading the box at once
 * races; the box is emptied first so an earlier code is never read as this one.
 */
export async function copyEmbedCode(page: Page): Promise<string> {
  const box = page.getByTestId("embed-code");
  await box.evaluate((t) => {
    (t as HTMLTextAreaElement).value = "";
  });
  await page.getByTestId("copy-embed").click();
  await expect(box).toHaveValue(/^<iframe src="/);
  return box.inputValue();
}

/**
 * In embed mode, the whole-image view's layer (`testId`) lies exactly over the image (within a
 * pixel), and the image inside the frame: the stack centres and scales the image, and the layer
 * and the ray overlay are placed over it (embed.ts `placeOverlay`).
 */
export async function expectLayerOverImage(page: Page, testId: string): Promise<void> {
  const layer = page.getByTestId(testId);
  await expect(layer).toBeVisible();
  const image = await page.getByTestId("image").boundingBox();
  const box = await layer.boundingBox();
  const viewport = page.viewportSize();
  if (!image || !box || !viewport) throw new Error("the image, the layer or the viewport has no box");
  expect(image.x).toBeGreaterThanOrEqual(0);
  expect(image.x + image.width).toBeLessThanOrEqual(viewport.width + 0.5);
  for (const k of ["x", "y", "width", "height"] as const)
    expect(Math.abs(box[k] - image[k])).toBeLessThanOrEqual(1);
}
