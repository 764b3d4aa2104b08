// A formula typeset by KaTeX, as HTML: the same function on the page (the built-in lessons) and in
// the lesson-pack parser's worker (markdownWorker.ts), so it needs no DOM. The result is still
// sanitized with the rest of the lesson text (lessonText.ts).
import katex from "katex";
import { type MathPiece, mathSource } from "./markdown";

const escapeHtml = (s: string): string => s.replace(/[&<>"']/g, (c) => `&#${c.charCodeAt(0)};`);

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
    const source = mathSource(m);
    const why = `this formula could not be typeset: ${(e as Error).message}`;
    return `<span class="lesson-math-error" title="${escapeHtml(why)}">${escapeHtml(source)}</span>`;
  }
}
