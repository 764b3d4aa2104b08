// The lesson pack's report, under the lesson list: which pack is open (title, URL), how many of its
// lessons are listed, each lesson withheld with why (its file and field), and what was neutralised
// or left out (a remote image, a lesson past the limit). A pack that failed whole (not found, refused
// by its server, a malformed index.json) says so here; the built-in lessons are there as before.
// Every text is set as text, never parsed as HTML (it quotes the pack's own files).

import { el } from "../lib/dom";
import type { PackReport } from "./lessons";

/** "Loading…" while the pack is fetched and checked (before the catalog is complete). */
export function packLoading(host: HTMLElement, spec: string): (done: number, total: number) => void {
  const root = el("section", {
    class: "pack-report",
    "data-testid": "pack-report",
    "data-state": "loading",
    "aria-live": "polite",
  });
  const status = el("p", { "data-testid": "pack-status" }, `Loading the lesson pack ${spec} …`);
  const bar = el("progress", { "aria-label": "Checking the pack's lessons" });
  root.append(status, bar);
  host.replaceChildren(root);
  // the trees are checked one lesson after another: say which
  return (done, total) => {
    status.textContent = `Checking the lesson pack's lessons with the tracer: ${done + 1} of ${total} …`;
    bar.max = total;
    bar.value = done;
  };
}

/**
 * The report in one line for the problems box above the image, or null when the pack opened whole:
 * the report itself is under the lesson list, below the fold (on a projector, off the screen).
 */
export function packProblem(r: PackReport): string | null {
  if (r.error) return `The lesson pack ${r.spec} could not be opened: ${r.error}`;
  const n = r.withheld.length;
  if (n === 0) return null;
  return `The lesson pack “${r.title}”: ${n} of its ${n + r.listed.length} lessons withheld (why: under All lessons)`;
}

/** Draws the report into `host` (replacing what was there). */
export function showPackReport(host: HTMLElement, r: PackReport): void {
  const state = r.error ? "error" : r.withheld.length ? "partial" : "ok";
  const root = el("section", {
    class: "pack-report",
    "data-testid": "pack-report",
    "data-state": state,
    "aria-live": "polite",
  });
  const link = r.url ?? r.spec;
  const status = el("p", { "data-testid": "pack-status" });
  if (r.error) {
    status.append(el("strong", {}, "The lesson pack could not be opened: "), r.error);
    root.append(
      status,
      el(
        "p",
        { class: "muted" },
        "The built-in lessons are unchanged. See docs/authoring.md for the pack format.",
      ),
    );
  } else {
    const n = r.listed.length;
    status.append(
      el("strong", {}, `Lesson pack “${r.title}”`),
      `: ${n} lesson${n === 1 ? "" : "s"} listed after the built-in ones${r.withheld.length ? `, ${r.withheld.length} withheld` : ""}. From ${link}`,
    );
    root.append(status);
  }
  if (r.withheld.length) {
    root.append(el("h4", {}, "Withheld (they would show broken)"));
    const ul = el("ul", { "data-testid": "pack-withheld-list" });
    for (const w of r.withheld) {
      const li = el("li", { "data-testid": "pack-withheld", "data-lesson-id": w.id });
      li.append(el("strong", {}, w.title), ": ");
      const reasons = el("ul", {});
      for (const why of w.reasons) reasons.append(el("li", { "data-testid": "pack-withheld-reason" }, why));
      li.append(reasons);
      ul.append(li);
    }
    root.append(ul);
  }
  if (r.notes.length) {
    const d = el("details", { "data-testid": "pack-notes" });
    d.open = true;
    d.append(el("summary", {}, `Notes (${r.notes.length})`));
    const ul = el("ul", {});
    for (const n of r.notes) ul.append(el("li", { "data-testid": "pack-note" }, n));
    d.append(ul);
    root.append(d);
  }
  host.replaceChildren(root);
}
