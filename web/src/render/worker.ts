/// <reference lib="webworker" />
// A tracer worker: owns one wasm Tracer, renders tiles and traces pixels on request. A wasm trap
// (a panic, running out of memory, …) leaves the Tracer borrowed forever and the module's memory in
// an unknown state, so after one the worker never touches wasm again: it reports itself broken
// ("fatal") and the pool replaces it with a fresh worker.

import type { WasmModule } from "../core/types";
import * as plainApi from "../wasm-pkg/raytree_wasm.js";
import initPlain, { Tracer as PlainTracer } from "../wasm-pkg/raytree_wasm.js";
import plainUrl from "../wasm-pkg/raytree_wasm_bg.wasm?url";
import * as simdApi from "../wasm-pkg-simd/raytree_wasm.js";
import initSimd, { Tracer as SimdTracer } from "../wasm-pkg-simd/raytree_wasm.js";
import simdUrl from "../wasm-pkg-simd/raytree_wasm_bg.wasm?url";
import { countMask, maskToRgba } from "./mask";
import {
  type FromWorker,
  failureFor,
  type InitWorker,
  isTrap,
  type ToWorker,
  trapText,
  treeSizeProblem,
} from "./protocol";
import { chooseBuild, type WasmBuild } from "./simd";

declare const self: DedicatedWorkerGlobalScope;

// Both builds' bindings are what the core's generated API declares (tsc fails when they drift).
const checkedApis: WasmModule[] = [plainApi, simdApi];
void checkedApis;

// The SIMD build when the browser validates a v128 instruction, else the plain one; the worker's
// name may force either ("…simd=0" / "…simd=1", see simd.ts). Both builds export the same API.
const build: WasmBuild = chooseBuild(self.name);
type Tracer = PlainTracer;
const Tracer: typeof PlainTracer = build === "simd" ? (SimdTracer as typeof PlainTracer) : PlainTracer;

let tracer: Tracer | null = null;
/** Why this worker's wasm can no longer be used (a trap); null while it is sound. */
let broken: string | null = null;
let sceneId = -1;
let options = "";
let camera: string | null = null;
// The wasm starts with the module the page sends in its "init" message (compiled once for all its
// workers: wasmModule.ts), or, without one, from this build's file.
let given: ((module: WebAssembly.Module | null) => void) | null = null;
const ready = new Promise<WebAssembly.Module | null>((resolve) => {
  given = resolve;
}).then((module) =>
  build === "simd"
    ? initSimd({ module_or_path: module ?? simdUrl })
    : initPlain({ module_or_path: module ?? plainUrl }),
);

function send(msg: FromWorker, transfer: Transferable[] = []): void {
  self.postMessage(msg, transfer);
}

function errorText(e: unknown): string {
  if (typeof e === "string") return e;
  if (e instanceof Error) return e.message;
  return String(e);
}

/** Brings the tracer to the requested options and camera (cheap when unchanged). */
function configure(opts: string | null, cam: string | null | undefined): Tracer {
  if (!tracer) throw new Error("no scene loaded");
  if (opts !== null && opts !== options) {
    tracer.set_options(opts);
    options = opts;
  }
  if (cam !== undefined && cam !== camera) {
    if (cam === null) tracer.reset_camera();
    else tracer.set_camera(cam);
    camera = cam;
  }
  return tracer;
}

/**
 * The tracer for a message about scene `id`, configured as `configure` does. Every message but
 * "load" goes through here: a message for a scene this worker does not hold fails instead of
 * silently tracing another scene.
 */
function tracerFor(id: number, opts: string | null, cam: string | null | undefined): Tracer {
  if (id !== sceneId) throw new Error(`scene ${id} is not loaded in this worker`);
  return configure(opts, cam);
}

function counts4(c: ArrayLike<number>): [number, number, number, number] {
  return [c[0] ?? 0, c[1] ?? 0, c[2] ?? 0, c[3] ?? 0];
}

/** Answers one message; a throw becomes the message's error reply (protocol.ts failureFor). */
function answer(msg: ToWorker): void {
  switch (msg.type) {
    case "load": {
      const t = new Tracer(msg.sceneJson);
      // Only a sound tracer is ever freed (broken workers do not get here).
      tracer?.free();
      tracer = t;
      sceneId = msg.sceneId;
      options = "";
      camera = null;
      send({ type: "loaded", sceneId, info: t.scene_info(), warnings: t.warnings() });
      return;
    }
    case "tile": {
      const t = tracerFor(msg.sceneId, msg.options, msg.camera);
      const start = performance.now();
      const { x, y, w, h } = msg.tile;
      const pixels = t.render_tile(x, y, w, h);
      const counts = counts4(t.last_counts());
      const ms = performance.now() - start;
      const rgba = pixels.buffer as ArrayBuffer;
      send({ type: "tile", generation: msg.generation, tile: msg.tile, rgba, counts, ms }, [rgba]);
      return;
    }
    case "trace": {
      // A pixel of the image is always traced with the scene's own camera.
      const t = tracerFor(msg.sceneId, msg.options, null);
      const tree = t.trace_pixel(msg.x, msg.y);
      // A tree too large for the page fails here, before it is copied to the page's thread.
      const problem = treeSizeProblem(tree);
      if (problem) throw new Error(problem);
      send({ type: "trace", requestId: msg.requestId, tree });
      return;
    }
    case "info": {
      const t = tracerFor(msg.sceneId, null, msg.camera);
      send({ type: "info", requestId: msg.requestId, info: t.scene_info() });
      return;
    }
    case "mask-tile": {
      // Epsilon lab highlight: which pixels' trees have a self-intersection (labs/epsilonLab.ts).
      const t = tracerFor(msg.sceneId, msg.options, msg.camera);
      const start = performance.now();
      const { x, y, w, h } = msg.tile;
      const mask = t.self_hit_mask(x, y, w, h);
      const rgba = maskToRgba(mask).buffer;
      const ms = performance.now() - start;
      send(
        { type: "mask-tile", generation: msg.generation, tile: msg.tile, rgba, count: countMask(mask), ms },
        [rgba],
      );
      return;
    }
    case "stats-tile": {
      // Whole-image views (views/): every pixel's statistics and its colour, from the same get_color.
      const t = tracerFor(msg.sceneId, msg.options, msg.camera);
      const start = performance.now();
      const { x, y, w, h } = msg.tile;
      const words = t.stats_tile(x, y, w, h);
      const counts = counts4(t.last_counts());
      const ms = performance.now() - start;
      const buffer = words.buffer as ArrayBuffer;
      send({ type: "stats-tile", generation: msg.generation, tile: msg.tile, words: buffer, counts, ms }, [
        buffer,
      ]);
      return;
    }
    case "sweep-render": {
      // Speed vs error (labs/sweepRunner.ts): one setting, the whole (reduced) image, timed.
      const t = tracerFor(msg.sceneId, msg.options, msg.camera);
      const w = t.width();
      const h = t.height();
      const times: number[] = [];
      let pixels: Uint8Array | null = null;
      let counts: [number, number, number, number] = [0, 0, 0, 0];
      for (let run = 0; run < Math.max(1, msg.runs); run++) {
        const start = performance.now();
        pixels = t.render_tile(0, 0, w, h);
        times.push(performance.now() - start);
        counts = counts4(t.last_counts());
      }
      const rgba = (pixels as Uint8Array).buffer as ArrayBuffer;
      send({ type: "sweep-render", requestId: msg.requestId, rgba, counts, times }, [rgba]);
      return;
    }
  }
}

async function handle(msg: ToWorker): Promise<void> {
  await ready;
  if (broken !== null) {
    // The pool is replacing this worker; should anything still arrive, it fails without wasm.
    send(failureFor(msg, broken));
    return;
  }
  try {
    answer(msg);
  } catch (e) {
    if (!isTrap(e)) {
      send(failureFor(msg, errorText(e)));
      return;
    }
    // Discarded, never freed or called again: every call on it would throw, and so would free().
    tracer = null;
    broken = trapText(e);
    send({ type: "fatal", error: broken });
  }
}

// Messages are handled strictly in order (a tile must see the scene loaded before it).
let chain: Promise<void> = Promise.resolve();
self.onmessage = (ev: MessageEvent<ToWorker | InitWorker>) => {
  const msg = ev.data;
  if (msg.type === "init") {
    given?.(msg.build === build ? msg.module : null);
    given = null;
    return;
  }
  chain = chain.then(() => handle(msg)).catch((e) => send({ type: "fatal", error: errorText(e) }));
};
ready.then(
  () => send({ type: "ready", build }),
  (e) => send({ type: "fatal", error: `could not start the wasm tracer: ${errorText(e)}` }),
);
