// The scene editor: the "Scene JSON" textarea with a line gutter, validated as you type by the core's
// validate() (errors marked at their line); a valid scene is applied after a short pause, an invalid
// one keeps the last good render. Edits persist per lesson in localStorage (the text as typed and the
// last valid text), so a reload keeps them and a bad edit never loses work. Open/save a scene file,
// import a Wavefront OBJ mesh (both within the limits of fileLimits.ts, checked before a file is read
// whole), reset to the lesson's scene. Validation runs off the page's thread (`validate`).
import { diagnosticText } from "../core/errors";
import type { Diagnostic, ValidationResult } from "../core/types";
import { MAX_OBJ_TRIANGLES, objFileProblem, sceneFileProblem } from "./fileLimits";
import { objProblemText, parseObj } from "./obj";

const KEY = "raytreelab:scene:";

/** Up to this many lines the gutter draws every line number; past it only those in view. */
const GUTTER_ALL_LINES = 2_000;

/** The lines of `text` (newlines + 1), counted without splitting it. */
export function lineCount(text: string): number {
  let n = 1;
  for (let i = text.indexOf("\n"); i >= 0; i = text.indexOf("\n", i + 1)) n++;
  return n;
}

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

/**
 * The longest edit (text and last valid text together, characters) kept in localStorage. Browsers
 * give a page about 5 MB there, and writing it happens on every keystroke, so a larger edit (an
 * imported mesh) is not kept: a reload brings back the lesson's scene, not an older edit.
 */
export const MAX_STORED_EDIT_CHARS = 1_000_000;

/** Keeps (or with null forgets) a lesson's edit; returns false when it was too large to keep. */
export function saveEdit(storage: Storage | null, lessonId: string, e: StoredEdit | null): boolean {
  const tooLarge = e !== null && e.text.length + e.good.length > MAX_STORED_EDIT_CHARS;
  try {
    if (e === null || tooLarge) storage?.removeItem(KEY + lessonId);
    else storage?.setItem(KEY + lessonId, JSON.stringify(e));
  } catch {
    // storage full or blocked: the edit still lives in the page
  }
  return !tooLarge;
}

/**
 * Arrays of numbers (a vec3, a triangle) per line in compactJson's output. A textarea's layout
 * costs by the line far more than by the character (Chromium: 5 MB as 150k lines takes ~4 s to lay
 * out, as 9k lines ~0.5 s, and that again on every keystroke), so a mesh's rows share lines.
 */
export const NUMBER_ARRAYS_PER_LINE = 16;

/**
 * JSON.stringify(…, 2) with every array of numbers on one line, and runs of such arrays in one
 * array (a mesh's positions or triangles) NUMBER_ARRAYS_PER_LINE to a line.
 */
export function compactJson(v: unknown): string {
  const text = JSON.stringify(v, null, 2).replace(
    /\[\s+((?:-?[\d.eE+-]+,\s*)*-?[\d.eE+-]+)\s+\]/g,
    (_, inner: string) => `[${inner.split(/,\s*/).join(", ")}]`,
  );
  const out: string[] = [];
  let run: string[] = [];
  let indent = "";
  const flush = () => {
    for (let i = 0; i < run.length; i += NUMBER_ARRAYS_PER_LINE)
      out.push(indent + run.slice(i, i + NUMBER_ARRAYS_PER_LINE).join(" "));
    run = [];
  };
  for (const line of text.split("\n")) {
    const m = /^(\s*)(\[[^[\]{}"]*\],?)$/.exec(line);
    // A row of a run: its indent, and the run so far ended with a comma (it is not the last).
    if (m && (run.length === 0 || (m[1] === indent && run[run.length - 1]?.endsWith(",")))) {
      indent = m[1] ?? "";
      run.push(m[2] ?? "");
      continue;
    }
    flush();
    if (m) {
      indent = m[1] ?? "";
      run.push(m[2] ?? "");
    } else out.push(line);
  }
  flush();
  return out.join("\n");
}

/** Adds an OBJ mesh to a scene text as a mesh object; returns the new text or the problems. */
export function addObjMesh(
  sceneText: string,
  objText: string,
  material: string,
): { text: string; added: number } | { errors: string[] } {
  const mesh = parseObj(objText);
  if (mesh.errors.length) return { errors: mesh.errors.map(objProblemText) };
  if (mesh.triangles.length > MAX_OBJ_TRIANGLES)
    return {
      errors: [
        `the mesh has ${mesh.triangles.length.toLocaleString("en")} triangles; meshes of up to ${MAX_OBJ_TRIANGLES.toLocaleString("en")} can be imported`,
      ],
    };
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
  /** The core's validate() of `text` (validateScene.ts runs it in a worker); may reject. */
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
  /** The gutter's marks by line, and the range of lines it has drawn (null: draw again). */
  private marks = new Map<number, { cls: string; msgs: string[] }>();
  private drawn: { first: number; last: number } | null = null;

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
    ta.addEventListener("scroll", () => this.drawGutter());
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
      openInput.value = "";
      if (!f) return;
      const problem = sceneFileProblem(f.name, f.size);
      if (problem) this.refuseFile(`Could not open ${f.name}:`, problem);
      else this.setText(await f.text());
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
      objInput.value = "";
      if (!f) return;
      this.setStatus("pending", `Reading ${f.name}…`, false);
      const problem = await objFileProblem(f, f.name);
      if (problem) this.refuseFile(`Could not import ${f.name}:`, problem);
      else this.importObj(await f.text(), f.name);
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

  /** A file was not read (too large): says why; the editor's text is untouched. */
  private refuseFile(status: string, problem: string): void {
    this.setStatus("invalid", status, false);
    this.fillList([{ text: problem, line: null }]);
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
    let kept = true;
    if (id) {
      if (text === this.o.lessonScene()) saveEdit(this.o.storage, id, null);
      else kept = saveEdit(this.o.storage, id, { text, good: text });
    }
    const note = kept ? "" : " (Too large to keep in this browser: a reload brings back the lesson's scene.)";
    this.setStatus("valid", `${changed ? "Valid — rendering the edited scene." : "Valid."}${note}`);
    if (apply && changed) this.o.apply(text);
  }

  /** `textInvalid`: whether the editor's text is what is wrong (not, e.g., a refused file). */
  private setStatus(
    state: "valid" | "invalid" | "pending",
    text: string,
    textInvalid = state === "invalid",
  ): void {
    this.status.dataset.state = state;
    this.status.textContent = text;
    this.o.textarea.setAttribute("aria-invalid", String(textInvalid));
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
    const n = lineCount(text);
    if (n !== this.lines) this.renderGutter([], n);
  }

  /** Sets the gutter's line count and marks (errors and warnings at their lines), and draws it. */
  private renderGutter(marks: { d: Diagnostic; cls: string }[], count?: number): void {
    this.lines = count ?? lineCount(this.o.textarea.value);
    const byLine = new Map<number, { cls: string; msgs: string[] }>();
    for (const { d, cls } of marks) {
      if (d.line == null) continue;
      const e = byLine.get(d.line) ?? { cls, msgs: [] };
      if (cls === "err") e.cls = "err";
      e.msgs.push(diagnosticText(d));
      byLine.set(d.line, e);
    }
    this.marks = byLine;
    this.drawn = null;
    this.drawGutter();
  }

  /**
   * Draws the gutter's line numbers: all of them up to GUTTER_ALL_LINES lines; past that only the
   * ones in view (and a margin), between spacers as tall as the lines left out, so a mesh of 100k
   * lines costs a hundred elements, not 100k (redrawn as the text scrolls).
   */
  private drawGutter(): void {
    const ta = this.o.textarea;
    let first = 1;
    let last = this.lines;
    let lh = 0;
    if (this.lines > GUTTER_ALL_LINES) {
      lh = Number.parseFloat(getComputedStyle(this.gutter).lineHeight) || 16;
      const margin = 100;
      first = Math.max(1, Math.floor(ta.scrollTop / lh) + 1 - margin);
      last = Math.min(this.lines, first + Math.ceil(ta.clientHeight / lh) + 2 * margin);
    }
    const d = this.drawn;
    const inView = Math.floor(ta.scrollTop / (lh || 1)) + 1;
    if (d && d.first <= Math.max(1, inView - 20) && d.last >= Math.min(this.lines, inView + 60)) {
      this.gutter.scrollTop = ta.scrollTop;
      return;
    }
    this.drawn = { first, last };
    const frag = document.createDocumentFragment();
    const spacer = (lines: number) => {
      const div = document.createElement("div");
      div.style.height = `${lines * lh}px`;
      frag.append(div);
    };
    if (first > 1) spacer(first - 1);
    for (let i = first; i <= last; i++) {
      const div = document.createElement("div");
      const m = this.marks.get(i);
      div.textContent = m ? `● ${i}` : String(i);
      if (m) {
        div.className = m.cls;
        div.title = m.msgs.join("\n");
        div.dataset.testid = m.cls === "err" ? "error-line" : "warning-line";
        div.dataset.line = String(i);
      }
      frag.append(div);
    }
    if (last < this.lines) spacer(this.lines - last);
    this.gutter.replaceChildren(frag);
    this.gutter.scrollTop = ta.scrollTop;
  }
}
