// The lesson panel: the lesson list with previous/next, the rendered lesson text (Markdown + KaTeX,
// sanitized) and the checkable question. Also how a lesson's `settings` become the view's options.

import { type OffsetMethod, TERM_NAMES, type TermName } from "../core/types";
import type { UrlState } from "../lib/urlState";
import type { Lesson, LessonCatalog } from "./lessons";
import { withPackParam } from "./pack";
import { parseQuestion, renderQuestion } from "./question";

/**
 * For a question answered from a view (lesson.json question.from_view, lessonCheck.ts), a link that
 * opens the lesson with that A/B in the difference view (`[data-testid=question-view]`); null for
 * any other question. The lesson's settings are A, as when the lesson opens.
 */
export function questionViewLink(l: Lesson, packSpec: string | null): HTMLAnchorElement | null {
  const fv = (l.meta?.question as { from_view?: { ab?: unknown } } | undefined)?.from_view;
  if (typeof fv?.ab !== "string" || !/^[a-z_]+:[A-Za-z0-9.+-]+$/.test(fv.ab)) return null;
  const a = document.createElement("a");
  a.href = withPackParam(`?lesson=${encodeURIComponent(l.id)}&ab=${fv.ab}&abmode=diff`, packSpec);
  a.dataset.testid = "question-view";
  a.className = "quiz-view";
  a.textContent = `Open the A/B it asks about: B = ${fv.ab}, the difference view`;
  return a;
}

/**
 * Fills the options a lesson's lesson.json `settings` sets into `state`, where the URL did not set
 * them (the URL wins). Returns the state (a copy).
 */
export function withLessonSettings(state: UrlState, settings: unknown): UrlState {
  const s = { ...state, off: [...state.off] };
  if (!settings || typeof settings !== "object") return s;
  const o = settings as Record<string, unknown>;
  const nonNeg = (v: unknown) => (typeof v === "number" && Number.isFinite(v) && v >= 0 ? v : null);
  if (s.max_depth === null) {
    const v = nonNeg(o.max_depth);
    if (v !== null && Number.isInteger(v)) s.max_depth = v;
  }
  if (s.min_contribution === null) s.min_contribution = nonNeg(o.min_contribution);
  if (s.epsilon === null) s.epsilon = nonNeg(o.epsilon);
  if (s.offset === null && (o.offset === "robust" || o.offset === "fixed" || o.offset === "none"))
    s.offset = o.offset as OffsetMethod;
  // "terms": {"shadows": false, …} switches terms off (only when the URL switched none)
  if (s.off.length === 0 && o.terms && typeof o.terms === "object") {
    const t = o.terms as Record<string, unknown>;
    s.off = TERM_NAMES.filter((n: TermName) => t[n] === false);
  }
  return s;
}

/** The previous and next lessons in the catalog's order. */
export function neighbours(
  catalog: LessonCatalog,
  id: string | null,
): { prev: Lesson | null; next: Lesson | null } {
  const i = catalog.lessons.findIndex((l) => l.id === id);
  if (i === -1) return { prev: null, next: catalog.lessons[0] ?? null };
  return { prev: catalog.lessons[i - 1] ?? null, next: catalog.lessons[i + 1] ?? null };
}

export interface LessonViewOptions {
  catalog: LessonCatalog;
  listEl: HTMLElement;
  questionEl: HTMLElement;
  bodyEl: HTMLElement;
  prevBtn: HTMLButtonElement | null;
  nextBtn: HTMLButtonElement | null;
  /** Opens a lesson (what choosing it in the lesson menu does). */
  open(id: string): void;
  /** Markdown → sanitized HTML (lessonText.ts; injected so this module stays light). */
  render(md: string, source?: Lesson["source"]): string;
}

export class LessonView {
  private readonly o: LessonViewOptions;
  private current: string | null = null;

  constructor(o: LessonViewOptions) {
    this.o = o;
    const ol = document.createElement("ol");
    ol.className = "lesson-list";
    ol.dataset.testid = "lesson-list";
    let pack: string | null = null;
    for (const l of o.catalog.lessons) {
      // a lesson pack's lessons follow the built-in ones under the pack's title
      let first = false;
      if (l.source && l.source.pack.url !== pack) {
        pack = l.source.pack.url;
        const h = document.createElement("li");
        h.className = "lesson-list-pack";
        h.dataset.testid = "lesson-list-pack";
        h.textContent = `Lesson pack: ${l.source.pack.title}`;
        ol.append(h);
        first = true;
      }
      const li = document.createElement("li");
      const a = document.createElement("a");
      a.href = `?lesson=${encodeURIComponent(l.id)}`;
      a.dataset.lessonId = l.id;
      if (l.source) a.dataset.pack = "true";
      a.textContent = l.title;
      a.addEventListener("click", (ev) => {
        if (ev.ctrlKey || ev.metaKey || ev.shiftKey || ev.button !== 0) return;
        ev.preventDefault();
        o.open(l.id);
      });
      // the pack's lessons are numbered from 1 under its heading
      if (first) li.value = 1;
      li.append(a);
      ol.append(li);
    }
    o.listEl.replaceChildren(ol);
    o.prevBtn?.addEventListener("click", () => this.go(-1));
    o.nextBtn?.addEventListener("click", () => this.go(1));
  }

  private go(dir: -1 | 1): void {
    const n = neighbours(this.o.catalog, this.current);
    const l = dir < 0 ? n.prev : n.next;
    if (l) this.o.open(l.id);
  }

  show(l: Lesson | null): void {
    // the same lesson again (e.g. its scene was edited): keep the student's answer and scroll position
    if (l && l.id === this.current && this.o.bodyEl.childElementCount > 0) return;
    this.current = l?.id ?? null;
    for (const a of this.o.listEl.querySelectorAll<HTMLAnchorElement>("a[data-lesson-id]")) {
      if (a.dataset.lessonId === this.current) a.setAttribute("aria-current", "page");
      else a.removeAttribute("aria-current");
    }
    const n = neighbours(this.o.catalog, this.current);
    for (const [btn, t, word] of [
      [this.o.prevBtn, n.prev, "Previous"],
      [this.o.nextBtn, n.next, "Next"],
    ] as const) {
      if (!btn) continue;
      btn.disabled = !t;
      btn.title = t ? `${word} lesson: ${t.title}` : `No ${word.toLowerCase()} lesson`;
    }
    const q = parseQuestion(l?.meta?.question);
    if (q) renderQuestion(this.o.questionEl, q);
    else this.o.questionEl.textContent = l ? "This lesson has no question." : "";
    const view = l && q ? questionViewLink(l, this.o.catalog.pack?.spec ?? null) : null;
    if (view) this.o.questionEl.querySelector(".quiz-prompt")?.after(view);
    const body = this.o.bodyEl;
    body.classList.add("md");
    if (l?.markdown) body.innerHTML = this.o.render(l.markdown, l.source);
    else body.textContent = l ? "This lesson has no text yet." : "";
  }
}
