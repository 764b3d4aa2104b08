// The browser half of the lesson text: KaTeX typesetting and DOMPurify sanitizing around markdown.ts.
import DOMPurify from "dompurify";
import katex from "katex";
import "katex/dist/katex.min.css";
import { type MathPiece, markdownToHtml } from "./markdown";

export function typeset(m: MathPiece): string {
  return katex.renderToString(m.tex, {
    displayMode: m.display,
    throwOnError: false,
    output: "htmlAndMathml",
    trust: false,
  });
}

/** Lesson Markdown → sanitized HTML (scripts, event handlers and javascript: URLs removed). */
export function renderLessonHtml(md: string): string {
  const html = markdownToHtml(md, typeset);
  return DOMPurify.sanitize(html, {
    // KaTeX's MathML wraps the formula in <semantics> with its TeX source in <annotation>.
    ADD_TAGS: ["semantics", "annotation"],
    ADD_ATTR: ["encoding"],
    FORBID_TAGS: ["style", "form", "input", "button", "textarea", "select"],
  });
}
