// What the inspection panels (the image, the inspection view, the tree panel) need of the page:
// the state they draw and the few commands they give. The app implements it (app/app.ts); tests
// give a fake.

import type { RayTree, SceneInfo } from "../core/types";
import type { Watchable } from "../lib/store";
import { optionsJsonOf, type UrlState } from "../lib/urlState";
import type { RenderPool } from "../render/pool";
import type { FlatNode } from "./treeText";

/** A scene the workers have loaded: its id in every worker and what the core reports of it. */
export interface LoadedScene {
  id: number;
  info: SceneInfo;
}

export interface InspectState {
  /** The view's state, as the URL holds it. */
  view: UrlState;
  /** Set once the workers have loaded the scene; null while loading or when it failed. */
  scene: LoadedScene | null;
  /** loading → ready, or error (the scene has errors). */
  sceneState: "none" | "loading" | "ready" | "error";
  /** The selected pixel's ray tree (from the core) and its depth-first flattening. */
  tree: RayTree | null;
  flat: FlatNode[];
  /** What the tree panel says when there is no tree. */
  treeStatus: string;
  treeState: "none" | "loading" | "ready" | "error";
  /** The options JSON the tree was traced with and how long the trace took (ms), for tests and tools. */
  treeTrace: { options: string; ms: number } | null;
  /** The ray (a FlatNode id) under the pointer or focused in the panel. */
  highlight: string | null;
  /** Whether the highlight came from a view (the panel then reveals the row). */
  highlightFromView: boolean;
  /** Counts requests to render again with unchanged settings. */
  refreshes: number;
}

export interface InspectHost {
  readonly store: Watchable<InspectState>;
  readonly state: Readonly<InspectState>;
  readonly view: Readonly<UrlState>;
  readonly info: SceneInfo | null;
  /** The main image's workers. */
  readonly renderPool: RenderPool;
  /** The click tracer, which also renders the inspection view. */
  readonly inspector: RenderPool;
  optionsJson(): string;
  /** Selects a pixel (clamped to the image) and traces its tree. */
  selectPixel(x: number, y: number): void;
  setHighlight(id: string | null, fromView?: boolean): void;
  setView(patch: Partial<UrlState>): void;
}

/** The selector of the view's options (equal strings, equal options). */
export const optionsOf = (s: Readonly<{ view: UrlState }>): string => optionsJsonOf(s.view);
