// Presenter mode for a projector (1280×720 is common): the page becomes one screen, the image as
// large as fits (at least 60 % of the height) beside the stepper's formula, numbers and call stack
// in large type (layout.css), thicker rays (overlay.ts reads body.presenter), high contrast, the
// render dimmed while a tree is shown. The ray tree and the inspection view are one key away (T, or
// the "Tree & view" button) in a drawer over the stepper's column. Toggle the mode with the button
// or P.
//
// A clicker's keys step, whatever was clicked last: Page Down, → / ↓ or Space advance the stepper,
// Page Up and ← / ↑ go back. The presenter's keys are read before the page's other handlers
// (`handleKey` is a capture-phase listener), so a clicked image, tree row, button or lesson list
// does not take them. Only a control reached with the keyboard (Tab) keeps the keys it uses: the
// arrows on the image (they move the pixel), the tree (its rows), the inspection view (it orbits), a
// list; Space on a button. Text fields and the code editor keep every key. B and "." (a clicker's
// blank-screen button, as in slide software) black the screen out; any key or a click brings it
// back. Esc (a clicker's start/stop button) closes the drawer, and otherwise keeps the step.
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
  /** What the drawer covers (the stepper's column): inert while it is open, so Tab does not land
   * on controls hidden under it; the clicker's keys still step. */
  covered?: HTMLElement | null;
}

/** Where the keyboard types text: every key is its own there. A read-only field (the embed
 * code, the copied link) is not typed in: the clicker's keys step there too. */
const TYPING =
  "textarea:not([readonly]), [contenteditable=true], .cm-editor, select[multiple], input:not([readonly], [type=checkbox], [type=radio], [type=range], [type=button], [type=submit], [type=reset], [type=color], [type=file])";
/** Controls that use the arrow keys. */
const ARROW_CONTROLS = "[role=tree], [role=application], [role=separator], select, input";
/** Controls that Space presses or toggles. */
const SPACE_CONTROLS = "button, a, summary, select, input, [role=treeitem]";

export class Presenter {
  private on = false;
  private panels = false;
  private blank: HTMLElement | null = null;
  /** The focused element got its focus from a pointer (a click or a tap), not from the keyboard. */
  private pointerFocus = false;
  private pointerDown = false;
  /** The drawer's layout is there (layout.css: presenter mode's one screen, 1000 px and wider). */
  private readonly wide = window.matchMedia("(min-width: 1000px)");
  private readonly o: PresenterOptions;
  constructor(o: PresenterOptions) {
    this.o = o;
    // Which way the focus came (a clicked control leaves the clicker's keys to the presenter); a
    // click on the blacked-out screen only brings it back.
    document.addEventListener(
      "pointerdown",
      (ev) => {
        this.pointerDown = true;
        // a click on the control that has the focus already leaves it with no focusin to read
        const focused = document.activeElement;
        if (focused && focused !== document.body && ev.target instanceof Node && focused.contains(ev.target))
          this.pointerFocus = true;
        if (this.blank) {
          ev.preventDefault();
          this.setBlank(false);
        }
      },
      true,
    );
    document.addEventListener(
      "keydown",
      () => {
        this.pointerDown = false;
      },
      true,
    );
    document.addEventListener(
      "focusin",
      () => {
        this.pointerFocus = this.pointerDown;
      },
      true,
    );
    // below 1000 px there is no drawer (the tree is on the page): the covered column must not stay
    // inert when the window narrows with the drawer open
    this.wide.addEventListener("change", () => this.setPanels(this.panels));
    o.button?.addEventListener("click", () => this.set(!this.on));
    o.panelsButton?.addEventListener("click", () => this.setPanels(!this.panels));
    // the one-screen layout needs the header's height (it wraps differently with each lesson title)
    // and the problems box's under it (shown or hidden as the problems come and go)
    const top = document.querySelector<HTMLElement>("header.top");
    if (top)
      new ResizeObserver(() => {
        document.body.style.setProperty("--top-h", `${top.offsetHeight}px`);
      }).observe(top);
    const problems = document.getElementById("scene-errors");
    if (problems)
      new ResizeObserver(() => {
        const h = problems.hidden ? 0 : problems.getBoundingClientRect().height;
        const margin = h ? Number.parseFloat(getComputedStyle(problems).marginTop) || 0 : 0;
        document.body.style.setProperty("--errors-h", `${Math.ceil(h + margin)}px`);
      }).observe(problems);
    this.set(o.initial, false);
  }
  get enabled(): boolean {
    return this.on;
  }
  /** Whether the tree and inspection drawer is open (presenter mode only). */
  get panelsShown(): boolean {
    return this.on && this.panels;
  }
  /** Whether the screen is blacked out (B or ".", presenter mode only). */
  get blanked(): boolean {
    return this.blank !== null;
  }
  set(on: boolean, notify = true): void {
    this.on = on;
    if (!on) this.setBlank(false);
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
    if (this.o.covered) this.o.covered.inert = this.on && shown && this.wide.matches;
    this.o.panelsButton?.setAttribute("aria-pressed", String(this.on && shown));
    if (layout) this.o.onLayout?.();
  }
  /** Blacks the screen out, or brings it back. */
  setBlank(on: boolean): void {
    if (on === this.blanked) return;
    if (on) {
      const b = document.createElement("div");
      b.className = "presenter-blank";
      b.dataset.testid = "presenter-blank";
      b.title = "The screen is blacked out (B or .): press any key or click to bring it back";
      document.body.append(b);
      this.blank = b;
    } else {
      this.blank?.remove();
      this.blank = null;
    }
  }
  /**
   * Presenter keys, for a capture-phase keydown listener on the document (before the focused
   * control's own handlers): returns whether the key was handled, and then the caller stops it.
   */
  handleKey(ev: KeyboardEvent): boolean {
    if (ev.ctrlKey || ev.metaKey || ev.altKey) return false;
    // The innermost target: the scene editor lives in a shadow root, whose host is all that
    // `ev.target` shows a listener on the document.
    const inner = ev.composedPath()[0] ?? ev.target;
    const t = inner instanceof Element ? inner : null;
    if (t?.closest(TYPING)) return false;
    if (this.blank) {
      // Any key brings the screen back, and does only that (as in slide software).
      if (["Shift", "Control", "Alt", "Meta"].includes(ev.key)) return false;
      this.setBlank(false);
      return true;
    }
    // a focused list box takes letters (they pick its options), as it takes the arrows
    const letter = ev.key.length === 1 && !t?.closest("select");
    if (letter && (ev.key === "p" || ev.key === "P")) {
      this.set(!this.on);
      return true;
    }
    if (!this.on) return false;
    switch (ev.key) {
      case "t":
      case "T":
        // the drawer exists on a projector's width only (the tree is on the page below it)
        if (!letter || !this.wide.matches) return false;
        this.setPanels(!this.panels);
        return true;
      case "b":
      case "B":
      case ".":
        if (!letter) return false;
        this.setBlank(true);
        return true;
      case "Escape":
        // A dialog's Esc closes the dialog, and so does a box's that closes with it.
        if (t?.closest("dialog, [role=dialog], [data-closes-on-escape]")) return false;
        if (this.panels) this.setPanels(false);
        return true;
    }
    // A control reached with the keyboard keeps the keys it uses; one clicked or tapped does not.
    const keeps = (controls: string) => !this.pointerFocus && !!t?.closest(controls);
    const arrows = !keeps(ARROW_CONTROLS);
    if (ev.key === "PageDown" || (arrows && (ev.key === "ArrowRight" || ev.key === "ArrowDown"))) {
      this.o.advance();
      return true;
    }
    if (ev.key === " " && !keeps(SPACE_CONTROLS) && !keeps(ARROW_CONTROLS)) {
      this.o.advance();
      return true;
    }
    if (ev.key === "PageUp" || (arrows && (ev.key === "ArrowLeft" || ev.key === "ArrowUp"))) {
      this.o.back();
      return true;
    }
    return false;
  }
}
