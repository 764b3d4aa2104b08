// Presenter mode for a projector (1280×720 is common): the page becomes one screen, the image as
// large as fits (at least 60 % of the height) beside the stepper's formula, numbers and call stack
// in large type (layout.css), thicker rays (overlay.ts reads body.presenter), high contrast, the
// render dimmed while a tree is shown. The ray tree and the inspection view are one key away (T, or
// the "Tree & view" button) in a drawer over the stepper's column. A clicker's keys step: Page Down,
// → / ↓ or Space advance the stepper, Page Up and ← / ↑ go back (the arrows and Space only when no
// control that uses them has the focus: on the image the arrows move the selected pixel). Toggle
// the mode with the button or P.

export interface PresenterOptions {
  button: HTMLButtonElement | null;
  /** Shows or hides the tree panel and the inspection view in presenter mode (T). */
  panelsButton?: HTMLButtonElement | null;
  initial: boolean;
  onToggle(on: boolean): void;
  advance(): void;
  back(): void;
  /** The page's layout changed (mode or drawer): the image is sized and drawn again. */
  onLayout?(): void;
}

export class Presenter {
  private on = false;
  private panels = false;
  private readonly o: PresenterOptions;
  constructor(o: PresenterOptions) {
    this.o = o;
    o.button?.addEventListener("click", () => this.set(!this.on));
    o.panelsButton?.addEventListener("click", () => this.setPanels(!this.panels));
    // the one-screen layout needs the header's height (it wraps differently with each lesson title)
    const top = document.querySelector<HTMLElement>("header.top");
    if (top)
      new ResizeObserver(() => {
        document.body.style.setProperty("--top-h", `${top.offsetHeight}px`);
      }).observe(top);
    this.set(o.initial, false);
  }
  get enabled(): boolean {
    return this.on;
  }
  /** Whether the tree and inspection drawer is open (presenter mode only). */
  get panelsShown(): boolean {
    return this.on && this.panels;
  }
  set(on: boolean, notify = true): void {
    this.on = on;
    document.body.classList.toggle("presenter", on);
    this.o.button?.setAttribute("aria-pressed", String(on));
    if (this.o.panelsButton) this.o.panelsButton.hidden = !on;
    this.setPanels(on && this.panels, false);
    if (notify) this.o.onToggle(on);
    this.o.onLayout?.();
  }
  setPanels(shown: boolean, layout = true): void {
    this.panels = shown;
    document.body.classList.toggle("presenter-panels", this.on && shown);
    this.o.panelsButton?.setAttribute("aria-pressed", String(this.on && shown));
    if (layout) this.o.onLayout?.();
  }
  /** Presenter keys; returns whether the key was handled. */
  handleKey(ev: KeyboardEvent): boolean {
    if (ev.ctrlKey || ev.metaKey || ev.altKey) return false;
    const t = ev.target as HTMLElement | null;
    if (t?.closest("input, textarea, select, [contenteditable=true], .cm-editor")) return false;
    if (ev.key === "p" || ev.key === "P") {
      this.set(!this.on);
      return true;
    }
    if (!this.on) return false;
    if (ev.key === "t" || ev.key === "T") {
      this.setPanels(!this.panels);
      return true;
    }
    const onControl = !!t?.closest("button, a, summary, [role=tree], [role=application]");
    // Some clickers send the arrow keys: → and ↓ advance, ← and ↑ go back, unless a control that
    // uses them has the focus (the image moves its pixel, the tree its row, the view orbits).
    const arrowNext = !onControl && (ev.key === "ArrowRight" || ev.key === "ArrowDown");
    const arrowBack = !onControl && (ev.key === "ArrowLeft" || ev.key === "ArrowUp");
    if (ev.key === "PageDown" || arrowNext || (ev.key === " " && !onControl)) {
      this.o.advance();
      return true;
    }
    if (ev.key === "PageUp" || arrowBack) {
      this.o.back();
      return true;
    }
    return false;
  }
}
