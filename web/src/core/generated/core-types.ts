// Generated from the Rust types of wasm-core by src/core_types/: do not edit.
// Regenerate: cd wasm-core && RAYTREE_BLESS=1 cargo test --release --lib core_types

// Numbers

/** `[x, y, z]`: a point, a direction or an RGB colour. */
export type Vec3 = [number, number, number];

// Diagnostics (src/diagnostics.rs)

/**
 * One problem found in a scene or an option set. `path` is a JSON path such as
 * `objects[3].radius`; `line`/`column` are 1-based positions in the source text when known.
 */
export interface Diagnostic {
  path: string;
  message: string;
  line: number | null;
  column: number | null;
}

/** The outcome of validating a scene: the errors (if any, the scene was rejected) and warnings. */
export interface ValidationResult {
  ok: boolean;
  errors: Diagnostic[];
  warnings: Diagnostic[];
}

/**
 * The one shape of every error that crosses the wasm boundary: a failing call throws the JSON of
 * a `CoreError` (a scene that does not load: its report without `ok`; a bad option set, camera or
 * pixel: its errors, no warnings).
 */
export interface CoreError {
  errors: Diagnostic[];
  warnings: Diagnostic[];
}

// Options (src/options.rs) and camera (src/camera.rs)

/** How a secondary ray's origin is moved off the surface it leaves. */
export type OffsetMethod = "robust" | "fixed" | "none";

/**
 * Each term of the shading model can be switched off for teaching; a switched-off term casts
 * no rays (shadows off means every light counts as visible).
 */
export interface TermSwitches {
  emission: boolean;
  ambient: boolean;
  diffuse: boolean;
  specular: boolean;
  shadows: boolean;
  reflection: boolean;
  transmission: boolean;
}

/** `set_options`' argument: every field optional; an absent one keeps the scene's value. */
export interface TracerOptions {
  max_depth?: number;
  min_contribution?: number;
  epsilon?: number;
  offset?: OffsetMethod;
  terms?: Partial<TermSwitches>;
  max_rays_per_pixel?: number;
  max_rays_per_frame?: number;
}

/** The render settings a tree was traced with (and `scene_info().render`). */
export interface RenderSettings {
  max_depth: number;
  min_contribution: number;
  epsilon: number;
  offset: OffsetMethod;
  /** Rays a pixel may cast (docs/scene-format.md, `render`). */
  max_rays_per_pixel?: number;
  /** Rays a frame may cast, shared out evenly over its pixels. */
  max_rays_per_frame?: number;
}

/** A camera as written in the scene file (world coordinates, f64). */
export interface CameraSpec {
  eye: Vec3;
  target: Vec3;
  up: Vec3;
  fov_y_deg: number;
  width: number;
  height: number;
}

// scene_info() (src/session.rs)

/** A camera spec with the frame the tracer derives from it (the projection a view inverts). */
export interface CameraInfo {
  forward: Vec3;
  right: Vec3;
  up_ortho: Vec3;
  tan_half_fov_y: number;
  eye: Vec3;
  target: Vec3;
  up: Vec3;
  fov_y_deg: number;
  width: number;
  height: number;
}

export type ObjectType = "sphere" | "plane" | "triangle" | "mesh" | "box";

/** A scene object as `scene_info()` reports it (world coordinates): the fields of its kind only. */
export type ObjectInfo =
  | { type: "sphere"; material: string; thick: boolean; center: Vec3; radius: number }
  | { type: "plane"; material: string; thick: boolean; point: Vec3; normal: Vec3 }
  | { type: "triangle"; material: string; thick: boolean; vertices: Vec3[] }
  | {
      type: "mesh";
      material: string;
      thick: boolean;
      triangles: number;
      closed: boolean;
      bounds_min: Vec3;
      bounds_max: Vec3;
    }
  | {
      type: "box";
      material: string;
      thick: boolean;
      triangles: number;
      closed: boolean;
      bounds_min: Vec3;
      bounds_max: Vec3;
      vertices: Vec3[];
    };

export interface LightInfo {
  position: Vec3;
  color: Vec3;
}

/** `scene_info()` (docs/wasm-api.md): the scene as a view draws it, and the camera it projects with. */
export interface SceneInfo {
  /** The camera in use (an inspection camera after `set_camera`). */
  camera: CameraInfo;
  /** The scene file's own camera. */
  scene_camera: CameraSpec;
  lights: LightInfo[];
  objects: ObjectInfo[];
  /** The options in effect. */
  render: RenderSettings;
  terms: TermSwitches;
  background: Vec3;
  /** World bounds of the bounded geometry, the eye and the lights (planes are unbounded). */
  bounds_min: Vec3;
  bounds_max: Vec3;
  /** Spheres, planes and triangles after meshes and boxes are expanded. */
  primitives: number;
}

// The ray tree (src/tree.rs, docs/ray-tree.md)

export type RayKind = "primary" | "reflected" | "transmitted" | "shadow";

export type PruneReason =
  "max_depth" | "min_contribution" | "total_internal_reflection" | "light_behind_surface" | "ray_budget";

export interface Refraction {
  beta: number;
  cos_in: number;
  sin2_out: number;
  theta_in_deg: number;
  /** `null` under total internal reflection. */
  theta_out_deg: number | null;
  tir: boolean;
}

/** The closest intersection of a ray (for a shadow ray, its blocker). */
export interface Hit {
  t: number;
  point: Vec3;
  /** Unit normal facing the ray's start. */
  normal: Vec3;
  object: number;
  object_type: ObjectType;
  triangle: number | null;
  material: string;
  entering: boolean;
  n_in: number;
  n_out: number;
  refraction: Refraction | null;
  /** The ray found the surface it just left (see `self_hit.rs`): what a too-small offset causes. */
  self_hit: boolean;
}

/** Why the closest-hit search did not take a candidate. */
export type Rejected = "behind_origin" | "farther" | "beyond_light" | "too_close";

/**
 * Another surface a ray crosses, besides its closest hit: where, which object, and why the
 * closest-hit search did not return it.
 */
export interface Candidate {
  /** The ray parameter (distance along the unit direction; negative behind the origin). */
  t: number;
  point: Vec3;
  object: number;
  object_type: ObjectType;
  triangle: number | null;
  material: string;
  /** The ray crosses the surface from its front (outward) side there. */
  entering: boolean;
  rejected: Rejected;
}

/** The amounts that add up to a node's `color`. */
export interface Terms {
  emission: Vec3;
  ambient: Vec3;
  diffuse: Vec3;
  specular: Vec3;
  reflected: Vec3;
  transmitted: Vec3;
}

/** One ray of a pixel's tree (docs/ray-tree.md). */
export interface RayNode {
  kind: RayKind;
  depth: number;
  origin: Vec3;
  direction: Vec3 | null;
  surface_point: Vec3 | null;
  offset: Vec3 | null;
  offset_method: OffsetMethod | null;
  offset_length: number | null;
  weight: Vec3;
  hit: Hit | null;
  color: Vec3;
  terms: Terms | null;
  pruned: PruneReason | null;
  children: RayNode[];
  /**
   * Cast rays only: the other surfaces the ray crosses (in front of its origin and behind it),
   * sorted by `t`, at most 16; absent when not computed (a tree records at most 4,096).
   */
  candidates?: Candidate[];
  /** How many crossings `candidates` left out (the ones farthest from the origin). */
  candidates_left_off?: number;
  /** Shadow rays only: the light's index in the scene's `lights`. */
  light?: number;
  /** Shadow rays only: an object lies between the point and the light. */
  blocked?: boolean;
  /** Shadow rays only. */
  light_position?: Vec3;
  /** Shadow rays only: from the shadow ray's origin to the light. */
  light_distance?: number;
  /** Root only: the pixel, its rendered 8-bit value and the settings that produced the tree. */
  pixel?: [number, number];
  rgb8?: [number, number, number];
  settings?: RenderSettings;
  /**
   * The tree stopped recording at 20,000 nodes (the pixel is unaffected): on the root, the
   * tree is incomplete; on another node, some of its children were not recorded.
   */
  truncated?: boolean;
  /** Root only, on a truncated tree: the nodes traced but not recorded. */
  omitted?: number;
  /** Root only: the rays the pixel cast, every kind (pruned nodes are rays not cast). */
  rays_cast?: number;
  /**
   * Root only: the pixel's ray budget; once it is spent the rays still to come are pruned
   * `ray_budget`.
   */
  ray_budget?: number;
  /**
   * Root only: the pixel spent its budget (some ray was pruned `ray_budget`, whether or not
   * the tree had room to record it).
   */
  budget_spent?: boolean;
}

/** What `trace_pixel` returns: the primary ray's node, with the root-only fields present. */
export type RayTree = RayNode & Required<Pick<RayNode, "pixel" | "rgb8" | "settings">>;

// The wasm API (wasm/src/lib.rs, docs/wasm-api.md)

/**
 * The wasm module (wasm-core/wasm/src/lib.rs) as wasm-bindgen declares it, with the JSON each
 * string carries. Assigning the generated bindings to it (`const m: WasmModule = wasm`) makes
 * `tsc` check that the two agree.
 */
export interface WasmModule {
  /**
   * Checks a scene without loading it.
   * `scene_json`: the JSON of a scene file (docs/scene-format.md).
   * Returns the JSON of `ValidationResult`.
   */
  validate(scene_json: string): string;
  Tracer: WasmTracerClass;
}

export interface WasmTracerClass {
  /**
   * Loads a scene; an invalid one throws its errors and warnings.
   * `scene_json`: the JSON of a scene file (docs/scene-format.md).
   * Throws the JSON of a `CoreError` (a string).
   */
  new (scene_json: string): WasmTracer;
}

/** A `Tracer`: a loaded scene with its options and camera (one per web worker). */
export interface WasmTracer {
  /**
   * The scene's warnings.
   * Returns the JSON of `Diagnostic[]`.
   */
  warnings(): string;
  /** Of the current camera. */
  width(): number;
  /** Of the current camera. */
  height(): number;
  /**
   * Options on top of the scene's own `render` settings; an absent field keeps the scene's value.
   * `options_json`: the JSON of `TracerOptions`.
   * Throws the JSON of a `CoreError` (a string).
   */
  set_options(options_json: string): void;
  /**
   * An inspection camera (the scene's `camera` object).
   * `camera_json`: the JSON of `CameraSpec`.
   * Throws the JSON of a `CoreError` (a string).
   */
  set_camera(camera_json: string): void;
  /** Back to the scene's camera. */
  reset_camera(): void;
  /** RGBA8 of a tile (clipped to the image), w*h*4 bytes, row-major. */
  render_tile(x: number, y: number, w: number, h: number): Uint8Array;
  /** One byte per pixel of the tile: 1 where the pixel's ray tree has a self-intersection. */
  self_hit_mask(x: number, y: number, w: number, h: number): Uint8Array;
  /**
   * The statistics of every pixel of a tile (clipped to the image), 10 words a pixel,
   * row-major: rays cast (primary, reflected, transmitted, shadow), deepest depth, tree nodes,
   * pruned reasons (bits: max_depth, min_contribution, total_internal_reflection,
   * light_behind_surface, ray_budget), blocked shadow rays, self-intersections, and the
   * pixel's RGBA8 packed little-endian (docs/aov.md). `last_counts` then gives its rays.
   */
  stats_tile(x: number, y: number, w: number, h: number): Uint32Array;
  /**
   * `[primary, reflected, transmitted, shadow]` rays cast by the last `render_tile`, then the
   * number of its pixels that spent their ray budget.
   */
  last_counts(): Uint32Array;
  /**
   * The pixel's ray tree (docs/ray-tree.md), in world coordinates, at most 20,000 nodes and
   * 8 MB; a pixel outside the image throws.
   * Returns the JSON of `RayTree`.
   * Throws the JSON of a `CoreError` (a string).
   */
  trace_pixel(x: number, y: number): string;
  /**
   * What a view needs to draw the scene and project points as the tracer does.
   * Returns the JSON of `SceneInfo`.
   */
  scene_info(): string;
}

/** The calls that throw; each throws a string, the JSON of a `CoreError`. */
export type WasmThrowing = "Tracer" | "set_options" | "set_camera" | "trace_pixel";
