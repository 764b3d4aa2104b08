// The whole-image views' part of the URL: view=colour|rays|depth|nodes|stop|shadow|selfhit and
// ab=OPTION:VALUE (the A/B comparison's second setting: ab=max_depth:2, ab=offset:fixed,
// ab=min_contribution:0.05, ab=epsilon:1e-7, ab=shadows:off, …, or a second scene revision with the
// same settings: ab=scene:original, the lesson's own scene, and ab=scene:pinned, the revision
// pinned as B, which a link carries in its #sceneb= fragment, scenePin.ts) with abmode=side|swipe|diff. Kept
// apart from lib/urlState.ts and appended to its query like the labs' state. Pure
// (viewState.test.ts).

import { inRange, rangeText } from "../core/settingRanges";
import { type OffsetMethod, TERM_NAMES, type TermName, type TracerOptions } from "../core/types";
import type { ScenePin } from "./scenePin";
import { VIEWS, type ViewName } from "./stats";

/** B's scene when B is a second scene revision: the lesson's own scene, or the pinned revision. */
export const SCENE_REVISIONS = ["original", "pinned"] as const;
export type SceneRevision = (typeof SCENE_REVISIONS)[number];

/** B's one setting that differs from A. */
export type AbSetting =
  | { option: "max_depth"; value: number }
  | { option: "min_contribution" | "epsilon"; value: number }
  | { option: "offset"; value: OffsetMethod }
  | { option: TermName; value: boolean }
  | { option: "scene"; value: SceneRevision };

/** Whether B is another scene (rendered with A's settings) rather than another setting. */
export const isSceneAb = (ab: AbSetting | null): ab is { option: "scene"; value: SceneRevision } =>
  ab?.option === "scene";

export const AB_MODES = ["side", "swipe", "diff"] as const;
export type AbMode = (typeof AB_MODES)[number];

export interface ViewsState {
  view: ViewName;
  ab: AbSetting | null;
  abMode: AbMode;
  /** The revision pinned as B for ab=scene:pinned (not in the query: localStorage or #sceneb=). */
  pin: ScenePin | null;
}

export const emptyViewsState = (): ViewsState => ({ view: "colour", ab: null, abMode: "side", pin: null });

const OFFSETS: readonly OffsetMethod[] = ["robust", "fixed", "none"];

/** Parses `OPTION:VALUE`; null with the reason when it is not a setting B can take. */
export function parseAb(text: string): { ab: AbSetting | null; problem: string | null } {
  const at = text.indexOf(":");
  const option = at < 0 ? text : text.slice(0, at);
  const value = at < 0 ? "" : text.slice(at + 1);
  const number = value.trim() === "" ? Number.NaN : Number(value);
  const fail = (why: string) => ({ ab: null, problem: `ab=${text}: ${why}` });
  if (option === "max_depth" || option === "min_contribution" || option === "epsilon") {
    if (inRange(option, number)) return { ab: { option, value: number }, problem: null };
    return fail(`${option} must be ${rangeText(option)}`);
  }
  if (option === "offset") {
    if ((OFFSETS as readonly string[]).includes(value))
      return { ab: { option, value: value as OffsetMethod }, problem: null };
    return fail(`offset must be one of ${OFFSETS.join(", ")}`);
  }
  if (option === "scene") {
    if ((SCENE_REVISIONS as readonly string[]).includes(value))
      return { ab: { option, value: value as SceneRevision }, problem: null };
    return fail(
      "scene must be original (the lesson's own scene) or pinned (the revision pinned as B, in the link's #sceneb=)",
    );
  }
  if ((TERM_NAMES as readonly string[]).includes(option)) {
    if (value === "on" || value === "off")
      return { ab: { option: option as TermName, value: value === "on" }, problem: null };
    return fail(`${option} must be on or off`);
  }
  return fail(
    `expected OPTION:VALUE with OPTION one of max_depth, min_contribution, epsilon, offset, ${TERM_NAMES.join(", ")}, scene`,
  );
}

/** `OPTION:VALUE` of a setting (parseAb's inverse). */
export function abText(ab: AbSetting): string {
  if (typeof ab.value === "boolean") return `${ab.option}:${ab.value ? "on" : "off"}`;
  return `${ab.option}:${String(ab.value)}`;
}

export function parseViewsState(search: string): { state: ViewsState; problems: string[] } {
  const q = new URLSearchParams(search.startsWith("?") ? search.slice(1) : search);
  const state = emptyViewsState();
  const problems: string[] = [];
  const view = q.get("view");
  if (view !== null) {
    if ((VIEWS as readonly string[]).includes(view)) state.view = view as ViewName;
    else problems.push(`view=${view}: expected one of ${VIEWS.join(", ")}`);
  }
  const ab = q.get("ab");
  if (ab !== null && ab !== "") {
    const r = parseAb(ab);
    state.ab = r.ab;
    if (r.problem) problems.push(r.problem);
  }
  const mode = q.get("abmode");
  if (mode !== null) {
    if ((AB_MODES as readonly string[]).includes(mode)) state.abMode = mode as AbMode;
    else problems.push(`abmode=${mode}: expected one of ${AB_MODES.join(", ")}`);
  }
  return { state, problems };
}

/** The views' parameters, for appending to the view's query (defaults are left out). */
export function viewsParams(s: ViewsState): [string, string][] {
  const out: [string, string][] = [];
  if (s.view !== "colour") out.push(["view", s.view]);
  if (s.ab) {
    out.push(["ab", abText(s.ab)]);
    if (s.abMode !== "side") out.push(["abmode", s.abMode]);
  }
  return out;
}

/** B's options: A's with the one setting changed (A's own when B is another scene revision). */
export function optionsB(a: TracerOptions, ab: AbSetting): TracerOptions {
  const b: TracerOptions = { ...a, terms: { ...(a.terms ?? {}) } };
  switch (ab.option) {
    case "scene":
      return { ...a };
    case "max_depth":
      b.max_depth = ab.value;
      break;
    case "min_contribution":
      b.min_contribution = ab.value;
      break;
    case "epsilon":
      b.epsilon = ab.value;
      break;
    case "offset":
      b.offset = ab.value;
      break;
    default:
      b.terms = { ...b.terms, [ab.option]: ab.value };
  }
  return b;
}
