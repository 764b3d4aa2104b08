// The image's size on the page: the largest scale of the rendered image (its camera's width ×
// height) that fits the room it has, so it grows with the window instead of a fixed column. The
// room is its frame's width and, outside presenter mode, the window's height less the header (the
// image never needs scrolling to be seen whole); when the page's CSS sets `--fit: height` on the
// frame (presenter mode: the page is one screen, the image beside the stepper), the frame's height;
// `--fit: width` (phones and tablets: one column that scrolls) the frame's width alone. A scale of 2 or more snaps to the integer below
// it when that keeps 90 % of the size, so the pixels stay square and even on a projector.

/** Vertical room kept outside presenter mode for the panel's head and status lines, CSS px. */
const CHROME_PX = 150;

export interface FitRoom {
  w: number;
  h: number;
}

/** The CSS size of an image of `w`×`h` pixels drawn at the largest scale fitting `room`. */
export function fitSize(w: number, h: number, room: FitRoom): { w: number; h: number; scale: number } {
  if (!(w > 0 && h > 0)) return { w: 0, h: 0, scale: 0 };
  let s = Math.max(0, Math.min(room.w / w, room.h / h));
  if (s >= 2 && Math.floor(s) / s >= 0.9) s = Math.floor(s);
  return { w: Math.floor(w * s), h: Math.floor(h * s), scale: s };
}

/** Keeps `stack` (the image and its overlays) at the fitted size inside `frame`. */
export class ImageFit {
  constructor(
    private readonly frame: HTMLElement,
    private readonly stack: HTMLElement,
    private readonly canvas: HTMLCanvasElement,
  ) {
    new ResizeObserver(() => this.update()).observe(frame);
    window.addEventListener("resize", () => this.update());
  }

  private room(): FitRoom {
    const cs = getComputedStyle(this.frame);
    // The page's CSS says whether the frame's height is the room (presenter mode's one-screen grid).
    const padX = Number.parseFloat(cs.paddingLeft) + Number.parseFloat(cs.paddingRight) || 0;
    const w = this.frame.clientWidth - padX;
    const fit = cs.getPropertyValue("--fit").trim();
    if (fit === "width") return { w, h: Number.POSITIVE_INFINITY };
    if (fit === "height") {
      // The image's column is as wide as the image (presenter mode): its room is the grid's width
      // less `--fit-reserve` px kept for the other column, the gap and the panel's own padding.
      const padY = Number.parseFloat(cs.paddingTop) + Number.parseFloat(cs.paddingBottom) || 0;
      const grid = this.frame.closest<HTMLElement>(".layout");
      const panel = this.frame.parentElement;
      const reserve = Number.parseFloat(cs.getPropertyValue("--fit-reserve")) || 0;
      let room = w;
      if (grid && panel) {
        const g = getComputedStyle(grid);
        const inner =
          grid.clientWidth -
          (Number.parseFloat(g.paddingLeft) || 0) -
          (Number.parseFloat(g.paddingRight) || 0) -
          (Number.parseFloat(g.columnGap) || 0);
        room = inner - reserve - (panel.offsetWidth - this.frame.clientWidth) - padX;
      }
      return { w: Math.max(100, room), h: this.frame.clientHeight - padY };
    }
    const top = document.querySelector<HTMLElement>("header.top")?.offsetHeight ?? 0;
    return { w, h: Math.max(200, window.innerHeight - top - CHROME_PX) };
  }

  /** Sizes the stack again (after a new image size, a resize or presenter mode). */
  update(): void {
    const { width, height } = this.canvas;
    if (width <= 1 || height <= 1) {
      this.stack.style.width = "";
      this.stack.style.height = "";
      return;
    }
    const f = fitSize(width, height, this.room());
    // only a change is written: a write invalidates the page's layout (costly beside a big tree)
    const [w, h, scale] = [`${f.w}px`, `${f.h}px`, f.scale.toFixed(3)];
    if (this.stack.style.width !== w) this.stack.style.width = w;
    if (this.stack.style.height !== h) this.stack.style.height = h;
    if (this.stack.dataset.scale !== scale) this.stack.dataset.scale = scale;
  }
}
