// The data that crosses the wasm boundary. Every type is generated from the core's Rust types
// (core/generated/core-types.ts: `cd wasm-core && RAYTREE_BLESS=1 cargo test --release --lib core_types`
// regenerates it; a test fails when it is stale). Only what the UI adds is written here.

export type {
  CameraInfo,
  CameraSpec,
  Candidate,
  CoreError,
  Diagnostic,
  Hit,
  LightInfo,
  ObjectInfo,
  ObjectType,
  OffsetMethod,
  PruneReason,
  RayKind,
  RayNode,
  RayTree,
  Refraction,
  Rejected,
  RenderSettings,
  SceneInfo,
  TermSwitches,
  Terms,
  TracerOptions,
  ValidationResult,
  Vec3,
  WasmModule,
  WasmTracer,
} from "./generated/core-types";

import type { TermSwitches } from "./generated/core-types";

/** The term switches in the order the settings panel lists them. */
export const TERM_NAMES = [
  "emission",
  "ambient",
  "diffuse",
  "specular",
  "shadows",
  "reflection",
  "transmission",
] as const satisfies readonly (keyof TermSwitches)[];
export type TermName = (typeof TERM_NAMES)[number];

/** Fails to compile when the core gains a term switch that TERM_NAMES does not list. */
type MissingTerm = Exclude<keyof TermSwitches, TermName>;
const everyTermListed: [MissingTerm] extends [never] ? true : MissingTerm = true;
void everyTermListed;
