// Makes a tracer worker (worker.ts) for any page, and hands it the page's compiled wasm module
// (wasmModule.ts): every page makes its tracer workers here.

import plainUrl from "../wasm-pkg/raytree_wasm_bg.wasm?url";
import simdUrl from "../wasm-pkg-simd/raytree_wasm_bg.wasm?url";
import type { InitWorker, WorkerLike } from "./protocol";
import { chooseBuild } from "./simd";
import { ModuleCache } from "./wasmModule";

const modules = new ModuleCache({ plain: plainUrl, simd: simdUrl });

/**
 * A tracer worker named `name` (its build preference: simd.ts workerName). Its first message, once
 * the page's module for its build is compiled (or could not be), is the "init" that starts its wasm.
 */
export function tracerWorker(name: string): WorkerLike {
  const worker = new Worker(new URL("./worker.ts", import.meta.url), { type: "module", name });
  // The worker decides its build from its name the same way (worker.ts), so the module fits.
  const build = chooseBuild(name);
  void modules.get(build).then((module) => {
    const init: InitWorker = { type: "init", build, module };
    worker.postMessage(init);
  });
  return worker as unknown as WorkerLike;
}
