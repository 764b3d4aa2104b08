// embed.html: a lecture demo for slides. Only the image, the ray-tree overlay and a minimal stepper,
// filling its iframe: embed.html?lesson=…&pixel=X,Y&step=N (plus any tracer setting of the app's
// links), and the scene of the app's links: #scene=… (an edited scene) or ?scene=URL (edit/sharedScene.ts). Renders in workers with transferable buffers (no SharedArrayBuffer, no special headers), so
// it runs in an iframe of any origin.
import { $ } from "../../lib/dom";
import "./embed.css";
import { errorLines } from "../../core/errors";
import type { RayTree, SceneInfo } from "../../core/types";
import { incomingScene } from "../../edit/sharedScene";
import { validateScene } from "../../edit/validateScene";
import { drawTree } from "../../inspect/draw";
import { drawOptions, type RayFocus } from "../../inspect/overlay";
import { flatten } from "../../inspect/treeText";
import { withParams } from "../../labs/labState";
import { insideImage, linkPixelOutside, parseState, serializeState, tracerOptions } from "../../lib/urlState";
import { renderFrame } from "../../render/frame";
import { RenderPool } from "../../render/pool";
import type { WorkerLike } from "../../render/protocol";
import { simdPreference, workerName } from "../../render/simd";
import { makeTiles } from "../../render/tiles";
import { tracerWorker } from "../../render/tracerWorker";
import { loadCatalog } from "../../teach/lessons";
import { withLessonSettings } from "../../teach/lessonView";
import { parseMarkdownOffThread } from "../../teach/markdownOffThread";
import { packParam, withPackParam } from "../../teach/pack";
import { openPack } from "../../teach/packCheck";
import { Stepper } from "../../teach/stepper";
import { showEmbedAb, showEmbedView } from "../../views/embedView";
import { pinFromLink } from "../../views/scenePin";
import type { StatsRun } from "../../views/statsRender";
import { abText, isSceneAb, optionsB, parseViewsState, viewsParams } from "../../views/viewState";

const imageCanvas = $<HTMLCanvasElement>("image");
const overlay = $<HTMLCanvasElement>("overlay");
const stack = $<HTMLDivElement>("image-stack");
const errorBox = $<HTMLParagraphElement>("embed-error");
const openFull = $<HTMLAnchorElement>("open-full");
const ctx = imageCanvas.getContext("2d") as CanvasRenderingContext2D;

const catalog = loadCatalog();
// ?lessons=URL: a lesson pack's lessons, fetched and checked by the core before the lesson is chosen
const packUrl = packParam(location.search);
if (packUrl)
  await openPack(catalog, packUrl, {
    fetch: (url, init) => fetch(url, init),
    pageHref: location.href,
    markdown: parseMarkdownOffThread,
    tracer: () =>
      new RenderPool({
        size: 1,
        make: () => tracerWorker("raytree-pack-check"),
      }),
  });
const parsed = parseState(location.search);
const parsedViews = parseViewsState(location.search);
const views = parsedViews.state;
/** What of the link was ignored, said once the scene is in (the instructor who made the link sees it). */
const linkProblems = [...parsed.problems, ...parsedViews.problems];
const showLinkProblems = () => showError([`Ignored in the link: ${linkProblems.join("; ")}`]);
const lesson =
  catalog.lessons.find((l) => l.id === parsed.state.lesson) ??
  catalog.lessons.find((l) => l.id === catalog.defaultId) ??
  null;
let state = withLessonSettings({ ...parsed.state, lesson: lesson?.id ?? null }, lesson?.meta?.settings);
if (state.pixel === null) state.pixel = lesson?.pixel ?? null;
if (state.presenter) document.body.classList.add("presenter");

let info: SceneInfo | null = null;
let tree: RayTree | null = null;
let traceSeq = 0;

const simd = simdPreference(location.search);
const makeWorker = (): WorkerLike => tracerWorker(workerName("raytree-embed", simd));
const workers = state.workers ?? Math.max(1, Math.min(4, navigator.hardwareConcurrency || 2));
const pool = new RenderPool({ size: workers, make: makeWorker });
const tracer = new RenderPool({ size: 1, make: makeWorker });

const optionsJson = (): string => JSON.stringify(tracerOptions(state));

function writeUrl(): void {
  const q = withPackParam(
    withParams(serializeState({ ...state, orbit: null }), viewsParams(views)).replace(/%3A/g, ":"),
    packUrl,
  );
  // the fragment (#scene=…) stays: it is the scene on show
  history.replaceState(null, "", `${location.pathname}${q}${location.hash}`);
  openFull.href = `index.html${q}${location.hash}`;
}

const stepper = new Stepper($<HTMLDivElement>("embed-stepper"), {
  minimal: true,
  onChange(step) {
    state.step = step;
    writeUrl();
    drawOverlay();
  },
});

function showError(lines: string[]): void {
  errorBox.hidden = lines.length === 0;
  errorBox.textContent = lines.join("; ");
}

const focus: RayFocus = { highlight: () => stepper.current(), pending: () => stepper.pending() };
const errorText = (text: string): string[] => errorLines(text).errors;

// ---------------------------------------------------------------------------------------------- overlay
/**
 * Lays the ray overlay, and the whole-image view's layer when one is shown (`view=`, `ab=`),
 * exactly over the image, which the stack centres and scales to fit; returns the image's CSS size.
 */
function placeOverlay(): { w: number; h: number } {
  const r = imageCanvas.getBoundingClientRect();
  const sr = stack.getBoundingClientRect();
  for (const c of [overlay, ...stack.querySelectorAll<HTMLCanvasElement>("canvas.view-layer")]) {
    c.style.left = `${r.left - sr.left}px`;
    c.style.top = `${r.top - sr.top}px`;
    c.style.width = `${r.width}px`;
    c.style.height = `${r.height}px`;
  }
  const dpr = window.devicePixelRatio || 1;
  const w = Math.max(1, Math.round(r.width * dpr));
  const h = Math.max(1, Math.round(r.height * dpr));
  if (overlay.width !== w || overlay.height !== h) {
    overlay.width = w;
    overlay.height = h;
  }
  return { w: r.width, h: r.height };
}

function drawOverlay(): void {
  const { w, h } = placeOverlay();
  const g = overlay.getContext("2d");
  if (!g) return;
  const dpr = window.devicePixelRatio || 1;
  g.setTransform(dpr, 0, 0, dpr, 0, 0);
  g.clearRect(0, 0, w, h);
  if (!info || !tree) return;
  const small = w < 360;
  drawTree(
    g,
    info.camera,
    flatten(tree),
    drawOptions(
      focus,
      info,
      tree,
      w / info.camera.width,
      !small,
      document.body.classList.contains("presenter") ? 1.6 : small ? 0.8 : 1,
    ),
    { primaryAsPoint: true },
  );
}
new ResizeObserver(drawOverlay).observe(stack);

// ---------------------------------------------------------------------------------------------- tracing
function trace(resetStep: boolean): void {
  if (!info || !state.pixel) return;
  const [x, y] = state.pixel;
  const seq = ++traceSeq;
  stack.dataset.treeState = "loading";
  tracer.trace(1, optionsJson(), x, y).then(
    (text) => {
      if (seq !== traceSeq) return;
      tree = JSON.parse(text) as RayTree;
      stepper.setTree(tree, resetStep ? (state.step === null ? null : 0) : state.step);
      state.step = stepper.step;
      writeUrl();
      stack.dataset.pixel = `${x},${y}`;
      stack.dataset.treeState = "ready";
      drawOverlay();
    },
    (e: Error) => {
      if (seq !== traceSeq) return;
      stack.dataset.treeState = "error";
      showError(errorText(e.message));
    },
  );
}

stack.addEventListener("pointerdown", (ev) => {
  if (!info) return;
  const r = imageCanvas.getBoundingClientRect();
  if (ev.clientX < r.left || ev.clientX > r.right || ev.clientY < r.top || ev.clientY > r.bottom) return;
  const x = Math.floor(((ev.clientX - r.left) / r.width) * info.camera.width);
  const y = Math.floor(((ev.clientY - r.top) / r.height) * info.camera.height);
  state.pixel = [
    Math.max(0, Math.min(info.camera.width - 1, x)),
    Math.max(0, Math.min(info.camera.height - 1, y)),
  ];
  stack.focus({ preventScroll: true });
  trace(true);
});
document.addEventListener("keydown", (ev) => {
  if (stepper.handleKey(ev)) {
    ev.preventDefault();
    return;
  }
  // A clicker's Page Down, Space or → / ↓ advances; Page Up or ← / ↑ goes back (as in the app's
  // presenter mode: nothing in the embed uses the arrows). Alt+← / → are the browser's back and
  // forward, and stay so.
  if (ev.ctrlKey || ev.metaKey || ev.altKey) return;
  const k = ev.key;
  if (
    k === "PageDown" ||
    k === "ArrowRight" ||
    k === "ArrowDown" ||
    (k === " " && !(ev.target as HTMLElement).closest("button, a"))
  ) {
    stepper.act("next");
    ev.preventDefault();
  } else if (k === "PageUp" || k === "ArrowLeft" || k === "ArrowUp") {
    stepper.act("back");
    ev.preventDefault();
  }
});

// ---------------------------------------------------------------------------------------------- start
async function start(): Promise<void> {
  writeUrl();
  if (!lesson) {
    imageCanvas.dataset.renderState = "error";
    showError(["There are no lessons in this build."]);
    return;
  }
  if (parsed.state.lesson !== null && parsed.state.lesson !== lesson.id) {
    linkProblems.unshift(
      `lesson=${parsed.state.lesson}: no such lesson${catalog.pack?.error ? ` (the lesson pack: ${catalog.pack.error})` : ""}; showing ${lesson.id}`,
    );
    showLinkProblems();
  }
  document.title = `${lesson.title} — Ray Tree Lab`;
  // The link's scene (validated by the core as it loads, like any scene) or the lesson's.
  const incoming = await incomingScene(location.hash, state.scene, location.href);
  if (incoming && "error" in incoming) {
    imageCanvas.dataset.renderState = "error";
    stack.dataset.treeState = "error";
    showError([incoming.error]);
    return;
  }
  const sceneJson = incoming?.text ?? lesson.sceneJson;
  try {
    const [text] = await Promise.all([pool.load(1, sceneJson), tracer.load(1, sceneJson)]);
    info = JSON.parse(text) as SceneInfo;
  } catch (e) {
    imageCanvas.dataset.renderState = "error";
    showError(errorText((e as Error).message));
    return;
  }
  const cam = info.camera;
  imageCanvas.width = cam.width;
  imageCanvas.height = cam.height;
  if (state.pixel && !insideImage(state.pixel, cam)) {
    // the link's own pixel (it falls back to the lesson's), or the lesson's (a link's #scene= may
    // have a smaller camera)
    if (parsed.state.pixel !== null) {
      const r = linkPixelOutside(state.pixel, cam, lesson.pixel, "lesson's");
      linkProblems.push(r.problem);
      state.pixel = r.pixel;
    } else {
      linkProblems.push(
        `the lesson's pixel ${state.pixel.join(",")}: outside the link's scene's ${cam.width}×${cam.height} image`,
      );
      state.pixel = null;
    }
    writeUrl();
  }
  if (linkProblems.length) showLinkProblems();
  renderFrame(
    pool,
    ctx,
    { sceneId: 1, options: optionsJson(), camera: null, tiles: makeTiles(cam.width, cam.height, 32) },
    {
      done() {
        imageCanvas.dataset.renderState = "done";
      },
      error(message) {
        imageCanvas.dataset.renderState = "error";
        showError(errorText(message));
      },
    },
  );
  drawOverlay();
  trace(false);
  // A whole-image view, or the A/B difference (ab= wins: both draw over the image).
  const run = { sceneId: 1, options: optionsJson(), width: cam.width, height: cam.height };
  const ab = views.ab;
  if (isSceneAb(ab)) {
    // B is a second scene revision with A's settings, in workers of its own.
    abScene(
      ab.value === "original" ? { text: lesson.sceneJson } : await pinFromLink(location.hash, validateScene),
    )
      .then(async (b) => {
        if (!b) return;
        showEmbedAb(pool, run, b, abText(ab), stack, overlay).catch((e: Error) =>
          showError(errorText(e.message)),
        );
        placeOverlay();
      })
      .catch((e: Error) =>
        showError([`B (${abText(ab)}) could not be loaded: ${errorText(e.message).join("; ")}`]),
      );
  } else if (ab) {
    const b = JSON.stringify(optionsB(tracerOptions(state), ab));
    showEmbedAb(pool, run, { pool, run: { ...run, options: b } }, abText(ab), stack, overlay).catch(
      (e: Error) => showError(errorText(e.message)),
    );
  } else if (views.view !== "colour") {
    showEmbedView(pool, run, views.view, stack, overlay).catch((e: Error) => showError(errorText(e.message)));
  }
  // The view's layer is in the stack now (the calls above add it before their first await).
  placeOverlay();
}

/**
 * B's scene for ab=scene:… loaded into a pool of its own (scene id 2); null (with the error shown)
 * when the link's pinned revision is missing or refused.
 */
async function abScene(
  b: { text: string } | { error: string } | null,
): Promise<{ pool: RenderPool; run: StatsRun } | null> {
  if (b === null) {
    showError([
      `${abText(views.ab ?? { option: "scene", value: "pinned" })}: this link carries no pinned revision (#sceneb=)`,
    ]);
    return null;
  }
  if ("error" in b) {
    showError([b.error]);
    return null;
  }
  const poolB = new RenderPool({ size: workers, make: makeWorker });
  const infoB = JSON.parse(await poolB.load(2, b.text)) as SceneInfo;
  return {
    pool: poolB,
    run: { sceneId: 2, options: optionsJson(), width: infoB.camera.width, height: infoB.camera.height },
  };
}

Object.assign(window, {
  rayTreeLab: {
    tree: () => tree,
    state: () => ({ ...state }),
    stepper: () => ({ step: stepper.step, current: stepper.current(), steps: stepper.steps.length }),
  },
});
state = { ...state };
void start();
