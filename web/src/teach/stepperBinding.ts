// The stepper follows the selected pixel's tree: the same pixel keeps its step (e.g. `step=` from a
// link, or new settings), a new pixel starts again at step 0 while stepping; the step is in the view.

import type { TeachHost } from "./host";
import { type SceneCoefficients, sceneCoefficients } from "./materials";
import type { Stepper } from "./stepper";

export function followTree(app: TeachHost, stepper: Stepper): void {
  // The scene file's coefficients, read again only when the scene text changes.
  let text: string | null = null;
  let coefficients: SceneCoefficients | null = null;
  const coefficientsNow = () => {
    if (app.state.sceneJson !== text) {
      text = app.state.sceneJson;
      coefficients = sceneCoefficients(text);
    }
    return coefficients;
  };
  app.store.watch(
    (st) => st.tree,
    (t, prev) => {
      if (!t) {
        stepper.setTree(null, null);
        return;
      }
      const step = app.view.step;
      const samePixel = prev === null || prev.pixel.join(",") === t.pixel.join(",");
      stepper.setTree(t, step === null ? null : samePixel ? step : 0, coefficientsNow());
      if (stepper.step !== step) app.setView({ step: stepper.step });
    },
  );
}
