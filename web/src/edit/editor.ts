// The scene editor: the "Scene JSON" textarea with a line gutter, validated as you type by the core's
// validate() (errors marked at their line); a valid scene is applied after a short pause, an invalid
// one keeps the last good render. Edits persist per lesson in localStorage (the text as typed and the
// last valid text), so a reload keeps them and a bad edit never loses work. Open/save a scene file,
// import a Wavefront OBJ mesh, reset to the lesson's scene.
import { diagnosticText } from "../core/errors";
import type { Diagnostic, ValidationResult } from "../core/types";
import { objProblemText, parseObj } from "./obj";

const KEY = "raytreelab:scene:";

export interface StoredEdit {
  /** The text as last typed (may be invalid). */
  text: string;
  /** The last text that validated (what is rendered). */
  good: string;
}

export function loadEdit(storage: Storage | null, lessonId: string): StoredEdit | null {
  try {
    const raw = storage?.getItem(KEY + lessonId);
    if (!raw) return null;
    const v = JSON.parse(raw) as Partial<StoredEdit>;
    if (typeof v.text === "string" && typeof v.good === "string") return { text: v.text, good: v.good };
  } catch {
    // unreadable: ignore
  }
  return null;
}

export function saveEdit(storage: Storage | null, lessonId: string, e: StoredEdit | null): void {
  try {
    if (e === null) storage?.removeItem(KEY + lessonId);
    else storage?.setItem(KEY + lessonId, JSON.stringify(e));
  } catch {
    // storage full or blocked: the edit still lives in the page
  }
}

/** Compacts arrays of numbers onto one line (for JSON.stringify(…, 2) output). */
export function compactJson(v: unknown): string {
  return JSON.stringify(v, null, 2).replace(
    /\[\s+((?:-?[\d.eE+-]+,\s*)*-?[\d.eE+-]+)\s+\]/g,
    (_, inner: string) => `[${inner.split(/,\s*/).join(", ")}]`,
  );
}

/** Adds an OBJ mesh to a scene text as a mesh object; returns the new text or the problems. */
export function addObjMesh(
  sceneText: string,
  objText: string,
  material: string,
): { text: string; added: number } | { errors: string[] } {
  const mesh = parseObj(objText);
  if (mesh.errors.length) return { errors: mesh.errors.map(objProblemText) };
  let scene: { objects?: unknown[] };
  try {
    scene = JSON.parse(sceneText) as { objects?: unknown[] };
  } catch (e) {
    return { errors: [`the scene is not valid JSON, fix it before importing: ${(e as Error).message}`] };
  }
  if (!scene || typeof scene !== "object" || Array.isArray(scene))
    return { errors: ["the scene is not a JSON object"] };
  const objects = Array.isArray(scene.objects) ? scene.objects : [];
  objects.push({ type: "mesh", positions: mesh.positions, triangles: mesh.triangles, material });
  scene.objects = objects;
  return { text: compactJson(scene), added: mesh.triangles.length };
}

export interface EditorOptions {
  textarea: HTMLTextAreaElement;
  /** Where the extra buttons go (after the textarea's row). */
  container: HTMLElement;
  storage: Storage | null;
  validate(text: string): Promise<ValidationResult>;
  /** Load and render this (valid) scene text. */
  apply(text: string): void;
  /** Errors of the text in the editor (empty: valid), for the page's error list. */
  showErrors(lines: string[]): void;
  lessonId(): string | null;
  /** The lesson's own scene text (for reset). */
  lessonScene(): string;
}

function button(text: string, testid: string, title = ""): HTMLButtonElement {
  const b = document.createElement("button");
  b.type = "button";
  b.textContent = text;
  b.dataset.testid = testid;
  if (title) b.title = title;
  return b;
}

export class SceneEditor {
  private readonly o: EditorOptions;
  private readonly gutter: HTMLDivElement;
  private readonly status: HTMLParagraphElement;
  private readonly list: HTMLUListElement;
  private readonly materialSelect: HTMLSelectElement;
  private timer = 0;
  private seq = 0;
  private lastGood = "";
  private lines = 0;

  constructor(o: EditorOptions) {
    this.o = o;
    const ta = o.textarea;
    const wrap = document.createElement("div");
    wrap.className = "editor";
    this.gutter = document.createElement("div");
    this.gutter.className = "gutter";
    this.gutter.setAttribute("aria-hidden", "true");
    ta.replaceWith(wrap);
    wrap.append(this.gutter, ta);
    ta.wrap = "off";
    ta.setAttribute("aria-describedby", "editor-status");
    this.status = document.createElement("p");
    this.status.id = "editor-status";
    this.status.className = "editor-status";
    this.status.dataset.testid = "editor-status";
    this.status.setAttribute("aria-live", "polite");
    this.list = document.createElement("ul");
    this.list.className = "editor-errors";
    this.list.dataset.testid = "editor-errors";
    wrap.after(this.status, this.list);

    ta.addEventListener("input", () => this.changed());
    ta.addEventListener("scroll", () => {
      this.gutter.scrollTop = ta.scrollTop;
    });
    new ResizeObserver(() => {
      this.gutter.style.height = `${ta.offsetHeight}px`;
    }).observe(ta);

    // open / save / OBJ import
    const row = document.createElement("div");
    row.className = "row";
    const openInput = document.createElement("input");
    openInput.type = "file";
    openInput.accept = ".json,application/json";
    openInput.hidden = true;
    openInput.dataset.testid = "scene-open-file";
    const openBtn = button("Open scene file…", "scene-open", "Load a scene JSON file into the editor");
    openBtn.addEventListener("click", () => openInput.click());
    openInput.addEventListener("change", async () => {
      const f = openInput.files?.[0];
      if (!f) return;
      this.setText(await f.text());
      openInput.value = "";
    });
    const saveBtn = button("Save scene file", "scene-save", "Download the editor's scene as a JSON file");
    saveBtn.addEventListener("click", () => {
      const blob = new Blob([ta.value], { type: "application/json" });
      const a = document.createElement("a");
      a.href = URL.createObjectURL(blob);
      a.download = `${o.lessonId() ?? "scene"}.scene.json`;
      document.body.append(a);
      a.click();
      a.remove();
      window.setTimeout(() => URL.revokeObjectURL(a.href), 10_000);
    });
    row.append(openBtn, openInput, saveBtn);

    const obj = document.createElement("div");
    obj.className = "obj-import";
    const objInput = document.createElement("input");
    objInput.type = "file";
    objInput.accept = ".obj,text/plain";
    objInput.hidden = true;
    objInput.dataset.testid = "obj-file";
    const lab = document.createElement("label");
    lab.textContent = "OBJ mesh material ";
    this.materialSelect = document.createElement("select");
    this.materialSelect.dataset.testid = "obj-material";
    lab.append(this.materialSelect);
    const objBtn = button(
      "Import OBJ mesh…",
      "obj-import",
      "Add a Wavefront OBJ mesh to the scene as a mesh object",
    );
    objBtn.addEventListener("click", () => objInput.click());
    objInput.addEventListener("change", async () => {
      const f = objInput.files?.[0];
      if (!f) return;
      this.importObj(await f.text(), f.name);
      objInput.value = "";
    });
    obj.append(lab, objBtn, objInput);
    o.container.append(row, obj);
    ta.addEventListener("focus", () => this.refreshMaterials());
    this.renderGutter([]);
  }

  /** The scene text to load for a lesson: the last valid edit, or the lesson's scene. Fills the editor. */
  open(lessonId: string, lessonScene: string): string {
    const e = loadEdit(this.o.storage, lessonId);
    this.lastGood = e?.good ?? lessonScene;
    this.o.textarea.value = e?.text ?? lessonScene;
    this.refreshMaterials();
    void this.check(false);
    return this.lastGood;
  }

  /** Whether the lesson has a stored edit. */
  edited(lessonId: string): boolean {
    return loadEdit(this.o.storage, lessonId) !== null;
  }

  /** Forgets the lesson's edit and puts its scene back. */
  reset(): string {
    const id = this.o.lessonId();
    if (id) saveEdit(this.o.storage, id, null);
    const text = this.o.lessonScene();
    this.lastGood = text;
    this.o.textarea.value = text;
    this.o.showErrors([]);
    this.setStatus("valid", "The lesson's scene.");
    this.list.replaceChildren();
    this.renderGutter([]);
    return text;
  }

  setText(text: string): void {
    this.o.textarea.value = text;
    this.changed(true);
  }

  /** Validates now and applies if valid (the Apply button). */
  applyNow(): void {
    window.clearTimeout(this.timer);
    void this.check(true);
  }

  importObj(objText: string, name = "mesh.obj"): void {
    const material = this.materialSelect.value;
    const r = addObjMesh(this.o.textarea.value, objText, material);
    if ("errors" in r) {
      this.setStatus("invalid", `Could not import ${name}:`);
      this.fillList(r.errors.map((m) => ({ text: m, line: null })));
      this.o.showErrors(r.errors);
      return;
    }
    this.setText(r.text);
    this.setStatus("pending", `Imported ${name}: ${r.added} triangles (material ${material}). Checking…`);
  }

  private refreshMaterials(): void {
    let names: string[] = [];
    try {
      const s = JSON.parse(this.o.textarea.value) as { materials?: Record<string, unknown> };
      names = Object.keys(s.materials ?? {});
    } catch {
      // keep the old list
      return;
    }
    const cur = this.materialSelect.value;
    this.materialSelect.replaceChildren(
      ...names.map((n) => {
        const opt = document.createElement("option");
        opt.value = n;
        opt.textContent = n;
        return opt;
      }),
    );
    if (names.includes(cur)) this.materialSelect.value = cur;
  }

  private changed(now = false): void {
    const id = this.o.lessonId();
    const text = this.o.textarea.value;
    if (id) saveEdit(this.o.storage, id, { text, good: this.lastGood });
    this.renderGutterCount(text);
    this.setStatus("pending", "Checking…");
    window.clearTimeout(this.timer);
    if (now) void this.check(true);
    else this.timer = window.setTimeout(() => void this.check(true), 350);
  }

  private async check(apply: boolean): Promise<void> {
    const seq = ++this.seq;
    const text = this.o.textarea.value;
    let r: ValidationResult;
    try {
      r = await this.o.validate(text);
    } catch (e) {
      if (seq !== this.seq) return;
      this.setStatus("invalid", `Could not validate: ${(e as Error).message}`);
      return;
    }
    if (seq !== this.seq) return;
    const errs = r.errors;
    this.renderGutter([
      ...errs.map((d) => ({ d, cls: "err" })),
      ...r.warnings.map((d) => ({ d, cls: "warn" })),
    ]);
    this.fillList([
      ...errs.map((d) => ({ text: diagnosticText(d), line: d.line })),
      ...r.warnings.map((d) => ({ text: `warning: ${diagnosticText(d)}`, line: d.line })),
    ]);
    if (!r.ok) {
      this.setStatus(
        "invalid",
        `${errs.length} error${errs.length === 1 ? "" : "s"} — the image shows the last valid scene. Your text is kept.`,
      );
      this.o.showErrors(errs.map(diagnosticText));
      return;
    }
    this.o.showErrors([]);
    this.refreshMaterials();
    const id = this.o.lessonId();
    const changed = text !== this.lastGood;
    this.lastGood = text;
    if (id) {
      if (text === this.o.lessonScene()) saveEdit(this.o.storage, id, null);
      else saveEdit(this.o.storage, id, { text, good: text });
    }
    this.setStatus("valid", changed ? "Valid — rendering the edited scene." : "Valid.");
    if (apply && changed) this.o.apply(text);
  }

  private setStatus(state: "valid" | "invalid" | "pending", text: string): void {
    this.status.dataset.state = state;
    this.status.textContent = text;
    this.o.textarea.setAttribute("aria-invalid", String(state === "invalid"));
  }

  private fillList(items: { text: string; line: number | null }[]): void {
    this.list.replaceChildren(
      ...items.map(({ text, line }) => {
        const li = document.createElement("li");
        li.textContent = text;
        if (line != null) {
          li.dataset.line = String(line);
          const b = button(`go to line ${line}`, "goto-line");
          b.className = "goto-line";
          b.addEventListener("click", () => this.gotoLine(line));
          li.append(" ", b);
        }
        return li;
      }),
    );
  }

  gotoLine(line: number): void {
    const ta = this.o.textarea;
    const lines = ta.value.split("\n");
    let start = 0;
    for (let i = 0; i < line - 1 && i < lines.length; i++) start += (lines[i]?.length ?? 0) + 1;
    const end = start + (lines[line - 1]?.length ?? 0);
    ta.focus();
    ta.setSelectionRange(start, end);
    const lh = Number.parseFloat(getComputedStyle(ta).lineHeight) || 16;
    ta.scrollTop = Math.max(0, (line - 4) * lh);
  }

  private renderGutterCount(text: string): void {
    const n = text.split("\n").length;
    if (n !== this.lines) this.renderGutter([], n);
  }

  private renderGutter(marks: { d: Diagnostic; cls: string }[], count?: number): void {
    const n = count ?? this.o.textarea.value.split("\n").length;
    this.lines = n;
    const byLine = new Map<number, { cls: string; msgs: string[] }>();
    for (const { d, cls } of marks) {
      if (d.line == null) continue;
      const e = byLine.get(d.line) ?? { cls, msgs: [] };
      if (cls === "err") e.cls = "err";
      e.msgs.push(diagnosticText(d));
      byLine.set(d.line, e);
    }
    const frag = document.createDocumentFragment();
    for (let i = 1; i <= n; i++) {
      const div = document.createElement("div");
      const m = byLine.get(i);
      div.textContent = m ? `● ${i}` : String(i);
      if (m) {
        div.className = m.cls;
        div.title = m.msgs.join("\n");
        div.dataset.testid = m.cls === "err" ? "error-line" : "warning-line";
        div.dataset.line = String(i);
      }
      frag.append(div);
    }
    this.gutter.replaceChildren(frag);
    this.gutter.scrollTop = this.o.textarea.scrollTop;
  }
}
