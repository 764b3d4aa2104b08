// What the labs (epsilonLab.ts, speedPanel.ts) need from the page (main.ts implements it).

import type { RenderSettings, SceneInfo, TracerOptions } from "../core/types";
import type { WorkerLike } from "../render/protocol";

export interface LabHost {
  makeWorker(): WorkerLike;
  workerCount: number;
  info(): SceneInfo | null;
  sceneId(): number;
  sceneJson(): string;
  /** The options the main view renders with (overrides and term switches). */
  options(): TracerOptions;
  /** The settings in effect: the view's overrides over the scene's render block. */
  effective(): RenderSettings | null;
  /** Sets render settings on the main view (controls, URL, image and tree follow). */
  apply(settings: Partial<RenderSettings>): void;
  /**
   * Loads a preset scene. `settings` non-null: the view's overrides become exactly these and the
   * pixel is `pixel`; null: the view's state is kept (a link being reopened; `pixel` if it has none).
   */
  openPreset(p: {
    title: string;
    summary: string;
    sceneJson: string;
    pixel: [number, number] | null;
    settings: Partial<RenderSettings> | null;
  }): Promise<void>;
  /** Rewrites the URL (the labs' parameters are appended by main.ts). */
  writeUrl(): void;
  imageStack: HTMLElement;
  imageCanvas: HTMLCanvasElement;
  /** The tree overlay canvas (the mask layer goes under it). */
  overlay: HTMLCanvasElement;
}
