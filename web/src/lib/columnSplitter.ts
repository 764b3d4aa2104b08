// A splitter between a grid's two columns: drag it, or focus it and use the arrow keys (Shift: 10 %
// at a time; Home: back to the default), to give the first column a share of the width. The share
// is the CSS variable `--main-col` (a percentage of the grid's content width) on the grid, kept in
// localStorage, so a reload keeps the teacher's layout. Hidden while the grid has one column (the
// first and second panel on different rows).

export interface SplitterOptions {
  /** The grid; the splitter is appended to it (it must be position: relative). */
  grid: HTMLElement;
  /** A panel of the first column and one of the second, to place the splitter between them. */
  first: HTMLElement;
  second: HTMLElement;
  /** Default share (%), and its bounds. */
  initial: number;
  min: number;
  max: number;
  storageKey: string;
  storage: Storage | null;
  /** Called after the share changed (the image is sized again). */
  onChange(): void;
}

export class ColumnSplitter {
  readonly el: HTMLDivElement;
  private share: number;

  constructor(private readonly o: SplitterOptions) {
    const saved = Number(o.storage?.getItem(o.storageKey) ?? Number.NaN);
    this.share = Number.isFinite(saved) ? this.clamp(saved) : o.initial;
    const el = document.createElement("div");
    el.className = "col-split";
    el.tabIndex = 0;
    el.setAttribute("role", "separator");
    el.setAttribute("aria-orientation", "vertical");
    el.setAttribute("aria-label", "Resize the image column (arrow keys)");
    el.setAttribute("aria-valuemin", String(o.min));
    el.setAttribute("aria-valuemax", String(o.max));
    el.dataset.testid = "column-splitter";
    this.el = el;
    o.grid.append(el);
    el.addEventListener("pointerdown", (ev) => {
      el.setPointerCapture(ev.pointerId);
      el.classList.add("dragging");
      ev.preventDefault();
    });
    el.addEventListener("pointermove", (ev) => {
      if (!el.classList.contains("dragging")) return;
      const r = o.grid.getBoundingClientRect();
      const cs = getComputedStyle(o.grid);
      const left = r.left + (Number.parseFloat(cs.paddingLeft) || 0);
      const width =
        r.width - (Number.parseFloat(cs.paddingLeft) || 0) - (Number.parseFloat(cs.paddingRight) || 0);
      if (width > 0) this.set(((ev.clientX - left) / width) * 100);
    });
    const end = () => {
      if (!el.classList.contains("dragging")) return;
      el.classList.remove("dragging");
      this.save();
    };
    el.addEventListener("pointerup", end);
    el.addEventListener("pointercancel", end);
    el.addEventListener("keydown", (ev) => {
      const step = ev.shiftKey ? 10 : 2;
      const next =
        ev.key === "ArrowLeft"
          ? this.share - step
          : ev.key === "ArrowRight"
            ? this.share + step
            : ev.key === "Home"
              ? o.initial
              : null;
      if (next === null) return;
      ev.preventDefault();
      ev.stopPropagation();
      this.set(next);
      this.save();
    });
    new ResizeObserver(() => this.place()).observe(o.grid);
    this.apply();
  }

  private clamp(v: number): number {
    return Math.max(this.o.min, Math.min(this.o.max, v));
  }

  set(share: number): void {
    this.share = Math.round(this.clamp(share) * 10) / 10;
    this.apply();
    this.o.onChange();
  }

  private apply(): void {
    this.o.grid.style.setProperty("--main-col", `${this.share}%`);
    this.el.setAttribute("aria-valuenow", String(this.share));
    this.place();
  }

  private save(): void {
    try {
      this.o.storage?.setItem(this.o.storageKey, String(this.share));
    } catch {
      // storage full or refused: the share lasts for this page only
    }
  }

  /** Puts the splitter in the gap between the columns; hides it when there is one column. */
  place(): void {
    const g = this.o.grid.getBoundingClientRect();
    const a = this.o.first.getBoundingClientRect();
    const b = this.o.second.getBoundingClientRect();
    const twoColumns = a.width > 0 && b.width > 0 && b.left >= a.right - 1;
    // only a change is written (a write invalidates the layout)
    if (this.el.hidden !== !twoColumns) this.el.hidden = !twoColumns;
    const left = `${Math.round((a.right + b.left) / 2 - g.left)}px`;
    if (twoColumns && this.el.style.left !== left) this.el.style.left = left;
  }
}
