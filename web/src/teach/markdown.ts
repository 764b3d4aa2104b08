// Lesson text: Markdown (marked) with KaTeX formulas, sanitized (DOMPurify) before it reaches the page.
// Math is cut out before the Markdown parser sees it (so `_` and `*` inside $…$ stay TeX), replaced by
// placeholders, and typeset after parsing.
import { Marked } from "marked";

export interface MathPiece {
  tex: string;
  display: boolean;
}

/** A placeholder token that Markdown leaves alone (letters and digits only). */
export const placeholder = (i: number): string => `KATEXMATHPLACEHOLDER${i}X`;
const PLACEHOLDER_RE = /KATEXMATHPLACEHOLDER(\d+)X/g;

/**
 * Replaces `$$…$$` (display) and `$…$` (inline) math outside code spans and fenced code blocks with
 * placeholders. `\$` is a literal dollar. Inline math must not start or end with a space and must
 * not span a blank line; an unclosed `$` is left as text.
 */
export function protectMath(md: string): { text: string; math: MathPiece[] } {
  const math: MathPiece[] = [];
  let out = "";
  let i = 0;
  const n = md.length;
  const atLineStart = (p: number) => p === 0 || md[p - 1] === "\n";
  while (i < n) {
    const c = md[i];
    // fenced code block
    if ((c === "`" || c === "~") && atLineStart(i) && md.startsWith(c.repeat(3), i)) {
      const fence = c.repeat(3);
      const close = md.indexOf(`\n${fence}`, i + 3);
      const end = close === -1 ? n : md.indexOf("\n", close + 1 + 3) + 1 || n;
      out += md.slice(i, end);
      i = end;
      continue;
    }
    if (c === "`") {
      let run = 0;
      while (md[i + run] === "`") run++;
      const ticks = "`".repeat(run);
      const close = md.indexOf(ticks, i + run);
      if (close !== -1) {
        out += md.slice(i, close + run);
        i = close + run;
        continue;
      }
      out += ticks;
      i += run;
      continue;
    }
    if (c === "\\" && md[i + 1] === "$") {
      out += "\\$";
      i += 2;
      continue;
    }
    if (c === "$" && md[i + 1] === "$") {
      const close = md.indexOf("$$", i + 2);
      if (close !== -1) {
        math.push({ tex: md.slice(i + 2, close).trim(), display: true });
        out += placeholder(math.length - 1);
        i = close + 2;
        continue;
      }
    } else if (c === "$") {
      const next = md[i + 1];
      if (next !== undefined && next !== " " && next !== "\n") {
        let j = i + 1;
        let found = -1;
        while (j < n) {
          const d = md[j];
          if (d === "\\") {
            j += 2;
            continue;
          }
          if (d === "\n" && md[j + 1] === "\n") break;
          if (d === "$") {
            if (md[j - 1] !== " ") found = j;
            break;
          }
          j++;
        }
        if (found !== -1) {
          math.push({ tex: md.slice(i + 1, found), display: false });
          out += placeholder(math.length - 1);
          i = found + 1;
          continue;
        }
      }
    }
    out += c;
    i++;
  }
  return { text: out, math };
}

/** Puts typeset math back in place of the placeholders. */
export function restoreMath(html: string, math: MathPiece[], typeset: (m: MathPiece) => string): string {
  return html.replace(PLACEHOLDER_RE, (whole, d: string) => {
    const m = math[Number(d)];
    return m ? typeset(m) : whole;
  });
}

const marked = new Marked({ gfm: true, breaks: false, async: false });

/** A lesson text parsed: its HTML with the math as placeholders, and the math. */
export interface MarkdownParts {
  html: string;
  math: MathPiece[];
}

/** Markdown → HTML with the math still as placeholders (to sanitize before the math goes back in). */
export function markdownParts(md: string): MarkdownParts {
  const { text, math } = protectMath(md);
  return { html: marked.parse(text, { async: false }) as string, math };
}

/** Markdown → HTML with math placeholders typeset; the result must still be sanitized. */
export function markdownToHtml(md: string, typeset: (m: MathPiece) => string): string {
  const { html, math } = markdownParts(md);
  return restoreMath(html, math, typeset);
}
