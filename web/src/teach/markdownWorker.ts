// The worker that parses a lesson pack's Markdown (markdownOffThread.ts): marked's parse of a
// hostile text can take tens of seconds (a 250 KB run of "_a"), and here it cannot freeze the page.
import { markdownParts } from "./markdown";

self.onmessage = (ev: MessageEvent<string>) => {
  try {
    self.postMessage({ ok: true, parts: markdownParts(ev.data) });
  } catch (e) {
    self.postMessage({ ok: false, error: (e as Error).message });
  }
};
