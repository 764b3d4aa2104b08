// `?scene=URL`: a scene file fetched from any site that allows it (CORS). The answer is untrusted
// input like a file: only http(s) URLs are fetched, without credentials, under a deadline; the size
// is checked from Content-Length before reading and again while the body streams (the same limit as
// an opened file, fileLimits.ts); the text is then validated by the core like any scene. Every
// failure is a sentence naming the URL and what to do (docs/sharing.md).
import { readCapped } from "../lib/readCapped";
import { MAX_SCENE_FILE_BYTES } from "./fileLimits";

/** How long a scene fetch may take, ms (a slow or stalled server gets an error, not a blank page). */
export const SCENE_FETCH_DEADLINE_MS = 20_000;

export type FetchedScene = { text: string; url: string } | { error: string };

const mib = (bytes: number) => `${Math.round((bytes / (1024 * 1024)) * 10) / 10} MB`;

/** The absolute http(s) URL `raw` names (relative to `base`), or why it is not fetched. */
export function sceneUrl(raw: string, base: string): { url: string } | { error: string } {
  let u: URL;
  try {
    u = new URL(raw, base);
  } catch {
    return { error: `scene=${raw}: not a URL` };
  }
  if (u.protocol !== "https:" && u.protocol !== "http:")
    return { error: `scene=${raw}: only http and https URLs are opened` };
  if (u.username || u.password) {
    // the browser refuses to fetch such a URL (the page sends no credentials), and the error must
    // not show the password to the class
    u.username = "";
    u.password = "";
    return {
      error: `scene=${u.href} (with a user name or password): a scene URL may not carry them; host the file where it can be read without`,
    };
  }
  return { url: u.href };
}

export interface FetchOptions {
  fetch?: typeof fetch;
  maxBytes?: number;
  deadlineMs?: number;
}

/** Fetches the scene text at `url` (already checked by sceneUrl), or says why it could not. */
export async function fetchScene(url: string, o: FetchOptions = {}): Promise<FetchedScene> {
  const maxBytes = o.maxBytes ?? MAX_SCENE_FILE_BYTES;
  const doFetch = o.fetch ?? fetch.bind(globalThis);
  const fail = (why: string) => ({ error: `Could not open the scene at ${url}: ${why}` });
  const abort = new AbortController();
  const timer = setTimeout(() => abort.abort(), o.deadlineMs ?? SCENE_FETCH_DEADLINE_MS);
  try {
    let res: Response;
    try {
      res = await doFetch(url, {
        mode: "cors",
        credentials: "omit",
        redirect: "follow",
        signal: abort.signal,
        headers: { accept: "application/json" },
      });
    } catch {
      if (abort.signal.aborted)
        return fail(`no answer within ${Math.round((o.deadlineMs ?? SCENE_FETCH_DEADLINE_MS) / 1000)} s.`);
      return fail(
        "the request failed. The server may be down, or it does not allow other sites to read the file (it must send Access-Control-Allow-Origin), or this page's policy does not allow it (only https:, and http: on localhost).",
      );
    }
    if (!res.ok)
      return fail(`the server answered ${res.status}${res.statusText ? ` ${res.statusText}` : ""}.`);
    const declared = Number(res.headers.get("content-length") ?? "");
    if (Number.isFinite(declared) && declared > maxBytes)
      return fail(`it is ${mib(declared)}; scene files of up to ${mib(maxBytes)} can be opened.`);
    if (!res.body) return { text: await res.text(), url };
    const bytes = await readCapped(res.body, maxBytes);
    if (bytes === "too-large")
      return fail(`it is larger than ${mib(maxBytes)}; scene files of up to that size can be opened.`);
    try {
      return { text: new TextDecoder("utf-8", { fatal: true }).decode(bytes), url };
    } catch {
      return fail("it is not UTF-8 text.");
    }
  } catch (e) {
    return fail(abort.signal.aborted ? "it took too long." : (e as Error).message);
  } finally {
    clearTimeout(timer);
  }
}
