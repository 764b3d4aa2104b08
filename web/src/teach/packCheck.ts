// A lesson pack's lessons checked by the core before they are listed, as `npm run lesson:check`
// checks them from the command line: each scene loads (its errors, by field and line, otherwise),
// the pixel is inside the image, and the pixel's tree — traced by the core in a tracer worker of
// its own, with the lesson's settings — shows what lesson.json's `expect` promises and agrees with
// the question's answer where `question.from_tree` says where it is. A lesson that fails is withheld
// with its reasons (the pack report lists them), never shown broken. The page computes nothing here:
// the tree is the core's.

import { errorLines } from "../core/errors";
import type { RayTree, SceneInfo } from "../core/types";
import { emptyState, optionsJsonOf } from "../lib/urlState";
import { checkMeta, checkTree, problemText } from "./lessonCheck";
import type { Lesson, LessonCatalog, PackReport } from "./lessons";
import { withLessonSettings } from "./lessonView";
import { type LoadedPack, loadPack, PACK_LIMITS, type PackOptions } from "./pack";

/** What the check needs of a tracer: the RenderPool's load and trace (render/pool.ts), and an end. */
export interface PackTracer {
  load(sceneId: number, sceneJson: string): Promise<string>;
  trace(sceneId: number, options: string, x: number, y: number): Promise<string>;
  terminate(): void;
}

/** Why a lesson's scene and tree do not hold, one line each; empty when they do. */
export async function lessonTreeProblems(l: Lesson, tracer: PackTracer, sceneId: number): Promise<string[]> {
  const where = l.id.replace(/^pack:/, "");
  let info: SceneInfo;
  try {
    info = JSON.parse(await tracer.load(sceneId, l.sceneJson)) as SceneInfo;
  } catch (e) {
    return errorLines((e as Error).message).errors.map((m) => `${where}/scene.json: ${m}`);
  }
  const { checked } = checkMeta(l.meta);
  const p = checked.pixel;
  if (!p) return [`${where}/lesson.json: pixel: missing`];
  const { width, height } = info.camera;
  if (p[0] >= width || p[1] >= height)
    return [`${where}/lesson.json: pixel: ${p.join(",")} is outside the ${width}×${height} image`];
  const options = optionsJsonOf(withLessonSettings(emptyState(), l.meta?.settings));
  let tree: RayTree;
  try {
    tree = JSON.parse(await tracer.trace(sceneId, options, p[0], p[1])) as RayTree;
  } catch (e) {
    return [
      `${where}: pixel ${p.join(",")} could not be traced: ${errorLines((e as Error).message).errors.join("; ")}`,
    ];
  }
  return checkTree(checked, tree).map((x) => problemText(where, x));
}

/**
 * Checks each loaded lesson's tree; the ones that fail move from the lessons to the report's
 * withheld. All of it within `budgetMs` (PACK_LIMITS.checkMs): each tree has the workers' own
 * deadline, but a pack of 40 slow lessons would otherwise keep the page on "Loading…" for minutes;
 * the lessons the budget does not reach are withheld, unchecked, with the reason.
 */
export async function checkPackTrees(
  pack: LoadedPack,
  tracer: PackTracer,
  progress?: (done: number, total: number) => void,
  budgetMs: number = PACK_LIMITS.checkMs,
): Promise<LoadedPack> {
  const ok: Lesson[] = [];
  const withheld = [...pack.report.withheld];
  const start = Date.now();
  const over = `checking this pack's lessons took longer than ${budgetMs / 1000} s in all`;
  let id = 0;
  try {
    for (const l of pack.lessons) {
      progress?.(id, pack.lessons.length);
      const left = budgetMs - (Date.now() - start);
      const where = l.id.replace(/^pack:/, "");
      let reasons: string[];
      if (left <= 0) reasons = [`${where}: not checked: ${over}`];
      else {
        let timer: ReturnType<typeof setTimeout> | undefined;
        const late = new Promise<string[]>((resolve) => {
          timer = setTimeout(() => resolve([`${where}: its tree was not traced in time: ${over}`]), left);
        });
        // a trace still running when the budget ends fails with the tracer's end (below), caught there
        reasons = await Promise.race([lessonTreeProblems(l, tracer, ++id), late]);
        clearTimeout(timer);
      }
      if (reasons.length) withheld.push({ id: l.id, title: l.title, reasons });
      else ok.push(l);
    }
  } finally {
    tracer.terminate();
  }
  const listed = ok.map((l) => l.id);
  return {
    lessons: ok,
    defaultId: pack.defaultId && listed.includes(pack.defaultId) ? pack.defaultId : null,
    report: { ...pack.report, listed, withheld },
  };
}

/**
 * Opens the pack ?lessons= names and adds its checked lessons to the catalog, after the built-in
 * ones; the catalog's `pack` is the report. The pack's default (or first) lesson becomes the catalog's
 * default, so a link to a pack opens the pack.
 */
export async function openPack(
  catalog: LessonCatalog,
  spec: string,
  o: PackOptions & {
    tracer: () => PackTracer;
    /** Told before each lesson's tree is checked (the page shows "checking 3 of 12"). */
    progress?: (done: number, total: number) => void;
  },
): Promise<PackReport> {
  const loaded = await loadPack(spec, o);
  const checked = loaded.lessons.length
    ? await checkPackTrees(loaded, o.tracer(), o.progress, o.limits?.checkMs ?? PACK_LIMITS.checkMs)
    : loaded;
  catalog.lessons.push(...checked.lessons);
  catalog.pack = checked.report;
  // a pack's link opens the pack: its default lesson, or its first
  const first = checked.defaultId ?? checked.lessons[0]?.id;
  if (first) catalog.defaultId = first;
  return checked.report;
}
