// Ray Tree Lab: the page. Renders the lesson's scene in workers, traces the selected pixel, and shows
// its ray tree over the image, in a second (orbiting) view, and as an ARIA tree.

import { diagnosticText, parseErrorText } from "../../core/errors";
import {
  type CameraInfo,
  type CameraSpec,
  type Diagnostic,
  type OffsetMethod,
  type RayNode,
  type RayTree,
  type RenderSettings,
  type SceneInfo,
  TERM_NAMES,
  type TracerOptions,
  type Vec3,
} from "../../core/types";
import { SceneEditor } from "../../edit/editor";
import { validateScene } from "../../edit/validateScene";
import { cameraFrame, orbitCamera, orbitOf } from "../../inspect/camera";
import {
  type DrawnSegment,
  drawSceneSchematic,
  drawTree,
  farDistanceFor,
  KIND_COLOURS,
  pick,
} from "../../inspect/draw";
import {
  colour,
  type FlatNode,
  findNode,
  flatten,
  num,
  prunedLabel,
  summary,
  vec,
} from "../../inspect/treeText";
import { EpsilonLab } from "../../labs/epsilonLab";
import type { LabHost } from "../../labs/labHost";
import { labParams, parseLabState, withParams } from "../../labs/labState";
import { SpeedPanel } from "../../labs/speedPanel";
import { $ } from "../../lib/dom";
import { compositeCanvas, downloadPng, exportFileName } from "../../lib/exportPng";
import {
  emptyState,
  type Orbit,
  parseState,
  serializeState,
  tracerOptions,
  type UrlState,
} from "../../lib/urlState";
import { RenderPool } from "../../render/pool";
import type { WorkerLike } from "../../render/protocol";
import { balancedTiles, coarsePass } from "../../render/schedule";
import { simdPreference, workerName } from "../../render/simd";
import { makeTiles } from "../../render/tiles";
import { type Lesson, loadCatalog } from "../../teach/lessons";
import { renderLessonHtml } from "../../teach/lessonText";
import { LessonView, withLessonSettings } from "../../teach/lessonView";
import { Presenter } from "../../teach/presenter";
import { Stepper } from "../../teach/stepper";
import { embedSnippet } from "../embed/embedCode";

// ---------------------------------------------------------------------------------------------- DOM
const imageCanvas = $<HTMLCanvasElement>("image");
const overlay = $<HTMLCanvasElement>("overlay");
const imageStack = $<HTMLDivElement>("image-stack");
const inspectCanvas = $<HTMLCanvasElement>("inspect");
const inspectOverlay = $<HTMLCanvasElement>("inspect-overlay");
const inspectStack = $<HTMLDivElement>("inspect-stack");
const progress = $<HTMLProgressElement>("progress");
const renderStats = $<HTMLSpanElement>("render-stats");
const selectedPixel = $<HTMLOutputElement>("selected-pixel");
const sceneErrors = $<HTMLDivElement>("scene-errors");
const treeEl = $<HTMLUListElement>("ray-tree");
const treeStatus = $<HTMLParagraphElement>("tree-status");
const nodeDetails = $<HTMLDivElement>("node-details");
const lessonSelect = $<HTMLSelectElement>("lesson-select");
const lessonTitle = $<HTMLHeadingElement>("lesson-title");
const lessonSummary = $<HTMLParagraphElement>("lesson-summary");
const lessonQuestion = $<HTMLDivElement>("lesson-question");
const lessonBody = $<HTMLDivElement>("lesson-body");
const maxDepthInput = $<HTMLInputElement>("max-depth");
const minContribInput = $<HTMLInputElement>("min-contribution");
const epsilonInput = $<HTMLInputElement>("epsilon");
const offsetSelect = $<HTMLSelectElement>("offset");
const termSwitches = $<HTMLDivElement>("term-switches");
const optionsError = $<HTMLParagraphElement>("options-error");
const sceneText = $<HTMLTextAreaElement>("scene-text");
const sceneBox = $<HTMLDetailsElement>("scene-box");

const imageCtx = imageCanvas.getContext("2d", { willReadFrequently: false }) as CanvasRenderingContext2D;
const inspectCtx = inspectCanvas.getContext("2d") as CanvasRenderingContext2D;

// ---------------------------------------------------------------------------------------------- state
const catalog = loadCatalog();
const parsed = parseState(location.search);
let state: UrlState = parsed.state;
const urlProblems = parsed.problems;
/** The labs' part of the URL (lab=epsilon|speed, preset, highlight, sweep=small; labState.ts). */
const labState = (() => {
  const r = parseLabState(location.search);
  urlProblems.push(...r.problems);
  return r.state;
})();
let lesson: Lesson | null = null;
/** The scene text in use: the lesson's, or the user's edit from the scene box. */
let sceneJson = "";
let customScene = false;
let sceneId = 0;
let info: SceneInfo | null = null;
let tree: RayTree | null = null;
let flat: FlatNode[] = [];
let highlight: string | null = null;
let drawnMain: DrawnSegment[] = [];
let drawnInspect: DrawnSegment[] = [];
let traceSeq = 0;
let loadErrors: string[] = [];
let loadWarnings: Diagnostic[] = [];
const INSPECT_MAX = 384;
let inspectW = INSPECT_MAX;
let inspectH = INSPECT_MAX;
let orbit: Orbit = { yaw: 0, pitch: 20, distance: 10 };

/** ?simd=0 forces the plain wasm build, ?simd=1 the SIMD one; by default the workers detect it. */
const simdPref = simdPreference(location.search);
/** Which wasm build renders the image, shown next to the render stats. */
const wasmBuild = document.createElement("span");
wasmBuild.id = "wasm-build";
wasmBuild.dataset.testid = "wasm-build";
wasmBuild.className = "wasm-build";
renderStats.after(wasmBuild);
function showBuild(build: string): void {
  wasmBuild.dataset.build = build;
  wasmBuild.textContent = build === "simd" ? " · wasm SIMD" : build === "plain" ? " · wasm (no SIMD)" : "";
  wasmBuild.title =
    build === "simd"
      ? "the tracer runs the wasm build compiled with +simd128 (?simd=0 forces the plain build)"
      : "the tracer runs the plain wasm build";
}
const workerCount = state.workers ?? Math.max(1, Math.min(8, navigator.hardwareConcurrency || 2));
const makeWorker = (): WorkerLike =>
  new Worker(new URL("../../render/worker.ts", import.meta.url), {
    type: "module",
    name: workerName("raytree", simdPref),
  }) as unknown as WorkerLike;
// Two tiles in flight per worker: each worker has its next tile queued when it finishes one.
const renderPool = new RenderPool(Array.from({ length: workerCount }, makeWorker), () => performance.now(), {
  inFlight: 2,
});
/** A separate tracer for clicks and for the inspection view, so neither waits for the main render. */
const inspector = new RenderPool([makeWorker()]);

// ---------------------------------------------------------------------------------------------- teaching (issue 5)
/** The step-through debugger over the inspected pixel's tree (steps.ts, stepper.ts). */
const stepper = new Stepper($<HTMLDivElement>("stepper"), {
  treeEl,
  onChange(step) {
    state.step = step;
    writeUrl();
    drawOverlays();
  },
});
/** Errors of the scene editor's text (the image keeps the last valid scene). */
let editorErrors: string[] = [];
const editor = new SceneEditor({
  textarea: sceneText,
  container: sceneBox,
  storage: (() => {
    try {
      return window.localStorage;
    } catch {
      return null;
    }
  })(),
  validate: validateScene,
  apply(text) {
    customScene = text !== lesson?.sceneJson;
    sceneJson = text;
    showLesson(lesson);
    void loadScene(text);
  },
  showErrors(lines) {
    editorErrors = lines;
    showProblems();
  },
  lessonId: () => lesson?.id ?? null,
  lessonScene: () => lesson?.sceneJson ?? "",
});
const presenter = new Presenter({
  button: document.getElementById("presenter-toggle") as HTMLButtonElement | null,
  initial: state.presenter,
  onToggle(on) {
    state.presenter = on;
    writeUrl();
    drawOverlays();
  },
  advance: () => stepper.act("next"),
  back: () => stepper.act("back"),
});
const lessonView = new LessonView({
  catalog,
  listEl: $<HTMLElement>("lesson-nav"),
  questionEl: lessonQuestion,
  bodyEl: lessonBody,
  prevBtn: document.getElementById("lesson-prev") as HTMLButtonElement | null,
  nextBtn: document.getElementById("lesson-next") as HTMLButtonElement | null,
  open(id) {
    lessonSelect.value = id;
    lessonSelect.dispatchEvent(new Event("change"));
  },
  render: renderLessonHtml,
});
document.addEventListener("keydown", (ev) => {
  if (presenter.handleKey(ev) || stepper.handleKey(ev)) ev.preventDefault();
});
document.getElementById("export-png")?.addEventListener("click", () => {
  drawOverlays();
  void downloadPng(
    compositeCanvas(imageCanvas, overlay),
    exportFileName(state.lesson, state.pixel, state.step),
  );
});
document.getElementById("copy-embed")?.addEventListener("click", async (ev) => {
  const btn = ev.currentTarget as HTMLButtonElement;
  const code = embedSnippet(
    location.href,
    state,
    info?.camera.width ?? 480,
    info?.camera.height ?? 360,
    lesson?.title,
  );
  const box = document.getElementById("embed-box");
  const area = document.getElementById("embed-code") as HTMLTextAreaElement | null;
  if (box && area) {
    box.hidden = false;
    area.value = code;
    area.select();
  }
  try {
    await navigator.clipboard.writeText(code);
    btn.textContent = "Embed code copied";
  } catch {
    btn.textContent = "Embed code below";
  }
  window.setTimeout(() => {
    btn.textContent = "Copy embed code";
  }, 1800);
});

// ---------------------------------------------------------------------------------------------- options
const optionsObject = (): TracerOptions => tracerOptions(state);
const optionsJson = (): string => JSON.stringify(optionsObject());

function writeUrl(): void {
  let q = withParams(serializeState(state), labParams(labState));
  // ?simd=0|1 (which wasm build the workers run) is not view state, but a link keeps it.
  if (simdPref !== "auto") q += `${q ? "&" : "?"}simd=${simdPref === "simd" ? 1 : 0}`;
  history.replaceState(null, "", `${location.pathname}${q}${location.hash}`);
}

function syncControls(): void {
  const r = info?.render;
  maxDepthInput.value = String(state.max_depth ?? r?.max_depth ?? "");
  minContribInput.value =
    state.min_contribution !== null ? String(state.min_contribution) : r ? num(r.min_contribution, 6) : "";
  epsilonInput.value = state.epsilon !== null ? String(state.epsilon) : r ? num(r.epsilon, 6) : "";
  offsetSelect.value = state.offset ?? r?.offset ?? "robust";
  for (const t of TERM_NAMES) {
    const box = document.getElementById(`term-${t}`) as HTMLInputElement | null;
    if (box) box.checked = !state.off.includes(t);
  }
}

function buildTermSwitches(): void {
  termSwitches.replaceChildren();
  for (const t of TERM_NAMES) {
    const label = document.createElement("label");
    const box = document.createElement("input");
    box.type = "checkbox";
    box.id = `term-${t}`;
    box.dataset.testid = `term-${t}`;
    box.checked = !state.off.includes(t);
    box.addEventListener("change", () => {
      state.off = TERM_NAMES.filter((n) => (n === t ? !box.checked : state.off.includes(n)));
      optionsChanged();
    });
    label.append(box, document.createTextNode(t));
    termSwitches.append(label);
  }
}

function readNumber(input: HTMLInputElement, integer: boolean): number | null | "bad" {
  const s = input.value.trim();
  if (s === "") return null;
  const v = Number(s);
  if (!Number.isFinite(v) || v < 0 || (integer && !Number.isInteger(v))) return "bad";
  return v;
}

function controlsChanged(): void {
  const md = readNumber(maxDepthInput, true);
  const mc = readNumber(minContribInput, false);
  const ep = readNumber(epsilonInput, false);
  const bad: string[] = [];
  if (md === "bad") bad.push("max_depth must be a whole number ≥ 0");
  if (mc === "bad") bad.push("min_contribution must be a number ≥ 0");
  if (ep === "bad") bad.push("epsilon must be a number ≥ 0");
  if (bad.length) {
    optionsError.textContent = bad.join("; ");
    optionsError.hidden = false;
    return;
  }
  const r = info?.render;
  // A value equal to the scene's own is not an override (keeps links short).
  const same = (a: number | null, b: number | undefined) =>
    a === null || (b !== undefined && Math.abs(a - b) <= 1e-7 * Math.max(1, Math.abs(b)));
  state.max_depth = md === null || md === r?.max_depth ? null : (md as number);
  state.min_contribution = same(mc as number | null, r?.min_contribution) ? null : (mc as number);
  state.epsilon = same(ep as number | null, r?.epsilon) ? null : (ep as number);
  const off = offsetSelect.value as OffsetMethod;
  state.offset = off === r?.offset ? null : off;
  optionsChanged();
}

let optionsDebounce = 0;
function optionsChanged(): void {
  optionsError.hidden = true;
  writeUrl();
  startRender();
  retrace();
  renderInspect(false);
  labs?.optionsChanged();
}

// ---------------------------------------------------------------------------------------------- errors
function showProblems(): void {
  sceneErrors.replaceChildren();
  const add = (title: string, lines: string[], cls = "") => {
    if (!lines.length) return;
    const h = document.createElement("h4");
    h.textContent = title;
    const ul = document.createElement("ul");
    if (cls) ul.className = cls;
    for (const l of lines) {
      const li = document.createElement("li");
      li.textContent = l;
      ul.append(li);
    }
    sceneErrors.append(h, ul);
  };
  add(customScene ? "The edited scene has errors" : "The scene has errors", loadErrors);
  add("The edited scene has errors (the image shows the last valid scene)", editorErrors);
  add("Warnings", loadWarnings.map(diagnosticText), "warn");
  add("Lesson files", catalog.problems, "warn");
  add("Ignored in the link", urlProblems, "warn");
  sceneErrors.hidden = sceneErrors.childElementCount === 0;
  sceneErrors.dataset.state =
    loadErrors.length || editorErrors.length ? "error" : sceneErrors.hidden ? "ok" : "warning";
}

function errorLines(text: string): { errors: string[]; warnings: Diagnostic[] } {
  const r = parseErrorText(text);
  const errors = r.errors.map(diagnosticText);
  if (r.text !== null) errors.push(r.text);
  return { errors, warnings: r.warnings };
}

function paintMessage(ctx: CanvasRenderingContext2D, text: string): void {
  const c = ctx.canvas;
  ctx.fillStyle = "#1a1d27";
  ctx.fillRect(0, 0, c.width, c.height);
  ctx.fillStyle = "#ff8f8f";
  ctx.font = `600 ${Math.max(12, Math.round(c.width / 28))}px system-ui, sans-serif`;
  ctx.textAlign = "center";
  ctx.fillText(text, c.width / 2, c.height / 2);
}

// ---------------------------------------------------------------------------------------------- lessons
function populateLessons(): void {
  lessonSelect.replaceChildren();
  for (const l of catalog.lessons) {
    const o = document.createElement("option");
    o.value = l.id;
    o.textContent = l.title;
    lessonSelect.append(o);
  }
  lessonSelect.disabled = catalog.lessons.length === 0;
}

function showLesson(l: Lesson | null): void {
  lessonTitle.textContent = customScene ? `${l?.title ?? "Scene"} (edited scene)` : (l?.title ?? "No lesson");
  lessonSummary.textContent = l?.summary ?? "";
  lessonSelect.value = l?.id ?? "";
  // The lesson list, the rendered lesson text and the checkable question (lessonView.ts).
  lessonView.show(l);
  document.title = l ? `${l.title} — Ray Tree Lab` : "Ray Tree Lab";
}

function chooseLesson(): Lesson | null {
  const want = state.lesson ?? catalog.defaultId;
  const found = catalog.lessons.find((l) => l.id === want) ?? null;
  if (!found && state.lesson !== null) {
    urlProblems.push(
      `lesson=${state.lesson}: there is no lessons/${state.lesson}/scene.json; showing the default lesson`,
    );
    state.lesson = null;
    return catalog.lessons.find((l) => l.id === catalog.defaultId) ?? null;
  }
  return found;
}

// ---------------------------------------------------------------------------------------------- loading
async function loadScene(text: string): Promise<void> {
  sceneId += 1;
  const id = sceneId;
  renderPool.cancel();
  inspector.cancel();
  imageCanvas.dataset.renderState = "rendering";
  loadErrors = [];
  loadWarnings = [];
  showProblems();
  try {
    const [infoText] = await Promise.all([renderPool.load(id, text), inspector.load(id, text)]);
    if (id !== sceneId) return;
    info = JSON.parse(infoText) as SceneInfo;
  } catch (e) {
    if (id !== sceneId) return;
    info = null;
    const r = errorLines((e as Error).message);
    loadErrors = r.errors.length ? r.errors : ["the scene could not be loaded"];
    loadWarnings = r.warnings;
    showProblems();
    imageCanvas.dataset.renderState = "error";
    imageCanvas.width = 512;
    imageCanvas.height = 256;
    paintMessage(imageCtx, "The scene has errors (see above)");
    inspectCanvas.width = 384;
    inspectCanvas.height = 192;
    paintMessage(inspectCtx, "No view: the scene has errors");
    setTree(null, "No tree: the scene has errors.");
    renderStats.textContent = "";
    return;
  }
  // (the scene editor owns the text in the box: a bad edit stays there while this scene renders)
  const cam = info.camera;
  imageCanvas.width = cam.width;
  imageCanvas.height = cam.height;
  const k = INSPECT_MAX / Math.max(cam.width, cam.height);
  inspectW = Math.max(16, Math.round(cam.width * k));
  inspectH = Math.max(16, Math.round(cam.height * k));
  inspectCanvas.width = inspectW;
  inspectCanvas.height = inspectH;
  if (!state.orbit) orbit = defaultOrbit(info);
  else orbit = { ...state.orbit };
  syncControls();
  resizeOverlays();
  startRender();
  if (state.pixel && (state.pixel[0] >= cam.width || state.pixel[1] >= cam.height)) {
    urlProblems.push(`pixel=${state.pixel.join(",")}: outside the ${cam.width}×${cam.height} image`);
    state.pixel = null;
    showProblems();
  }
  if (state.pixel) selectPixel(state.pixel[0], state.pixel[1]);
  else setTree(null, "Select a pixel to see its ray tree.");
  renderInspect(false);
  labs?.sceneLoaded();
}

/** The inspection camera orbits the midpoint between the scene camera's eye and its target. */
function orbitCentre(): Vec3 {
  const c = info?.scene_camera ?? info?.camera;
  if (!c) return [0, 0, 0];
  return [(c.eye[0] + c.target[0]) / 2, (c.eye[1] + c.target[1]) / 2, (c.eye[2] + c.target[2]) / 2];
}

function defaultOrbit(si: SceneInfo): Orbit {
  const c = si.scene_camera ?? si.camera;
  const o = orbitOf(c.eye, c.target);
  // From the side and above, far enough to see the eye, the image plane and the objects.
  return { yaw: o.yaw + 70, pitch: Math.min(70, o.pitch + 28), distance: o.distance * 1.45 };
}

async function openLesson(l: Lesson | null, pixel: [number, number] | null): Promise<void> {
  lesson = l;
  customScene = false;
  state.pixel = pixel;
  showLesson(l);
  if (!l) {
    loadErrors = ["There are no lessons: lessons/<id>/scene.json files are missing from this build."];
    imageCanvas.dataset.renderState = "error";
    showProblems();
    return;
  }
  // The lesson's settings (lesson.json) apply where the URL set nothing; its stored edit, if any, loads.
  state = withLessonSettings(state, l.meta?.settings);
  sceneJson = editor.open(l.id, l.sceneJson);
  customScene = sceneJson !== l.sceneJson;
  if (customScene) showLesson(l);
  writeUrl();
  await loadScene(sceneJson);
}

// ---------------------------------------------------------------------------------------------- render
/** The last full-resolution frame's time; a frame that quick needs no coarse pass first. */
let lastFullMs = Number.POSITIVE_INFINITY;
const COARSE_BELOW_MS = 50;
let renderSeq = 0;
const coarseImage = document.createElement("canvas");

function startRender(): void {
  if (!info) return;
  const cam = info.camera;
  imageCanvas.dataset.renderState = "rendering";
  progress.value = 0;
  renderStats.textContent = "rendering…";
  const opts = optionsJson();
  const seq = ++renderSeq;
  // A coarse frame first (1/4 size, the same camera, drawn scaled up at once), then the full one.
  // data-render-state becomes "done" only when the full-resolution frame is complete.
  const coarse = lastFullMs >= COARSE_BELOW_MS ? coarsePass(cam.width, cam.height, 4) : null;
  const spec = info.scene_camera ?? info.camera;
  if (coarse) {
    imageCanvas.dataset.coarse = "rendering";
    coarseImage.width = coarse.width;
    coarseImage.height = coarse.height;
    const camera = JSON.stringify({
      eye: spec.eye,
      target: spec.target,
      up: spec.up,
      fov_y_deg: spec.fov_y_deg,
      width: coarse.width,
      height: coarse.height,
    });
    renderPool.render(
      {
        sceneId,
        options: opts,
        camera,
        tiles: balancedTiles(coarse.width, coarse.height, { workers: renderPool.size, maxSize: 32 }),
      },
      {
        tile(t, rgba) {
          coarseImage
            .getContext("2d")
            ?.putImageData(new ImageData(rgba as Uint8ClampedArray<ArrayBuffer>, t.w, t.h), t.x, t.y);
          imageCtx.imageSmoothingEnabled = true;
          imageCtx.drawImage(
            coarseImage,
            t.x,
            t.y,
            t.w,
            t.h,
            t.x * coarse.scaleX,
            t.y * coarse.scaleY,
            t.w * coarse.scaleX,
            t.h * coarse.scaleY,
          );
        },
        progress() {},
        done(s) {
          if (seq !== renderSeq) return;
          imageCanvas.dataset.coarse = "done";
          renderStats.dataset.coarseMs = String(s.ms);
          renderFull(seq, opts);
        },
        error(message) {
          if (seq !== renderSeq) return;
          imageCanvas.dataset.renderState = "error";
          const r = errorLines(message);
          optionsError.textContent = `The tracer rejected the settings: ${r.errors.join("; ")}`;
          optionsError.hidden = false;
          renderStats.textContent = "render failed";
        },
      },
    );
  } else {
    imageCanvas.dataset.coarse = "skipped";
    renderFull(seq, opts);
  }
}

function renderFull(seq: number, opts: string): void {
  if (!info || seq !== renderSeq) return;
  const cam = info.camera;
  renderPool.render(
    {
      sceneId,
      options: opts,
      camera: null,
      tiles: balancedTiles(cam.width, cam.height, { workers: renderPool.size }),
    },
    {
      tile(t, rgba) {
        imageCtx.putImageData(new ImageData(rgba as Uint8ClampedArray<ArrayBuffer>, t.w, t.h), t.x, t.y);
      },
      progress(done, total) {
        progress.max = Math.max(1, total);
        progress.value = done;
      },
      done(s) {
        imageCanvas.dataset.renderState = "done";
        lastFullMs = s.ms;
        if (inspectPending) renderInspect(false);
        const sec = s.ms / 1000;
        const rps = sec > 0 ? s.rays / sec : 0;
        renderStats.textContent = `${num(s.ms, 3)} ms · ${(rps / 1e6).toFixed(2)} M rays/s · ${s.rays.toLocaleString("en")} rays · ${s.workers} worker${s.workers === 1 ? "" : "s"}`;
        showBuild(s.build);
        renderStats.dataset.ms = String(s.ms);
        renderStats.dataset.rays = String(s.rays);
        renderStats.dataset.workers = String(s.workers);
        renderStats.title = `primary ${s.counts[0]}, reflected ${s.counts[1]}, transmitted ${s.counts[2]}, shadow ${s.counts[3]}`;
      },
      error(message) {
        imageCanvas.dataset.renderState = "error";
        const r = errorLines(message);
        optionsError.textContent = `The tracer rejected the settings: ${r.errors.join("; ")}`;
        optionsError.hidden = false;
        renderStats.textContent = "render failed";
      },
    },
  );
}

// ---------------------------------------------------------------------------------------------- inspection view
function inspectSpec(w: number, h: number): CameraSpec {
  const c = info?.scene_camera ?? info?.camera;
  return orbitCamera(orbitCentre(), orbit.yaw, orbit.pitch, orbit.distance, c?.fov_y_deg ?? 45, w, h);
}
const inspectCam = (): CameraInfo => cameraFrame(inspectSpec(inspectW, inspectH));
const coarseCanvas = document.createElement("canvas");

let inspectPending = false;
function renderInspect(coarse: boolean): void {
  if (!info) return;
  drawInspectOverlay();
  // The main image has the cores first; a full inspection render waits for it (drags don't).
  if (!coarse && imageCanvas.dataset.renderState === "rendering") {
    inspectPending = true;
    return;
  }
  inspectPending = false;
  const w = coarse ? Math.max(8, Math.round(inspectW / 4)) : inspectW;
  const h = coarse ? Math.max(8, Math.round(inspectH / 4)) : inspectH;
  const spec = inspectSpec(w, h);
  inspectStack.dataset.renderState = "rendering";
  inspectStack.dataset.coarse = String(coarse);
  inspector.render(
    {
      sceneId,
      options: optionsJson(),
      camera: JSON.stringify(spec),
      tiles: coarse ? makeTiles(w, h, Math.max(w, h)) : makeTiles(w, h, 64),
    },
    {
      tile(t, rgba) {
        const img = new ImageData(rgba as Uint8ClampedArray<ArrayBuffer>, t.w, t.h);
        if (coarse) {
          coarseCanvas.width = w;
          coarseCanvas.height = h;
          coarseCanvas.getContext("2d")?.putImageData(img, t.x, t.y);
          inspectCtx.imageSmoothingEnabled = true;
          inspectCtx.drawImage(coarseCanvas, 0, 0, inspectW, inspectH);
        } else inspectCtx.putImageData(img, t.x, t.y);
      },
      progress() {},
      done() {
        inspectStack.dataset.renderState = "done";
      },
      error(message) {
        inspectStack.dataset.renderState = "error";
        paintMessage(inspectCtx, errorLines(message).errors.join("; ").slice(0, 80));
      },
    },
  );
}

let refineTimer = 0;
function orbitChanged(): void {
  state.orbit = { ...orbit };
  renderInspect(true);
  window.clearTimeout(refineTimer);
  refineTimer = window.setTimeout(() => {
    writeUrl();
    if (!dragging) renderInspect(false);
  }, 180);
}

let dragging: { x: number; y: number; yaw: number; pitch: number } | null = null;
inspectStack.addEventListener("pointerdown", (ev) => {
  dragging = { x: ev.clientX, y: ev.clientY, yaw: orbit.yaw, pitch: orbit.pitch };
  inspectStack.setPointerCapture(ev.pointerId);
  inspectStack.classList.add("dragging");
});
inspectStack.addEventListener("pointermove", (ev) => {
  if (dragging) {
    orbit.yaw = dragging.yaw - (ev.clientX - dragging.x) * 0.4;
    orbit.pitch = Math.max(-85, Math.min(85, dragging.pitch + (ev.clientY - dragging.y) * 0.4));
    orbitChanged();
    return;
  }
  hoverPick(ev, inspectStack, drawnInspect);
});
const endDrag = () => {
  if (!dragging) return;
  dragging = null;
  inspectStack.classList.remove("dragging");
  writeUrl();
  renderInspect(false);
};
inspectStack.addEventListener("pointerup", endDrag);
inspectStack.addEventListener("pointercancel", endDrag);
inspectStack.addEventListener("pointerleave", () => {
  if (!dragging) setHighlight(null);
});
inspectStack.addEventListener(
  "wheel",
  (ev) => {
    ev.preventDefault();
    orbit.distance = Math.max(0.2, Math.min(1e4, orbit.distance * Math.exp(ev.deltaY * 0.0015)));
    orbitChanged();
  },
  { passive: false },
);
inspectStack.addEventListener("keydown", (ev) => {
  const step = ev.shiftKey ? 15 : 5;
  let handled = true;
  switch (ev.key) {
    case "ArrowLeft":
      orbit.yaw -= step;
      break;
    case "ArrowRight":
      orbit.yaw += step;
      break;
    case "ArrowUp":
      orbit.pitch = Math.min(85, orbit.pitch + step);
      break;
    case "ArrowDown":
      orbit.pitch = Math.max(-85, orbit.pitch - step);
      break;
    case "+":
    case "=":
      orbit.distance = Math.max(0.2, orbit.distance / 1.15);
      break;
    case "-":
    case "_":
      orbit.distance *= 1.15;
      break;
    case "Home":
      if (info) orbit = defaultOrbit(info);
      break;
    default:
      handled = false;
  }
  if (handled) {
    ev.preventDefault();
    orbitChanged();
  }
});
$<HTMLButtonElement>("inspect-reset").addEventListener("click", () => {
  if (!info) return;
  orbit = defaultOrbit(info);
  state.orbit = null;
  writeUrl();
  renderInspect(false);
});

// ---------------------------------------------------------------------------------------------- overlays
function sizeOverlay(o: HTMLCanvasElement, base: HTMLCanvasElement): CanvasRenderingContext2D | null {
  const r = base.getBoundingClientRect();
  const dpr = window.devicePixelRatio || 1;
  const w = Math.max(1, Math.round(r.width * dpr));
  const h = Math.max(1, Math.round(r.height * dpr));
  if (o.width !== w || o.height !== h) {
    o.width = w;
    o.height = h;
  }
  const g = o.getContext("2d");
  if (!g) return null;
  g.setTransform(dpr, 0, 0, dpr, 0, 0);
  g.clearRect(0, 0, r.width, r.height);
  return g;
}

function drawOptions(pixelScale: number, labels: boolean) {
  return {
    pixelScale,
    // while stepping, the current step's ray is highlighted and what is not yet computed is faint
    highlight: highlight ?? stepper.current(),
    pending: stepper.pending(),
    settings: tree?.settings ?? info?.render ?? null,
    farDistance: info ? farDistanceFor(info) : 1000,
    labels,
    lineScale: document.body.classList.contains("presenter") ? 1.6 : 1,
  };
}

function drawMainOverlay(): void {
  const g = sizeOverlay(overlay, imageCanvas);
  drawnMain = [];
  if (!g || !info || !tree) return;
  const scale = imageCanvas.getBoundingClientRect().width / info.camera.width;
  drawnMain = drawTree(g, info.camera, flat, drawOptions(scale, true), { primaryAsPoint: true });
}

function drawInspectOverlay(): void {
  const g = sizeOverlay(inspectOverlay, inspectCanvas);
  drawnInspect = [];
  if (!g || !info) return;
  const cam = inspectCam();
  const scale = inspectCanvas.getBoundingClientRect().width / cam.width;
  const o = drawOptions(scale, false);
  drawSceneSchematic(g, cam, info, o, tree ? tree.pixel : null);
  if (tree) drawnInspect = drawTree(g, cam, flat, o, { primaryAsPoint: false });
}

function drawOverlays(): void {
  drawMainOverlay();
  drawInspectOverlay();
}

function resizeOverlays(): void {
  drawOverlays();
}
new ResizeObserver(resizeOverlays).observe(imageStack);
new ResizeObserver(() => drawInspectOverlay()).observe(inspectStack);

function hoverPick(ev: PointerEvent | MouseEvent, stack: HTMLElement, drawn: DrawnSegment[]): void {
  const r = stack.getBoundingClientRect();
  const id = pick(drawn, { x: ev.clientX - r.left, y: ev.clientY - r.top });
  if (id !== highlight) setHighlight(id, true);
}

// ---------------------------------------------------------------------------------------------- pixel selection
function selectPixel(x: number, y: number): void {
  if (!info) return;
  const cx = Math.max(0, Math.min(info.camera.width - 1, Math.floor(x)));
  const cy = Math.max(0, Math.min(info.camera.height - 1, Math.floor(y)));
  state.pixel = [cx, cy];
  selectedPixel.textContent = `${cx},${cy}`;
  writeUrl();
  retrace();
}

function retrace(): void {
  if (!info || !state.pixel) return;
  const [x, y] = state.pixel;
  const seq = ++traceSeq;
  const opts = optionsJson();
  treeEl.dataset.treeState = "loading";
  const t0 = performance.now();
  inspector.trace(sceneId, opts, x, y).then(
    (text) => {
      if (seq !== traceSeq) return;
      const t = JSON.parse(text) as RayTree;
      setTree(t, "");
      treeEl.dataset.options = opts;
      treeEl.dataset.pixel = `${x},${y}`;
      treeEl.dataset.traceMs = String(performance.now() - t0);
      treeEl.dataset.treeState = "ready";
    },
    (e: Error) => {
      if (seq !== traceSeq) return;
      setTree(null, `Could not trace pixel ${x},${y}: ${errorLines(e.message).errors.join("; ")}`);
      treeEl.dataset.treeState = "error";
    },
  );
}

imageStack.addEventListener("pointerdown", (ev) => {
  if (!info) return;
  const r = imageCanvas.getBoundingClientRect();
  const x = ((ev.clientX - r.left) / r.width) * info.camera.width;
  const y = ((ev.clientY - r.top) / r.height) * info.camera.height;
  imageStack.focus({ preventScroll: true });
  selectPixel(x, y);
});
imageStack.addEventListener("pointermove", (ev) => hoverPick(ev, imageStack, drawnMain));
imageStack.addEventListener("pointerleave", () => setHighlight(null));
imageStack.addEventListener("keydown", (ev) => {
  if (!info) return;
  const step = ev.shiftKey ? 10 : 1;
  const [x, y] = state.pixel ?? [Math.floor(info.camera.width / 2), Math.floor(info.camera.height / 2)];
  const moves: Record<string, [number, number]> = {
    ArrowLeft: [-step, 0],
    ArrowRight: [step, 0],
    ArrowUp: [0, -step],
    ArrowDown: [0, step],
  };
  const m = moves[ev.key];
  if (m) {
    ev.preventDefault();
    selectPixel(x + m[0], y + m[1]);
  } else if (ev.key === "Enter" || ev.key === " ") {
    ev.preventDefault();
    selectPixel(x, y);
  }
});

// ---------------------------------------------------------------------------------------------- tree panel
const domId = (id: string) => `node-${id.replace(/\./g, "-")}`;

function swatch(c: Vec3): HTMLElement {
  const s = document.createElement("span");
  s.className = "chip";
  const b = (v: number) => Math.round(Math.max(0, Math.min(1, v)) * 255);
  s.style.background = `rgb(${b(c[0])}, ${b(c[1])}, ${b(c[2])})`;
  s.setAttribute("aria-hidden", "true");
  return s;
}

function numsLine(n: RayNode): string {
  const parts: string[] = [`depth ${n.depth}`, `weight ${colour(n.weight)}`];
  if (n.hit) {
    parts.push(`t ${num(n.hit.t, 4)}`, `object #${n.hit.object} ${n.hit.object_type}`);
    parts.push(n.hit.entering ? "entering" : "leaving");
    parts.push(`n ${num(n.hit.n_in, 3)} → ${num(n.hit.n_out, 3)}`);
    const rf = n.hit.refraction;
    if (rf) {
      parts.push(
        rf.tir
          ? `θin ${num(rf.theta_in_deg, 3)}°, θout — (TIR: sin²θout ${num(rf.sin2_out, 3)} > 1)`
          : `θin ${num(rf.theta_in_deg, 3)}° → θout ${num(rf.theta_out_deg, 3)}°`,
      );
    }
  }
  if (n.kind === "shadow" && n.light_distance !== undefined)
    parts.push(`light at ${num(n.light_distance, 3)}`);
  if (n.offset_method) parts.push(`ε ${n.offset_method} ${num(n.offset_length, 2)}`);
  parts.push(`colour ${colour(n.color)}`);
  return parts.join(" · ");
}

function termsLine(n: RayNode): string {
  if (!n.terms) return "";
  const t = n.terms;
  return `emission ${colour(t.emission)} · ambient ${colour(t.ambient)} · diffuse ${colour(t.diffuse)} · specular ${colour(t.specular)} · reflected ${colour(t.reflected)} · transmitted ${colour(t.transmitted)}`;
}

function buildItem(f: FlatNode, children: FlatNode[], byParent: Map<string, FlatNode[]>): HTMLLIElement {
  const n = f.node;
  const settings = tree?.settings ?? null;
  const li = document.createElement("li");
  li.setAttribute("role", "treeitem");
  li.id = domId(f.id);
  li.dataset.testid = "ray-node";
  li.dataset.nodeId = f.id;
  li.dataset.kind = n.kind;
  li.dataset.depth = String(n.depth);
  if (n.hit) li.dataset.entering = String(n.hit.entering);
  if (n.hit?.self_hit) li.dataset.selfHit = "true";
  if (n.pruned) li.dataset.pruned = n.pruned;
  if (n.kind === "shadow") li.dataset.blocked = String(!!n.blocked);
  li.setAttribute("aria-level", String(f.level));
  li.setAttribute("aria-setsize", String(f.siblings));
  li.setAttribute("aria-posinset", String(f.index + 1));
  li.tabIndex = -1;
  const text = `${n.kind}, depth ${n.depth}: ${summary(n, settings)}`;
  li.setAttribute("aria-label", text);

  const row = document.createElement("div");
  row.className = "node-row";
  const tw = document.createElement("button");
  tw.type = "button";
  tw.className = "twisty";
  tw.tabIndex = -1;
  tw.setAttribute("aria-hidden", "true");
  tw.hidden = children.length === 0;
  tw.textContent = "▾";
  tw.addEventListener("click", (ev) => {
    ev.stopPropagation();
    toggle(li);
  });
  const main = document.createElement("div");
  main.className = "node-main";
  const badge = document.createElement("span");
  badge.className = n.pruned ? "badge pruned" : `badge kind-${n.kind}`;
  badge.textContent = n.kind;
  main.append(badge, swatch(n.color), document.createTextNode(summary(n, settings)));
  if (n.hit?.self_hit) {
    const tag = document.createElement("span");
    tag.className = "badge self-hit";
    tag.textContent = "self-intersection";
    tag.title = "this ray re-hit the surface it left (hit.self_hit): the offset was too small";
    main.append(tag);
  }
  const nums = document.createElement("div");
  nums.className = "node-nums";
  nums.textContent = numsLine(n);
  row.append(tw, main, nums);
  const tl = termsLine(n);
  if (tl) {
    const terms = document.createElement("div");
    terms.className = "node-nums";
    terms.textContent = tl;
    row.append(terms);
  }
  li.append(row);
  if (children.length) {
    li.setAttribute("aria-expanded", "true");
    const ul = document.createElement("ul");
    ul.setAttribute("role", "group");
    for (const c of children) ul.append(buildItem(c, byParent.get(c.id) ?? [], byParent));
    li.append(ul);
  }
  row.addEventListener("mouseenter", () => setHighlight(f.id, false));
  row.addEventListener("mouseleave", () => {
    if (highlight === f.id && document.activeElement !== li) setHighlight(null);
  });
  row.addEventListener("click", () => focusItem(li));
  li.addEventListener("focus", () => setHighlight(f.id, false));
  return li;
}

function setTree(t: RayTree | null, status: string): void {
  const prevPixel = tree ? tree.pixel.join(",") : null;
  tree = t;
  flat = t ? flatten(t) : [];
  highlight = null;
  treeEl.replaceChildren();
  nodeDetails.replaceChildren();
  treeStatus.textContent = status;
  treeStatus.hidden = status === "";
  if (t) {
    const byParent = new Map<string, FlatNode[]>();
    for (const f of flat) {
      if (f.parentId === null) continue;
      const list = byParent.get(f.parentId) ?? [];
      list.push(f);
      byParent.set(f.parentId, list);
    }
    const root = flat[0];
    if (root) {
      const li = buildItem(root, byParent.get(root.id) ?? [], byParent);
      li.tabIndex = 0;
      treeEl.append(li);
    }
    const p = t.pixel;
    selectedPixel.textContent = `${p[0]},${p[1]}`;
    treeStatus.hidden = false;
    treeStatus.textContent = `Pixel ${p[0]},${p[1]} → rgb8 (${t.rgb8.join(", ")}) · ${flat.length} ray${flat.length === 1 ? "" : "s"} · max_depth ${t.settings.max_depth}, min_contribution ${num(t.settings.min_contribution, 3)}, ε ${num(t.settings.epsilon, 3)} (${t.settings.offset})`;
    showDetails("0");
  } else {
    selectedPixel.textContent = state.pixel ? `${state.pixel[0]},${state.pixel[1]}` : "";
  }
  // The stepper follows the tree: the same pixel keeps its step (e.g. step= from a link), a new pixel
  // starts again at step 0 while stepping.
  if (t) {
    const samePixel = prevPixel === null || prevPixel === t.pixel.join(",");
    stepper.setTree(t, state.step === null ? null : samePixel ? state.step : 0);
    if (state.step !== stepper.step) {
      state.step = stepper.step;
      writeUrl();
    }
  } else stepper.setTree(null, null);
  imageStack.classList.toggle("has-tree", !!t);
  drawOverlays();
}

function visibleItems(): HTMLLIElement[] {
  return [...treeEl.querySelectorAll<HTMLLIElement>("li[role=treeitem]")].filter((li) => {
    for (
      let p = li.parentElement?.closest("li[role=treeitem]");
      p;
      p = p.parentElement?.closest("li[role=treeitem]")
    )
      if (p.getAttribute("aria-expanded") === "false") return false;
    return true;
  });
}

function focusItem(li: HTMLLIElement): void {
  for (const other of treeEl.querySelectorAll<HTMLLIElement>("li[role=treeitem]")) other.tabIndex = -1;
  li.tabIndex = 0;
  li.focus();
}

function toggle(li: HTMLLIElement, open?: boolean): void {
  if (!li.hasAttribute("aria-expanded")) return;
  const now = li.getAttribute("aria-expanded") === "true";
  li.setAttribute("aria-expanded", String(open ?? !now));
}

treeEl.addEventListener("keydown", (ev) => {
  const li = (ev.target as HTMLElement).closest<HTMLLIElement>("li[role=treeitem]");
  if (!li) return;
  const items = visibleItems();
  const i = items.indexOf(li);
  const go = (el: HTMLLIElement | undefined | null) => {
    if (el) focusItem(el);
  };
  const expanded = li.getAttribute("aria-expanded");
  switch (ev.key) {
    case "ArrowDown":
      go(items[i + 1]);
      break;
    case "ArrowUp":
      go(items[i - 1]);
      break;
    case "Home":
      go(items[0]);
      break;
    case "End":
      go(items[items.length - 1]);
      break;
    case "ArrowRight":
      if (expanded === "false") toggle(li, true);
      else if (expanded === "true") go(li.querySelector<HTMLLIElement>(":scope > ul > li"));
      break;
    case "ArrowLeft":
      if (expanded === "true") toggle(li, false);
      else go(li.parentElement?.closest<HTMLLIElement>("li[role=treeitem]"));
      break;
    case "Enter":
    case " ":
      toggle(li);
      break;
    case "*":
      for (const s of li.parentElement?.querySelectorAll<HTMLLIElement>(":scope > li[aria-expanded]") ?? [])
        toggle(s, true);
      break;
    default:
      return;
  }
  ev.preventDefault();
});
treeEl.addEventListener("focusout", (ev) => {
  if (!treeEl.contains(ev.relatedTarget as Node | null)) setHighlight(null);
});
$<HTMLButtonElement>("expand-all").addEventListener("click", () => {
  for (const li of treeEl.querySelectorAll<HTMLLIElement>("li[aria-expanded]")) toggle(li, true);
});
$<HTMLButtonElement>("collapse-all").addEventListener("click", () => {
  for (const li of treeEl.querySelectorAll<HTMLLIElement>("li[aria-expanded]"))
    toggle(li, li.dataset.nodeId === "0");
});

function setHighlight(id: string | null, fromView = false): void {
  if (id === highlight) return;
  highlight = id;
  for (const el of treeEl.querySelectorAll(".hl")) el.classList.remove("hl");
  if (id) {
    const li = document.getElementById(domId(id));
    li?.classList.add("hl");
    if (fromView && li) {
      // reveal it
      for (
        let p = li.parentElement?.closest("li[role=treeitem]");
        p;
        p = p.parentElement?.closest("li[role=treeitem]")
      )
        p.setAttribute("aria-expanded", "true");
      const row = li.querySelector<HTMLElement>(".node-row");
      if (row) revealInPanel(row);
    }
    showDetails(id);
  }
  drawOverlays();
}

/** Scrolls the tree panel (only it, never the page) so that `row` is visible. */
function revealInPanel(row: HTMLElement): void {
  const panel = document.getElementById("tree-panel");
  if (!panel) return;
  const p = panel.getBoundingClientRect();
  const r = row.getBoundingClientRect();
  if (r.top < p.top) panel.scrollTop -= p.top - r.top + 8;
  else if (r.bottom > p.bottom) panel.scrollTop += r.bottom - p.bottom + 8;
}

function showDetails(id: string): void {
  if (!tree) return;
  const n = findNode(tree, id);
  if (!n) return;
  const rows: [string, string][] = [
    ["ray", `${n.kind}, depth ${n.depth}`],
    ["origin", vec(n.origin, 4)],
    ["direction", vec(n.direction, 4)],
    ["weight", colour(n.weight, 4)],
  ];
  if (n.surface_point) rows.push(["surface point", vec(n.surface_point, 6)]);
  if (n.offset)
    rows.push(["ε offset", `${vec(n.offset, 3)} · |offset| ${num(n.offset_length, 3)} (${n.offset_method})`]);
  if (n.kind === "shadow") {
    rows.push([
      "light",
      `#${n.light ?? "?"} at ${vec(n.light_position ?? null)} · distance ${num(n.light_distance, 4)}`,
    ]);
    rows.push([
      "verdict",
      n.pruned ? prunedLabel(n, tree.settings) : n.blocked ? `blocked by object #${n.hit?.object}` : "lit",
    ]);
  }
  if (n.hit) {
    const h = n.hit;
    rows.push([
      "hit",
      `${h.material} ${h.object_type} #${h.object}${h.triangle !== null ? ` triangle ${h.triangle}` : ""} at t = ${num(h.t, 6)}`,
    ]);
    rows.push(["point", vec(h.point, 5)]);
    rows.push(["normal (toward ray start)", vec(h.normal, 4)]);
    rows.push([
      "side",
      `${h.entering ? "entering" : "leaving"} · n_in ${num(h.n_in, 4)} → n_out ${num(h.n_out, 4)}`,
    ]);
    if (h.refraction) {
      const r = h.refraction;
      rows.push([
        "Snell",
        `β = ${num(r.beta, 4)} · cos θin ${num(r.cos_in, 4)} · θin ${num(r.theta_in_deg, 4)}° · sin²θout ${num(r.sin2_out, 4)} · θout ${r.theta_out_deg === null ? "— (total internal reflection)" : `${num(r.theta_out_deg, 4)}°`}`,
      ]);
    }
  } else if (n.kind !== "shadow" && !n.pruned)
    rows.push(["hit", "none: the ray leaves the scene (background)"]);
  if (n.terms) rows.push(["terms", termsLine(n)]);
  rows.push(["colour", colour(n.color, 4)]);
  if (n.pruned) rows.push(["pruned", prunedLabel(n, tree.settings)]);
  const dl = document.createElement("dl");
  for (const [k, v] of rows) {
    const dt = document.createElement("dt");
    dt.textContent = k;
    const dd = document.createElement("dd");
    dd.textContent = v;
    dl.append(dt, dd);
  }
  const h = document.createElement("h4");
  h.textContent = "Selected ray";
  h.style.margin = "0 0 4px";
  h.style.color = n.pruned ? "var(--pruned)" : KIND_COLOURS[n.kind];
  nodeDetails.replaceChildren(h, dl);
}

// ---------------------------------------------------------------------------------------------- controls wiring
for (const input of [maxDepthInput, minContribInput, epsilonInput]) {
  input.addEventListener("input", () => {
    window.clearTimeout(optionsDebounce);
    optionsDebounce = window.setTimeout(controlsChanged, 250);
  });
  input.addEventListener("change", () => {
    window.clearTimeout(optionsDebounce);
    controlsChanged();
  });
}
offsetSelect.addEventListener("change", controlsChanged);
$<HTMLButtonElement>("reset-settings").addEventListener("click", () => {
  state = { ...state, max_depth: null, min_contribution: null, epsilon: null, offset: null, off: [] };
  syncControls();
  optionsChanged();
});
$<HTMLButtonElement>("copy-link").addEventListener("click", async (ev) => {
  const btn = ev.currentTarget as HTMLButtonElement;
  try {
    await navigator.clipboard.writeText(location.href);
    btn.textContent = "Link copied";
  } catch {
    btn.textContent = "Copy failed: use the address bar";
  }
  window.setTimeout(() => {
    btn.textContent = "Copy link to this view";
  }, 1800);
});
$<HTMLFormElement>("controls").addEventListener("submit", (ev) => ev.preventDefault());
lessonSelect.addEventListener("change", () => {
  const l = catalog.lessons.find((x) => x.id === lessonSelect.value) ?? null;
  state = { ...emptyState(), lesson: l?.id ?? null, workers: state.workers };
  buildTermSwitches();
  void openLesson(l, l?.pixel ?? null);
});
$<HTMLButtonElement>("scene-apply").addEventListener("click", () => {
  // validated first: a bad scene shows its errors and keeps the last good render (editor.ts)
  editor.applyNow();
});
$<HTMLButtonElement>("scene-reset").addEventListener("click", () => {
  editor.reset();
  void openLesson(lesson, state.pixel);
});

// Test and tooling hook (read-only views of the page's state).
Object.assign(window, {
  rayTreeLab: {
    sceneInfo: () => info,
    tree: () => tree,
    state: () => ({ ...state }),
    stepper: () => ({
      step: stepper.step,
      current: stepper.current(),
      steps: stepper.steps.map((s) => ({
        kind: s.kind,
        nodeId: s.nodeId,
        line: s.line,
        frames: s.frames.length,
      })),
    }),
    renderMarkdown: renderLessonHtml,
    workers: workerCount,
  },
});

// ---------------------------------------------------------------------------------------------- labs (issue 4)
/** Sets render settings as overrides (a value equal to the scene's own is no override). */
function applySettings(s: Partial<RenderSettings>): void {
  const r = info?.render;
  const same = (a: number, b: number | undefined) =>
    b !== undefined && Math.abs(a - b) <= 1e-7 * Math.max(1, Math.abs(b));
  if (s.max_depth !== undefined) state.max_depth = s.max_depth === r?.max_depth ? null : s.max_depth;
  if (s.min_contribution !== undefined)
    state.min_contribution = same(s.min_contribution, r?.min_contribution) ? null : s.min_contribution;
  if (s.epsilon !== undefined) state.epsilon = same(s.epsilon, r?.epsilon) ? null : s.epsilon;
  if (s.offset !== undefined) state.offset = s.offset === r?.offset ? null : s.offset;
  syncControls();
  optionsChanged();
}
const labHost: LabHost = {
  makeWorker,
  workerCount,
  info: () => info,
  sceneId: () => sceneId,
  sceneJson: () => sceneJson,
  options: optionsObject,
  effective: () => {
    const r = info?.render;
    if (!r) return null;
    return {
      max_depth: state.max_depth ?? r.max_depth,
      min_contribution: state.min_contribution ?? r.min_contribution,
      epsilon: state.epsilon ?? r.epsilon,
      offset: state.offset ?? r.offset,
    };
  },
  apply: applySettings,
  async openPreset(p) {
    const l = catalog.lessons.find((x) => x.id === "epsilon") ?? lesson;
    lesson = l;
    customScene = false;
    if (!p.settings) state = { ...state, lesson: l?.id ?? null, pixel: state.pixel ?? p.pixel };
    else {
      state = { ...emptyState(), lesson: l?.id ?? null, workers: state.workers, pixel: p.pixel };
      if (p.settings.offset !== undefined) state.offset = p.settings.offset;
      if (p.settings.epsilon !== undefined) state.epsilon = p.settings.epsilon;
      if (p.settings.max_depth !== undefined) state.max_depth = p.settings.max_depth;
      if (p.settings.min_contribution !== undefined) state.min_contribution = p.settings.min_contribution;
      buildTermSwitches();
    }
    showLesson(l);
    lessonTitle.textContent = p.title;
    lessonSummary.textContent = p.summary;
    sceneJson = p.sceneJson;
    sceneText.value = p.sceneJson;
    writeUrl();
    await loadScene(sceneJson);
  },
  writeUrl,
  imageStack,
  imageCanvas,
  overlay,
};
const epsilonLab = new EpsilonLab(labHost, labState);
// in the settings panel, after the form: next to the offset and epsilon it drives
document.getElementById("controls")?.after(epsilonLab.root);
const speedPanel = new SpeedPanel(labHost, labState);
document.querySelector("main.layout")?.after(speedPanel.root);
const labs = {
  sceneLoaded() {
    epsilonLab.sceneLoaded();
    speedPanel.sceneLoaded();
  },
  optionsChanged() {
    epsilonLab.optionsChanged();
    speedPanel.optionsChanged();
  },
};
urlProblems.push(...epsilonLab.problems);
lessonSelect.addEventListener("change", () => {
  epsilonLab.leavePreset();
  writeUrl();
});
$<HTMLButtonElement>("scene-reset").addEventListener("click", () => {
  epsilonLab.leavePreset();
  writeUrl();
});

// ---------------------------------------------------------------------------------------------- start
buildTermSwitches();
populateLessons();
if (state.pixel === null && sceneBox.open) sceneBox.open = false;
{
  const l = chooseLesson();
  const pixel = state.pixel ?? l?.pixel ?? null;
  if (state.lesson === null && l) state.lesson = l.id;
  if (!epsilonLab.openFromUrl()) void openLesson(l, pixel);
}
