/// <reference lib="webworker" />
// The scene editor's validation worker: the core's validate() off the page's thread, so a large or
// slow scene never freezes typing. One request at a time ({id, text}), one reply each; a trap (or a
// wasm module that cannot start) is reported as an error, after which the page drops this worker.
import type { WasmModule } from "../core/types";
import init, * as api from "../wasm-pkg/raytree_wasm.js";
import wasmUrl from "../wasm-pkg/raytree_wasm_bg.wasm?url";
import type { FromValidator, ToValidator } from "./validator";

declare const self: DedicatedWorkerGlobalScope;

// The bindings are what the core's generated API declares (tsc fails when they drift).
const core: WasmModule = api;
const ready = init({ module_or_path: wasmUrl });

const text = (e: unknown) => (e instanceof Error ? `${e.name}: ${e.message}` : String(e));

self.onmessage = async (ev: MessageEvent<ToValidator>) => {
  const { id } = ev.data;
  let reply: FromValidator;
  try {
    await ready;
    reply = { id, result: core.validate(ev.data.text) };
  } catch (e) {
    reply = { id, error: `the validator failed (${text(e)})` };
  }
  self.postMessage(reply);
};
