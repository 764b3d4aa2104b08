// What the whole-image views (the view switch, its legend and histogram, the A/B comparison) need
// of the page: the inspection state they follow, their own part of the state, and the workers. The
// app implements it (app/app.ts).

import type { RayTree, TracerOptions } from "../core/types";
import type { InspectHost, InspectState } from "../inspect/host";
import type { Watchable } from "../lib/store";
import type { ViewsState } from "./viewState";

export interface ViewsAppState extends InspectState {
  /** The view switch and the A/B setting (view=, ab=, abmode= in the URL). */
  views: ViewsState;
}

export interface ViewsHost extends InspectHost {
  readonly store: Watchable<ViewsAppState>;
  readonly state: Readonly<ViewsAppState>;
  /** The options the main view renders with. */
  options(): TracerOptions;
  setViews(patch: Partial<ViewsState>): void;
  /** The tree of pixel (x, y) traced with `options` (JSON), from the click tracer. */
  traceWith(options: string, x: number, y: number): Promise<RayTree>;
}
