// The browser half of the lesson text: KaTeX typesetting and DOMPurify sanitizing around markdown.ts.
// Every lesson text is treated as untrusted (a lesson pack comes from any site, and the built-in
// lessons get the same rules, so a lesson that reads right here reads right in a pack):
//  1. the author's HTML (Markdown's output, math still as placeholders) is sanitized strictly: no
//     script, event handler, style, form, frame, media or embedded SVG/MathML; no id, name, class,
//     style or data-* attribute (they could restyle or spoof the page's own elements and hooks);
//     links only to http(s), mailto and #fragments, resolved against the lesson's folder, opened in
//     a new tab without a referrer; images only the pack's own files, fetched and checked when the
//     pack was loaded (pack.ts) and inlined as data: URLs — any other image is replaced by a note;
//  2. the formulas are typeset by KaTeX from their TeX (trust: false, so no \href, \url or HTML
//     extensions; a pack's off the page's thread, with its parse) into the placeholders that are
//     text outside code, each formula once (placeMath); a placeholder in code or an attribute
//     becomes the formula's TeX source;
//  3. the whole is sanitized again with KaTeX's needs (its classes, inline styles and MathML).
import DOMPurify from "dompurify";
import "katex/dist/katex.min.css";
import type { LessonSource } from "./lessons";
import { type MathPiece, markdownParts, placeholdersAsSource, splitPlaceholders } from "./markdown";
import { typeset } from "./typeset";

/** What the author's HTML may not contain (on top of DOMPurify's own rules: no script, no handlers). */
const AUTHOR_FORBID_TAGS = [
  "style",
  "form",
  "input",
  "button",
  "textarea",
  "select",
  "option",
  "iframe",
  "frame",
  "object",
  "embed",
  "base",
  "link",
  "meta",
  "svg",
  "math",
  "audio",
  "video",
  "source",
  "track",
  "picture",
  "dialog",
  "template",
];
// `background` and the like: HTML's old attributes that load an image (the CSP would stop the
// request, with a console error; the text says no image but the pack's own is loaded)
const AUTHOR_FORBID_ATTR = [
  "style",
  "id",
  "name",
  "class",
  "srcset",
  "target",
  "tabindex",
  "autofocus",
  "background",
  "poster",
  "lowsrc",
  "dynsrc",
  "ping",
];

/** Why an image is not shown, or null when `src` is one of the lesson's own (already inlined). */
function imageProblem(src: string, source: LessonSource | undefined): string {
  if (!src) return "it has no source";
  if (/^\s*data:/i.test(src)) return "data: images are not taken from lesson text";
  let url: URL | null = null;
  try {
    url = new URL(src, source?.base ?? "http://invalid.invalid/");
  } catch {
    return "its address does not parse";
  }
  if (!source) return "a built-in lesson's images must be added to the build";
  if (!url.href.startsWith(source.packBase)) return `it is not a file of the lesson pack (${url.origin})`;
  return "the pack's image could not be loaded (see the pack's report)";
}

/** An author's link, resolved, or null when it is not one a lesson may have. */
function safeHref(href: string, source: LessonSource | undefined): string | null {
  const h = href.trim();
  if (h.startsWith("#")) return h;
  let url: URL;
  try {
    url = new URL(h, source?.base ?? location.href);
  } catch {
    return null;
  }
  return url.protocol === "https:" || url.protocol === "http:" || url.protocol === "mailto:"
    ? url.href
    : null;
}

let strictPurifier: ReturnType<typeof DOMPurify> | null = null;
let current: LessonSource | undefined;

/** A DOMPurify instance of its own for the author's HTML (its hook must not touch KaTeX's pass). */
function strict(): ReturnType<typeof DOMPurify> {
  if (strictPurifier) return strictPurifier;
  const p = DOMPurify(window);
  p.addHook("afterSanitizeAttributes", (node) => {
    const el = node as Element;
    if (el.tagName === "IMG") {
      // the source moves aside, so the node the live page imports requests nothing (placeImages)
      el.setAttribute("data-lesson-src", el.getAttribute("src") ?? "");
      el.removeAttribute("src");
      return;
    }
    if (el.tagName !== "A") return;
    const href = el.getAttribute("href");
    if (href === null) return;
    const safe = safeHref(href, current);
    if (safe === null) {
      el.removeAttribute("href");
      el.setAttribute("title", "link removed: only http(s), mailto and # links are kept");
      return;
    }
    el.setAttribute("href", safe);
    if (!safe.startsWith("#")) {
      el.setAttribute("target", "_blank");
      el.setAttribute("rel", "noopener noreferrer");
    }
  });
  strictPurifier = p;
  return p;
}

/**
 * The images of the sanitized author's HTML: the pack's own are inlined (data: URLs fetched and
 * checked by pack.ts), every other is replaced by a note naming it and why — so the page never
 * requests an image a lesson text names.
 */
function placeImages(root: DocumentFragment, source: LessonSource | undefined): void {
  for (const img of [...root.querySelectorAll("img")]) {
    const src = img.getAttribute("data-lesson-src") ?? "";
    img.removeAttribute("data-lesson-src");
    const inlined = source?.images[src];
    if (inlined) {
      img.setAttribute("src", inlined);
      img.setAttribute("loading", "lazy");
      continue;
    }
    const note = document.createElement("span");
    note.className = "lesson-image-note";
    note.dataset.testid = "lesson-image-blocked";
    const alt = img.getAttribute("alt");
    note.textContent = `[image not shown${alt ? `: ${alt}` : ""} — ${src || "(no source)"}: ${imageProblem(src, source)}]`;
    img.replaceWith(note);
  }
}

const MATH_MARK = /<span data-lesson-math="(\d+)"><\/span>/g;

/**
 * Marks where each formula goes: a placeholder in a text node outside code becomes an empty
 * `<span data-lesson-math=i>` (filled in by renderLessonHtml), each formula once; one in code or
 * in an attribute (a link's title) becomes the formula's source. Markdown may put a formula's
 * placeholder in an attribute, and KaTeX's HTML pasted there would break out of it.
 */
function placeMath(root: DocumentFragment, math: readonly MathPiece[], tag: string): void {
  if (math.length === 0) return;
  const used = new Set<number>();
  const walker = document.createTreeWalker(root, NodeFilter.SHOW_TEXT);
  const texts: Text[] = [];
  for (let n = walker.nextNode(); n; n = walker.nextNode()) texts.push(n as Text);
  for (const t of texts) {
    // an indented code block or an author's <code>: the formula's source, as the author wrote it
    if (t.parentElement?.closest("code, pre")) {
      const v = placeholdersAsSource(t.data, tag, math);
      if (v !== t.data) t.data = v;
      continue;
    }
    const parts = splitPlaceholders(t.data, tag, math.length, used);
    if (!parts.some((p) => typeof p === "number")) continue;
    t.replaceWith(
      ...parts.map((p) => {
        if (typeof p === "string") return p;
        const mark = document.createElement("span");
        mark.setAttribute("data-lesson-math", String(p));
        return mark;
      }),
    );
  }
  for (const el of root.querySelectorAll("*")) {
    for (const a of [...el.attributes]) {
      const v = placeholdersAsSource(a.value, tag, math);
      if (v !== a.value) el.setAttribute(a.name, v);
    }
  }
}

/**
 * Lesson Markdown → sanitized HTML (scripts, event handlers, javascript: URLs, remote images and
 * styling removed). `source`: the lesson pack the text comes from (its links resolve against the
 * lesson's folder; its own images are the only ones shown); none for a built-in lesson.
 */
export function renderLessonHtml(md: string, source?: LessonSource): string {
  // where DOMPurify cannot work (no usable DOM), the text is shown as text, never as HTML
  if (!DOMPurify.isSupported) {
    const p = document.createElement("pre");
    p.textContent = md;
    return p.outerHTML;
  }
  // a pack's text was parsed when the pack loaded, off the page's thread and within its limits
  const { html: raw, math, tag } = source?.parsed ?? markdownParts(md);
  let frag: DocumentFragment | null;
  current = source;
  try {
    frag = strict().sanitize(raw, {
      FORBID_TAGS: AUTHOR_FORBID_TAGS,
      FORBID_ATTR: AUTHOR_FORBID_ATTR,
      ALLOW_DATA_ATTR: false,
      ALLOW_UNKNOWN_PROTOCOLS: false,
      RETURN_DOM_FRAGMENT: true,
    });
  } finally {
    current = undefined;
  }
  const box = document.createElement("div");
  if (frag) {
    placeImages(frag, source);
    placeMath(frag, math, tag);
    box.append(frag);
  }
  // KaTeX's output goes in where placeMath marked a formula (a mark the author's text cannot make:
  // the strict pass removed every data-* attribute), then the whole is checked again
  const done = source?.parsed?.typeset;
  const html = box.innerHTML.replace(MATH_MARK, (whole, d: string) => {
    const i = Number(d);
    const m = math[i];
    return m ? (done?.[i] ?? typeset(m)) : whole;
  });
  return DOMPurify.sanitize(html, {
    // KaTeX's MathML wraps the formula in <semantics> with its TeX source in <annotation>.
    ADD_TAGS: ["semantics", "annotation"],
    ADD_ATTR: ["encoding", "target", "rel"],
    FORBID_TAGS: ["style", "form", "input", "button", "textarea", "select", "iframe", "object", "embed"],
  });
}
