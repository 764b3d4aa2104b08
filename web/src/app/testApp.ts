// Test support (not used by the app): an App on fake tracer workers with a small scene and the
// TIR fixture tree, so panels can be tested against the real state and commands without wasm.
import type { RayTree, SceneInfo } from "../core/types";
import { emptyState, type UrlState } from "../lib/urlState";
import { FakeTracerWorker } from "../render/fakeWorker";
import tirTree from "../teach/fixtures/tir-tree.json";
import type { Lesson, LessonCatalog } from "../teach/lessons";
import { App } from "./app";

export const TEST_INFO: SceneInfo = {
  camera: {
    eye: [0, 0, 5],
    target: [0, 0, 0],
    up: [0, 1, 0],
    fov_y_deg: 45,
    width: 320,
    height: 240,
    forward: [0, 0, -1],
    right: [1, 0, 0],
    up_ortho: [0, 1, 0],
    tan_half_fov_y: Math.tan(Math.PI / 8),
  },
  lights: [{ position: [2, 3, 4], color: [1, 1, 1] }],
  scene_camera: { eye: [0, 0, 5], target: [0, 0, 0], up: [0, 1, 0], fov_y_deg: 45, width: 320, height: 240 },
  objects: [{ type: "sphere", center: [0, 0, 0], radius: 1, material: "glass", thick: true }],
  render: { max_depth: 5, min_contribution: 0.004, epsilon: 0.0001, offset: "robust" },
  terms: {
    emission: true,
    ambient: true,
    diffuse: true,
    specular: true,
    shadows: true,
    reflection: true,
    transmission: true,
  },
  background: [0, 0, 0],
  bounds_min: [-1, -1, -1],
  bounds_max: [1, 1, 1],
  primitives: 1,
};

/** The fixture tree, traced at (x, y) with the options' max_depth if they set one. */
export function testTree(x: number, y: number, options: string): RayTree {
  const t = structuredClone(tirTree) as unknown as RayTree;
  t.pixel = [x, y];
  const o = JSON.parse(options) as { max_depth?: number };
  if (o.max_depth !== undefined) t.settings = { ...t.settings, max_depth: o.max_depth };
  return t;
}

export const TEST_LESSON: Lesson = {
  id: "test",
  title: "A test lesson",
  summary: "one sphere",
  sceneJson: '{"scene": "test"}',
  markdown: null,
  meta: null,
  pixel: [230, 150],
};

export function testApp(
  view: Partial<UrlState> = {},
  search = "",
): { app: App; workers: FakeTracerWorker[] } {
  const workers: FakeTracerWorker[] = [];
  const catalog: LessonCatalog = { lessons: [TEST_LESSON], defaultId: "test", problems: [] };
  const app = new App({
    catalog,
    search,
    view: { ...emptyState(), workers: 2, ...view },
    urlProblems: [],
    makeWorker: () => {
      const w = new FakeTracerWorker({
        // a scene with a camera of its own size answers with that size (a scene edited smaller)
        info: (json) => {
          const cam = (JSON.parse(json) as { camera?: { width: number; height: number } }).camera;
          return JSON.stringify(cam ? { ...TEST_INFO, camera: { ...TEST_INFO.camera, ...cam } } : TEST_INFO);
        },
        tree: (x, y, options) => JSON.stringify(testTree(x, y, options)),
      });
      workers.push(w);
      return w;
    },
  });
  return { app, workers };
}

/** Waits until the fake workers have answered everything posted so far (and what that caused). */
export async function settle(rounds = 20): Promise<void> {
  for (let i = 0; i < rounds; i++) await new Promise((r) => setTimeout(r, 0));
}
