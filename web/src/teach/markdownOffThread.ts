// A lesson pack's Markdown parsed off the page's thread, within a deadline (docs/authoring.md): a
// worker of its own per lesson text, ended when the deadline passes, so a text that takes marked
// tens of seconds (a run of "_a" within the 256 KB limit) withholds its lesson with the reason
// instead of freezing the tab. The page's own lessons are parsed in place (they are the build's).
import type { MarkdownParts } from "./markdown";

/** Why a lesson text could not be parsed: names what happened, without marked's own plea. */
export function markdownError(message: string): string {
  const m = message
    .replace(/\s*Please report this to https:\/\/github\.com\/markedjs\/marked\.?/i, "")
    .trim();
  return /call stack/i.test(m)
    ? `its Markdown is nested too deeply to render (${m})`
    : `its Markdown could not be parsed: ${m}`;
}

/**
 * Parses `md` in a worker, rejecting with the reason after `deadlineMs` (the pack's
 * `PACK_LIMITS.markdownMs`; marked parses a normal 256 KB text in < 0.3 s) or on any failure.
 */
export function parseMarkdownOffThread(md: string, deadlineMs: number): Promise<MarkdownParts> {
  return new Promise((resolve, reject) => {
    const worker = new Worker(new URL("./markdownWorker.ts", import.meta.url), { type: "module" });
    const done = () => {
      clearTimeout(timer);
      worker.terminate();
    };
    const timer = setTimeout(() => {
      done();
      reject(
        new Error(
          `its Markdown took longer than ${deadlineMs / 1000} s to parse (a text this slow would freeze the page)`,
        ),
      );
    }, deadlineMs);
    worker.onmessage = (
      ev: MessageEvent<{ ok: true; parts: MarkdownParts } | { ok: false; error: string }>,
    ) => {
      done();
      const r = ev.data;
      if (r.ok) resolve(r.parts);
      else reject(new Error(markdownError(r.error)));
    };
    worker.onerror = (ev) => {
      done();
      ev.preventDefault();
      reject(new Error(markdownError(ev.message || "the parser's worker failed")));
    };
    worker.postMessage(md);
  });
}
