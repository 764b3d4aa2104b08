// The rendered image: frames from the render workers (a coarse quarter-size frame first when frames
// are slow), the selected pixel by pointer or keyboard, and the ray tree drawn over it.
// `data-render-state` on the canvas is "rendering", "done" (the full-resolution frame is complete)
// or "error"; `data-coarse` tells whether the coarse frame ran.

import { errorLines } from "../core/errors";
import type { SceneInfo } from "../core/types";
import { paintMessage, renderFrame } from "../render/frame";
import { balancedTiles, coarsePass } from "../render/schedule";
import { type DrawnSegment, drawTree, pick } from "./draw";
import { type InspectHost, optionsOf } from "./host";
import { drawOptions, type RayFocus, sizeOverlay } from "./overlay";
import { num } from "./treeText";

/** A full frame quicker than this (ms) needs no coarse frame first. */
const COARSE_BELOW_MS = 50;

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
  /** Called when a full-resolution frame is complete (the inspection view waits for it). */
  onFrameDone: () => void = () => {};
  /** Called with the error lines when the tracer refuses the settings. */
  onRenderError: (lines: string[]) => void = () => {};

  constructor(
    private readonly app: InspectHost,
    private readonly e: ImageViewElements,
    private readonly focus: RayFocus,
  ) {
    this.ctx = e.canvas.getContext("2d", { willReadFrequently: false }) as CanvasRenderingContext2D;
    // Which wasm build renders the image, shown next to the render stats.
    this.build = document.createElement("span");
    this.build.id = "wasm-build";
    this.build.dataset.testid = "wasm-build";
    this.build.className = "wasm-build";
    e.stats.after(this.build);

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

    e.stack.addEventListener("pointerdown", (ev) => {
      const info = app.info;
      if (!info) return;
      const r = e.canvas.getBoundingClientRect();
      const x = ((ev.clientX - r.left) / r.width) * info.camera.width;
      const y = ((ev.clientY - r.top) / r.height) * info.camera.height;
      e.stack.focus({ preventScroll: true });
      app.selectPixel(x, y);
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
          canvas.dataset.renderState = "done";
          this.lastFullMs = s.ms;
          this.onFrameDone();
          const sec = s.ms / 1000;
          const rps = sec > 0 ? s.rays / sec : 0;
          stats.textContent = `${num(s.ms, 3)} ms · ${(rps / 1e6).toFixed(2)} M rays/s · ${s.rays.toLocaleString("en")} rays · ${s.workers} worker${s.workers === 1 ? "" : "s"}`;
          this.showBuild(s.build);
          stats.dataset.ms = String(s.ms);
          stats.dataset.rays = String(s.rays);
          stats.dataset.workers = String(s.workers);
          stats.title = `primary ${s.counts[0]}, reflected ${s.counts[1]}, transmitted ${s.counts[2]}, shadow ${s.counts[3]}`;
        },
        error: (message) => this.renderFailed(message),
      },
    );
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
    if (!g || !info || !tree) return;
    const scale = canvas.getBoundingClientRect().width / info.camera.width;
    this.drawn = drawTree(g, info.camera, flat, drawOptions(this.focus, info, tree, scale, true), {
      primaryAsPoint: true,
    });
  }

  private hover(ev: PointerEvent): void {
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
