// A lesson pack's Markdown parsed and its formulas typeset off the page's thread, within a deadline
// (docs/authoring.md): a worker of its own per lesson text, ended when the deadline passes, so a
// text that takes marked or KaTeX tens of seconds (a run of "_a" within the 256 KB limit) withholds
// its lesson with the reason instead of freezing the tab. The page's own lessons are parsed in
// place (they are the build's).
import type { MarkdownParts } from "./markdown";
import type { ParseRequest } from "./markdownWorker";

/** Why a lesson text could not be parsed: names what happened, without marked's own plea. */
export function markdownError(message: string): string {
  const m = message
    .replace(/\s*Please report this to https:\/\/github\.com\/markedjs\/marked\.?/i, "")
    .trim();
  return /call stack/i.test(m)
    ? `its Markdown is nested too deeply to render (${m})`
    : `its Markdown could not be parsed: ${m}`;
}

/** How long the parser's worker may take to start (fetch and run its script), ms. */
export const PARSER_START_MS = 15_000;

type Reply =
  | { type: "ready" }
  | { type: "done"; ok: true; parts: MarkdownParts }
  | { type: "done"; ok: false; error: string };

/**
 * Parses `md` and typesets its formulas (at most `maxFormulas`; past it they are left to the
 * caller's count check) in a worker, rejecting with the reason after `deadlineMs` (the pack's
 * `PACK_LIMITS.markdownMs`; marked parses a normal 256 KB text in < 0.3 s) or on any failure. The
 * deadline counts from when the worker has started: a slow network or a busy machine delays the
 * start, which is not the text's fault (PARSER_START_MS bounds it, with its own reason).
 */
export function parseMarkdownOffThread(
  md: string,
  deadlineMs: number,
  maxFormulas: number,
): Promise<MarkdownParts> {
  return new Promise((resolve, reject) => {
    const worker = new Worker(new URL("./markdownWorker.ts", import.meta.url), { type: "module" });
    let timer: ReturnType<typeof setTimeout>;
    const done = () => {
      clearTimeout(timer);
      worker.terminate();
    };
    const fail = (reason: string) => {
      done();
      reject(new Error(reason));
    };
    timer = setTimeout(
      () => fail(`the parser of its Markdown did not start within ${PARSER_START_MS / 1000} s`),
      PARSER_START_MS,
    );
    let started = false;
    worker.onmessage = (ev: MessageEvent<Reply>) => {
      const r = ev.data;
      if (r.type === "ready") {
        started = true;
        clearTimeout(timer);
        timer = setTimeout(
          () =>
            fail(
              `its Markdown took longer than ${deadlineMs / 1000} s to parse and typeset (a text this slow would freeze the page)`,
            ),
          deadlineMs,
        );
        return;
      }
      done();
      if (r.ok) resolve(r.parts);
      else reject(new Error(markdownError(r.error)));
    };
    worker.onerror = (ev) => {
      ev.preventDefault();
      // before it said ready, its script did not load or run: not the text's fault
      fail(
        started
          ? markdownError(ev.message || "the parser's worker failed")
          : `the parser of its Markdown could not start (${ev.message || "its script did not load"})`,
      );
    };
    worker.onmessageerror = () => fail("the parsed text could not be handed back to the page");
    worker.postMessage({ md, maxFormulas } satisfies ParseRequest);
  });
}
