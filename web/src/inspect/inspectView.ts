// The inspection view: the scene from an orbiting camera (rendered by the click worker), with the
// eye, the image plane, the lights and the selected pixel's rays drawn in it. Drag, wheel or arrow
// keys orbit; Home resets. A drag or new settings render a coarse frame at once and the full frame
// after; a full frame waits for the main image's frame (which has the cores first).

import { errorLines } from "../core/errors";
import type { CameraInfo, CameraSpec, SceneInfo, Vec3 } from "../core/types";
import type { Orbit } from "../lib/urlState";
import { paintMessage, renderFrame } from "../render/frame";
import { makeTiles } from "../render/tiles";
import { cameraFrame, orbitCamera, orbitOf } from "./camera";
import { type DrawnSegment, drawSceneSchematic, drawTree, pick } from "./draw";
import { type InspectHost, optionsOf } from "./host";
import { drawOptions, type RayFocus, sizeOverlay } from "./overlay";

/** The inspection image's longer side, in pixels. */
const INSPECT_MAX = 384;

/** The inspection camera orbits the midpoint between the scene camera's eye and its target. */
function orbitCentre(info: SceneInfo | null): Vec3 {
  const c = info?.scene_camera ?? info?.camera;
  if (!c) return [0, 0, 0];
  return [(c.eye[0] + c.target[0]) / 2, (c.eye[1] + c.target[1]) / 2, (c.eye[2] + c.target[2]) / 2];
}

export function defaultOrbit(si: SceneInfo): Orbit {
  const c = si.scene_camera ?? si.camera;
  const o = orbitOf(c.eye, c.target);
  // From the side and above, far enough to see the eye, the image plane and the objects.
  return { yaw: o.yaw + 70, pitch: Math.min(70, o.pitch + 28), distance: o.distance * 1.45 };
}

export interface InspectViewElements {
  stack: HTMLElement;
  canvas: HTMLCanvasElement;
  overlay: HTMLCanvasElement;
  reset: HTMLButtonElement;
}

export class InspectView {
  private readonly ctx: CanvasRenderingContext2D;
  private readonly coarseCanvas = document.createElement("canvas");
  private w = INSPECT_MAX;
  private h = INSPECT_MAX;
  /** The live orbit (the view's `orbit` follows it once a drag settles). */
  private orbit: Orbit = { yaw: 0, pitch: 20, distance: 10 };
  private drawn: DrawnSegment[] = [];
  private dragging: { x: number; y: number; yaw: number; pitch: number } | null = null;
  /** A full frame was asked for while the main image rendered: it runs when that frame is done. */
  private pending = false;
  private refineTimer = 0;

  constructor(
    private readonly app: InspectHost,
    private readonly e: InspectViewElements,
    private readonly focus: RayFocus,
    /** Whether the main image is rendering its full frame. */
    private readonly mainRendering: () => boolean,
  ) {
    this.ctx = e.canvas.getContext("2d") as CanvasRenderingContext2D;
    const s = app.store;
    s.watch(
      (st) => st.sceneState,
      (state) => {
        if (state !== "error") return;
        e.canvas.width = 384;
        e.canvas.height = 192;
        paintMessage(this.ctx, "No view: the scene has errors");
      },
    );
    s.watch(
      (st) => st.scene,
      (scene) => {
        if (!scene) return;
        const cam = scene.info.camera;
        const k = INSPECT_MAX / Math.max(cam.width, cam.height);
        this.w = Math.max(16, Math.round(cam.width * k));
        this.h = Math.max(16, Math.round(cam.height * k));
        e.canvas.width = this.w;
        e.canvas.height = this.h;
        const o = app.view.orbit;
        this.orbit = o ? { ...o } : defaultOrbit(scene.info);
        this.render(false);
      },
    );
    // New settings: a coarse frame at once, which also cancels a full frame of the old settings
    // still in flight (left running, it would compete for the cores with the main image's new
    // frame and show in that frame's time); the full frame waits for the main image's.
    s.watch(optionsOf, () => {
      this.render(true);
      this.render(false);
    });
    this.listen();
    new ResizeObserver(() => this.drawOverlay()).observe(e.stack);
  }

  /** The main image finished a frame: a full frame that waited for it runs now. */
  mainFrameDone(): void {
    if (this.pending) this.render(false);
  }

  private spec(w: number, h: number): CameraSpec {
    const info = this.app.info;
    const c = info?.scene_camera ?? info?.camera;
    const o = this.orbit;
    return orbitCamera(orbitCentre(info), o.yaw, o.pitch, o.distance, c?.fov_y_deg ?? 45, w, h);
  }
  private camera(): CameraInfo {
    return cameraFrame(this.spec(this.w, this.h));
  }

  render(coarse: boolean): void {
    const scene = this.app.state.scene;
    if (!scene) return;
    this.drawOverlay();
    if (!coarse && this.mainRendering()) {
      this.pending = true;
      return;
    }
    this.pending = false;
    const w = coarse ? Math.max(8, Math.round(this.w / 4)) : this.w;
    const h = coarse ? Math.max(8, Math.round(this.h / 4)) : this.h;
    const { stack } = this.e;
    stack.dataset.renderState = "rendering";
    stack.dataset.coarse = String(coarse);
    renderFrame(
      this.app.inspector,
      this.ctx,
      {
        sceneId: scene.id,
        options: this.app.optionsJson(),
        camera: JSON.stringify(this.spec(w, h)),
        tiles: coarse ? makeTiles(w, h, Math.max(w, h)) : makeTiles(w, h, 64),
      },
      {
        paint: (t, image) => {
          if (!coarse) {
            this.ctx.putImageData(image, t.x, t.y);
            return;
          }
          this.coarseCanvas.width = w;
          this.coarseCanvas.height = h;
          this.coarseCanvas.getContext("2d")?.putImageData(image, t.x, t.y);
          this.ctx.imageSmoothingEnabled = true;
          this.ctx.drawImage(this.coarseCanvas, 0, 0, this.w, this.h);
        },
        done() {
          stack.dataset.renderState = "done";
        },
        error: (message) => {
          stack.dataset.renderState = "error";
          paintMessage(this.ctx, errorLines(message).errors.join("; ").slice(0, 80));
        },
      },
    );
  }

  /** The scene schematic and the selected pixel's rays, seen from the orbit. */
  drawOverlay(): void {
    const { overlay, canvas } = this.e;
    const g = sizeOverlay(overlay, canvas);
    this.drawn = [];
    const info = this.app.info;
    if (!g || !info) return;
    const { tree, flat } = this.app.state;
    const cam = this.camera();
    const scale = canvas.getBoundingClientRect().width / cam.width;
    const o = drawOptions(this.focus, info, tree, scale, false);
    drawSceneSchematic(g, cam, info, o, tree ? tree.pixel : null);
    if (tree)
      this.drawn = drawTree(g, cam, this.focus.rays?.(flat) ?? flat, o, { primaryAsPoint: false }).segments;
  }

  /** Shows or hides the scene schematic and the rays drawn over the inspection view. */
  setOverlayShown(on: boolean): void {
    this.e.overlay.style.visibility = on ? "" : "hidden";
    this.e.stack.dataset.overlay = on ? "shown" : "hidden";
  }

  private orbitChanged(): void {
    this.render(true);
    window.clearTimeout(this.refineTimer);
    this.refineTimer = window.setTimeout(() => {
      this.app.setView({ orbit: { ...this.orbit } });
      if (!this.dragging) this.render(false);
    }, 180);
  }

  private listen(): void {
    const { stack, reset } = this.e;
    // Fingers on the view: one orbits (as a mouse drag), two pinch to zoom (their distance's ratio).
    const touches = new Map<number, { x: number; y: number }>();
    let pinch: { span: number; distance: number } | null = null;
    const span = () => {
      const [a, b] = [...touches.values()];
      return a && b ? Math.hypot(a.x - b.x, a.y - b.y) : 0;
    };
    stack.addEventListener("pointerdown", (ev) => {
      stack.setPointerCapture(ev.pointerId);
      if (ev.pointerType === "touch") {
        touches.set(ev.pointerId, { x: ev.clientX, y: ev.clientY });
        if (touches.size === 2) {
          this.dragging = null;
          pinch = { span: Math.max(1, span()), distance: this.orbit.distance };
          return;
        }
        if (touches.size > 2) return;
      }
      this.dragging = { x: ev.clientX, y: ev.clientY, yaw: this.orbit.yaw, pitch: this.orbit.pitch };
      stack.classList.add("dragging");
    });
    stack.addEventListener("pointermove", (ev) => {
      if (touches.has(ev.pointerId)) touches.set(ev.pointerId, { x: ev.clientX, y: ev.clientY });
      if (pinch && touches.size >= 2) {
        const ratio = Math.max(1, span()) / pinch.span;
        this.orbit.distance = Math.max(0.2, Math.min(1e4, pinch.distance / ratio));
        this.orbitChanged();
        return;
      }
      const d = this.dragging;
      if (d) {
        this.orbit.yaw = d.yaw - (ev.clientX - d.x) * 0.4;
        this.orbit.pitch = Math.max(-85, Math.min(85, d.pitch + (ev.clientY - d.y) * 0.4));
        this.orbitChanged();
        return;
      }
      if (stack.dataset.overlay === "hidden") return;
      const r = stack.getBoundingClientRect();
      const id = pick(this.drawn, { x: ev.clientX - r.left, y: ev.clientY - r.top });
      if (id !== this.app.state.highlight) this.app.setHighlight(id, true);
    });
    const endDrag = (ev: PointerEvent) => {
      touches.delete(ev.pointerId);
      if (pinch && touches.size < 2) {
        pinch = null;
        this.app.setView({ orbit: { ...this.orbit } });
        this.render(false);
        return;
      }
      if (!this.dragging) return;
      this.dragging = null;
      stack.classList.remove("dragging");
      this.app.setView({ orbit: { ...this.orbit } });
      this.render(false);
    };
    stack.addEventListener("pointerup", endDrag);
    stack.addEventListener("pointercancel", endDrag);
    stack.addEventListener("pointerleave", () => {
      if (!this.dragging) this.app.setHighlight(null);
    });
    stack.addEventListener(
      "wheel",
      (ev) => {
        ev.preventDefault();
        this.orbit.distance = Math.max(
          0.2,
          Math.min(1e4, this.orbit.distance * Math.exp(ev.deltaY * 0.0015)),
        );
        this.orbitChanged();
      },
      { passive: false },
    );
    stack.addEventListener("keydown", (ev) => {
      if (this.orbitKey(ev)) {
        ev.preventDefault();
        this.orbitChanged();
      }
    });
    reset.addEventListener("click", () => {
      const info = this.app.info;
      if (!info) return;
      this.orbit = defaultOrbit(info);
      this.app.setView({ orbit: null });
      this.render(false);
    });
  }

  /** Arrow keys orbit (Shift: 15° a step), +/− zoom, Home resets; returns whether the key was one. */
  private orbitKey(ev: KeyboardEvent): boolean {
    const step = ev.shiftKey ? 15 : 5;
    const o = this.orbit;
    switch (ev.key) {
      case "ArrowLeft":
        o.yaw -= step;
        return true;
      case "ArrowRight":
        o.yaw += step;
        return true;
      case "ArrowUp":
        o.pitch = Math.min(85, o.pitch + step);
        return true;
      case "ArrowDown":
        o.pitch = Math.max(-85, o.pitch - step);
        return true;
      case "+":
      case "=":
        o.distance = Math.max(0.2, o.distance / 1.15);
        return true;
      case "-":
      case "_":
        o.distance *= 1.15;
        return true;
      case "Home": {
        const info = this.app.info;
        if (info) this.orbit = defaultOrbit(info);
        return true;
      }
      default:
        return false;
    }
  }
}
