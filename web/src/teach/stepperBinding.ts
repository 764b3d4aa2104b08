// The stepper follows the selected pixel's tree: the same pixel keeps its step (e.g. `step=` from a
// link, or new settings), a new pixel starts again at step 0 while stepping; the step is in the view.

import type { TeachHost } from "./host";
import type { Stepper } from "./stepper";

export function followTree(app: TeachHost, stepper: Stepper): void {
  app.store.watch(
    (st) => st.tree,
    (t, prev) => {
      if (!t) {
        stepper.setTree(null, null);
        return;
      }
      const step = app.view.step;
      const samePixel = prev === null || prev.pixel.join(",") === t.pixel.join(",");
      stepper.setTree(t, step === null ? null : samePixel ? step : 0);
      if (stepper.step !== step) app.setView({ step: stepper.step });
    },
  );
}
