import { describe, expect, it } from "vitest";
import type { CameraSpec, Vec3 } from "../core/types";
import { madd } from "../lib/vec";
import {
  cameraFrame,
  clipNear,
  clipRect,
  imagePlaneCorners,
  orbitCamera,
  orbitOf,
  pixelOf,
  pixelRayDirection,
  project,
  projectSegment,
  rayDirection,
} from "./camera";

// Eye at the origin looking down −z, 90° vertical field of view (tan = 1), 200 × 100 pixels.
const simple: CameraSpec = {
  eye: [0, 0, 0],
  target: [0, 0, -1],
  up: [0, 1, 0],
  fov_y_deg: 90,
  width: 200,
  height: 100,
};

describe("cameraFrame", () => {
  it("derives the frame like the core (right = forward × up)", () => {
    const c = cameraFrame(simple);
    expect(c.forward).toEqual([0, 0, -1]);
    expect(c.right[0]).toBeCloseTo(1, 12);
    expect(c.right[1]).toBeCloseTo(0, 12);
    expect(c.right[2]).toBeCloseTo(0, 12);
    expect(c.up_ortho[1]).toBeCloseTo(1, 12);
    expect(c.tan_half_fov_y).toBeCloseTo(1, 12);
  });
});

describe("project", () => {
  const cam = cameraFrame(simple);
  it("maps hand-computed points to pixels", () => {
    const cases: [Vec3, number, number][] = [
      [[0, 0, -5], 100, 50], // on the axis: the image centre
      [[2, 0, -2], 150, 50], // px/(pz·tan·aspect) = 2/(2·1·2) = 0.5 → (0.5+1)·100
      [[0, 1, -2], 100, 25], // py/(pz·tan) = 0.5 → (1−0.5)·50
      [[-4, -2, -4], 50, 75],
      [[4, 1, -1], 300, 0], // off the image to the right, on its top edge
    ];
    for (const [p, x, y] of cases) {
      const q = project(cam, p);
      expect(q.x).toBeCloseTo(x, 9);
      expect(q.y).toBeCloseTo(y, 9);
    }
    expect(project(cam, [0, 0, -5]).depth).toBeCloseTo(5, 12);
    expect(project(cam, [0, 0, 3]).depth).toBeCloseTo(-3, 12);
  });

  it("reports the pixel containing a point, or null off-image / behind the eye", () => {
    expect(pixelOf(cam, [0, 0, -5])).toEqual([100, 50]);
    expect(pixelOf(cam, [-4.2, -2.2, -4])).toEqual([47, 77]); // (−4.2/8+1)·100 = 47.5, (1+2.2/4)·50 = 77.5
    expect(pixelOf(cam, [4, 1, -1])).toBeNull();
    expect(pixelOf(cam, [0, 0, 5])).toBeNull();
  });

  it("inverts the camera-ray formula for an arbitrary camera (round trip)", () => {
    const spec: CameraSpec = {
      eye: [0.3, 1.6, 6.5],
      target: [-0.2, 0.4, 0.1],
      up: [0.1, 1, 0],
      fov_y_deg: 47,
      width: 320,
      height: 240,
    };
    const c = cameraFrame(spec);
    for (const [x, y] of [
      [0, 0],
      [319, 239],
      [160, 120],
      [17, 203],
      [301, 5],
    ] as [number, number][]) {
      const d = pixelRayDirection(c, x, y);
      for (const t of [0.5, 3, 40]) {
        const q = project(c, madd(c.eye, d, t));
        expect(q.x).toBeCloseTo(x + 0.5, 6);
        expect(q.y).toBeCloseTo(y + 0.5, 6);
        expect(q.depth).toBeGreaterThan(0);
      }
      expect(pixelOf(c, madd(c.eye, d, 2))).toEqual([x, y]);
    }
    // and the other way: a continuous coordinate → ray → projection
    const d = rayDirection(c, 12.25, 99.75);
    const q = project(c, madd(c.eye, d, 7));
    expect(q.x).toBeCloseTo(12.25, 6);
    expect(q.y).toBeCloseTo(99.75, 6);
  });

  it("puts the image-plane corners on the image corners", () => {
    const c = cameraFrame({ ...simple, eye: [1, 2, 3], target: [0, 0, 0] });
    const corners = imagePlaneCorners(c, 2).map((p) => project(c, p));
    const want = [
      [0, 0],
      [200, 0],
      [200, 100],
      [0, 100],
    ];
    corners.forEach((q, i) => {
      expect(q.x).toBeCloseTo(want[i]?.[0] ?? Number.NaN, 6);
      expect(q.y).toBeCloseTo(want[i]?.[1] ?? Number.NaN, 6);
    });
  });
});

describe("clipping", () => {
  const cam = cameraFrame(simple);
  it("clips a segment crossing the eye plane to the near plane", () => {
    const r = clipNear(cam, [0, 0, 1], [0, 0, -3], 0.5);
    expect(r).not.toBeNull();
    expect(r?.[0][2]).toBeCloseTo(-0.5, 12);
    expect(r?.[1]).toEqual([0, 0, -3]);
    expect(clipNear(cam, [0, 0, 1], [0, 0, 2], 0.5)).toBeNull();
  });

  it("clips 2D segments to a rectangle", () => {
    const rect = { x0: 0, y0: 0, x1: 10, y1: 10 };
    expect(clipRect({ x: -5, y: 5 }, { x: 15, y: 5 }, rect)).toEqual([
      { x: 0, y: 5 },
      { x: 10, y: 5 },
    ]);
    expect(clipRect({ x: -5, y: -5 }, { x: -1, y: 20 }, rect)).toBeNull();
    expect(clipRect({ x: 2, y: 2 }, { x: 3, y: 4 }, rect)).toEqual([
      { x: 2, y: 2 },
      { x: 3, y: 4 },
    ]);
  });

  it("runs a far segment to the edge of the view", () => {
    const s = projectSegment(cam, [0, 0, -1], [1000, 0, -1]);
    expect(s).not.toBeNull();
    expect(s?.[0].x).toBeCloseTo(100, 9);
    // the line y = 50 going right: ends on the right edge
    expect(s?.[1].x).toBeCloseTo(200, 9);
    expect(s?.[1].y).toBeCloseTo(50, 9);
  });
});

describe("orbit camera", () => {
  it("round-trips yaw, pitch and distance", () => {
    const target: Vec3 = [0.5, 0.2, -1];
    const spec = orbitCamera(target, 35, 20, 7, 40, 100, 100);
    const o = orbitOf(spec.eye, target);
    expect(o.yaw).toBeCloseTo(35, 9);
    expect(o.pitch).toBeCloseTo(20, 9);
    expect(o.distance).toBeCloseTo(7, 9);
    // The target projects to the image centre.
    const q = project(cameraFrame(spec), target);
    expect(q.x).toBeCloseTo(50, 9);
    expect(q.y).toBeCloseTo(50, 9);
  });
});
