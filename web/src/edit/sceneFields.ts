// The scene format's field names (docs/scene-format.md), for the editor's completion. Where the core's
// generated types describe a part of the file (the camera, the render block, the term switches, the
// object kinds) the list is typed against them, so tsc fails when the core adds or drops a field; the
// rest is listed here, and sceneFields.test.ts fails when a name is missing from the format's doc or
// from the core's own field lists (wasm-core/src/scene/parse.rs, objects/*.rs, src/options.rs).
import type { CameraSpec, ObjectType, OffsetMethod, RenderSettings, TermSwitches } from "../core/types";

/** A field: its name and a one-line reminder of its type and meaning (shown beside the completion). */
export interface FieldDoc {
  name: string;
  detail: string;
}

const list = (o: Record<string, string>): FieldDoc[] =>
  Object.entries(o).map(([name, detail]) => ({ name, detail }));

export const TOP_FIELDS = list({
  camera: "object: the pinhole camera (required)",
  background: "colour: what a ray that hits nothing returns",
  ambient: "colour: the global ambient light I_a",
  lights: "array of point lights",
  materials: "object: name → material",
  objects: "array of objects (required)",
  render: "object: stopping conditions and the ray offset",
});

export const CAMERA_FIELDS = list({
  eye: "vec3: the centre of projection",
  target: "vec3: a point the camera looks at",
  up: "vec3: roughly up",
  fov_y_deg: "number: vertical field of view, degrees (0.01 … 179)",
  width: "integer: image width in pixels (1 … 4096)",
  height: "integer: image height in pixels (1 … 4096)",
} satisfies Record<keyof CameraSpec, string>);

export const LIGHT_FIELDS = list({
  position: "vec3: the point light's position",
  color: "colour: its intensity I_i",
});

export const MATERIAL_FIELDS = list({
  emission: "colour: I_e, light the surface gives off",
  ambient: "colour: k_a, multiplies the scene's ambient",
  diffuse: "colour: k_d, Lambertian reflection",
  specular: "colour: k_s, the highlight and the reflected ray's weight",
  transmission: "colour: k_t, the transmitted ray's weight",
  shininess: "number: the Phong exponent n (0 … 100000)",
  ior: "number: index of refraction of the inside (0.01 … 100)",
});

export const RENDER_FIELDS = list({
  max_depth: "integer: deepest ray cast, primary = 0 (0 … 64)",
  min_contribution: "number: a child below this weight is not cast (0 … 1)",
  epsilon: "number: the fixed offset, scene units",
  offset: 'string: "robust", "fixed" or "none"',
  terms: "object: switch shading terms off",
  max_rays_per_pixel: "integer: the pixel's ray budget",
  max_rays_per_frame: "integer: the frame's ray budget",
} satisfies Record<keyof RenderSettings | "terms", string>);

export const TERM_FIELDS = list({
  emission: "boolean",
  ambient: "boolean",
  diffuse: "boolean",
  specular: "boolean",
  shadows: "boolean: false treats every light as visible",
  reflection: "boolean",
  transmission: "boolean",
} satisfies Record<keyof TermSwitches, string>);

/** Every object's shared fields. */
const OBJECT_HEAD = { type: "string: the object's kind", material: "string: a name in materials" };

/** The fields of each object kind (its `type`). */
export const OBJECT_FIELDS: Record<ObjectType, FieldDoc[]> = {
  sphere: list({ ...OBJECT_HEAD, center: "vec3", radius: "number > 0" }),
  plane: list({ ...OBJECT_HEAD, point: "vec3: a point on the plane", normal: "vec3: its front (non-zero)" }),
  triangle: list({ ...OBJECT_HEAD, vertices: "[[x,y,z],[x,y,z],[x,y,z]], counter-clockwise from the front" }),
  mesh: list({
    ...OBJECT_HEAD,
    positions: "array of vec3",
    triangles: "array of [i, j, k] indices into positions",
  }),
  box: list({ ...OBJECT_HEAD, min: "vec3: the low corner", max: "vec3: the high corner" }),
};

/** The object kinds (the values of an object's `type`). */
export const OBJECT_TYPES = Object.keys(OBJECT_FIELDS) as ObjectType[];

/** The values of `render.offset`. */
export const OFFSET_METHODS: OffsetMethod[] = (["robust", "fixed", "none"] satisfies OffsetMethod[]).slice();

/** An object of some kind's fields; for an object whose `type` is unknown yet, every kind's. */
export function objectFields(type: string | null): FieldDoc[] {
  const own = type && type in OBJECT_FIELDS ? OBJECT_FIELDS[type as ObjectType] : null;
  if (own) return own;
  const seen = new Map<string, FieldDoc>();
  for (const fields of Object.values(OBJECT_FIELDS)) for (const f of fields) seen.set(f.name, f);
  return [...seen.values()];
}
