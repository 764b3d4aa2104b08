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
//     extensions) into the placeholders;
//  3. the whole is sanitized again with KaTeX's needs (its classes, inline styles and MathML).
import DOMPurify from "dompurify";
import katex from "katex";
import "katex/dist/katex.min.css";
import type { LessonSource } from "./lessons";
import { type MathPiece, markdownParts, restoreMath } from "./markdown";

export function typeset(m: MathPiece): string {
  try {
    return katex.renderToString(m.tex, {
      displayMode: m.display,
      throwOnError: false,
      output: "htmlAndMathml",
      trust: false,
      // a formula's macros cannot grow without bound (a hostile \def loop): KaTeX's own limit, stated
      maxExpand: 1000,
      maxSize: 20,
    });
  } catch (e) {
    // throwOnError covers TeX errors, not the engine's own (a formula nested 20,000 braces deep
    // overflows KaTeX's stack): the formula is shown as its source, with why
    const span = document.createElement("span");
    span.className = "lesson-math-error";
    span.title = `this formula could not be typeset: ${(e as Error).message}`;
    span.textContent = m.display ? `$$${m.tex}$$` : `$${m.tex}$`;
    return span.outerHTML;
  }
}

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
  const { html: raw, math } = source?.parsed ?? markdownParts(md);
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
    box.append(frag);
  }
  const html = box.innerHTML;
  // KaTeX's output goes in where the author's text had a formula, then the whole is checked again
  return DOMPurify.sanitize(restoreMath(html, math, typeset), {
    // KaTeX's MathML wraps the formula in <semantics> with its TeX source in <annotation>.
    ADD_TAGS: ["semantics", "annotation"],
    ADD_ATTR: ["encoding", "target", "rel"],
    FORBID_TAGS: ["style", "form", "input", "button", "textarea", "select", "iframe", "object", "embed"],
  });
}
