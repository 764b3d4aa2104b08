// What the teaching panels (the lesson panel, the stepper's binding) need of the page. The app
// implements it (app/app.ts).

import type { RayTree } from "../core/types";
import type { Watchable } from "../lib/store";
import type { UrlState } from "../lib/urlState";
import type { Lesson, LessonCatalog } from "./lessons";

export interface TeachState {
  view: UrlState;
  lesson: Lesson | null;
  /** The scene text is not the lesson's own (an edit, kept per lesson). */
  customScene: boolean;
  /** A preset scene of a lab is open: its title and summary replace the lesson's. */
  preset: { title: string; summary: string } | null;
  tree: RayTree | null;
  /** The scene text in use (the stepper reads its materials' coefficients). */
  sceneJson: string;
}

export interface TeachHost {
  readonly store: Watchable<TeachState>;
  readonly state: Readonly<TeachState>;
  readonly view: Readonly<UrlState>;
  readonly catalog: LessonCatalog;
  setView(patch: Partial<UrlState>): void;
}
