// The scene editor's validate(): the core's validate() in a worker of its own (validator.ts), so the
// page's thread stays free while a large scene is checked. The worker starts on first use.
import type { ValidationResult } from "../core/types";
import { SceneValidator, type ValidatorWorkerLike } from "./validator";

let validator: SceneValidator | null = null;

export function validateScene(text: string): Promise<ValidationResult> {
  validator ??= new SceneValidator(
    () =>
      new Worker(new URL("./validateWorker.ts", import.meta.url), {
        type: "module",
        name: "raytree-validate",
      }) as unknown as ValidatorWorkerLike,
  );
  return validator.validate(text);
}
