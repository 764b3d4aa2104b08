// The lessons, read from the repository's lessons/ folder at build time. Each lessons/<id>/ has
// scene.json and, once written, lesson.json (title, summary, pixel, question) and lesson.md; a
// lesson may have more scenes, lessons/<id>/scene-<name>.json (a broken variant to compare, say),
// which the lesson panel offers to open (lesson.json "scenes" gives each a title and summary).

import type { MarkdownParts } from "./markdown";
export interface LessonMeta {
  title?: string;
  summary?: string;
  pixel?: [number, number];
  question?: unknown;
  [key: string]: unknown;
}

/** A second scene of a lesson (lessons/<id>/scene-<name>.json), opened from the lesson panel. */
export interface LessonScene {
  /** Its file name, e.g. "scene-broken.json", as the lesson text names it. */
  file: string;
  title: string;
  summary: string;
  sceneJson: string;
}

/** Where a lesson from a lesson pack (pack.ts) comes from; built-in lessons have none. */
export interface LessonSource {
  /** The pack's title and the URL of its index.json. */
  pack: { title: string; url: string };
  /** The pack's folder URL (ends in /): only files under it are the pack's. */
  packBase: string;
  /** The lesson's folder URL (ends in /): the base of the lesson text's relative links and images. */
  base: string;
  /** The pack's images the text uses, fetched and checked when the pack loaded: src as written → data: URL. */
  images: Record<string, string>;
  /** lesson.md as parsed when the pack loaded (off the page's thread, within its limits). */
  parsed?: MarkdownParts;
}

export interface Lesson {
  /** The folder name; a pack's lessons are "pack:<folder>" (they never clash with the built-in ones). */
  id: string;
  title: string;
  summary: string;
  pixel: [number, number] | null;
  meta: LessonMeta | null;
  sceneJson: string;
  /** The lesson's Markdown text, or null when it has none yet. */
  markdown: string | null;
  /** Its other scenes, by file name. */
  scenes?: LessonScene[];
  /** Set for a lesson pack's lesson. */
  source?: LessonSource;
}

const scenes = import.meta.glob<string>("../../../lessons/*/scene.json", {
  query: "?raw",
  import: "default",
  eager: true,
});
const extraScenes = import.meta.glob<string>("../../../lessons/*/scene-*.json", {
  query: "?raw",
  import: "default",
  eager: true,
});
const metas = import.meta.glob<string>("../../../lessons/*/lesson.json", {
  query: "?raw",
  import: "default",
  eager: true,
});
const texts = import.meta.glob<string>("../../../lessons/*/lesson.md", {
  query: "?raw",
  import: "default",
  eager: true,
});
const indexes = import.meta.glob<string>("../../../lessons/index.json", {
  query: "?raw",
  import: "default",
  eager: true,
});

const idOf = (path: string): string => path.split("/").at(-2) ?? path;

function parseMeta(id: string, text: string | undefined, problems: string[]): LessonMeta | null {
  if (text === undefined) return null;
  try {
    const v: unknown = JSON.parse(text);
    if (v && typeof v === "object" && !Array.isArray(v)) return v as LessonMeta;
    problems.push(`lessons/${id}/lesson.json is not a JSON object`);
  } catch (e) {
    problems.push(`lessons/${id}/lesson.json: ${(e as Error).message}`);
  }
  return null;
}

/** A lesson's other scenes, described by lesson.json's "scenes": {"scene-x.json": {title, summary}}. */
function scenesOf(id: string, meta: LessonMeta | null): LessonScene[] {
  const described = (meta?.scenes && typeof meta.scenes === "object" ? meta.scenes : {}) as Record<
    string,
    { title?: unknown; summary?: unknown }
  >;
  const out: LessonScene[] = [];
  for (const [path, sceneJson] of Object.entries(extraScenes)) {
    if (idOf(path) !== id) continue;
    const file = path.split("/").at(-1) ?? path;
    const d = described[file] ?? {};
    out.push({
      file,
      title: typeof d.title === "string" ? d.title : file,
      summary: typeof d.summary === "string" ? d.summary : "",
      sceneJson,
    });
  }
  return out.sort((a, b) => a.file.localeCompare(b.file));
}

function validPixel(p: unknown): [number, number] | null {
  if (Array.isArray(p) && p.length === 2 && p.every((v) => Number.isInteger(v) && v >= 0))
    return [p[0] as number, p[1] as number];
  return null;
}

function humanize(id: string): string {
  return id.replace(/[-_]+/g, " ").replace(/^./, (c) => c.toUpperCase());
}

export interface LessonCatalog {
  lessons: Lesson[];
  defaultId: string | null;
  /** Problems with the lesson files (shown in the page, not thrown). */
  problems: string[];
  /** The lesson pack opened with ?lessons=URL, its lessons already in `lessons` (pack.ts). */
  pack?: PackReport;
}

/** What became of a lesson pack: shown by the pack report (packReport.ts). */
export interface PackReport {
  /** The URL as given in ?lessons= and the index.json it named. */
  spec: string;
  url: string | null;
  title: string;
  /** The whole pack failed (not found, refused, malformed index.json): why; its lessons are none. */
  error: string | null;
  /** The pack's lessons that are listed. */
  listed: string[];
  /** Lessons not listed, each with why (a broken scene, an expect that does not hold, …). */
  withheld: { id: string; title: string; reasons: string[] }[];
  /** What was neutralised or is worth knowing, one line each (a lesson shown anyway). */
  notes: string[];
}

export function loadCatalog(): LessonCatalog {
  const problems: string[] = [];
  const byId = new Map<string, Lesson>();
  const metaById = new Map(Object.entries(metas).map(([p, t]) => [idOf(p), t]));
  const textById = new Map(Object.entries(texts).map(([p, t]) => [idOf(p), t]));
  for (const [path, sceneJson] of Object.entries(scenes)) {
    const id = idOf(path);
    const meta = parseMeta(id, metaById.get(id), problems);
    byId.set(id, {
      id,
      title: typeof meta?.title === "string" ? meta.title : humanize(id),
      summary: typeof meta?.summary === "string" ? meta.summary : "",
      pixel: validPixel(meta?.pixel),
      meta,
      sceneJson,
      markdown: textById.get(id) ?? null,
      scenes: scenesOf(id, meta),
    });
  }
  let order: string[] = [];
  let defaultId: string | null = null;
  const indexText = Object.values(indexes)[0];
  if (indexText !== undefined) {
    try {
      const index = JSON.parse(indexText) as { default?: unknown; order?: unknown };
      if (Array.isArray(index.order)) order = index.order.filter((x): x is string => typeof x === "string");
      if (typeof index.default === "string") defaultId = index.default;
    } catch (e) {
      problems.push(`lessons/index.json: ${(e as Error).message}`);
    }
  }
  const ordered: Lesson[] = [];
  for (const id of order) {
    const l = byId.get(id);
    if (l) {
      ordered.push(l);
      byId.delete(id);
    } else problems.push(`lessons/index.json lists "${id}", which has no scene.json`);
  }
  ordered.push(...[...byId.values()].sort((a, b) => a.id.localeCompare(b.id)));
  if (defaultId === null || !ordered.some((l) => l.id === defaultId)) {
    defaultId = ordered.find((l) => l.id === "classroom")?.id ?? ordered[0]?.id ?? null;
  }
  return { lessons: ordered, defaultId, problems };
}
