// Messages between the page and the tracer workers (worker.ts). A worker handles messages strictly in
// order and answers each with exactly one reply: its result, or the error variant `failureFor` builds,
// or, when the worker itself is broken (its wasm could not start, or trapped on this message), a
// `fatal`, after which the pool terminates and replaces it.
import type { WasmBuild } from "./simd";
import type { Tile } from "./tiles";

/**
 * The page's first message to a tracer worker (tracerWorker.ts), before any ToWorker: the wasm module
 * of `build` that the page compiled once for all its workers (wasmModule.ts), or null when it could
 * not, and the worker then fetches and compiles its build itself. A module of another build than the
 * worker's own is not used.
 */
export type InitWorker = { type: "init"; build: WasmBuild; module: WebAssembly.Module | null };

export type ToWorker =
  | { type: "load"; sceneId: number; sceneJson: string }
  | {
      type: "tile";
      generation: number;
      sceneId: number;
      options: string;
      /** A camera JSON for an inspection render, or null for the scene's own camera. */
      camera: string | null;
      tile: Tile;
    }
  | { type: "trace"; requestId: number; sceneId: number; options: string; x: number; y: number }
  | { type: "info"; requestId: number; sceneId: number; camera: string | null }
  /** Epsilon lab: the tile's self_hit_mask, sent back as a translucent RGBA layer ("mask-tile"). */
  | {
      type: "mask-tile";
      generation: number;
      sceneId: number;
      options: string;
      camera: string | null;
      tile: Tile;
    }
  /** Whole-image views: the tile's per-pixel statistics (stats_tile), sent back as "stats-tile". */
  | {
      type: "stats-tile";
      generation: number;
      sceneId: number;
      options: string;
      camera: string | null;
      tile: Tile;
    }
  /** Speed vs error: the whole image at `camera` (JSON), rendered `runs` times ("sweep-render"). */
  | {
      type: "sweep-render";
      requestId: number;
      sceneId: number;
      options: string;
      camera: string;
      runs: number;
    };

export type FromWorker =
  /** `build`: which wasm build the worker runs (web/src/simd.ts). */
  | { type: "ready"; build?: "simd" | "plain" }
  | { type: "loaded"; sceneId: number; info: string; warnings: string }
  | { type: "load-error"; sceneId: number; error: string }
  | {
      type: "tile";
      generation: number;
      tile: Tile;
      rgba: ArrayBuffer;
      counts: [number, number, number, number];
      ms: number;
    }
  | { type: "tile-error"; generation: number; tile: Tile; error: string }
  | { type: "trace"; requestId: number; tree: string }
  | { type: "info"; requestId: number; info: string }
  | { type: "request-error"; requestId: number; error: string }
  /** `rgba`: w*h*4 bytes, magenta where the pixel's tree has a self-intersection; `count` such pixels. */
  | { type: "mask-tile"; generation: number; tile: Tile; rgba: ArrayBuffer; count: number; ms: number }
  | { type: "mask-error"; generation: number; tile: Tile; error: string }
  /**
   * `words`: a Uint32Array's buffer, STATS_WORDS words per pixel of the tile (views/stats.ts: the
   * core's statistics, then the pixel's RGBA8); `counts` its rays by kind.
   */
  | {
      type: "stats-tile";
      generation: number;
      tile: Tile;
      words: ArrayBuffer;
      counts: [number, number, number, number];
      ms: number;
    }
  | { type: "stats-error"; generation: number; tile: Tile; error: string }
  /** The last run's RGBA8 pixels, its ray counts, and every run's time in ms. */
  | {
      type: "sweep-render";
      requestId: number;
      rgba: ArrayBuffer;
      counts: [number, number, number, number];
      times: number[];
    }
  /** This worker cannot go on: sent before "ready" (no wasm) or instead of the reply to a message that trapped. */
  | { type: "fatal"; error: string };

/** The part of a Worker the pool uses (so tests can substitute fakes). */
export interface WorkerLike {
  postMessage(message: ToWorker, transfer?: Transferable[]): void;
  onmessage: ((ev: MessageEvent<FromWorker>) => void) | null;
  onerror: ((ev: ErrorEvent) => void) | null;
  terminate(): void;
}

/** The error reply to `msg`; `error` is the core's error text (a JSON string), passed on untouched. */
export function failureFor(msg: ToWorker, error: string): FromWorker {
  switch (msg.type) {
    case "load":
      return { type: "load-error", sceneId: msg.sceneId, error };
    case "tile":
      return { type: "tile-error", generation: msg.generation, tile: msg.tile, error };
    case "mask-tile":
      return { type: "mask-error", generation: msg.generation, tile: msg.tile, error };
    case "stats-tile":
      return { type: "stats-error", generation: msg.generation, tile: msg.tile, error };
    case "trace":
    case "info":
    case "sweep-render":
      return { type: "request-error", requestId: msg.requestId, error };
  }
}

/**
 * Whether a throw from a wasm call is a trap rather than an error the core reports. The core throws
 * only strings (its CoreError JSON); a trap is a WebAssembly.RuntimeError (`unreachable` after a
 * panic or a failed allocation, out-of-bounds access), a RangeError (stack overflow, memory that
 * cannot grow) or the bindings' refusal to use a Tracer a trap left borrowed.
 */
export function isTrap(e: unknown): boolean {
  if (typeof e === "string") return false;
  if (typeof WebAssembly === "object" && e instanceof WebAssembly.RuntimeError) return true;
  if (e instanceof RangeError) return true;
  return e instanceof Error && /recursive use of an object|null pointer passed to rust/i.test(e.message);
}

/** The text a broken worker reports for trap `e`. */
export function trapText(e: unknown): string {
  const name = e instanceof Error ? e.name : "";
  return `the wasm tracer trapped (${name && name !== "Error" ? `${name}: ` : ""}${e instanceof Error ? e.message : String(e)})`;
}

/**
 * The largest ray tree, in JSON characters, a worker sends to the page (about 5,000 rays; the
 * heaviest lesson pixel's tree is under 100 KB). Past it the page would spend seconds parsing the
 * tree and drawing its panel: a pixel of a scene whose rays do not decay can fill the core's ray
 * budget with a tree of 150 MB.
 */
export const MAX_TREE_JSON_CHARS = 8 * 1024 * 1024;

/** Why tree JSON `tree` is not sent to the page, or null when it may be. */
export function treeSizeProblem(tree: string, limit = MAX_TREE_JSON_CHARS): string | null {
  if (tree.length <= limit) return null;
  let rays = 0;
  for (let i = tree.indexOf('"kind":'); i >= 0; i = tree.indexOf('"kind":', i + 7)) rays++;
  const mb = (n: number) => `${Math.round(n / 1e5) / 10} MB`;
  return (
    `this pixel's ray tree is too large to show (${rays.toLocaleString("en")} rays, ${mb(tree.length)} of JSON; ` +
    `the page shows up to ${mb(limit)}): lower max_depth or raise min_contribution`
  );
}
