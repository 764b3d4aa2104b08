// The scene editor's text area: CodeMirror 6 with the JSON language, bracket matching and closing,
// folding, search (Ctrl/Cmd-F), undo history, completion of the scene format's fields and the
// scene's material names (completion.ts), and the core's diagnostics as lint marks at their line and
// column (underlined, with their message on hover, and a marker in a gutter of their own). It only
// holds and shows the text; checking it is editor.ts's job. CodeMirror draws only the lines in
// view, so a mesh of 100k lines costs what its visible lines cost.
//
// It lives in a shadow root of its host element: CodeMirror writes its styles at run time, into a
// <style> element in a document (which the pages' policy, style-src-elem 'self', refuses) but into
// a constructed style sheet in a shadow root, which the policy does not govern. So the policy stays
// as it is, and the editor's looks are CodeMirror themes (`theme` below) in the page's colours
// (CSS custom properties inherit into the shadow root).
import {
  autocompletion,
  closeBrackets,
  closeBracketsKeymap,
  completionKeymap,
} from "@codemirror/autocomplete";
import { defaultKeymap, history, historyKeymap, indentWithTab } from "@codemirror/commands";
import { json } from "@codemirror/lang-json";
import {
  bracketMatching,
  foldGutter,
  foldKeymap,
  HighlightStyle,
  indentOnInput,
  syntaxHighlighting,
} from "@codemirror/language";
import { type Diagnostic as LintDiagnostic, lintKeymap, setDiagnostics } from "@codemirror/lint";
import { highlightSelectionMatches, searchKeymap } from "@codemirror/search";
import { Annotation, EditorState, RangeSet, StateEffect, StateField, type Text } from "@codemirror/state";
import {
  drawSelection,
  EditorView,
  GutterMarker,
  gutter,
  highlightActiveLine,
  highlightActiveLineGutter,
  keymap,
  lineNumbers,
} from "@codemirror/view";
import { tags as t } from "@lezer/highlight";
import { sceneCompletion } from "./completion";

/** A diagnostic to show: 1-based line and column (characters) as the core reports them. */
export interface Mark {
  line: number;
  column: number | null;
  message: string;
  severity: "error" | "warning";
}

/** Text set by the program (opening a lesson, a file, reset), not typed: no change event. */
const programmatic = Annotation.define<boolean>();

class DiagnosticMarker extends GutterMarker {
  constructor(
    readonly severity: "error" | "warning",
    readonly line: number,
    readonly messages: string[],
  ) {
    super();
  }
  override eq(o: DiagnosticMarker): boolean {
    return o.severity === this.severity && o.line === this.line && o.messages.join() === this.messages.join();
  }
  override toDOM(): Node {
    const d = document.createElement("div");
    d.className = `cm-diag-marker ${this.severity === "error" ? "err" : "warn"}`;
    d.textContent = "●";
    d.title = this.messages.join("\n");
    d.dataset.testid = this.severity === "error" ? "error-line" : "warning-line";
    d.dataset.line = String(this.line);
    return d;
  }
}

/** Whether the text is what is wrong (aria-invalid): state, since CodeMirror owns its content element. */
const setInvalidEffect = StateEffect.define<boolean>();
const invalidField = StateField.define<boolean>({
  create: () => false,
  update(v, tr) {
    for (const e of tr.effects) if (e.is(setInvalidEffect)) return e.value;
    return v;
  },
  provide: (f) => EditorView.contentAttributes.from(f, (v) => ({ "aria-invalid": String(v) })),
});

const setMarkers = StateEffect.define<RangeSet<GutterMarker>>();
const markerField = StateField.define<RangeSet<GutterMarker>>({
  create: () => RangeSet.empty,
  update(v, tr) {
    for (const e of tr.effects) if (e.is(setMarkers)) return e.value;
    return v.map(tr.changes);
  },
});

/** The end of the JSON token starting at `from` on its line (a string to its closing quote). */
function tokenEnd(doc: Text, from: number, lineEnd: number): number {
  const s = doc.sliceString(from, Math.min(lineEnd, from + 400));
  if (s.startsWith('"')) {
    const m = /^"(?:[^"\\]|\\.)*"?/.exec(s);
    return from + (m?.[0].length ?? 1);
  }
  const m = /^[^,\]}\s]+/.exec(s);
  return from + (m ? m[0].length : Math.min(1, lineEnd - from));
}

/** A mark's place in `doc` (clamped: the text may have changed since it was checked). */
export function markRange(doc: Text, m: Mark): { from: number; to: number } {
  const line = doc.line(Math.max(1, Math.min(doc.lines, m.line)));
  if (m.column == null) return { from: line.from, to: line.to };
  const from = Math.min(line.to, line.from + Math.max(0, m.column - 1));
  return { from, to: tokenEnd(doc, from, line.to) };
}

const highlight = HighlightStyle.define([
  { tag: t.propertyName, color: "var(--code-key, #7cc4ff)" },
  { tag: t.string, color: "var(--code-string, #a5d68a)" },
  { tag: t.number, color: "var(--code-number, #ffb86b)" },
  { tag: [t.bool, t.null], color: "var(--code-atom, #e879f9)" },
  { tag: t.invalid, color: "var(--error-line)" },
]);

const mix = (v: string, pct: number) => `color-mix(in srgb, var(${v}) ${pct}%, transparent)`;

/** The editor in the page's colours, dark or light (its CSS custom properties). */
const theme = EditorView.theme({
  "&": {
    height: "22em",
    maxHeight: "420px",
    fontSize: "var(--code-font-size, 0.8rem)",
    color: "var(--text)",
    backgroundColor: "var(--panel-2)",
  },
  "&.cm-focused": { outline: "2px solid var(--focus)", outlineOffset: "-2px" },
  ".cm-scroller": { fontFamily: 'ui-monospace, "SFMono-Regular", Menlo, monospace', lineHeight: "1.35" },
  ".cm-content": { caretColor: "var(--text)" },
  ".cm-cursor, .cm-dropCursor": { borderLeftColor: "var(--text)" },
  ".cm-gutters": {
    backgroundColor: "var(--panel)",
    color: "var(--muted)",
    borderRight: "1px solid var(--line)",
  },
  ".cm-activeLine, .cm-activeLineGutter": { backgroundColor: mix("--focus", 10) },
  ".cm-selectionBackground, &.cm-focused > .cm-scroller > .cm-selectionLayer .cm-selectionBackground": {
    backgroundColor: mix("--focus", 35),
  },
  ".cm-selectionMatch": { backgroundColor: mix("--accent", 20) },
  "&.cm-focused .cm-matchingBracket": {
    backgroundColor: mix("--accent", 30),
    outline: "1px solid var(--accent)",
  },
  "&.cm-focused .cm-nonmatchingBracket": { backgroundColor: mix("--error-line", 40) },
  ".cm-diag-gutter": { minWidth: "1.2em" },
  ".cm-diag-marker": { textAlign: "center", cursor: "help" },
  ".cm-diag-marker.err": { color: "var(--error-line)" },
  ".cm-diag-marker.warn": { color: "#ffcc55" },
  ".cm-lintRange-error": { textDecoration: "underline wavy var(--error-line)", backgroundImage: "none" },
  ".cm-lintRange-warning": { textDecoration: "underline wavy #ffcc55", backgroundImage: "none" },
  ".cm-tooltip, .cm-panels": {
    backgroundColor: "var(--panel)",
    color: "var(--text)",
    border: "1px solid var(--line)",
  },
  ".cm-tooltip-autocomplete ul li[aria-selected]": { backgroundColor: "var(--focus)", color: "#000" },
  ".cm-tooltip.cm-tooltip-autocomplete > ul": {
    fontFamily: 'ui-monospace, "SFMono-Regular", Menlo, monospace',
  },
  ".cm-completionDetail": { color: "var(--muted)", marginLeft: "1em", fontStyle: "normal" },
  ".cm-panel input, .cm-panel button, .cm-textfield": {
    font: "inherit",
    fontSize: "0.8rem",
    color: "var(--text)",
    backgroundColor: "var(--panel-2)",
    border: "1px solid var(--line)",
    borderRadius: "4px",
  },
  ".cm-button": { backgroundImage: "none" },
  ".cm-foldPlaceholder": {
    backgroundColor: "var(--panel)",
    color: "var(--muted)",
    border: "1px solid var(--line)",
  },
});

export interface CodeEditorOptions {
  /** The host element; the editor goes into its (open) shadow root. */
  parent: HTMLElement;
  /** The accessible name of the text. */
  label: string;
  /** The id of the element that describes it (the editor's status line). */
  describedBy: string;
  /** The text was changed by typing (or pasting, undo…), not by setText. */
  onChange(): void;
  onFocus?(): void;
}

export class CodeEditor {
  readonly view: EditorView;

  constructor(o: CodeEditorOptions) {
    const shadow = o.parent.shadowRoot ?? o.parent.attachShadow({ mode: "open" });
    // Keys typed in the editor (or its search field) are text, not the page's shortcuts (N, B, H,
    // P…): out of a shadow root their target is the host, which the shortcuts' "is this a text
    // field?" test cannot see into, so they stop here.
    for (const type of ["keydown", "keypress", "keyup"] as const)
      o.parent.addEventListener(type, (ev) => ev.stopPropagation());
    const mount = document.createElement("div");
    shadow.replaceChildren(mount);
    this.view = new EditorView({
      root: shadow,
      parent: mount,
      state: EditorState.create({
        doc: "",
        extensions: [
          lineNumbers(),
          gutter({ class: "cm-diag-gutter", markers: (v) => v.state.field(markerField) }),
          markerField,
          invalidField,
          foldGutter(),
          highlightActiveLineGutter(),
          history(),
          drawSelection(),
          indentOnInput(),
          bracketMatching(),
          closeBrackets(),
          autocompletion({ override: [sceneCompletion], icons: false }),
          highlightActiveLine(),
          highlightSelectionMatches(),
          json(),
          syntaxHighlighting(highlight),
          theme,
          EditorState.tabSize.of(2),
          keymap.of([
            ...closeBracketsKeymap,
            ...defaultKeymap,
            ...searchKeymap,
            ...historyKeymap,
            ...foldKeymap,
            ...completionKeymap,
            ...lintKeymap,
            // Tab indents; Escape then Tab leaves the editor (CodeMirror's keyboard-trap escape).
            indentWithTab,
          ]),
          EditorView.contentAttributes.of({
            "aria-label": o.label,
            "aria-describedby": o.describedBy,
            "aria-multiline": "true",
            spellcheck: "false",
          }),
          EditorView.updateListener.of((u) => {
            if (u.docChanged && !u.transactions.some((tr) => tr.annotation(programmatic))) o.onChange();
            if (u.focusChanged && u.view.hasFocus) o.onFocus?.();
          }),
        ],
      }),
    });
  }

  get text(): string {
    return this.view.state.doc.toString();
  }

  /** Replaces the text (undoable); `typed`: report it as a change, as if typed. */
  setText(text: string, typed = false): void {
    this.view.dispatch({
      changes: { from: 0, to: this.view.state.doc.length, insert: text },
      annotations: typed ? [] : [programmatic.of(true)],
      selection: { anchor: 0 },
      scrollIntoView: true,
    });
  }

  /** Shows the core's diagnostics (those with a line) as lint marks and gutter markers. */
  setMarks(marks: Mark[]): void {
    const doc = this.view.state.doc;
    const lint: LintDiagnostic[] = [];
    const byLine = new Map<number, { severity: "error" | "warning"; messages: string[] }>();
    for (const m of marks) {
      const r = markRange(doc, m);
      lint.push({ ...r, severity: m.severity, message: m.message, source: "core" });
      const line = doc.lineAt(r.from).number;
      const e = byLine.get(line) ?? { severity: m.severity, messages: [] };
      if (m.severity === "error") e.severity = "error";
      e.messages.push(m.message);
      byLine.set(line, e);
    }
    const markers = [...byLine.entries()]
      .sort((a, b) => a[0] - b[0])
      .map(([line, e]) => new DiagnosticMarker(e.severity, line, e.messages).range(doc.line(line).from));
    this.view.dispatch(setDiagnostics(this.view.state, lint), {
      effects: setMarkers.of(RangeSet.of(markers)),
    });
  }

  /** Selects line `line` (1-based), scrolls it into view and focuses the editor. */
  gotoLine(line: number): void {
    const doc = this.view.state.doc;
    const l = doc.line(Math.max(1, Math.min(doc.lines, line)));
    this.view.dispatch({
      selection: { anchor: l.from, head: l.to },
      effects: EditorView.scrollIntoView(l.from, { y: "center" }),
    });
    this.view.focus();
  }

  setInvalid(invalid: boolean): void {
    if (this.view.state.field(invalidField) !== invalid)
      this.view.dispatch({ effects: setInvalidEffect.of(invalid) });
  }
}
