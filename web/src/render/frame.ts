// Rendering one frame into a canvas through a pool: the tiles are painted as they arrive.

import type { RenderJob, RenderPool, RenderStats } from "./pool";
import type { Tile } from "./tiles";

export interface FrameListener {
  progress?(done: number, total: number): void;
  done(stats: RenderStats): void;
  /** The core's error text (JSON of its diagnostics; core/errors.ts reads it). */
  error(message: string): void;
  /** Paints a tile; by default it is put at its place in `ctx`. */
  paint?(tile: Tile, image: ImageData): void;
}

export function renderFrame(
  pool: RenderPool,
  ctx: CanvasRenderingContext2D,
  job: RenderJob,
  l: FrameListener,
): void {
  pool.render(job, {
    tile(t, rgba) {
      const image = new ImageData(rgba as Uint8ClampedArray<ArrayBuffer>, t.w, t.h);
      if (l.paint) l.paint(t, image);
      else ctx.putImageData(image, t.x, t.y);
    },
    progress(done, total) {
      l.progress?.(done, total);
    },
    done: (s) => l.done(s),
    error: (m) => l.error(m),
  });
}

/** Fills the canvas with a message (a scene or render that failed). */
export function paintMessage(ctx: CanvasRenderingContext2D, text: string): void {
  const c = ctx.canvas;
  ctx.fillStyle = "#1a1d27";
  ctx.fillRect(0, 0, c.width, c.height);
  ctx.fillStyle = "#ff8f8f";
  ctx.font = `600 ${Math.max(12, Math.round(c.width / 28))}px system-ui, sans-serif`;
  ctx.textAlign = "center";
  ctx.fillText(text, c.width / 2, c.height / 2);
}
