// The core's validate() on the page's own thread (the scene editor checks every edit with it; the
// workers only ever load scenes that passed). Loads the plain wasm build once, on first use.
import type { ValidationResult, WasmModule } from "../core/types";
import init, * as api from "../wasm-pkg/raytree_wasm.js";
import wasmUrl from "../wasm-pkg/raytree_wasm_bg.wasm?url";

let ready: Promise<unknown> | null = null;

export async function validateScene(text: string): Promise<ValidationResult> {
  ready ??= init({ module_or_path: wasmUrl });
  await ready;
  const core: WasmModule = api;
  return JSON.parse(core.validate(text)) as ValidationResult;
}
