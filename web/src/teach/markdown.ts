// Lesson text: Markdown (marked) with KaTeX formulas, sanitized (DOMPurify) before it reaches the page.
// Math is cut out before the Markdown parser sees it (so `_` and `*` inside $…$ stay TeX), replaced by
// placeholders, and typeset after parsing.
import { Marked } from "marked";

export interface MathPiece {
  tex: string;
  display: boolean;
}

/** A formula as its author wrote it, with its dollars (shown where it is not typeset). */
export const mathSource = (m: MathPiece): string => (m.display ? `$$${m.tex}$$` : `$${m.tex}$`);

/**
 * A formula's placeholder: a token Markdown leaves alone (letters and digits only), with a tag made
 * afresh for each text (`newTag`), so no text can imitate it — typed, or made up of entities and
 * comments that the sanitizer removes.
 */
export const placeholder = (i: number, tag: string): string => `KATEXMATH${tag}P${i}X`;
const placeholders = (tag: string) => new RegExp(`KATEXMATH${tag}P(\\d+)X`, "g");

/** A fresh tag: 12 random capital letters (the page's and the parser worker's crypto). */
export function newTag(): string {
  const bytes = crypto.getRandomValues(new Uint8Array(12));
  return String.fromCharCode(...[...bytes].map((b) => 65 + (b % 26)));
}

/**
 * Replaces `$$…$$` (display) and `$…$` (inline) math outside code spans and fenced code blocks with
 * placeholders. `\$` is a literal dollar. Inline math must not start or end with a space and must
 * not span a blank line; an unclosed `$` is left as text.
 */
export function protectMath(md: string, tag = newTag()): { text: string; math: MathPiece[]; tag: string } {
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
        out += placeholder(math.length - 1, tag);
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
          out += placeholder(math.length - 1, tag);
          i = found + 1;
          continue;
        }
      }
    }
    out += c;
    i++;
  }
  return { text: out, math, tag };
}

/**
 * A text node's text cut at its formula placeholders (of `tag`): strings, and the indices of the
 * formulas that go between them. Each formula goes in once (`used` holds those placed already),
 * and only one of `count`, so a text cannot typeset a formula twice (nor could it imitate the tag).
 */
export function splitPlaceholders(
  text: string,
  tag: string,
  count: number,
  used: Set<number>,
): (string | number)[] {
  const out: (string | number)[] = [];
  let last = 0;
  for (const m of text.matchAll(placeholders(tag))) {
    const i = Number(m[1]);
    if (!(i < count) || used.has(i)) continue;
    used.add(i);
    if (m.index > last) out.push(text.slice(last, m.index));
    out.push(i);
    last = m.index + m[0].length;
  }
  if (last < text.length) out.push(text.slice(last));
  return out;
}

/**
 * `text` with every placeholder (of `tag`) replaced by its formula's TeX source: for attributes (a
 * link's title) and code, where a formula is not typeset.
 */
export function placeholdersAsSource(text: string, tag: string, math: readonly MathPiece[]): string {
  return text.replace(placeholders(tag), (whole, d: string) => {
    const m = math[Number(d)];
    return m ? mathSource(m) : whole;
  });
}

const marked = new Marked({ gfm: true, breaks: false, async: false });

/** A lesson text parsed: its HTML with the math as placeholders, and the math. */
export interface MarkdownParts {
  html: string;
  math: MathPiece[];
  /** The placeholders' tag (`placeholder`). */
  tag: string;
  /**
   * Each formula typeset (typeset.ts), when that was done off the page's thread with the parse (a
   * lesson pack's text: markdownWorker.ts); absent, the page typesets them.
   */
  typeset?: string[];
}

/** Markdown → HTML with the math still as placeholders (to sanitize before the math goes back in). */
export function markdownParts(md: string): MarkdownParts {
  const { text, math, tag } = protectMath(md);
  return { html: marked.parse(text, { async: false }) as string, math, tag };
}
