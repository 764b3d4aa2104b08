// The lesson header and panel: the lesson menu, the title and summary (or an open preset's), the
// lesson list, text and question (lessonView.ts), and the page title.

import type { TeachHost } from "./host";
import type { Lesson } from "./lessons";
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
}

export class LessonPanel {
  private readonly view: LessonView;

  constructor(
    private readonly app: TeachHost,
    private readonly e: LessonPanelElements,
    /** Opens a lesson as choosing it in the menu does. */
    open: (l: Lesson | null) => void,
    render: (md: string) => string,
  ) {
    const { catalog } = app;
    e.select.replaceChildren();
    for (const l of catalog.lessons) {
      const o = document.createElement("option");
      o.value = l.id;
      o.textContent = l.title;
      e.select.append(o);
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

  private show(): void {
    const { lesson: l, customScene, preset } = this.app.state;
    const { e } = this;
    e.title.textContent =
      preset?.title ?? (customScene ? `${l?.title ?? "Scene"} (edited scene)` : (l?.title ?? "No lesson"));
    e.summary.textContent = preset?.summary ?? l?.summary ?? "";
    e.select.value = l?.id ?? "";
    this.view.show(l);
    document.title = l ? `${l.title} — Ray Tree Lab` : "Ray Tree Lab";
  }
}
