// The app page (index.html): builds the app object and its panels and wires them together. Each
// panel owns its DOM and listeners; the app's state lives in `app.store` (app/app.ts).

import { App } from "../../app/app";
import { followApp, labsHost } from "../../app/labsHost";
import { ProblemsPanel } from "../../app/problemsPanel";
import { SettingsPanel } from "../../app/settingsPanel";
import { SharePanel } from "../../app/sharePanel";
import { diagnosticText } from "../../core/errors";
import { SceneEditor } from "../../edit/editor";
import { SCENE_FRAGMENT_KEY, withFragmentField } from "../../edit/sceneLink";
import { incomingScene, type SharedScene } from "../../edit/sharedScene";
import { validateScene } from "../../edit/validateScene";
import { ImageView, OverlaySwitch } from "../../inspect/imageView";
import { InspectView } from "../../inspect/inspectView";
import type { RayFocus } from "../../inspect/overlay";
import { RayFilter } from "../../inspect/rayFilter";
import { TreePanel } from "../../inspect/treePanel";
import { EpsilonLab } from "../../labs/epsilonLab";
import { SpeedPanel } from "../../labs/speedPanel";
import { ColumnSplitter } from "../../lib/columnSplitter";
import { $ } from "../../lib/dom";
import { parseState } from "../../lib/urlState";
import { RenderPool } from "../../render/pool";
import { LessonPanel, sceneTitle } from "../../teach/lessonPanel";
import { type Lesson, loadCatalog } from "../../teach/lessons";
import { renderLessonHtml } from "../../teach/lessonText";
import { parseMarkdownOffThread } from "../../teach/markdownOffThread";
import { openPack } from "../../teach/packCheck";
import { packLoading, packProblem, showPackReport } from "../../teach/packReport";
import { Presenter } from "../../teach/presenter";
import { Stepper } from "../../teach/stepper";
import { followTree } from "../../teach/stepperBinding";
import { AbPanel } from "../../views/abPanel";
import { StatsService } from "../../views/statsRender";
import { ViewPanel } from "../../views/viewPanel";

const parsed = parseState(location.search);
const app = new App({
  catalog: loadCatalog(),
  search: location.search,
  view: parsed.state,
  urlProblems: parsed.problems,
});
const { store } = app;
// ?lessons=URL: a lesson pack is fetched and its lessons checked by the core (a tracer worker of its
// own) before the lesson menu and list are built, so its lessons are listed beside the built-in ones.
const packReportEl = document.createElement("div");
packReportEl.className = "pack-report-slot";
if (app.packUrl) {
  $<HTMLElement>("lesson-nav").before(packReportEl);
  $<HTMLDetailsElement>("lesson-list-box").open = true;
  const progress = packLoading(packReportEl, app.packUrl);
  const report = await openPack(app.catalog, app.packUrl, {
    progress,
    fetch: (url, init) => fetch(url, init),
    pageHref: location.href,
    markdown: parseMarkdownOffThread,
    tracer: () => new RenderPool({ size: 1, make: () => app.makeWorker() }),
  });
  showPackReport(packReportEl, report);
  const problem = packProblem(report);
  if (problem) app.catalog.problems.push(problem);
}
store.watch(
  (s) => s.view,
  () => app.writeUrl(),
);

const imageStack = $<HTMLDivElement>("image-stack");
const imageCanvas = $<HTMLCanvasElement>("image");
const overlay = $<HTMLCanvasElement>("overlay");
const treeEl = $<HTMLUListElement>("ray-tree");
const sceneBox = $<HTMLDetailsElement>("scene-box");

// The step-through debugger over the selected pixel's tree.
const stepper = new Stepper($<HTMLDivElement>("stepper"), {
  treeEl,
  onChange: (step) => app.setView({ step }),
});
// Focus mode and the depth filter (F, D): which rays both overlays draw.
const rayFilter = new RayFilter(
  {
    focus: document.getElementById("focus-toggle") as HTMLButtonElement | null,
    depth: document.getElementById("depth-filter") as HTMLSelectElement | null,
  },
  () => drawOverlays(),
);
const focus: RayFocus = {
  // while stepping, the current step's ray is highlighted and what is not yet computed is faint
  highlight: () => app.state.highlight ?? stepper.current(),
  pending: () => stepper.pending(),
  // focus mode follows the ray chosen in the tree panel, else the stepper's (not the pointer over the image)
  selected: () => (app.state.highlightFromView ? null : app.state.highlight) ?? stepper.current(),
  rays: (flat) => rayFilter.visible(flat, focus.selected?.() ?? null),
  focused: () => rayFilter.focused,
};

const settings = new SettingsPanel(app, {
  form: $<HTMLFormElement>("controls"),
  maxDepth: $<HTMLInputElement>("max-depth"),
  minContribution: $<HTMLInputElement>("min-contribution"),
  epsilon: $<HTMLInputElement>("epsilon"),
  offset: $<HTMLSelectElement>("offset"),
  terms: $<HTMLDivElement>("term-switches"),
  reset: $<HTMLButtonElement>("reset-settings"),
  error: $<HTMLParagraphElement>("options-error"),
});
const image = new ImageView(
  app,
  {
    stack: imageStack,
    canvas: imageCanvas,
    overlay,
    progress: $<HTMLProgressElement>("progress"),
    stats: $<HTMLSpanElement>("render-stats"),
  },
  focus,
);
const inspect = new InspectView(
  app,
  {
    stack: $<HTMLDivElement>("inspect-stack"),
    canvas: $<HTMLCanvasElement>("inspect"),
    overlay: $<HTMLCanvasElement>("inspect-overlay"),
    reset: $<HTMLButtonElement>("inspect-reset"),
  },
  focus,
  () => image.rendering,
);
image.onFrameDone = () => inspect.mainFrameDone();
const overlaySwitch = new OverlaySwitch(
  document.getElementById("overlay-toggle") as HTMLButtonElement | null,
  [image, inspect],
);
image.onRenderError = (lines) => settings.showRenderError(lines);
image.onTimeAgain = () => app.refresh();
new TreePanel(app, {
  panel: $<HTMLElement>("tree-panel"),
  tree: treeEl,
  status: $<HTMLParagraphElement>("tree-status"),
  details: $<HTMLDivElement>("node-details"),
  pixel: $<HTMLOutputElement>("selected-pixel"),
  expandAll: $<HTMLButtonElement>("expand-all"),
  collapseAll: $<HTMLButtonElement>("collapse-all"),
});
followTree(app, stepper);
new ProblemsPanel(app, $<HTMLDivElement>("scene-errors"));

// The whole-image views: the view switch over the image (maps of the recursion at every pixel).
const statsService = new StatsService(app.renderPool);
// The view switch goes with the image panel's tools in its head, never over the image itself.
const imageTools = imageStack.closest(".image-panel")?.querySelector<HTMLElement>(".panel-head .panel-tools");
if (!imageTools) throw new Error("index.html: the image panel has no .panel-head .panel-tools");
const viewPanel = new ViewPanel(app, statsService, { imageStack, overlay, tools: imageTools });
// The A/B comparison of two settings or two scene revisions, down to the differing rays of the
// selected pixel (pinned revisions are kept per lesson, like edits).
const abPanel = new AbPanel(
  app,
  statsService,
  treeEl,
  (() => {
    try {
      return window.localStorage;
    } catch {
      return null;
    }
  })(),
);
// Both under the image's figures (the rays by kind and the timing line come first).
// Under the image's figures (its timing line), in the image's panel: not inside the image's frame,
// which sizes and centres the image alone.
const imagePanel = imageStack.closest(".image-panel") ?? imageStack.parentElement;
const imageFigures = imagePanel?.querySelector(".render-timing") ?? imageStack;
imageFigures.after(viewPanel.root, abPanel.root);

const drawOverlays = () => {
  image.drawOverlay();
  inspect.drawOverlay();
};
// The overlays follow the tree, the highlighted ray, the stepper's step and presenter mode.
store.watch(
  (s) => s.flat,
  (flat) => rayFilter.setTree(flat),
);
store.watch((s) => s.tree, drawOverlays);
store.watch((s) => s.highlight, drawOverlays);
store.watch((s) => s.view.step, drawOverlays);
store.watch((s) => s.view.presenter, drawOverlays);

new SharePanel(
  app,
  {
    copyLink: $<HTMLButtonElement>("copy-link"),
    shareBox: document.getElementById("share-box"),
    shareLink: document.getElementById("share-link") as HTMLInputElement | null,
    shareNote: document.getElementById("share-note"),
    copyEmbed: document.getElementById("copy-embed") as HTMLButtonElement | null,
    embedBox: document.getElementById("embed-box"),
    embedCode: document.getElementById("embed-code") as HTMLTextAreaElement | null,
    embedClose: document.getElementById("embed-close") as HTMLButtonElement | null,
    exportPng: document.getElementById("export-png") as HTMLButtonElement | null,
    image: imageCanvas,
    overlay,
  },
  drawOverlays,
);

// A scene that came with the link (#scene= or ?scene=URL): shown for the link's lesson until it is
// edited, reset or left (then the link's scene part is dropped from the address bar).
let shared: SharedScene | null = null;
function dropShared(): void {
  if (!shared && !app.view.scene) return;
  shared = null;
  // Only the scene's field: the A/B's pinned revision (#sceneb=) stays while it is in use.
  if (location.hash)
    history.replaceState(
      null,
      "",
      `${location.pathname}${location.search}${withFragmentField(location.hash, SCENE_FRAGMENT_KEY, null)}`,
    );
  if (app.view.scene) app.setView({ scene: null });
}

const editor = new SceneEditor({
  parent: $<HTMLDivElement>("scene-editor"),
  container: sceneBox,
  storage: (() => {
    try {
      return window.localStorage;
    } catch {
      return null;
    }
  })(),
  validate: validateScene,
  apply: (text) => void app.useScene(text),
  showErrors: (lines) => app.setEditorErrors(lines),
  lessonId: () => app.state.lesson?.id ?? null,
  lessonScene: () => app.state.lesson?.sceneJson ?? "",
  edited: dropShared,
});
// The code editor (CodeMirror) is loaded when the scene box is first opened.
sceneBox.addEventListener("toggle", () => {
  if (sceneBox.open) void editor.load();
});
if (sceneBox.open) void editor.load();
const sceneFor = (l: Lesson) =>
  shared
    ? editor.openShared(shared.text, shared.source, shared.valid === false ? l.sceneJson : shared.text)
    : editor.open(l.id, l.sceneJson);

const presenter = new Presenter({
  button: document.getElementById("presenter-toggle") as HTMLButtonElement | null,
  initial: app.view.presenter,
  onToggle: (on) => {
    app.setView({ presenter: on });
    stepper.presenterKeys(on);
  },
  advance: () => stepper.act("next"),
  back: () => stepper.act("back"),
  panelsButton: document.getElementById("presenter-panels") as HTMLButtonElement | null,
  covered: document.getElementById("stepper-panel"),
  onLayout: () => {
    image.refit();
    drawOverlays();
    // the drawer just opened: its tree shows the current ray, wherever the stepper took it meanwhile
    if (document.body.classList.contains("presenter-panels")) stepper.revealCurrent();
  },
});
stepper.presenterKeys(presenter.enabled);
// The splitter between the image column and the stepper's (layout.css).
const layoutGrid = document.querySelector<HTMLElement>("main.layout");
if (layoutGrid)
  new ColumnSplitter({
    grid: layoutGrid,
    first: imageStack.closest<HTMLElement>(".image-panel") ?? imageStack,
    second: $<HTMLElement>("stepper-panel"),
    initial: 56,
    min: 30,
    max: 75,
    storageKey: "raytree.layout.mainColumn",
    storage: (() => {
      try {
        return window.localStorage;
      } catch {
        return null;
      }
    })(),
    onChange: () => image.refit(),
  });
// The presenter's keys first, before the focused control's own (a clicker steps whatever was
// clicked last; teach/presenter.ts).
document.addEventListener(
  "keydown",
  (ev) => {
    if (presenter.handleKey(ev)) {
      ev.preventDefault();
      ev.stopPropagation();
    }
  },
  true,
);
document.addEventListener("keydown", (ev) => {
  if (overlaySwitch.handleKey(ev) || rayFilter.handleKey(ev) || stepper.handleKey(ev)) ev.preventDefault();
});

// The labs: the epsilon lab in the settings panel (next to the offset and epsilon it drives), the
// speed-vs-error panel under the layout.
const host = labsHost(app, { imageStack, imageCanvas, overlay }, (text) => {
  dropShared();
  editor.show(text);
});
const epsilonLab = new EpsilonLab(host, app.labState);
$<HTMLFormElement>("controls").after(epsilonLab.root);
const speedPanel = new SpeedPanel(host, app.labState);
document.querySelector("main.layout")?.after(speedPanel.root);
followApp(app, [epsilonLab, speedPanel]);
for (const p of epsilonLab.problems) app.addUrlProblem(p);

/** Choosing a lesson (menu, list, prev/next) opens it in a clean view. */
function chooseLesson(l: Lesson | null): void {
  epsilonLab.leavePreset();
  dropShared();
  void app.openLesson(l, l?.pixel ?? null, sceneFor, app.freshView(l?.id ?? null));
  app.writeUrl();
}
new LessonPanel(
  app,
  {
    select: $<HTMLSelectElement>("lesson-select"),
    title: $<HTMLHeadingElement>("lesson-title"),
    summary: $<HTMLParagraphElement>("lesson-summary"),
    list: $<HTMLElement>("lesson-nav"),
    question: $<HTMLDivElement>("lesson-question"),
    body: $<HTMLDivElement>("lesson-body"),
    prev: document.getElementById("lesson-prev") as HTMLButtonElement | null,
    next: document.getElementById("lesson-next") as HTMLButtonElement | null,
    scenes: document.getElementById("lesson-scenes"),
  },
  chooseLesson,
  renderLessonHtml,
  {
    open(l, scene) {
      epsilonLab.leavePreset();
      if (!scene) {
        void app.openLesson(l, app.view.pixel, sceneFor);
        return;
      }
      // The editor shows the other scene (it is not kept as an edit of the lesson); the header names it.
      dropShared();
      editor.show(scene.sceneJson);
      void app.useScene(scene.sceneJson, {
        preset: { title: sceneTitle(l, scene), summary: scene.summary },
        customScene: false,
      });
    },
    warnings: (text) => validateScene(text).then((r) => r.warnings.map(diagnosticText)),
  },
);
// "Pin this scene as B" under the editor too: the instructor pins, then goes on editing.
$<HTMLButtonElement>("scene-reset").after(abPanel.pinButton("scene-pin"));
$<HTMLButtonElement>("scene-apply").addEventListener("click", () => {
  // validated first: a bad scene shows its errors and keeps the last good render (editor.ts)
  editor.applyNow();
});
$<HTMLButtonElement>("scene-reset").addEventListener("click", () => {
  epsilonLab.leavePreset();
  dropShared();
  editor.reset();
  void app.openLesson(app.state.lesson, app.view.pixel, sceneFor);
  app.writeUrl();
});

// Test and tooling hook (read-only views of the page's state).
Object.assign(window, {
  rayTreeLab: {
    sceneInfo: () => app.info,
    tree: () => app.state.tree,
    state: () => ({ ...app.view }),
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
    pack: () => app.catalog.pack ?? null,
    /** The scene editor's text (it draws only the lines in view, so the DOM does not hold it all). */
    editorText: () => editor.text,
    workers: app.workerCount,
  },
});

// Start: the link's lesson (or the default) at the link's pixel (or the lesson's), unless the link
// opens an epsilon-lab preset; with the link's scene (#scene=, ?scene=URL) when it has one.
if (app.view.pixel === null && sceneBox.open) sceneBox.open = false;
void (async () => {
  const l = app.chooseLesson();
  const pixel = app.view.pixel ?? l?.pixel ?? null;
  if (app.view.lesson === null && l) app.setView({ lesson: l.id });
  if (epsilonLab.openFromUrl()) return;
  // The A/B's pinned revision a link carries (#sceneb=), checked by the core's validator.
  void abPanel.adoptLinkPin(location.hash, l?.id ?? null, validateScene);
  const incoming = await incomingScene(location.hash, app.view.scene, location.href);
  if (incoming && "error" in incoming) {
    app.addUrlProblem(incoming.error);
    dropShared();
  } else if (incoming) {
    // checked first: an invalid scene from a link shows its errors in the editor over the lesson's
    // scene (like a bad edit), never a blank image
    const ok = await validateScene(incoming.text).then(
      (r) => r.ok,
      () => true,
    );
    shared = { ...incoming, valid: ok };
    if (!ok) void editor.load().then(() => sceneBox.setAttribute("open", ""));
  }
  void app.openLesson(l, pixel, sceneFor);
})();
