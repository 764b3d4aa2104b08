// The lesson header and panel: the lesson menu, the title and summary (or an open preset's), the
// lesson list, text and question (lessonView.ts), the lesson's other scenes (a button each, so a
// text that says "open scene-broken.json" can be followed from the page), and the page title.

import { el } from "../lib/dom";
import type { TeachHost } from "./host";
import type { Lesson, LessonScene } from "./lessons";
import { LessonView } from "./lessonView";

export interface LessonPanelElements {
  select: HTMLSelectElement;
  title: HTMLElement;
  summary: HTMLElement;
  list: HTMLElement;
  question: HTMLElement;
  body: HTMLElement;
  prev: HTMLButtonElement | null;
  next: HTMLButtonElement | null;
  /** Where the lesson's other scenes are offered (none: not offered). */
  scenes?: HTMLElement | null;
}

/** Opening a lesson's other scene, and back to its own (scene null). */
export interface LessonScenes {
  open(l: Lesson, scene: LessonScene | null): void;
  /** The core's warnings about a scene text, one line each (shown when the scene opens). */
  warnings?(sceneJson: string): Promise<string[]>;
}

/** The title an open lesson scene shows in the header (it is open while the header says so). */
export const sceneTitle = (l: Lesson, s: LessonScene): string => `${l.title} — ${s.file}`;

export class LessonPanel {
  private readonly view: LessonView;

  constructor(
    private readonly app: TeachHost,
    private readonly e: LessonPanelElements,
    /** Opens a lesson as choosing it in the menu does. */
    open: (l: Lesson | null) => void,
    render: (md: string) => string,
    private readonly scenes: LessonScenes | null = null,
  ) {
    const { catalog } = app;
    e.select.replaceChildren();
    // a lesson pack's lessons in a group of their own, after the built-in ones
    let group: HTMLOptGroupElement | null = null;
    for (const l of catalog.lessons) {
      const o = document.createElement("option");
      o.value = l.id;
      o.textContent = l.title;
      if (l.source && group?.dataset.pack !== l.source.pack.url) {
        group = document.createElement("optgroup");
        group.label = `Lesson pack: ${l.source.pack.title}`;
        group.dataset.pack = l.source.pack.url;
        e.select.append(group);
      }
      (l.source && group ? group : e.select).append(o);
    }
    e.select.disabled = catalog.lessons.length === 0;
    const byId = (id: string) => catalog.lessons.find((x) => x.id === id) ?? null;
    e.select.addEventListener("change", () => open(byId(e.select.value)));
    this.view = new LessonView({
      catalog,
      listEl: e.list,
      questionEl: e.question,
      bodyEl: e.body,
      prevBtn: e.prev,
      nextBtn: e.next,
      open(id) {
        e.select.value = id;
        open(byId(id));
      },
      render,
    });
    const s = app.store;
    s.watch(
      (st) => st.lesson,
      () => this.show(),
    );
    s.watch(
      (st) => st.customScene,
      () => this.show(),
    );
    s.watch(
      (st) => st.preset,
      () => this.show(),
    );
  }

  /** The lesson's own scene and its others, one button each; the open one is pressed. */
  private showScenes(l: Lesson | null): void {
    const host = this.e.scenes;
    if (!host) return;
    const list = l?.scenes ?? [];
    host.hidden = !l || list.length === 0 || !this.scenes;
    if (!l || host.hidden) {
      host.replaceChildren();
      return;
    }
    const preset = this.app.state.preset;
    const open = list.find((x) => preset?.title === sceneTitle(l, x)) ?? null;
    if (host.dataset.lesson === l.id && host.dataset.open === (open?.file ?? "scene.json")) return;
    host.dataset.lesson = l.id;
    host.dataset.open = open?.file ?? "scene.json";
    const note = el("div", { class: "lesson-scene-note", "data-testid": "lesson-scene-note" });
    note.setAttribute("aria-live", "polite");
    const button = (file: string, label: string, pressed: boolean, go: () => void) => {
      const b = el("button", {
        type: "button",
        class: "small",
        "data-testid": "lesson-scene",
        "data-file": file,
      });
      b.textContent = label;
      b.setAttribute("aria-pressed", String(pressed));
      b.addEventListener("click", go);
      return b;
    };
    const row = el("div", { class: "row" });
    row.append(
      button("scene.json", "The lesson's scene.json", open === null, () => this.scenes?.open(l, null)),
      ...list.map((x) =>
        button(x.file, `Open ${x.file}`, open === x, () => {
          this.scenes?.open(l, x);
        }),
      ),
    );
    host.replaceChildren(el("h4", {}, "Scenes of this lesson"), row, note);
    if (!open) {
      note.textContent = `The lesson's own scene is open. ${list.map((x) => `${x.file}: ${x.summary}`).join(" ")}`;
      return;
    }
    note.textContent = `${open.file} is open (in the scene editor too). ${open.summary}`;
    const warn = this.scenes?.warnings;
    if (!warn) return;
    void warn(open.sceneJson).then((lines) => {
      if (host.dataset.open !== open.file) return;
      if (!lines.length) return;
      const ul = el("ul", { "data-testid": "lesson-scene-warnings" });
      for (const w of lines) ul.append(el("li", {}, w));
      note.append(el("p", {}, "The core's warnings about it:"), ul);
    });
  }

  private show(): void {
    const { lesson: l, customScene, preset } = this.app.state;
    const { e } = this;
    e.title.textContent =
      preset?.title ?? (customScene ? `${l?.title ?? "Scene"} (edited scene)` : (l?.title ?? "No lesson"));
    e.summary.textContent = preset?.summary ?? l?.summary ?? "";
    e.select.value = l?.id ?? "";
    this.view.show(l);
    this.showScenes(l);
    document.title = l ? `${l.title} — Ray Tree Lab` : "Ray Tree Lab";
  }
}
