// Presenter mode for a projector: larger type, thicker rays (draw.ts reads body.presenter), high
// contrast, the render dimmed while a tree is shown, and one key (Space or Page Down, what a
// clicker sends) to advance the stepper; Page Up goes back. Toggle with the button or P.

export interface PresenterOptions {
  button: HTMLButtonElement | null;
  initial: boolean;
  onToggle(on: boolean): void;
  advance(): void;
  back(): void;
}

export class Presenter {
  private on = false;
  private readonly o: PresenterOptions;
  constructor(o: PresenterOptions) {
    this.o = o;
    o.button?.addEventListener("click", () => this.set(!this.on));
    this.set(o.initial, false);
  }
  get enabled(): boolean {
    return this.on;
  }
  set(on: boolean, notify = true): void {
    this.on = on;
    document.body.classList.toggle("presenter", on);
    this.o.button?.setAttribute("aria-pressed", String(on));
    if (notify) this.o.onToggle(on);
  }
  /** Presenter keys; returns whether the key was handled. */
  handleKey(ev: KeyboardEvent): boolean {
    if (ev.ctrlKey || ev.metaKey || ev.altKey) return false;
    const t = ev.target as HTMLElement | null;
    if (t?.closest("input, textarea, select, [contenteditable=true]")) return false;
    if (ev.key === "p" || ev.key === "P") {
      this.set(!this.on);
      return true;
    }
    if (!this.on) return false;
    const onControl = !!t?.closest("button, a, summary, [role=tree], [role=application]");
    if (ev.key === "PageDown" || (ev.key === " " && !onControl)) {
      this.o.advance();
      return true;
    }
    if (ev.key === "PageUp") {
      this.o.back();
      return true;
    }
    return false;
  }
}
