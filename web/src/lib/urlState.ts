// The view's state in the URL: ?lesson=…&pixel=X,Y&max_depth=…&min_contribution=…&epsilon=…
// &offset=robust|fixed|none&shadows=off&…&orbit=yaw,pitch,distance&scene=URL — a link reopens the same
// view. An edited scene travels in the fragment instead (#scene=…, edit/sceneLink.ts).

import { inRange, rangeText } from "../core/settingRanges";
import { type OffsetMethod, TERM_NAMES, type TermName, type TracerOptions } from "../core/types";

export interface Orbit {
  yaw: number;
  pitch: number;
  distance: number;
}

export interface UrlState {
  lesson: string | null;
  pixel: [number, number] | null;
  max_depth: number | null;
  min_contribution: number | null;
  epsilon: number | null;
  offset: OffsetMethod | null;
  /** Only the switched-off terms are listed (absent = on). */
  off: TermName[];
  orbit: Orbit | null;
  /** Worker count override (for measurements); null = one per core. */
  workers: number | null;
  /** The stepper's step (0-based); null = not stepping. */
  step: number | null;
  /** Presenter mode (projector): larger type, thicker rays, dimmed render. */
  presenter: boolean;
  /** ?scene=URL: a scene file to fetch (CORS) instead of the lesson's (edit/sceneFetch.ts). */
  scene: string | null;
}

export function emptyState(): UrlState {
  return {
    lesson: null,
    pixel: null,
    max_depth: null,
    min_contribution: null,
    epsilon: null,
    offset: null,
    off: [],
    orbit: null,
    workers: null,
    step: null,
    presenter: false,
    scene: null,
  };
}

const OFFSETS: readonly OffsetMethod[] = ["robust", "fixed", "none"];
// a lessons/ folder name, or pack:<folder> for a lesson of the ?lessons= pack (teach/pack.ts)
const LESSON_ID = /^(pack:)?[A-Za-z0-9][A-Za-z0-9_-]*$/;

function num(s: string): number | null {
  if (s.trim() === "") return null;
  const v = Number(s);
  return Number.isFinite(v) ? v : null;
}

/** Parses a query string. Values that do not parse are ignored and listed in `problems`. */
export function parseState(search: string): { state: UrlState; problems: string[] } {
  const q = new URLSearchParams(search.startsWith("?") ? search.slice(1) : search);
  const state = emptyState();
  const problems: string[] = [];
  const bad = (key: string, value: string, why: string) => problems.push(`${key}=${value}: ${why}`);

  const lesson = q.get("lesson");
  if (lesson !== null) {
    if (LESSON_ID.test(lesson)) state.lesson = lesson;
    else bad("lesson", lesson, "not a lesson folder name");
  }
  const pixel = q.get("pixel");
  if (pixel !== null) {
    const m = /^\s*(\d+)\s*,\s*(\d+)\s*$/.exec(pixel);
    if (m) state.pixel = [Number(m[1]), Number(m[2])];
    else bad("pixel", pixel, "expected X,Y (whole numbers)");
  }
  // the core's ranges (core/settingRanges.ts): a value past them would fail the render
  for (const key of ["max_depth", "min_contribution", "epsilon"] as const) {
    const s = q.get(key);
    if (s === null) continue;
    const v = num(s);
    if (inRange(key, v)) state[key] = v;
    else bad(key, s, `expected ${rangeText(key)}`);
  }
  const offset = q.get("offset");
  if (offset !== null) {
    if ((OFFSETS as readonly string[]).includes(offset)) state.offset = offset as OffsetMethod;
    else bad("offset", offset, `expected one of ${OFFSETS.join(", ")}`);
  }
  for (const term of TERM_NAMES) {
    const s = q.get(term);
    if (s === null) continue;
    if (s === "off" || s === "0" || s === "false") state.off.push(term);
    else if (!(s === "on" || s === "1" || s === "true")) bad(term, s, "expected on or off");
  }
  const orbit = q.get("orbit");
  if (orbit !== null) {
    const parts = orbit.split(",").map(num);
    const [yaw, pitch, distance] = parts;
    if (parts.length === 3 && yaw != null && pitch != null && distance != null && distance > 0)
      state.orbit = { yaw, pitch, distance };
    else bad("orbit", orbit, "expected yaw,pitch,distance");
  }
  const workers = q.get("workers");
  if (workers !== null) {
    const v = num(workers);
    if (v !== null && Number.isInteger(v) && v >= 1 && v <= 16) state.workers = v;
    else bad("workers", workers, "expected a whole number from 1 to 16");
  }
  const step = q.get("step");
  if (step !== null) {
    const v = num(step);
    if (v !== null && Number.isInteger(v) && v >= 0) state.step = v;
    else bad("step", step, "expected a whole number ≥ 0");
  }
  const presenter = q.get("presenter");
  if (presenter !== null) {
    if (presenter === "1" || presenter === "on" || presenter === "true" || presenter === "")
      state.presenter = true;
    else if (!(presenter === "0" || presenter === "off" || presenter === "false"))
      bad("presenter", presenter, "expected 1 or 0");
  }
  const scene = q.get("scene");
  if (scene !== null) {
    if (scene.trim() !== "") state.scene = scene.trim();
    else bad("scene", scene, "expected the URL of a scene file");
  }
  return { state, problems };
}

/** Short, exact text for a number (round-trips through Number()). */
function fmt(v: number): string {
  return String(v);
}

const round = (v: number) => Math.round(v * 100) / 100;

/** Serializes a state to a query string (with the leading "?", or "" when empty). */
export function serializeState(state: UrlState): string {
  const q = new URLSearchParams();
  if (state.lesson !== null) q.set("lesson", state.lesson);
  if (state.pixel !== null) q.set("pixel", `${state.pixel[0]},${state.pixel[1]}`);
  if (state.max_depth !== null) q.set("max_depth", fmt(state.max_depth));
  if (state.min_contribution !== null) q.set("min_contribution", fmt(state.min_contribution));
  if (state.epsilon !== null) q.set("epsilon", fmt(state.epsilon));
  if (state.offset !== null) q.set("offset", state.offset);
  for (const term of TERM_NAMES) if (state.off.includes(term)) q.set(term, "off");
  if (state.orbit !== null)
    q.set("orbit", [state.orbit.yaw, state.orbit.pitch, state.orbit.distance].map(round).join(","));
  if (state.workers !== null) q.set("workers", fmt(state.workers));
  if (state.step !== null) q.set("step", fmt(state.step));
  if (state.presenter) q.set("presenter", "1");
  if (state.scene !== null) q.set("scene", state.scene);
  const s = q.toString().replace(/%2C/g, ",");
  return s ? `?${s}` : "";
}

/** The core's `set_options` overrides a view's state asks for: only the settings the link sets
 * (the scene's own apply otherwise), and every term switch. */
export function tracerOptions(state: UrlState): TracerOptions {
  const o: TracerOptions = {};
  if (state.max_depth !== null) o.max_depth = state.max_depth;
  if (state.min_contribution !== null) o.min_contribution = state.min_contribution;
  if (state.epsilon !== null) o.epsilon = state.epsilon;
  if (state.offset !== null) o.offset = state.offset;
  o.terms = Object.fromEntries(TERM_NAMES.map((t) => [t, !state.off.includes(t)])) as Record<
    TermName,
    boolean
  >;
  return o;
}

/** The view's tracer options as the workers receive them (equal strings, equal options). */
export const optionsJsonOf = (view: UrlState): string => JSON.stringify(tracerOptions(view));

/** Whether pixel `p` lies in an image of `camera`'s size. */
export const insideImage = (p: readonly number[], camera: { width: number; height: number }): boolean =>
  (p[0] ?? 0) < camera.width && (p[1] ?? 0) < camera.height;

/**
 * A link's pixel= that lies outside the scene's image: it falls back to the scene's own pixel
 * (`own`, named `ownName`: the lesson's, a preset's), as a pixel= that does not parse does, when
 * that one is inside; `problem` says so for the list of what the link had that was ignored.
 */
export function linkPixelOutside(
  p: readonly [number, number],
  camera: { width: number; height: number },
  own: readonly [number, number] | null,
  ownName: string,
): { pixel: [number, number] | null; problem: string } {
  const fallback = own && insideImage(own, camera) ? own : null;
  const showing = fallback ? `; showing the ${ownName} pixel ${fallback.join(",")}` : "";
  return {
    pixel: fallback ? [fallback[0], fallback[1]] : null,
    problem: `pixel=${p.join(",")}: outside the ${camera.width}×${camera.height} image${showing}`,
  };
}
