// A lesson pack: a folder of lessons hosted anywhere, opened with ?lessons=URL — its index.json and
// one folder per lesson, in the format of the repository's lessons/ (docs/authoring.md). A pack is
// untrusted input: every file is fetched as text (or, for the pack's own images, as bytes checked to
// be an image), without credentials, with a size limit enforced while it streams in and a deadline;
// nothing fetched is ever run. What is wrong is reported by file and field (the pack report), never
// thrown at the page: a broken lesson is withheld, a broken pack leaves the built-in lessons as they
// are. The lessons' trees are checked by the core afterwards (packCheck.ts).

import { readCapped } from "../lib/readCapped";
import { checkMeta, type LessonProblem, problemText } from "./lessonCheck";
import type { Lesson, LessonMeta, LessonScene, PackReport } from "./lessons";
import { type MarkdownParts, markdownParts } from "./markdown";

/** Every limit on a pack (docs/authoring.md lists them; lesson:check applies the same). */
export const PACK_LIMITS = {
  /** index.json, bytes. */
  indexBytes: 64 * 1024,
  /** Lessons in a pack (the rest of `order` is reported and left out). */
  lessons: 40,
  /** A scene file, bytes (a pack's scenes are traced in the page, like the editor's: fileLimits.ts). */
  sceneBytes: 2 * 1024 * 1024,
  /** lesson.json, bytes. */
  metaBytes: 64 * 1024,
  /** lesson.md, bytes. */
  textBytes: 256 * 1024,
  /** lesson.md's parse and its formulas' typesetting, ms (off the page's thread: markdownOffThread.ts). */
  markdownMs: 3_000,
  /** Formulas ($…$, $$…$$) in a lesson text (KaTeX typesets them with the parse, ≈ 0.3 ms each). */
  formulasPerLesson: 2_000,
  /** A lesson text's HTML with its formulas typeset, characters (what the page sanitizes and shows). */
  htmlChars: 2 * 1024 * 1024,
  /** Other scenes (lesson.json "scenes") per lesson. */
  scenesPerLesson: 8,
  /** Images per lesson text, and bytes per image (PNG, JPEG, GIF or WebP). */
  imagesPerLesson: 16,
  imageBytes: 1024 * 1024,
  /** Everything fetched for one pack, bytes. */
  packBytes: 16 * 1024 * 1024,
  /** Each file's deadline, ms (from the request to its last byte). */
  fileMs: 15_000,
  /** Files fetched at once. */
  parallel: 4,
  /** Checking all the pack's lessons' trees (packCheck.ts), ms: each tree also has the workers' own deadline. */
  checkMs: 30_000,
} as const;

export type PackLimits = { -readonly [K in keyof typeof PACK_LIMITS]: number };

/** A lesson folder name, as in lessons/ (and ?lesson=). */
export const LESSON_FOLDER = /^[A-Za-z0-9][A-Za-z0-9_-]*$/;
/** A pack lesson's id in the catalog and in links: lesson=pack:<folder>. */
export const packLessonId = (folder: string): string => `pack:${folder}`;

/** The ?lessons= parameter (the pack's folder or its index.json), or null. */
export function packParam(search: string): string | null {
  const v = new URLSearchParams(search.startsWith("?") ? search.slice(1) : search).get("lessons");
  return v?.trim() ? v.trim() : null;
}

/**
 * A link's query with the pack kept: `lessons=URL` added to `query` ("?…" or ""), written readably
 * (":" and "/" need no escaping in a query, and lesson=pack:<folder> reads as it is).
 */
export function withPackParam(query: string, packUrl: string | null): string {
  if (!packUrl) return query;
  const q = new URLSearchParams(query.startsWith("?") ? query.slice(1) : query);
  q.set("lessons", packUrl);
  return `?${q.toString().replace(/%2C/g, ",").replace(/%3A/gi, ":").replace(/%2F/gi, "/")}`;
}

const LOOPBACK = /^(localhost|127\.0\.0\.1)$/;

/**
 * The pack's index.json URL and folder, from ?lessons= (relative to the page): a URL ending in
 * `.json` is the index itself, anything else is the folder (a missing final / is added). Refused
 * before any request: a scheme other than https: (http: only from this site or a loopback host,
 * which is what the page's connect-src allows), and URLs with credentials in them.
 */
export function packUrls(
  spec: string,
  pageHref: string,
): { index: string; base: string } | { error: string } {
  let url: URL;
  try {
    url = new URL(spec, pageHref);
  } catch {
    return { error: `lessons=${spec}: not a URL` };
  }
  const page = new URL(pageHref);
  const sameSite = url.origin === page.origin;
  if (url.protocol !== "https:" && !(url.protocol === "http:" && (sameSite || LOOPBACK.test(url.hostname))))
    return {
      error: `lessons=${spec}: a lesson pack is fetched over https (http only from this site or from localhost)`,
    };
  if (url.username || url.password)
    return { error: `lessons=${spec}: a pack URL may not carry a user name or password` };
  url.hash = "";
  if (/\.json$/i.test(url.pathname)) {
    const base = new URL("./", url);
    base.search = "";
    return { index: url.href, base: base.href };
  }
  if (!url.pathname.endsWith("/")) url.pathname += "/";
  const base = new URL(url.href);
  base.search = "";
  return { index: new URL(`index.json${url.search}`, url).href, base: base.href };
}

/** A fetch that failed, said for the page (the file, and what to do about it). */
export class PackFetchError extends Error {
  constructor(
    message: string,
    /** 404 and the like: the file is not there (an optional file may be absent). */
    readonly missing = false,
  ) {
    super(message);
  }
}

export type FetchLike = (url: string, init: RequestInit) => Promise<Response>;

/** Counts the bytes of a whole pack against its limit. */
class Budget {
  used = 0;
  constructor(readonly limit: number) {}
  take(n: number, url: string): void {
    this.used += n;
    if (this.used > this.limit)
      throw new PackFetchError(
        `${url}: the pack is larger than ${kib(this.limit)} in all (the limit for a lesson pack)`,
      );
  }
}

const kib = (n: number) =>
  n >= 1024 * 1024 ? `${Number((n / (1024 * 1024)).toFixed(1))} MiB` : `${Number((n / 1024).toFixed(1))} KiB`;

/**
 * Fetches one file of the pack as bytes, at most `max` of them (counted as they arrive: a server's
 * Content-Length may be absent or wrong), within the deadline. No cookies or credentials are sent;
 * a redirect is followed (the page's connect-src still bounds where it may lead).
 */
export async function fetchBytes(
  fetchFn: FetchLike,
  url: string,
  max: number,
  budget: Budget,
  deadlineMs: number,
): Promise<Uint8Array> {
  const ctl = new AbortController();
  // the deadline holds whatever the network does: every wait below races it
  let timedOut: () => void = () => {};
  const deadline = new Promise<never>((_, reject) => {
    timedOut = () => reject(new Error("deadline"));
  });
  deadline.catch(() => {});
  const timer = setTimeout(() => {
    ctl.abort();
    timedOut();
  }, deadlineMs);
  try {
    let res: Response;
    try {
      res = await Promise.race([
        deadline,
        fetchFn(url, {
          credentials: "omit",
          mode: "cors",
          cache: "no-cache",
          redirect: "follow",
          referrerPolicy: "no-referrer",
          signal: ctl.signal,
        }),
      ]);
    } catch {
      if (ctl.signal.aborted) throw new PackFetchError(`${url}: no answer within ${deadlineMs / 1000} s`);
      throw new PackFetchError(
        `${url}: could not be fetched — the server is not reachable, or it does not let other sites read its files (it must send Access-Control-Allow-Origin: *)`,
      );
    }
    if (!res.ok) {
      const missing = res.status === 404 || res.status === 410;
      throw new PackFetchError(
        `${url}: HTTP ${res.status}${res.statusText ? ` ${res.statusText}` : ""}`,
        missing,
      );
    }
    const declared = Number(res.headers.get("content-length"));
    if (Number.isFinite(declared) && declared > max) {
      ctl.abort();
      throw new PackFetchError(
        `${url}: ${kib(Math.ceil(declared / 1024) * 1024)} is more than the limit of ${kib(max)}`,
      );
    }
    if (!res.body) {
      const buf = new Uint8Array(await Promise.race([deadline, res.arrayBuffer()]));
      if (buf.length > max) throw new PackFetchError(`${url}: more than the limit of ${kib(max)}`);
      budget.take(buf.length, url);
      return buf;
    }
    let out: Uint8Array | "too-large";
    try {
      out = await readCapped(res.body, max, {
        onChunk: (k) => budget.take(k, url),
        race: (read) => Promise.race([deadline, read]),
      });
    } catch (e) {
      if (e instanceof PackFetchError) throw e;
      throw new PackFetchError(
        ctl.signal.aborted
          ? `${url}: not finished within ${deadlineMs / 1000} s`
          : `${url}: the download broke off`,
      );
    }
    if (out === "too-large") {
      ctl.abort();
      throw new PackFetchError(`${url}: more than the limit of ${kib(max)}`);
    }
    return out;
  } finally {
    clearTimeout(timer);
  }
}

/** UTF-8 text (a byte-order mark dropped; bytes that are not UTF-8 are refused). */
function text(bytes: Uint8Array, url: string): string {
  try {
    return new TextDecoder("utf-8", { fatal: true, ignoreBOM: false }).decode(bytes);
  } catch {
    throw new PackFetchError(`${url}: not UTF-8 text`);
  }
}

/** The image type of a file, by its first bytes (its name and the server's Content-Type are not trusted). */
export function imageType(b: Uint8Array): string | null {
  const at = (i: number, ...v: number[]) => v.every((x, k) => b[i + k] === x);
  if (at(0, 0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a)) return "image/png";
  if (at(0, 0xff, 0xd8, 0xff)) return "image/jpeg";
  if (at(0, 0x47, 0x49, 0x46, 0x38)) return "image/gif";
  if (at(0, 0x52, 0x49, 0x46, 0x46) && at(8, 0x57, 0x45, 0x42, 0x50)) return "image/webp";
  return null;
}

function base64(b: Uint8Array): string {
  let s = "";
  for (let i = 0; i < b.length; i += 0x8000) s += String.fromCharCode(...b.subarray(i, i + 0x8000));
  return btoa(s);
}

/** The image sources a lesson text names: Markdown images and <img src> in its HTML. */
export function imageSources(md: string): string[] {
  return imageSourcesOf(markdownParts(md).html);
}

/** The image sources of a lesson text's HTML (`markdownParts`). */
export function imageSourcesOf(html: string): string[] {
  const out = new Set<string>();
  for (const m of html.matchAll(/<img\b[^>]*?\ssrc\s*=\s*(?:"([^"]*)"|'([^']*)'|([^\s>]+))/gi)) {
    const src = m[1] ?? m[2] ?? m[3] ?? "";
    // marked writes &amp; and the like in attributes: the page's sanitizer sees the decoded value
    out.add(
      src
        .replace(/&amp;/g, "&")
        .replace(/&quot;/g, '"')
        .replace(/&#39;/g, "'")
        .replace(/&lt;/g, "<")
        .replace(/&gt;/g, ">"),
    );
  }
  return [...out];
}

/** Runs `f` over `items`, `n` at a time, in order of the results. */
async function mapLimit<T, R>(items: T[], n: number, f: (x: T, i: number) => Promise<R>): Promise<R[]> {
  const out: R[] = new Array(items.length);
  let next = 0;
  const run = async () => {
    while (next < items.length) {
      const i = next++;
      out[i] = await f(items[i] as T, i);
    }
  };
  await Promise.all(Array.from({ length: Math.min(n, items.length) }, run));
  return out;
}

export interface LoadedPack {
  report: PackReport;
  /** The lessons that passed every check that needs no tree (packCheck.ts checks their trees). */
  lessons: Lesson[];
  defaultId: string | null;
}

export interface PackOptions {
  fetch: FetchLike;
  pageHref: string;
  limits?: Partial<PackLimits>;
  /**
   * Parses a lesson text (and typesets up to `maxFormulas` formulas), rejecting with the reason
   * after `deadlineMs`. The page's runs in a worker (markdownOffThread.ts), so a slow text cannot
   * freeze it; by default (tests, tools) in place, leaving the typesetting to the page.
   */
  markdown?: (md: string, deadlineMs: number, maxFormulas: number) => Promise<MarkdownParts>;
}

const parseInPlace = async (md: string): Promise<MarkdownParts> => markdownParts(md);

/** Fetches and checks a pack (not its trees: packCheck.ts). Never throws: failures are in the report. */
export async function loadPack(spec: string, o: PackOptions): Promise<LoadedPack> {
  const L: PackLimits = { ...PACK_LIMITS, ...o.limits };
  const report: PackReport = {
    spec,
    url: null,
    title: "Lesson pack",
    error: null,
    listed: [],
    withheld: [],
    notes: [],
  };
  const fail = (error: string): LoadedPack => ({
    report: { ...report, error },
    lessons: [],
    defaultId: null,
  });
  const urls = packUrls(spec, o.pageHref);
  if ("error" in urls) return fail(urls.error);
  report.url = urls.index;
  const budget = new Budget(L.packBytes);
  const get = (url: string, max: number) => fetchBytes(o.fetch, url, max, budget, L.fileMs);

  // index.json: {"title"?, "order": [folder, …], "default"?}
  let index: unknown;
  try {
    const t = text(await get(urls.index, L.indexBytes), urls.index);
    try {
      index = JSON.parse(t);
    } catch (e) {
      return fail(`index.json is not valid JSON: ${(e as Error).message}`);
    }
  } catch (e) {
    return fail(`the pack's index.json could not be read: ${(e as Error).message}`);
  }
  if (!index || typeof index !== "object" || Array.isArray(index))
    return fail('index.json must be an object: {"title": …, "order": ["lesson-folder", …]}');
  const idx = index as Record<string, unknown>;
  if (typeof idx.title === "string" && idx.title.trim()) report.title = idx.title.trim().slice(0, 120);
  if (!Array.isArray(idx.order))
    return fail(
      'index.json: "order" is required: the list of the pack\'s lesson folders (a static host cannot list them)',
    );
  for (const k of Object.keys(idx))
    if (!["title", "order", "default"].includes(k))
      report.notes.push(`index.json: ${k}: unknown field (ignored)`);
  const folders: string[] = [];
  idx.order.forEach((f, i) => {
    if (typeof f !== "string" || !LESSON_FOLDER.test(f))
      report.notes.push(
        `index.json: order[${i}]: ${JSON.stringify(f)} is not a lesson folder name (letters, digits, - and _)`,
      );
    else if (folders.includes(f)) report.notes.push(`index.json: order[${i}]: "${f}" is listed twice`);
    else folders.push(f);
  });
  if (folders.length > L.lessons) {
    report.notes.push(
      `index.json lists ${folders.length} lessons; a pack shows at most ${L.lessons} (the rest are left out)`,
    );
    folders.length = L.lessons;
  }
  if (folders.length === 0) return fail('index.json: "order" lists no lesson folder');

  const loaded = await mapLimit(folders, L.parallel, async (folder) => {
    try {
      return await loadLesson(
        folder,
        urls.base,
        report.title,
        urls.index,
        get,
        L,
        o.markdown ?? parseInPlace,
      );
    } catch (e) {
      return { folder, error: [(e as Error).message] };
    }
  });
  const lessons: Lesson[] = [];
  for (const r of loaded) {
    if ("error" in r) report.withheld.push({ id: packLessonId(r.folder), title: r.folder, reasons: r.error });
    else {
      lessons.push(r.lesson);
      report.notes.push(...r.notes);
    }
  }
  const def =
    typeof idx.default === "string" && folders.includes(idx.default) ? packLessonId(idx.default) : null;
  if (idx.default !== undefined && def === null)
    report.notes.push(
      `index.json: default: ${JSON.stringify(idx.default)} is not one of the lessons in "order"`,
    );
  return { report, lessons, defaultId: def };
}

async function loadLesson(
  folder: string,
  packBase: string,
  packTitle: string,
  indexUrl: string,
  get: (url: string, max: number) => Promise<Uint8Array>,
  L: PackLimits,
  parse: (md: string, deadlineMs: number, maxFormulas: number) => Promise<MarkdownParts>,
): Promise<{ lesson: Lesson; notes: string[] } | { folder: string; error: string[] }> {
  const base = new URL(`${folder}/`, packBase).href;
  const where = folder;
  const fileUrl = (f: string) => new URL(f, base).href;
  const readText = async (f: string, max: number) => text(await get(fileUrl(f), max), fileUrl(f));
  const notes: string[] = [];
  const errors: string[] = [];
  // scene.json and lesson.json are required; lesson.md may be absent ("no text yet")
  const [sceneJson, metaText, markdown] = await Promise.all([
    readText("scene.json", L.sceneBytes).catch((e: Error) => {
      errors.push(`${where}/scene.json: ${e.message}`);
      return null;
    }),
    readText("lesson.json", L.metaBytes).catch((e: Error) => {
      errors.push(`${where}/lesson.json: ${e.message}`);
      return null;
    }),
    readText("lesson.md", L.textBytes).catch((e: Error) => {
      if (e instanceof PackFetchError && e.missing)
        notes.push(`${where}/lesson.md: absent (the lesson has no text)`);
      else errors.push(`${where}/lesson.md: ${e.message}`);
      return null;
    }),
  ]);
  if (sceneJson !== null) {
    try {
      JSON.parse(sceneJson);
    } catch (e) {
      errors.push(`${where}/scene.json: not valid JSON: ${(e as Error).message}`);
    }
  }
  let meta: LessonMeta | null = null;
  let problems: LessonProblem[] = [];
  if (metaText !== null) {
    try {
      meta = JSON.parse(metaText) as LessonMeta;
      problems = checkMeta(meta).problems;
    } catch (e) {
      errors.push(`${where}/lesson.json: not valid JSON: ${(e as Error).message}`);
    }
  }
  for (const p of problems) (p.warning ? notes : errors).push(problemText(where, p));
  if (errors.length || sceneJson === null || meta === null) return { folder, error: errors };

  // the other scenes lesson.json names (a static host cannot list the folder)
  const scenes: LessonScene[] = [];
  const described = (meta.scenes && typeof meta.scenes === "object" ? meta.scenes : {}) as Record<
    string,
    { title?: unknown; summary?: unknown }
  >;
  const files = Object.keys(described).filter((f) => /^scene-[A-Za-z0-9_-]+\.json$/.test(f));
  if (files.length > L.scenesPerLesson)
    notes.push(
      `${where}/lesson.json: scenes: ${files.length} scenes; at most ${L.scenesPerLesson} are loaded`,
    );
  for (const file of files.slice(0, L.scenesPerLesson)) {
    try {
      const t = await readText(file, L.sceneBytes);
      JSON.parse(t);
      const d = described[file] ?? {};
      scenes.push({
        file,
        title: typeof d.title === "string" ? d.title : file,
        summary: typeof d.summary === "string" ? d.summary : "",
        sceneJson: t,
      });
    } catch (e) {
      errors.push(`${where}/${file}: ${(e as Error).message}`);
    }
  }
  if (errors.length) return { folder, error: errors };

  // the text, parsed within its deadline and its limits (the page shows what was parsed here)
  let parsed: MarkdownParts | undefined;
  if (markdown !== null) {
    try {
      parsed = await parse(markdown, L.markdownMs, L.formulasPerLesson);
    } catch (e) {
      return { folder, error: [`${where}/lesson.md: ${(e as Error).message}`] };
    }
    if (parsed.math.length > L.formulasPerLesson)
      errors.push(
        `${where}/lesson.md: ${parsed.math.length.toLocaleString("en")} formulas; at most ${L.formulasPerLesson.toLocaleString("en")} are typeset in a lesson text`,
      );
    // the formulas' HTML counts too, when it was typeset with the parse (KaTeX's output of one
    // formula can be a hundred times its TeX)
    const chars = parsed.html.length + (parsed.typeset ?? []).reduce((n, h) => n + h.length, 0);
    if (chars > L.htmlChars)
      errors.push(
        `${where}/lesson.md: its HTML${parsed.typeset ? ", with the formulas typeset," : ""} is ${chars.toLocaleString("en")} characters; at most ${L.htmlChars.toLocaleString("en")} are shown`,
      );
    if (errors.length) return { folder, error: errors };
  }

  // the pack's own images the text shows, inlined; any other image stays a note in the text
  const images: Record<string, string> = {};
  if (parsed) {
    const srcs = imageSourcesOf(parsed.html);
    let n = 0;
    for (const src of srcs) {
      let url: URL;
      try {
        url = new URL(src, base);
      } catch {
        continue;
      }
      if (!url.href.startsWith(packBase) || url.search) {
        notes.push(`${where}/lesson.md: the image ${src} is not a file of the pack, so it is not shown`);
        continue;
      }
      if (++n > L.imagesPerLesson) {
        notes.push(`${where}/lesson.md: more than ${L.imagesPerLesson} images; ${src} is not shown`);
        continue;
      }
      try {
        const bytes = await get(url.href, L.imageBytes);
        const type = imageType(bytes);
        if (!type)
          notes.push(`${where}/lesson.md: ${src} is not a PNG, JPEG, GIF or WebP image, so it is not shown`);
        else images[src] = `data:${type};base64,${base64(bytes)}`;
      } catch (e) {
        notes.push(`${where}/lesson.md: the image ${src}: ${(e as Error).message}`);
      }
    }
  }
  const pixel = meta.pixel as [number, number];
  return {
    lesson: {
      id: packLessonId(folder),
      title: String(meta.title),
      summary: typeof meta.summary === "string" ? meta.summary : "",
      pixel: [pixel[0], pixel[1]],
      meta,
      sceneJson,
      markdown,
      scenes,
      source: { pack: { title: packTitle, url: indexUrl }, packBase, base, images, parsed },
    },
    notes,
  };
}
