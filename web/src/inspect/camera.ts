// The pinhole camera model of docs/wasm-api.md, and its inverse: projecting world points to pixels.
// Pixel coordinates are continuous: pixel (x, y) covers [x, x+1) × [y, y+1), its centre is (x+.5, y+.5).
import type { CameraInfo, CameraSpec, Vec3 } from "../core/types";
import { cross, dot, madd, normalize, sub } from "../lib/vec";

export interface Projected {
  x: number;
  y: number;
  /** Distance in front of the eye along `forward` (≤ 0: behind the eye, not drawable). */
  depth: number;
}

export interface Point2 {
  x: number;
  y: number;
}

/** The camera frame derived exactly as the core does it (forward, right = forward × up, up_ortho). */
export function cameraFrame(spec: CameraSpec): CameraInfo {
  const forward = normalize(sub(spec.target, spec.eye));
  const right = normalize(cross(forward, spec.up));
  const up_ortho = cross(right, forward);
  const tan_half_fov_y = Math.tan((spec.fov_y_deg * Math.PI) / 360);
  return { ...spec, forward, right, up_ortho, tan_half_fov_y };
}

/** Direction (unit) of the camera ray through continuous pixel coordinates (px, py). */
export function rayDirection(cam: CameraInfo, px: number, py: number): Vec3 {
  const w = cam.width;
  const h = cam.height;
  const sx = ((2 * px) / w - 1) * cam.tan_half_fov_y * (w / h);
  const sy = (1 - (2 * py) / h) * cam.tan_half_fov_y;
  let d: Vec3 = [cam.forward[0], cam.forward[1], cam.forward[2]];
  d = madd(d, cam.right, sx);
  d = madd(d, cam.up_ortho, sy);
  return normalize(d);
}

/** Direction of the primary ray of integer pixel (x, y), as the tracer casts it. */
export function pixelRayDirection(cam: CameraInfo, x: number, y: number): Vec3 {
  return rayDirection(cam, x + 0.5, y + 0.5);
}

/** Projects a world point to continuous pixel coordinates. */
export function project(cam: CameraInfo, p: Vec3): Projected {
  const rel = sub(p, cam.eye);
  const pz = dot(rel, cam.forward);
  const px = dot(rel, cam.right);
  const py = dot(rel, cam.up_ortho);
  const w = cam.width;
  const h = cam.height;
  const aspect = w / h;
  return {
    x: (px / (pz * cam.tan_half_fov_y * aspect) + 1) * (w / 2),
    y: (1 - py / (pz * cam.tan_half_fov_y)) * (h / 2),
    depth: pz,
  };
}

/** The integer pixel that contains the projection of p, or null when p is behind the eye or off the image. */
export function pixelOf(cam: CameraInfo, p: Vec3): [number, number] | null {
  const q = project(cam, p);
  if (!(q.depth > 0)) return null;
  const x = Math.floor(q.x);
  const y = Math.floor(q.y);
  if (x < 0 || y < 0 || x >= cam.width || y >= cam.height) return null;
  return [x, y];
}

/** Clips the 3D segment a→b to the half-space in front of the eye (depth ≥ near). */
export function clipNear(cam: CameraInfo, a: Vec3, b: Vec3, near: number): [Vec3, Vec3] | null {
  const da = dot(sub(a, cam.eye), cam.forward);
  const db = dot(sub(b, cam.eye), cam.forward);
  if (da < near && db < near) return null;
  if (da >= near && db >= near) return [a, b];
  const t = (near - da) / (db - da);
  const m = madd(a, sub(b, a), t);
  return da < near ? [m, b] : [a, m];
}

/** Liang–Barsky clipping of a 2D segment to the rectangle [x0, x1] × [y0, y1]. */
export function clipRect(
  p: Point2,
  q: Point2,
  rect: { x0: number; y0: number; x1: number; y1: number },
): [Point2, Point2] | null {
  const dx = q.x - p.x;
  const dy = q.y - p.y;
  let t0 = 0;
  let t1 = 1;
  const checks: [number, number][] = [
    [-dx, p.x - rect.x0],
    [dx, rect.x1 - p.x],
    [-dy, p.y - rect.y0],
    [dy, rect.y1 - p.y],
  ];
  for (const [pk, qk] of checks) {
    if (pk === 0) {
      if (qk < 0) return null;
      continue;
    }
    const r = qk / pk;
    if (pk < 0) {
      if (r > t1) return null;
      if (r > t0) t0 = r;
    } else {
      if (r < t0) return null;
      if (r < t1) t1 = r;
    }
  }
  return [
    { x: p.x + t0 * dx, y: p.y + t0 * dy },
    { x: p.x + t1 * dx, y: p.y + t1 * dy },
  ];
}

/**
 * Projects the world segment a→b into the view, clipped to the near plane and to the image
 * rectangle (grown by `margin` pixels). Null when nothing of it is visible.
 */
export function projectSegment(cam: CameraInfo, a: Vec3, b: Vec3, margin = 0): [Point2, Point2] | null {
  const near = 1e-3 * Math.max(1e-6, distanceScale(cam));
  const c = clipNear(cam, a, b, near);
  if (!c) return null;
  const pa = project(cam, c[0]);
  const pb = project(cam, c[1]);
  return clipRect(pa, pb, { x0: -margin, y0: -margin, x1: cam.width + margin, y1: cam.height + margin });
}

function distanceScale(cam: CameraInfo): number {
  const d = sub(cam.target, cam.eye);
  return Math.sqrt(dot(d, d));
}

/** A camera orbiting `target` at `distance`: yaw about world +y, pitch above the horizon, in degrees. */
export function orbitCamera(
  target: Vec3,
  yawDeg: number,
  pitchDeg: number,
  distance: number,
  fovYDeg: number,
  width: number,
  height: number,
): CameraSpec {
  const yaw = (yawDeg * Math.PI) / 180;
  const pitch = (pitchDeg * Math.PI) / 180;
  const eye: Vec3 = [
    target[0] + distance * Math.cos(pitch) * Math.sin(yaw),
    target[1] + distance * Math.sin(pitch),
    target[2] + distance * Math.cos(pitch) * Math.cos(yaw),
  ];
  return { eye, target: [...target], up: [0, 1, 0], fov_y_deg: fovYDeg, width, height };
}

/** The yaw, pitch (degrees) and distance of `eye` seen from `target` (the inverse of orbitCamera). */
export function orbitOf(eye: Vec3, target: Vec3): { yaw: number; pitch: number; distance: number } {
  const d = sub(eye, target);
  const distance = Math.sqrt(dot(d, d));
  const pitch = distance > 0 ? Math.asin(Math.max(-1, Math.min(1, d[1] / distance))) : 0;
  const yaw = Math.atan2(d[0], d[2]);
  return { yaw: (yaw * 180) / Math.PI, pitch: (pitch * 180) / Math.PI, distance };
}

/** The four corners of the camera's image plane at distance `dist` in front of its eye (TL, TR, BR, BL). */
export function imagePlaneCorners(cam: CameraInfo, dist = 1): Vec3[] {
  const tx = cam.tan_half_fov_y * (cam.width / cam.height) * dist;
  const ty = cam.tan_half_fov_y * dist;
  const c = madd(cam.eye, cam.forward, dist);
  const corner = (sx: number, sy: number): Vec3 => madd(madd(c, cam.right, sx * tx), cam.up_ortho, sy * ty);
  return [corner(-1, 1), corner(1, 1), corner(1, -1), corner(-1, -1)];
}
