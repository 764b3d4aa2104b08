// The worker that parses a lesson pack's Markdown and typesets its formulas (markdownOffThread.ts):
// marked's parse of a hostile text can take tens of seconds (a 250 KB run of "_a"), and so can KaTeX
// on a formula within the size limit; here neither can freeze the page.
import { markdownParts } from "./markdown";
import { typeset } from "./typeset";

/** What the page sends: the text, and how many formulas a lesson may have (more are not typeset). */
export interface ParseRequest {
  md: string;
  maxFormulas: number;
}

self.onmessage = (ev: MessageEvent<ParseRequest>) => {
  try {
    const parts = markdownParts(ev.data.md);
    // past the limit the lesson is withheld for its count (pack.ts): typesetting them would be wasted
    if (parts.math.length <= ev.data.maxFormulas) parts.typeset = parts.math.map(typeset);
    self.postMessage({ type: "done", ok: true, parts });
  } catch (e) {
    self.postMessage({ type: "done", ok: false, error: (e as Error).message });
  }
};
// the parse deadline starts now: fetching and starting this worker (marked and KaTeX) is not the text's
self.postMessage({ type: "ready" });
