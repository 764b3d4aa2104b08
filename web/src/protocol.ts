// Messages between the page and the tracer workers (web/src/worker.ts).
import type { Tile } from "./tiles";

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
  | { type: "info"; requestId: number; sceneId: number; camera: string | null };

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
  | { type: "fatal"; error: string };

/** The part of a Worker the pool uses (so tests can substitute fakes). */
export interface WorkerLike {
  postMessage(message: ToWorker, transfer?: Transferable[]): void;
  onmessage: ((ev: MessageEvent<FromWorker>) => void) | null;
  onerror: ((ev: ErrorEvent) => void) | null;
  terminate(): void;
}
