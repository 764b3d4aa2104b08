// The material coefficients of the scene in use, read from its scene file, for the stepper's
// shading steps. The tree records what each term added up to, not the coefficients it was made
// from (k_d, k_s, k_t, the shininess n); those are inputs, written in the scene file the editor
// shows, so they are read from there and shown as written — nothing is computed from them.

import type { Vec3 } from "../core/types";

export interface MaterialCoefficients {
  ambient: Vec3;
  diffuse: Vec3;
  specular: Vec3;
  transmission: Vec3;
  /** The Phong exponent n (the scene format's default is 32). */
  shininess: number;
  ior: number;
}

export interface SceneCoefficients {
  materials: Record<string, MaterialCoefficients>;
  /** The scene's ambient light I_a. */
  ambient: Vec3;
}

/** A colour as the scene format writes it: a number (grey) or [r, g, b]; absent is 0. */
function colourOf(v: unknown): Vec3 {
  if (typeof v === "number" && Number.isFinite(v)) return [v, v, v];
  if (Array.isArray(v) && v.length === 3 && v.every((x) => typeof x === "number"))
    return [v[0] as number, v[1] as number, v[2] as number];
  return [0, 0, 0];
}

/** The scene text's materials and ambient light; null when the text is not a scene object. */
export function sceneCoefficients(sceneJson: string): SceneCoefficients | null {
  let scene: unknown;
  try {
    scene = JSON.parse(sceneJson);
  } catch {
    return null;
  }
  if (!scene || typeof scene !== "object") return null;
  const s = scene as { materials?: unknown; ambient?: unknown };
  const materials: Record<string, MaterialCoefficients> = {};
  if (s.materials && typeof s.materials === "object") {
    for (const [name, m] of Object.entries(s.materials as Record<string, unknown>)) {
      const o = (m && typeof m === "object" ? m : {}) as Record<string, unknown>;
      materials[name] = {
        ambient: colourOf(o.ambient),
        diffuse: colourOf(o.diffuse),
        specular: colourOf(o.specular),
        transmission: colourOf(o.transmission),
        shininess: typeof o.shininess === "number" ? o.shininess : 32,
        ior: typeof o.ior === "number" ? o.ior : 1,
      };
    }
  }
  return { materials, ambient: colourOf(s.ambient) };
}
