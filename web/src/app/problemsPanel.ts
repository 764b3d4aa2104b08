// The problems box above the image: the scene's errors, the editor's, warnings, lesson-file
// problems and the parts of the link that were ignored. `data-state` is ok, warning or error.

import { diagnosticText } from "../core/errors";
import { el } from "../lib/dom";
import type { App } from "./app";

export class ProblemsPanel {
  constructor(
    private readonly app: App,
    private readonly host: HTMLElement,
  ) {
    app.store.watch(
      (st) => st.problems,
      () => this.show(),
    );
    app.store.watch(
      (st) => st.customScene,
      () => this.show(),
    );
    this.show();
  }

  show(): void {
    const { problems: p, customScene } = this.app.state;
    const host = this.host;
    host.replaceChildren();
    const add = (title: string, lines: string[], cls?: string) => {
      if (!lines.length) return;
      host.append(el("h4", {}, title), el("ul", { class: cls }, ...lines.map((l) => el("li", {}, l))));
    };
    add(customScene ? "The edited scene has errors" : "The scene has errors", p.load);
    add("The edited scene has errors (the image shows the last valid scene)", p.editor);
    add("Warnings", p.loadWarnings.map(diagnosticText), "warn");
    add("Lesson files", this.app.catalog.problems, "warn");
    add("Ignored in the link", p.url, "warn");
    host.hidden = host.childElementCount === 0;
    host.dataset.state = p.load.length || p.editor.length ? "error" : host.hidden ? "ok" : "warning";
  }
}
