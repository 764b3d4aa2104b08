#!/usr/bin/env node
// The Stanford bunny (npm package `bunny`: 1,839 vertices, 3,674 triangles) as a Ray Tree Lab scene:
// scaled to 2 units tall, standing on a reflective floor, between a glass sphere and a mirror sphere,
// so reflection and refraction are both on. Deterministic; bench/bunny.json is its output.
// Usage: node scripts/bunny-scene.mjs [OUT.json]   (default: print to stdout)
import { writeFileSync } from "node:fs";
import { createRequire } from "node:module";

const require = createRequire(import.meta.url);

export function bunnyScene() {
  const { positions, cells } = require("bunny");
  const lo = [Infinity, Infinity, Infinity];
  const hi = [-Infinity, -Infinity, -Infinity];
  for (const p of positions)
    for (let i = 0; i < 3; i++) {
      lo[i] = Math.min(lo[i], p[i]);
      hi[i] = Math.max(hi[i], p[i]);
    }
  const height = 2;
  const s = height / (hi[1] - lo[1]);
  const cx = (lo[0] + hi[0]) / 2;
  const cz = (lo[2] + hi[2]) / 2;
  const r5 = (v) => Math.round(v * 1e5) / 1e5;
  // on the floor (y = -1), centred at the origin
  const pos = positions.map((p) => [r5((p[0] - cx) * s), r5((p[1] - lo[1]) * s - 1), r5((p[2] - cz) * s)]);
  return {
    camera: { eye: [0, 1.4, 5.2], target: [0, 0, 0], up: [0, 1, 0], fov_y_deg: 45, width: 512, height: 512 },
    background: [0.08, 0.1, 0.18],
    ambient: [0.15, 0.15, 0.15],
    lights: [
      { position: [-6, 9, 7], color: [0.75, 0.72, 0.65] },
      { position: [7, 5, 3], color: [0.35, 0.38, 0.45] },
    ],
    materials: {
      clay: { ambient: [0.6, 0.45, 0.35], diffuse: [0.75, 0.55, 0.42], specular: 0.1, shininess: 30 },
      glass: { specular: 0.1, shininess: 120, transmission: 0.85, ior: 1.5 },
      mirror: { ambient: 0.05, diffuse: 0.1, specular: 0.8, shininess: 200 },
      floor: { ambient: [0.5, 0.45, 0.4], diffuse: [0.6, 0.55, 0.5], specular: 0.2, shininess: 20 },
    },
    objects: [
      { type: "plane", point: [0, -1, 0], normal: [0, 1, 0], material: "floor" },
      { type: "mesh", positions: pos, triangles: cells, material: "clay" },
      { type: "sphere", center: [1.55, -0.35, 1.1], radius: 0.65, material: "glass" },
      { type: "sphere", center: [-1.7, -0.3, -0.6], radius: 0.7, material: "mirror" },
    ],
    render: { max_depth: 5, min_contribution: 0.004, epsilon: 0.0001 },
  };
}

if (import.meta.url === `file://${process.argv[1]}`) {
  const text = `${JSON.stringify(bunnyScene())}\n`;
  if (process.argv[2]) writeFileSync(process.argv[2], text);
  else process.stdout.write(text);
}
