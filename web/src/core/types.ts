// Types of the data that crosses the wasm boundary (docs/wasm-api.md, docs/ray-tree.md).

export type Vec3 = [number, number, number];

export interface Diagnostic {
  path: string;
  message: string;
  line: number | null;
  column: number | null;
}

export interface ValidationResult {
  ok: boolean;
  errors: Diagnostic[];
  warnings: Diagnostic[];
}

export interface CameraSpec {
  eye: Vec3;
  target: Vec3;
  up: Vec3;
  fov_y_deg: number;
  width: number;
  height: number;
}

/** The camera block of scene_info(): the spec plus the frame the tracer derives from it. */
export interface CameraInfo extends CameraSpec {
  forward: Vec3;
  right: Vec3;
  up_ortho: Vec3;
  tan_half_fov_y: number;
}

export type ObjectInfo =
  | { type: "sphere"; center: Vec3; radius: number; material: string }
  | { type: "plane"; point: Vec3; normal: Vec3; material: string }
  | {
      type: "mesh";
      triangles: number;
      bounds_min: Vec3;
      bounds_max: Vec3;
      closed: boolean;
      material: string;
    };

export type OffsetMethod = "robust" | "fixed" | "none";

export interface RenderSettings {
  max_depth: number;
  min_contribution: number;
  epsilon: number;
  offset: OffsetMethod;
}

export interface SceneInfo {
  camera: CameraInfo;
  lights: { position: Vec3; color: Vec3 }[];
  objects: ObjectInfo[];
  render: RenderSettings;
  /** The scene's own camera (scene_info's `camera` is the current one, e.g. an inspection camera). */
  scene_camera?: CameraSpec;
  terms?: TermSwitches;
  background?: Vec3;
  bounds_min: Vec3;
  bounds_max: Vec3;
}

export const TERM_NAMES = [
  "emission",
  "ambient",
  "diffuse",
  "specular",
  "shadows",
  "reflection",
  "transmission",
] as const;
export type TermName = (typeof TERM_NAMES)[number];
export type TermSwitches = Record<TermName, boolean>;

export interface TracerOptions {
  max_depth?: number;
  min_contribution?: number;
  epsilon?: number;
  offset?: OffsetMethod;
  terms?: Partial<TermSwitches>;
}

export type RayKind = "primary" | "reflected" | "transmitted" | "shadow";
export type PruneReason =
  "max_depth" | "min_contribution" | "total_internal_reflection" | "light_behind_surface";

export interface Refraction {
  beta: number;
  cos_in: number;
  sin2_out: number;
  theta_in_deg: number;
  theta_out_deg: number | null;
  tir: boolean;
}

export interface Hit {
  t: number;
  point: Vec3;
  normal: Vec3;
  object: number;
  object_type: string;
  triangle: number | null;
  material: string;
  entering: boolean;
  n_in: number;
  n_out: number;
  refraction: Refraction | null;
  /** A secondary ray re-found the surface it left (docs/ray-tree.md): a self-intersection. */
  self_hit?: boolean;
}

export interface Terms {
  emission: Vec3;
  ambient: Vec3;
  diffuse: Vec3;
  specular: Vec3;
  reflected: Vec3;
  transmitted: Vec3;
}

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
  // shadow rays only
  light?: number;
  blocked?: boolean;
  light_position?: Vec3;
  light_distance?: number;
}

export interface RayTree extends RayNode {
  pixel: [number, number];
  rgb8: Vec3;
  settings: RenderSettings;
}
