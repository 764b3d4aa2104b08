// Completion for the scene editor: at a key, the fields the scene format allows there (sceneFields.ts)
// that the object does not have yet; at a value, the scene's material names (an object's
// "material"), the object kinds ("type") and the offset methods ("offset"). Where the cursor is comes
// from lang-json's syntax tree (which tolerates the half-typed text an editor holds).
import {
  type Completion,
  type CompletionContext,
  type CompletionResult,
  insertCompletionText,
  pickedCompletion,
} from "@codemirror/autocomplete";
import { ensureSyntaxTree, syntaxTree } from "@codemirror/language";
import type { EditorState } from "@codemirror/state";
import type { EditorView } from "@codemirror/view";
import type { SyntaxNode } from "@lezer/common";
import {
  CAMERA_FIELDS,
  type FieldDoc,
  LIGHT_FIELDS,
  MATERIAL_FIELDS,
  OBJECT_TYPES,
  OFFSET_METHODS,
  objectFields,
  RENDER_FIELDS,
  TERM_FIELDS,
  TOP_FIELDS,
} from "./sceneFields";

/** A JSON string token's text (its quotes removed), or null. */
function stringText(state: EditorState, n: SyntaxNode | null): string | null {
  if (!n) return null;
  const raw = state.sliceDoc(n.from, n.to);
  try {
    const v = JSON.parse(raw) as unknown;
    return typeof v === "string" ? v : null;
  } catch {
    return raw.replace(/^"|"$/g, "");
  }
}

/** The key of a Property node. */
const propertyName = (state: EditorState, prop: SyntaxNode) =>
  stringText(state, prop.getChild("PropertyName"));

/** The keys of an Object node's properties, each with its value node. */
function properties(state: EditorState, obj: SyntaxNode): Map<string, SyntaxNode | null> {
  const out = new Map<string, SyntaxNode | null>();
  for (let c = obj.firstChild; c; c = c.nextSibling) {
    if (c.name !== "Property") continue;
    const name = propertyName(state, c);
    if (name === null) continue;
    const key = c.getChild("PropertyName");
    let v = key?.nextSibling ?? null;
    while (v && v.name === ":") v = v.nextSibling;
    out.set(name, v);
  }
  return out;
}

/** Where an Object node sits in the scene: the keys (and "[]" for an array element) from the top. */
function pathOf(state: EditorState, obj: SyntaxNode): string[] {
  const path: string[] = [];
  for (let n = obj.parent; n && n.name !== "JsonText"; n = n.parent) {
    if (n.name === "Property") path.push(propertyName(state, n) ?? "?");
    else if (n.name === "Array") path.push("[]");
  }
  return path.reverse();
}

/** The fields allowed in the object at `path` (null: not a place of the scene format). */
function fieldsAt(state: EditorState, obj: SyntaxNode, path: string[]): FieldDoc[] | null {
  const p = path.join("/");
  if (p === "") return TOP_FIELDS;
  if (p === "camera") return CAMERA_FIELDS;
  if (p === "lights/[]") return LIGHT_FIELDS;
  if (p === "render") return RENDER_FIELDS;
  if (p === "render/terms") return TERM_FIELDS;
  if (path.length === 2 && path[0] === "materials") return MATERIAL_FIELDS;
  if (p === "objects/[]") return objectFields(stringText(state, properties(state, obj).get("type") ?? null));
  return null;
}

/** The scene's material names (the keys of its top-level "materials"). */
export function materialNames(state: EditorState): string[] {
  const top = (ensureSyntaxTree(state, state.doc.length, 200) ?? syntaxTree(state)).topNode.getChild(
    "Object",
  );
  const m = top ? properties(state, top).get("materials") : null;
  return m?.name === "Object" ? [...properties(state, m).keys()] : [];
}

/** The innermost Object node around `pos`. */
function enclosingObject(node: SyntaxNode | null, pos: number): SyntaxNode | null {
  for (let n = node; n; n = n.parent) if (n.name === "Object" && n.from < pos) return n;
  return null;
}

/**
 * The change a picked completion makes: `text` replaces from `start` (the opening quote, when the
 * user typed one) to `to`, and a closing quote right after (typed, or put there by the bracket
 * closer) too.
 */
export function completionChange(
  state: EditorState,
  start: number,
  to: number,
  text: string,
): { from: number; to: number; insert: string } {
  const quoted = state.sliceDoc(start, start + 1) === '"';
  const end = quoted && state.sliceDoc(to, to + 1) === '"' ? to + 1 : to;
  return { from: start, to: end, insert: text };
}

/** A completion inserting `text` over the typed word from `start` (its quote included). */
function option(label: string, detail: string, type: string, text: string, start: number): Completion {
  const c: Completion = {
    label,
    detail,
    type,
    apply: (view: EditorView, _c: Completion, _from: number, to: number) => {
      const ch = completionChange(view.state, start, to, text);
      view.dispatch({
        ...insertCompletionText(view.state, ch.insert, ch.from, ch.to),
        annotations: pickedCompletion.of(c),
      });
    },
  };
  return c;
}

/** The scene editor's completion source. */
export function sceneCompletion(ctx: CompletionContext): CompletionResult | null {
  const { state, pos } = ctx;
  const word = ctx.matchBefore(/"?[\w-]*/);
  if (!word) return null;
  if (word.from === word.to && !ctx.explicit) return null;
  // What precedes the word: "{" or "," starts a key (in an object), ":" a value.
  const before = state.sliceDoc(Math.max(0, word.from - 200), word.from).replace(/\s+$/, "");
  const prev = before.slice(-1);
  const quoted = word.text.startsWith('"');
  // The list filters by what follows the quote; a pick replaces the quote too (completionChange).
  const from = quoted ? word.from + 1 : word.from;
  const to = state.sliceDoc(pos, pos + 1) === '"' && quoted ? pos + 1 : pos;
  // The tree up to a little past the cursor (a busy page may not have parsed the last keystroke yet).
  const tree = ensureSyntaxTree(state, Math.min(state.doc.length, pos + 4000), 200) ?? syntaxTree(state);
  const node = tree.resolveInner(pos, -1);
  const obj = enclosingObject(node, pos);

  if (prev === "{" || prev === ",") {
    if (!obj) return null;
    // A "," inside an array (between values) is not a key.
    for (let n: SyntaxNode | null = node; n && n !== obj; n = n.parent) if (n.name === "Array") return null;
    const fields = fieldsAt(state, obj, pathOf(state, obj));
    if (!fields) return null;
    const have = properties(state, obj);
    // the key being edited is offered too (it may be rewritten as itself)
    let own: string | null = null;
    for (let n: SyntaxNode | null = node; n && n !== obj; n = n.parent)
      if (n.name === "PropertyName") own = stringText(state, n);
    const colonAfter = /^\s*:/.test(state.sliceDoc(to, to + 50));
    const options: Completion[] = fields
      .filter((f) => !have.has(f.name) || f.name === own)
      .map((f) =>
        option(f.name, f.detail, "property", colonAfter ? `"${f.name}"` : `"${f.name}": `, word.from),
      );
    return { from, options, validFor: /^[\w-]*$/ };
  }

  if (prev === ":" && obj) {
    const keyMatch = /"([\w-]+)"\s*:?$/.exec(before);
    const key = keyMatch?.[1];
    const path = pathOf(state, obj).join("/");
    let values: string[] = [];
    let detail = "";
    if (key === "material" && path === "objects/[]") {
      values = materialNames(state);
      detail = "material";
    } else if (key === "type" && path === "objects/[]") {
      values = OBJECT_TYPES;
      detail = "object kind";
    } else if (key === "offset" && path === "render") {
      values = OFFSET_METHODS;
      detail = "offset method";
    } else return null;
    return {
      from,
      options: values.map((v) => option(v, detail, "constant", JSON.stringify(v), word.from)),
      validFor: /^[\w-]*$/,
    };
  }
  return null;
}
