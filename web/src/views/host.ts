// What the whole-image views (the view switch, its legend and histogram, the A/B comparison) need
// of the page: the inspection state they follow, the scene texts (the lesson's own, the one in
// use) that a scene A/B compares, their own part of the state, and the workers. The app implements
// it (app/app.ts).

import type { RayTree, TracerOptions } from "../core/types";
import type { InspectHost, InspectState } from "../inspect/host";
import type { Watchable } from "../lib/store";
import type { WorkerLike } from "../render/protocol";
import type { TeachState } from "../teach/host";
import type { ViewsState } from "./viewState";

export interface ViewsAppState
  extends InspectState,
    Pick<TeachState, "lesson" | "sceneJson" | "customScene" | "preset"> {
  /** The view switch and the A/B setting (view=, ab=, abmode= in the URL; the pinned revision). */
  views: ViewsState;
}

export interface ViewsHost extends InspectHost {
  readonly store: Watchable<ViewsAppState>;
  readonly state: Readonly<ViewsAppState>;
  /** How many image workers the page runs (B's scene gets as many, at most four). */
  readonly workerCount: number;
  /** The options the main view renders with. */
  options(): TracerOptions;
  setViews(patch: Partial<ViewsState>): void;
  /** The tree of pixel (x, y) traced with `options` (JSON), from the click tracer. */
  traceWith(options: string, x: number, y: number): Promise<RayTree>;
  /** A tracer worker like the image's (B's scene is loaded into workers of its own). */
  makeWorker(): WorkerLike;
  /** Reports a part of the link that could not be used (the problems panel lists it). */
  addUrlProblem(text: string): void;
}
