// The app's one shared object: its state (a Store every panel subscribes to), the workers, and the
// few commands that change more than one panel's part (open a lesson, load a scene, select a pixel,
// change the settings). Panels own their DOM and listeners; each part declares what it needs of the
// page (inspect/host.ts, teach/host.ts, labs/labHost.ts) and this object provides it. Nothing here
// touches the DOM except the URL.

import { errorLines } from "../core/errors";
import type { Diagnostic, RayTree, RenderSettings, SceneInfo, TracerOptions } from "../core/types";
import type { InspectHost, InspectState } from "../inspect/host";
import { flatten } from "../inspect/treeText";
import { type LabState, labParams, parseLabState, withParams } from "../labs/labState";
import { Store } from "../lib/store";
import {
  emptyState,
  insideImage,
  linkPixelOutside,
  optionsJsonOf,
  serializeState,
  tracerOptions,
  type UrlState,
} from "../lib/urlState";
import { RenderPool } from "../render/pool";
import type { WorkerLike } from "../render/protocol";
import { simdPreference, workerName } from "../render/simd";
import { tracerWorker } from "../render/tracerWorker";
import type { TeachHost, TeachState } from "../teach/host";
import type { Lesson, LessonCatalog } from "../teach/lessons";
import { withLessonSettings } from "../teach/lessonView";
import { packParam, withPackParam } from "../teach/pack";
import type { ViewsAppState, ViewsHost } from "../views/host";
import { parseViewsState, type ViewsState, viewsParams } from "../views/viewState";

/** What the problems panel lists; every list is shown under its own heading. */
export interface Problems {
  /** Why the scene in use could not be loaded (its diagnostics, one line each). */
  load: string[];
  loadWarnings: Diagnostic[];
  /** The scene editor's text has errors (the image keeps the last valid scene). */
  editor: string[];
  /** Parts of the link that were ignored. */
  url: string[];
}

/**
 * The page's state: what the inspection panels read (inspect/host.ts), what the teaching panels
 * read (teach/host.ts), and the app's own part.
 */
export interface AppState extends InspectState, TeachState, ViewsAppState {
  /** The scene text in use: the lesson's, or the user's edit from the scene box. */
  sceneJson: string;
  problems: Problems;
}

/** The options the view renders with, as the workers receive them: equal strings, equal options. */
export const optionsKey = (s: Readonly<AppState>): string => optionsJsonOf(s.view);

const sameNumber = (a: number, b: number | undefined) =>
  b !== undefined && Math.abs(a - b) <= 1e-7 * Math.max(1, Math.abs(b));

export class App implements InspectHost, TeachHost, ViewsHost {
  readonly store: Store<AppState>;
  readonly catalog: LessonCatalog;
  /** The labs' part of the URL (lab=epsilon|speed, preset, highlight, sweep=small; labState.ts). */
  readonly labState: LabState;
  /** ?simd=0 forces the plain wasm build, ?simd=1 the SIMD one; by default the workers detect it. */
  readonly simdPref: ReturnType<typeof simdPreference>;
  /** ?lessons=URL: the lesson pack the page opened (teach/pack.ts); kept in every link. */
  readonly packUrl: string | null;
  /** The selected pixel is the link's (pixel=): no scene has been loaded since the page opened. */
  private linkPixel: boolean;
  /** The pixel the scene on show comes with: its lesson's, or its epsilon-lab preset's. */
  private ownPixel: readonly [number, number] | null = null;
  readonly workerCount: number;
  /** The main image's workers (two tiles in flight each: the next is queued when one finishes). */
  readonly renderPool: RenderPool;
  /** A separate tracer for clicks and the inspection view, so neither waits for the main render. */
  readonly inspector: RenderPool;
  private sceneSeq = 0;
  private traceSeq = 0;

  private readonly workerFactory: (() => WorkerLike) | null;

  constructor(o: {
    catalog: LessonCatalog;
    search: string;
    view: UrlState;
    urlProblems: string[];
    /** Makes a tracer worker (tests pass fakes); by default a module worker running render/worker.ts. */
    makeWorker?: () => WorkerLike;
  }) {
    this.catalog = o.catalog;
    this.workerFactory = o.makeWorker ?? null;
    const lab = parseLabState(o.search);
    const views = parseViewsState(o.search);
    this.labState = lab.state;
    this.simdPref = simdPreference(o.search);
    this.packUrl = packParam(o.search);
    this.linkPixel = o.view.pixel !== null;
    this.workerCount = o.view.workers ?? Math.max(1, Math.min(8, navigator.hardwareConcurrency || 2));
    // Factories, not workers: a worker that traps, errors or overruns a deadline is replaced.
    const make = () => this.makeWorker();
    this.renderPool = new RenderPool({ size: this.workerCount, make }, () => performance.now(), {
      inFlight: 2,
    });
    this.inspector = new RenderPool({ size: 1, make });
    this.store = new Store<AppState>({
      view: o.view,
      lesson: null,
      sceneJson: "",
      customScene: false,
      preset: null,
      scene: null,
      sceneState: "none",
      tree: null,
      flat: [],
      treeStatus: "",
      treeState: "none",
      treeTrace: null,
      highlight: null,
      highlightFromView: false,
      problems: {
        load: [],
        loadWarnings: [],
        editor: [],
        url: [...o.urlProblems, ...lab.problems, ...views.problems],
      },
      views: views.state,
      refreshes: 0,
    });
    // New settings: the selected pixel is traced again (the views re-render on the same change).
    this.store.watch(optionsKey, () => this.retrace());
  }

  get state(): Readonly<AppState> {
    return this.store.state;
  }
  get view(): Readonly<UrlState> {
    return this.store.state.view;
  }
  get info(): SceneInfo | null {
    return this.store.state.scene?.info ?? null;
  }

  makeWorker(): WorkerLike {
    if (this.workerFactory) return this.workerFactory();
    return tracerWorker(workerName("raytree", this.simdPref));
  }

  /** Changes the view (the URL follows, and every panel watching the changed part). */
  setView(patch: Partial<UrlState>): void {
    this.store.update({ view: { ...this.view, ...patch } });
  }

  /** The options the main view renders with (overrides and term switches). */
  options(): TracerOptions {
    return tracerOptions(this.view);
  }
  optionsJson(): string {
    return JSON.stringify(this.options());
  }

  /** The settings in effect: the view's overrides over the scene's render block. */
  effective(): RenderSettings | null {
    const r = this.info?.render;
    if (!r) return null;
    const v = this.view;
    return {
      max_depth: v.max_depth ?? r.max_depth,
      min_contribution: v.min_contribution ?? r.min_contribution,
      epsilon: v.epsilon ?? r.epsilon,
      offset: v.offset ?? r.offset,
    };
  }

  /** Sets render settings as overrides (a value equal to the scene's own is no override). */
  applySettings(s: Partial<RenderSettings>): void {
    const r = this.info?.render;
    const patch: Partial<UrlState> = {};
    if (s.max_depth !== undefined) patch.max_depth = s.max_depth === r?.max_depth ? null : s.max_depth;
    if (s.min_contribution !== undefined)
      patch.min_contribution = sameNumber(s.min_contribution, r?.min_contribution)
        ? null
        : s.min_contribution;
    if (s.epsilon !== undefined) patch.epsilon = sameNumber(s.epsilon, r?.epsilon) ? null : s.epsilon;
    if (s.offset !== undefined) patch.offset = s.offset === r?.offset ? null : s.offset;
    this.setView(patch);
  }

  /** Changes the whole-image views' state (view=, ab=, abmode=; the URL follows). */
  setViews(patch: Partial<ViewsState>): void {
    this.store.update({ views: { ...this.state.views, ...patch } });
    this.writeUrl();
  }

  /** The tree of pixel (x, y) traced with `options` (the A/B comparison's B), from the click tracer. */
  async traceWith(options: string, x: number, y: number): Promise<RayTree> {
    const scene = this.state.scene;
    if (!scene) throw new Error("no scene");
    return JSON.parse(await this.inspector.trace(scene.id, options, x, y)) as RayTree;
  }

  /** Renders the image again with the same settings (e.g. to time a frame). */
  refresh(): void {
    this.store.update({ refreshes: this.state.refreshes + 1 });
  }

  /** Rewrites the URL from the view and the labs' state (keeping ?simd= and the fragment). */
  writeUrl(): void {
    // ab=max_depth:2 reads as written (a colon is allowed in a query); the pack's link kept.
    let q = withPackParam(
      withParams(
        withParams(serializeState(this.view), labParams(this.labState)),
        viewsParams(this.state.views),
      ).replace(/%3A/g, ":"),
      this.packUrl,
    );
    // ?simd=0|1 (which wasm build the workers run) is not view state, but a link keeps it.
    if (this.simdPref !== "auto") q += `${q ? "&" : "?"}simd=${this.simdPref === "simd" ? 1 : 0}`;
    history.replaceState(null, "", `${location.pathname}${q}${location.hash}`);
  }

  addUrlProblem(text: string): void {
    const p = this.state.problems;
    this.store.update({ problems: { ...p, url: [...p.url, text] } });
  }
  setEditorErrors(lines: string[]): void {
    this.store.update({ problems: { ...this.state.problems, editor: lines } });
  }

  /** The lesson the URL names, or the default one (an unknown id is reported and replaced). */
  chooseLesson(): Lesson | null {
    const want = this.view.lesson ?? this.catalog.defaultId;
    const found = this.catalog.lessons.find((l) => l.id === want) ?? null;
    if (found || this.view.lesson === null) return found;
    const withheld = this.catalog.pack?.withheld.find((w) => w.id === this.view.lesson);
    this.addUrlProblem(
      withheld
        ? `lesson=${this.view.lesson}: the lesson pack's lesson is withheld (${withheld.reasons[0] ?? "it does not check"}); showing the default lesson`
        : this.view.lesson.startsWith("pack:")
          ? `lesson=${this.view.lesson}: no such lesson in ${this.packUrl ? `the lesson pack ${this.packUrl}` : "this page (no ?lessons= pack is open)"}; showing the default lesson`
          : `lesson=${this.view.lesson}: there is no lessons/${this.view.lesson}/scene.json; showing the default lesson`,
    );
    this.setView({ lesson: null });
    return this.catalog.lessons.find((l) => l.id === this.catalog.defaultId) ?? null;
  }

  /**
   * Opens a lesson: its settings (lesson.json) apply where the view sets nothing, and its stored
   * edit, if any, is the scene (`sceneFor` asks the editor). `view` replaces the whole view first
   * (choosing another lesson starts from a clean view).
   */
  async openLesson(
    l: Lesson | null,
    pixel: [number, number] | null,
    sceneFor: (l: Lesson) => string,
    view: UrlState = this.view,
  ): Promise<void> {
    if (!l) {
      this.store.update({
        view: { ...view, pixel },
        lesson: null,
        customScene: false,
        preset: null,
        sceneState: "error",
        problems: {
          ...this.state.problems,
          load: ["There are no lessons: lessons/<id>/scene.json files are missing from this build."],
        },
      });
      return;
    }
    const sceneJson = sceneFor(l);
    this.ownPixel = l.pixel;
    this.store.update({
      view: withLessonSettings({ ...view, pixel }, l.meta?.settings),
      lesson: l,
      sceneJson,
      customScene: sceneJson !== l.sceneJson,
      preset: null,
      scene: null,
    });
    await this.loadScene(sceneJson);
  }

  /** Uses `text` as the scene (an edit, or a preset's) and loads it. */
  async useScene(
    text: string,
    patch: Partial<AppState> = {},
    ownPixel?: readonly [number, number] | null,
  ): Promise<void> {
    const lesson = patch.lesson !== undefined ? patch.lesson : this.state.lesson;
    if (ownPixel !== undefined) this.ownPixel = ownPixel;
    this.store.update({
      preset: null,
      ...patch,
      sceneJson: text,
      customScene: patch.customScene ?? text !== lesson?.sceneJson,
    });
    await this.loadScene(text);
  }

  /** Loads the scene text into every worker; the panels follow `scene` and `sceneState`. */
  private async loadScene(text: string): Promise<void> {
    const id = ++this.sceneSeq;
    // only the first scene's pixel is the link's (whether that load succeeds, fails or is overtaken)
    const fromLink = this.linkPixel;
    this.linkPixel = false;
    this.traceSeq++;
    this.renderPool.cancel();
    this.inspector.cancel();
    this.store.update({
      scene: null,
      sceneState: "loading",
      problems: { ...this.state.problems, load: [], loadWarnings: [] },
    });
    let info: SceneInfo;
    try {
      const [infoText] = await Promise.all([this.renderPool.load(id, text), this.inspector.load(id, text)]);
      if (id !== this.sceneSeq) return;
      info = JSON.parse(infoText) as SceneInfo;
    } catch (e) {
      if (id !== this.sceneSeq) return;
      const r = errorLines((e as Error).message);
      this.store.update({
        sceneState: "error",
        problems: {
          ...this.state.problems,
          load: r.errors.length ? r.errors : ["the scene could not be loaded"],
          loadWarnings: r.warnings,
        },
        tree: null,
        flat: [],
        treeStatus: "No tree: the scene has errors.",
        treeState: "none",
        highlight: null,
      });
      return;
    }
    // A pixel outside this image is dropped before anyone traces it: the link's is reported as a
    // part of the link that was ignored; another (selected before the scene was edited smaller, or
    // the lesson's with a link's smaller scene) is said in the tree's place.
    const p = this.view.pixel;
    let outside: string | null = null;
    if (p && !insideImage(p, info.camera)) {
      if (fromLink) {
        const r = linkPixelOutside(p, info.camera, this.ownPixel, this.state.preset ? "scene's" : "lesson's");
        this.addUrlProblem(r.problem);
        this.setView({ pixel: r.pixel });
      } else {
        outside = `The selected pixel ${p.join(",")} is outside this scene's ${info.camera.width}×${info.camera.height} image: select a pixel.`;
        this.setView({ pixel: null });
      }
    }
    // The selected pixel's trace is posted before the panels see the scene: the inspection view
    // starts its first frame on the same click worker when they do, and a worker answers in the
    // order it was asked (a running tile cannot be interrupted), so the tree comes first.
    if (this.view.pixel) this.retrace({ id, info });
    this.store.update({ scene: { id, info }, sceneState: "ready" });
    if (!this.view.pixel) this.setTree(null, outside ?? "Select a pixel to see its ray tree.");
  }

  /** Selects a pixel (clamped to the image) and traces its tree. */
  selectPixel(x: number, y: number): void {
    const info = this.info;
    if (!info) return;
    const cx = Math.max(0, Math.min(info.camera.width - 1, Math.floor(x)));
    const cy = Math.max(0, Math.min(info.camera.height - 1, Math.floor(y)));
    this.setView({ pixel: [cx, cy] });
    this.retrace();
  }

  /** Traces the selected pixel with the current options (the click worker; stale answers dropped). */
  retrace(scene = this.state.scene): void {
    const pixel = this.view.pixel;
    if (!scene || !pixel) return;
    const [x, y] = pixel;
    const seq = ++this.traceSeq;
    const opts = this.optionsJson();
    this.store.update({ treeState: "loading" });
    const t0 = performance.now();
    this.inspector.trace(scene.id, opts, x, y).then(
      (text) => {
        if (seq !== this.traceSeq) return;
        this.setTree(JSON.parse(text) as RayTree, "", { options: opts, ms: performance.now() - t0 });
      },
      (e: Error) => {
        if (seq !== this.traceSeq) return;
        this.setTree(null, `Could not trace pixel ${x},${y}: ${errorLines(e.message).errors.join("; ")}`);
        this.store.update({ treeState: "error" });
      },
    );
  }

  private setTree(tree: RayTree | null, status: string, trace: AppState["treeTrace"] = null): void {
    this.store.update({
      tree,
      treeTrace: trace,
      flat: tree ? flatten(tree) : [],
      treeStatus: status,
      treeState: tree ? "ready" : "none",
      highlight: null,
      highlightFromView: false,
    });
  }

  setHighlight(id: string | null, fromView = false): void {
    if (id === this.state.highlight) return;
    this.store.update({ highlight: id, highlightFromView: fromView });
  }

  /** A clean view of another lesson. It keeps only the room's settings: the worker count (a
   * measurement setting) and presenter mode, so a link or a reload after a change of lesson on
   * the projector stays in presenter mode. */
  freshView(lesson: string | null): UrlState {
    return { ...emptyState(), lesson, workers: this.view.workers, presenter: this.view.presenter };
  }
}
