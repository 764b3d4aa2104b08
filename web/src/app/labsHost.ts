// The labs' host (labs/labHost.ts) on the app: what the epsilon lab and the speed panel may read and
// do, and the two moments they follow (a scene loaded, the settings changed).

import type { LabHost } from "../labs/labHost";
import { emptyState } from "../lib/urlState";
import { type App, optionsKey } from "./app";

export interface LabsHostElements {
  imageStack: HTMLElement;
  imageCanvas: HTMLCanvasElement;
  overlay: HTMLCanvasElement;
}

export interface LabPanel {
  sceneLoaded(): void;
  optionsChanged(): void;
}

export function labsHost(app: App, e: LabsHostElements, setEditorText: (text: string) => void): LabHost {
  return {
    makeWorker: () => app.makeWorker(),
    workerCount: app.workerCount,
    info: () => app.info,
    sceneId: () => app.state.scene?.id ?? -1,
    sceneJson: () => app.state.sceneJson,
    options: () => app.options(),
    effective: () => app.effective(),
    apply: (s) => app.applySettings(s),
    async openPreset(p) {
      const l = app.catalog.lessons.find((x) => x.id === "epsilon") ?? app.state.lesson;
      const v = app.view;
      let view = { ...v, lesson: l?.id ?? null, pixel: v.pixel ?? p.pixel };
      if (p.settings) {
        view = { ...emptyState(), lesson: l?.id ?? null, workers: v.workers, pixel: p.pixel };
        if (p.settings.offset !== undefined) view.offset = p.settings.offset;
        if (p.settings.epsilon !== undefined) view.epsilon = p.settings.epsilon;
        if (p.settings.max_depth !== undefined) view.max_depth = p.settings.max_depth;
        if (p.settings.min_contribution !== undefined) view.min_contribution = p.settings.min_contribution;
      }
      setEditorText(p.sceneJson);
      await app.useScene(
        p.sceneJson,
        {
          view,
          lesson: l,
          customScene: false,
          preset: { title: p.title, summary: p.summary },
          scene: null,
        },
        p.pixel,
      );
    },
    writeUrl: () => app.writeUrl(),
    imageStack: e.imageStack,
    imageCanvas: e.imageCanvas,
    overlay: e.overlay,
  };
}

/** The labs follow the scene and the settings, after the views (they reuse the views' workers' time). */
export function followApp(app: App, labs: LabPanel[]): void {
  app.store.watch(
    (st) => st.scene,
    (scene) => {
      if (scene) for (const l of labs) l.sceneLoaded();
    },
  );
  app.store.watch(optionsKey, () => {
    if (app.state.scene) for (const l of labs) l.optionsChanged();
  });
}
