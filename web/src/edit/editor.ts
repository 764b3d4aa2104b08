// The scene editor: the "Scene JSON" code editor (codeEditor.ts: CodeMirror, the core's diagnostics
// marked at their line and column), validated as you type by the core's validate(); a valid scene is
// applied after a short pause, an invalid one keeps the last good render. Edits persist per lesson in
// localStorage (the text as typed and the last valid text), so a reload keeps them and a bad edit
// never loses work. Open/save a scene file, import a Wavefront OBJ mesh (both within the limits of
// fileLimits.ts, checked before a file is read whole), reset to the lesson's scene, and show a scene
// that came with a link (`openShared`) without touching the lesson's stored edit. Validation runs
// off the page's thread (`validate`).
import { diagnosticText } from "../core/errors";
import type { Diagnostic, ValidationResult } from "../core/types";
import type { CodeEditor, Mark } from "./codeEditor";
import { MAX_OBJ_TRIANGLES, objFileProblem, sceneFileProblem } from "./fileLimits";
import { objProblemText, parseObj } from "./obj";
import "./editor.css";

const KEY = "raytreelab:scene:";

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

/**
 * Keeps (or with null forgets) a lesson's edit. Returns null when it is kept (or forgotten), else
 * why it is not: too large, or the browser's storage for this site full or blocked. An edit not
 * kept also forgets the lesson's older one, so a reload brings back the lesson's scene, not an
 * older edit the author has since changed.
 */
export function saveEdit(storage: Storage | null, lessonId: string, e: StoredEdit | null): string | null {
  const forget = () => {
    try {
      storage?.removeItem(KEY + lessonId);
    } catch {
      // blocked: nothing is kept either way
    }
  };
  if (e === null) {
    forget();
    return null;
  }
  if (e.text.length + e.good.length > MAX_STORED_EDIT_CHARS) {
    forget();
    return "too large to keep in this browser";
  }
  try {
    storage?.setItem(KEY + lessonId, JSON.stringify(e));
    return null;
  } catch (err) {
    forget();
    return (err as Error).name === "QuotaExceededError"
      ? "not kept: this browser's storage for the site is full (other lessons' edits fill it: “Reset to the lesson's scene” there frees theirs)"
      : "not kept: this browser does not let the page store it";
  }
}

/**
 * Arrays of numbers (a vec3, a triangle) per line in compactJson's output, so an imported mesh's
 * rows share lines: a mesh of 100k triangles is ~9k lines to scroll through and fold, not 150k.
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
  /** The element the code editor fills (`[data-testid=scene-editor]`). */
  parent: HTMLElement;
  /** Where the extra buttons go (after the editor's row). */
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
  /** The text was typed in (called before it is checked); e.g. a scene from a link stops being one. */
  edited?(): void;
}

function button(text: string, testid: string, title = ""): HTMLButtonElement {
  const b = document.createElement("button");
  b.type = "button";
  b.textContent = text;
  b.dataset.testid = testid;
  if (title) b.title = title;
  return b;
}

/** What the editor needs of its text view: the code editor once loaded, a plain holder before. */
interface TextView {
  readonly text: string;
  setText(text: string, typed?: boolean): void;
  setMarks(marks: Mark[]): void;
  gotoLine(line: number): void;
  setInvalid(invalid: boolean): void;
}

/**
 * The text before the code editor is loaded (CodeMirror is a chunk of its own, fetched when the
 * scene box is first opened, so the page does not wait for it): it keeps what the code editor will
 * show.
 */
class PlainText implements TextView {
  text = "";
  marks: Mark[] = [];
  invalid = false;
  line: number | null = null;
  constructor(private readonly onChange: () => void) {}
  setText(text: string, typed = false): void {
    this.text = text;
    if (typed) this.onChange();
  }
  setMarks(marks: Mark[]): void {
    this.marks = marks;
  }
  gotoLine(line: number): void {
    this.line = line;
  }
  setInvalid(invalid: boolean): void {
    this.invalid = invalid;
  }
}

export class SceneEditor {
  private readonly o: EditorOptions;
  private code: TextView;
  private loading: Promise<CodeEditor> | null = null;
  private readonly status: HTMLParagraphElement;
  private readonly list: HTMLUListElement;
  private readonly materialSelect: HTMLSelectElement;
  private timer = 0;
  private seq = 0;
  private lastGood = "";
  /** The text shown is a scene from a link, not the lesson's stored edit (until it is edited). */
  private shared = false;

  constructor(o: EditorOptions) {
    this.o = o;
    this.status = document.createElement("p");
    this.status.id = "editor-status";
    this.status.className = "editor-status";
    this.status.dataset.testid = "editor-status";
    this.status.setAttribute("aria-live", "polite");
    this.list = document.createElement("ul");
    this.list.className = "editor-errors";
    this.list.dataset.testid = "editor-errors";
    o.parent.classList.add("scene-editor");
    o.parent.dataset.state = "loading";
    this.code = new PlainText(() => this.changed());
    o.parent.after(this.status, this.list);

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
    saveBtn.addEventListener("click", () => this.download());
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
  }

  /** The editor's text. */
  get text(): string {
    return this.code.text;
  }

  /**
   * Loads the code editor (once) and puts it in place of the plain text, with the text, marks and
   * state it held. `[data-testid=scene-editor]` gets data-state="ready" then.
   */
  load(): Promise<CodeEditor> {
    this.loading ??= import("./codeEditor").then(({ CodeEditor }) => {
      const plain = this.code as PlainText;
      const code = new CodeEditor({
        parent: this.o.parent,
        label: "Scene JSON",
        describedBy: this.status.id,
        onChange: () => this.changed(),
        onFocus: () => this.refreshMaterials(),
      });
      code.setText(plain.text);
      code.setMarks(plain.marks);
      code.setInvalid(plain.invalid);
      this.code = code;
      this.o.parent.dataset.state = "ready";
      if (plain.line !== null) code.gotoLine(plain.line);
      return code;
    });
    return this.loading;
  }

  /** The scene text to load for a lesson: the last valid edit, or the lesson's scene. Fills the editor. */
  open(lessonId: string, lessonScene: string): string {
    const e = loadEdit(this.o.storage, lessonId);
    this.shared = false;
    this.lastGood = e?.good ?? lessonScene;
    this.code.setText(e?.text ?? lessonScene);
    this.refreshMaterials();
    void this.check(false);
    return this.lastGood;
  }

  /**
   * Shows a scene that came with a link (#scene=, ?scene=) for the lesson: it is checked like any
   * text, and rendered as the scene; the lesson's own stored edit is left alone until this text is
   * edited (then it becomes the lesson's edit). `good`: what to render when `text` is invalid (the
   * lesson's scene: the invalid text is shown with its errors, like a bad edit). Returns the text to
   * load.
   */
  openShared(text: string, source: string, good = text): string {
    this.shared = true;
    this.lastGood = good;
    this.code.setText(text);
    this.refreshMaterials();
    void this.check(false, `The scene from ${source}.`);
    return good;
  }

  /** Puts a text in the editor as the scene in view (a lesson's other scene, a lab's preset), not as
   * an edit: nothing is stored until it is edited. */
  show(text: string): void {
    this.shared = false;
    this.seq++;
    window.clearTimeout(this.timer);
    this.code.setText(text);
    this.code.setMarks([]);
    this.list.replaceChildren();
    this.setStatus("valid", "");
    this.refreshMaterials();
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
    this.shared = false;
    this.lastGood = text;
    this.seq++;
    window.clearTimeout(this.timer);
    this.code.setText(text);
    this.code.setMarks([]);
    this.o.showErrors([]);
    this.setStatus("valid", "The lesson's scene.");
    this.list.replaceChildren();
    return text;
  }

  /** Replaces the text as if typed (an opened file, an import): kept, checked and applied. */
  setText(text: string): void {
    this.code.setText(text, true);
  }

  /** Validates now and applies if valid (the Apply button). */
  applyNow(): void {
    window.clearTimeout(this.timer);
    void this.check(true);
  }

  /** Downloads the editor's text as a scene file. */
  download(): void {
    const blob = new Blob([this.text], { type: "application/json" });
    const a = document.createElement("a");
    a.href = URL.createObjectURL(blob);
    a.download = `${this.o.lessonId() ?? "scene"}.scene.json`;
    document.body.append(a);
    a.click();
    a.remove();
    window.setTimeout(() => URL.revokeObjectURL(a.href), 10_000);
  }

  importObj(objText: string, name = "mesh.obj"): void {
    const material = this.materialSelect.value;
    const r = addObjMesh(this.text, objText, material);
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
      const s = JSON.parse(this.text) as { materials?: Record<string, unknown> };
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

  private changed(): void {
    const id = this.o.lessonId();
    const text = this.text;
    if (this.shared) {
      this.shared = false;
      this.o.edited?.();
    }
    if (id) saveEdit(this.o.storage, id, { text, good: this.lastGood });
    this.setStatus("pending", "Checking…");
    window.clearTimeout(this.timer);
    this.timer = window.setTimeout(() => void this.check(true), 350);
  }

  private async check(apply: boolean, validNote = ""): Promise<void> {
    const seq = ++this.seq;
    const text = this.text;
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
    const mark = (d: Diagnostic, severity: Mark["severity"]): Mark[] =>
      d.line == null ? [] : [{ line: d.line, column: d.column, message: diagnosticText(d), severity }];
    this.code.setMarks([
      ...errs.flatMap((d) => mark(d, "error")),
      ...r.warnings.flatMap((d) => mark(d, "warning")),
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
    let notKept: string | null = null;
    if (id && !this.shared) {
      if (text === this.o.lessonScene()) saveEdit(this.o.storage, id, null);
      else notKept = saveEdit(this.o.storage, id, { text, good: text });
    }
    const note = notKept
      ? ` (${notKept[0]?.toUpperCase()}${notKept.slice(1)}: a reload brings back the lesson's scene; “Save scene file” keeps it as a file.)`
      : "";
    const say = validNote || (changed ? "Valid — rendering the edited scene." : "Valid.");
    this.setStatus("valid", `${say}${note}`);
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
    this.code.setInvalid(textInvalid);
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
    this.code.gotoLine(line);
    void this.load();
  }
}
