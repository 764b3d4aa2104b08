// The rendered image: frames from the render workers (a coarse quarter-size frame first when frames
// are slow), the selected pixel by pointer or keyboard, and the ray tree drawn over it.
// `data-render-state` on the canvas is "rendering", "done" (the full-resolution frame is complete)
// or "error"; `data-coarse` tells whether the coarse frame ran.
//
// The frame's figures are shown so that two settings can be compared honestly: the rays by kind on
// the page, the full frame's time apart from the coarse preview's, the workers' own tracing time
// beside the wall-clock time, the first frame since the page opened marked as a warm-up (the
// browser compiles the tracer while it runs it), and the best of the frames timed with the same
// settings ("Time again" renders once more), since one frame of a few tens of milliseconds on a
// busy machine varies by a factor of two.

import { errorLines } from "../core/errors";
import type { SceneInfo } from "../core/types";
import { paintMessage, renderFrame } from "../render/frame";
import { balancedTiles, coarsePass } from "../render/schedule";
import { type DrawnSegment, drawTree, pick } from "./draw";
import { type InspectHost, optionsOf } from "./host";
import { ImageFit } from "./imageFit";
import { drawOptions, publishDrawing, type RayFocus, sizeOverlay } from "./overlay";
import { num } from "./treeText";

/** A touch that moves farther than this (CSS px) before lifting is a swipe, not a tap. */
const TAP_SLOP_PX = 12;

/** A full frame quicker than this (ms) needs no coarse frame first. */
const COARSE_BELOW_MS = 50;

/** The frames timed with one set of options: their wall-clock and tracing times, ms. */
interface Timings {
  wall: number[];
  trace: number[];
}

export interface ImageViewElements {
  stack: HTMLElement;
  canvas: HTMLCanvasElement;
  overlay: HTMLCanvasElement;
  progress: HTMLProgressElement;
  stats: HTMLElement;
}

export class ImageView {
  private readonly ctx: CanvasRenderingContext2D;
  private readonly build: HTMLSpanElement;
  private readonly coarseImage = document.createElement("canvas");
  private drawn: DrawnSegment[] = [];
  private lastFullMs = Number.POSITIVE_INFINITY;
  private renderSeq = 0;
  /** Full frames finished since the page opened (the first one is the warm-up). */
  private fullFrames = 0;
  /** Warm frames by options, for the best-of figure; cleared with a new scene. */
  private timings = new Map<string, Timings>();
  private readonly kinds: HTMLElement;
  private readonly timing: HTMLElement;
  private readonly timingText: HTMLElement;
  /** The image's size on the page (when the stack sits in an `.image-frame`). */
  private readonly fit: ImageFit | null;
  /** Called when a full-resolution frame is complete (the inspection view waits for it). */
  onFrameDone: () => void = () => {};
  /** "Time again": render the same frame once more (the page renders again with unchanged settings). */
  onTimeAgain: () => void = () => {};
  /** Called with the error lines when the tracer refuses the settings. */
  onRenderError: (lines: string[]) => void = () => {};

  constructor(
    private readonly app: InspectHost,
    private readonly e: ImageViewElements,
    private readonly focus: RayFocus,
  ) {
    this.ctx = e.canvas.getContext("2d", { willReadFrequently: false }) as CanvasRenderingContext2D;
    const frame = e.stack.parentElement;
    this.fit = frame?.classList.contains("image-frame") ? new ImageFit(frame, e.stack, e.canvas) : null;
    // Which wasm build renders the image, shown next to the render stats.
    this.build = document.createElement("span");
    this.build.id = "wasm-build";
    this.build.dataset.testid = "wasm-build";
    this.build.className = "wasm-build";
    e.stats.after(this.build);
    // Rays by kind, and what the time means, on lines of their own under the status row.
    this.kinds = document.createElement("p");
    this.kinds.className = "render-kinds";
    this.kinds.dataset.testid = "render-kinds";
    this.timing = document.createElement("p");
    this.timing.className = "render-timing hint";
    this.timing.dataset.testid = "render-timing";
    const again = document.createElement("button");
    again.type = "button";
    again.className = "small";
    again.dataset.testid = "time-again";
    again.textContent = "Time again";
    again.title = "Render the same frame once more, to compare the best of several frames";
    again.addEventListener("click", () => this.onTimeAgain());
    this.timingText = document.createElement("span");
    this.timing.append(this.timingText, " ", again);
    e.stats.parentElement?.after(this.kinds, this.timing);

    const s = app.store;
    s.watch(
      (st) => st.sceneState,
      (state) => {
        if (state === "loading") e.canvas.dataset.renderState = "rendering";
        if (state === "error") this.showSceneError();
      },
    );
    s.watch(
      (st) => st.scene,
      (scene) => {
        if (!scene) return;
        e.canvas.width = scene.info.camera.width;
        e.canvas.height = scene.info.camera.height;
        this.fit?.update();
        this.timings.clear();
        this.drawOverlay();
        this.render();
      },
    );
    s.watch(optionsOf, () => this.render());
    s.watch(
      (st) => st.refreshes,
      () => this.render(),
    );
    s.watch(
      (st) => st.tree,
      (tree) => e.stack.classList.toggle("has-tree", !!tree),
    );

    const pickAt = (ev: PointerEvent) => {
      const info = app.info;
      if (!info) return;
      const r = e.canvas.getBoundingClientRect();
      const x = ((ev.clientX - r.left) / r.width) * info.camera.width;
      const y = ((ev.clientY - r.top) / r.height) * info.camera.height;
      e.stack.focus({ preventScroll: true });
      app.selectPixel(x, y);
    };
    // A mouse or pen picks at once; a finger picks on lifting after a tap, so that a swipe over the
    // image still scrolls the page (the stack allows vertical panning; a pan cancels the pointer).
    let touchStart: { id: number; x: number; y: number } | null = null;
    e.stack.addEventListener("pointerdown", (ev) => {
      if (ev.pointerType === "touch") {
        touchStart = ev.isPrimary ? { id: ev.pointerId, x: ev.clientX, y: ev.clientY } : null;
        return;
      }
      pickAt(ev);
    });
    e.stack.addEventListener("pointerup", (ev) => {
      const t = touchStart;
      touchStart = null;
      if (ev.pointerType !== "touch" || !t || t.id !== ev.pointerId) return;
      if (Math.hypot(ev.clientX - t.x, ev.clientY - t.y) <= TAP_SLOP_PX) pickAt(ev);
    });
    e.stack.addEventListener("pointercancel", () => {
      touchStart = null;
    });
    e.stack.addEventListener("pointermove", (ev) => this.hover(ev));
    e.stack.addEventListener("pointerleave", () => app.setHighlight(null));
    e.stack.addEventListener("keydown", (ev) => this.key(ev));
    new ResizeObserver(() => this.drawOverlay()).observe(e.stack);
  }

  /** A full-resolution frame is being rendered. */
  get rendering(): boolean {
    return this.e.canvas.dataset.renderState === "rendering";
  }

  private showSceneError(): void {
    const { canvas, stats } = this.e;
    canvas.dataset.renderState = "error";
    canvas.width = 512;
    canvas.height = 256;
    this.fit?.update();
    paintMessage(this.ctx, "The scene has errors (see above)");
    stats.textContent = "";
  }

  private showBuild(build: string): void {
    this.build.dataset.build = build;
    this.build.textContent = build === "simd" ? " · wasm SIMD" : build === "plain" ? " · wasm (no SIMD)" : "";
    this.build.title =
      build === "simd"
        ? "the tracer runs the wasm build compiled with +simd128 (?simd=0 forces the plain build)"
        : "the tracer runs the plain wasm build";
  }

  /** Renders the scene with the current options: a coarse frame first when frames are slow. */
  render(): void {
    const scene = this.app.state.scene;
    if (!scene) return;
    const { canvas, progress, stats } = this.e;
    const cam = scene.info.camera;
    canvas.dataset.renderState = "rendering";
    progress.value = 0;
    stats.textContent = "rendering…";
    const opts = this.app.optionsJson();
    const seq = ++this.renderSeq;
    // A coarse frame first (1/4 size, the same camera, drawn scaled up at once), then the full one.
    const coarse = this.lastFullMs >= COARSE_BELOW_MS ? coarsePass(cam.width, cam.height, 4) : null;
    if (!coarse) {
      canvas.dataset.coarse = "skipped";
      this.renderFull(seq, opts);
      return;
    }
    const spec = scene.info.scene_camera ?? scene.info.camera;
    canvas.dataset.coarse = "rendering";
    this.coarseImage.width = coarse.width;
    this.coarseImage.height = coarse.height;
    const camera = JSON.stringify({
      eye: spec.eye,
      target: spec.target,
      up: spec.up,
      fov_y_deg: spec.fov_y_deg,
      width: coarse.width,
      height: coarse.height,
    });
    const pool = this.app.renderPool;
    renderFrame(
      pool,
      this.ctx,
      {
        sceneId: scene.id,
        options: opts,
        camera,
        tiles: balancedTiles(coarse.width, coarse.height, { workers: pool.size, maxSize: 32 }),
      },
      {
        paint: (t, image) => {
          this.coarseImage.getContext("2d")?.putImageData(image, t.x, t.y);
          this.ctx.imageSmoothingEnabled = true;
          this.ctx.drawImage(
            this.coarseImage,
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
        done: (s) => {
          if (seq !== this.renderSeq) return;
          canvas.dataset.coarse = "done";
          stats.dataset.coarseMs = String(s.ms);
          this.renderFull(seq, opts);
        },
        error: (message) => {
          if (seq === this.renderSeq) this.renderFailed(message);
        },
      },
    );
  }

  private renderFull(seq: number, opts: string): void {
    const scene = this.app.state.scene;
    if (!scene || seq !== this.renderSeq) return;
    const { canvas, progress, stats } = this.e;
    const cam = scene.info.camera;
    const pool = this.app.renderPool;
    renderFrame(
      pool,
      this.ctx,
      {
        sceneId: scene.id,
        options: opts,
        camera: null,
        tiles: balancedTiles(cam.width, cam.height, { workers: pool.size }),
      },
      {
        progress(done, total) {
          progress.max = Math.max(1, total);
          progress.value = done;
        },
        done: (s) => {
          if (seq !== this.renderSeq) return;
          canvas.dataset.renderState = "done";
          this.lastFullMs = s.ms;
          this.fullFrames++;
          this.onFrameDone();
          const sec = s.ms / 1000;
          const rps = sec > 0 ? s.rays / sec : 0;
          // The workers' own time spent tracing this frame's tiles: the work, without the waiting.
          const traceMs = s.busyMs.reduce((a, b) => a + b, 0);
          stats.textContent = `${num(s.ms, 3)} ms · ${(rps / 1e6).toFixed(2)} M rays/s · ${s.rays.toLocaleString("en")} rays · ${s.workers} worker${s.workers === 1 ? "" : "s"}`;
          this.showBuild(s.build);
          stats.dataset.ms = String(s.ms);
          stats.dataset.traceMs = String(traceMs);
          stats.dataset.rays = String(s.rays);
          stats.dataset.workers = String(s.workers);
          stats.dataset.counts = s.counts.join(",");
          stats.dataset.warmup = String(this.fullFrames === 1);
          stats.removeAttribute("title");
          const [primary, reflected, transmitted, shadow] = s.counts.map((c) => c.toLocaleString("en"));
          this.kinds.textContent = `Rays by kind: primary ${primary} · reflected ${reflected} · transmitted ${transmitted} · shadow ${shadow}`;
          this.showTiming(
            opts,
            s.ms,
            traceMs,
            canvas.dataset.coarse === "done" ? Number(stats.dataset.coarseMs) : null,
          );
        },
        error: (message) => this.renderFailed(message),
      },
    );
  }

  /** What the frame's time means: warm-up or not, the coarse preview apart, the best of its settings. */
  private showTiming(opts: string, wall: number, trace: number, coarseMs: number | null): void {
    const parts: string[] = [];
    parts.push(`This frame: ${num(wall, 3)} ms on the clock, ${num(trace, 3)} ms of tracing in the workers.`);
    if (coarseMs !== null)
      parts.push(`The ¼-size preview before it (${num(coarseMs, 3)} ms) is not counted.`);
    if (this.fullFrames === 1) {
      parts.push(
        "It is the first frame since the page opened: the browser compiles the tracer while it runs, so it is slower than the ones after it — time again before comparing.",
      );
    } else {
      const t = this.timings.get(opts) ?? { wall: [], trace: [] };
      t.wall.push(wall);
      t.trace.push(trace);
      this.timings.set(opts, t);
      if (t.wall.length > 1)
        parts.push(
          `Best of the ${t.wall.length} frames with these settings: ${num(Math.min(...t.wall), 3)} ms on the clock, ${num(Math.min(...t.trace), 3)} ms of tracing.`,
        );
      else
        parts.push(
          "One frame varies with what else the machine is doing: time again to compare the best of a few.",
        );
      this.e.stats.dataset.bestMs = String(Math.min(...t.wall));
      this.e.stats.dataset.bestTraceMs = String(Math.min(...t.trace));
      this.e.stats.dataset.frames = String(t.wall.length);
    }
    this.timingText.textContent = parts.join(" ");
  }

  private renderFailed(message: string): void {
    this.e.canvas.dataset.renderState = "error";
    this.e.stats.textContent = "render failed";
    this.onRenderError(errorLines(message).errors);
  }

  /** Draws the selected pixel's tree over the image (primary ray as a point: it runs into the screen). */
  drawOverlay(): void {
    const { overlay, canvas } = this.e;
    const g = sizeOverlay(overlay, canvas);
    this.drawn = [];
    const info: SceneInfo | null = this.app.info;
    const { tree, flat } = this.app.state;
    const rays = this.focus.rays?.(flat) ?? flat;
    if (!g || !info || !tree) {
      publishDrawing(overlay, null, this.focusedMode(), 0);
      return;
    }
    // the overlay covers the canvas exactly: one box for the scale and the published label boxes
    const rect = canvas.getBoundingClientRect();
    const scale = rect.width / info.camera.width;
    const result = drawTree(g, info.camera, rays, drawOptions(this.focus, info, tree, scale, true), {
      primaryAsPoint: true,
    });
    this.drawn = result.segments;
    publishDrawing(overlay, result, this.focusedMode(), rays.length, rect);
  }

  /** Focus mode in effect (the page's filter says; without one, never). */
  private focusedMode(): boolean {
    return this.focus.focused?.() ?? false;
  }

  /** Sizes the image again (presenter mode changes its room). */
  refit(): void {
    this.fit?.update();
  }

  /** Shows or hides the rays drawn over the image (the image and its pixel selection stay). */
  setOverlayShown(on: boolean): void {
    this.e.overlay.style.visibility = on ? "" : "hidden";
    this.e.stack.dataset.overlay = on ? "shown" : "hidden";
    if (!on && this.app.state.highlightFromView) this.app.setHighlight(null);
  }

  private get overlayShown(): boolean {
    return this.e.stack.dataset.overlay !== "hidden";
  }

  private hover(ev: PointerEvent): void {
    // hidden rays are not picked: the pointer then only selects pixels
    if (!this.overlayShown) return;
    const r = this.e.stack.getBoundingClientRect();
    const id = pick(this.drawn, { x: ev.clientX - r.left, y: ev.clientY - r.top });
    if (id !== this.app.state.highlight) this.app.setHighlight(id, true);
  }

  /** Arrow keys move the selected pixel (Shift: 10 at a time); Enter or Space selects it. */
  private key(ev: KeyboardEvent): void {
    const info = this.app.info;
    if (!info) return;
    const step = ev.shiftKey ? 10 : 1;
    const [x, y] = this.app.view.pixel ?? [
      Math.floor(info.camera.width / 2),
      Math.floor(info.camera.height / 2),
    ];
    const moves: Record<string, [number, number]> = {
      ArrowLeft: [-step, 0],
      ArrowRight: [step, 0],
      ArrowUp: [0, -step],
      ArrowDown: [0, step],
    };
    const m = moves[ev.key];
    if (m) {
      ev.preventDefault();
      this.app.selectPixel(x + m[0], y + m[1]);
    } else if (ev.key === "Enter" || ev.key === " ") {
      ev.preventDefault();
      this.app.selectPixel(x, y);
    }
  }
}

/** A view whose drawn rays can be hidden. */
export interface OverlayOwner {
  setOverlayShown(on: boolean): void;
}

/**
 * The show/hide switch of the rays drawn over the image and the inspection view: a button and the
 * key H, so what lies under stacked labels and rays can be seen (the selected pixel and its tree
 * stay; only the drawing goes).
 */
export class OverlaySwitch {
  private on = true;
  constructor(
    private readonly button: HTMLButtonElement | null,
    private readonly views: OverlayOwner[],
  ) {
    button?.addEventListener("click", () => this.set(!this.on));
    this.set(true);
  }
  get shown(): boolean {
    return this.on;
  }
  set(on: boolean): void {
    this.on = on;
    for (const v of this.views) v.setOverlayShown(on);
    if (this.button) {
      this.button.setAttribute("aria-pressed", String(!on));
      this.button.textContent = on ? "Hide rays" : "Show rays";
      this.button.title = `${on ? "Hide" : "Show"} the rays drawn over the image and the inspection view (H)`;
    }
  }
  /** H toggles; returns whether the key was handled. */
  handleKey(ev: KeyboardEvent): boolean {
    if (ev.ctrlKey || ev.metaKey || ev.altKey) return false;
    const t = ev.target as HTMLElement | null;
    if (t?.closest("input, textarea, select, [contenteditable=true]")) return false;
    if (ev.key !== "h" && ev.key !== "H") return false;
    this.set(!this.on);
    return true;
  }
}
