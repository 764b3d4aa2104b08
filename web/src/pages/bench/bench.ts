// The performance bench page (web/bench.html): renders a scene with the app's own worker pool and
// tile plan, N workers, the plain or the SIMD wasm build, and reports ms and rays per frame.
// scripts/bench-perf.mjs and scripts/bench-lessons.mjs drive it through window.rayTreeBench.run();
// nothing here is app code.
import classroomScene from "../../../../lessons/classroom/scene.json?raw";
import { RenderPool, type RenderStats } from "../../render/pool";
import { balancedTiles } from "../../render/schedule";
import { simdPreference, type WasmBuild, workerName } from "../../render/simd";
import { tracerWorker } from "../../render/tracerWorker";

export interface BenchRequest {
  /** The scene JSON text (default: the default lesson). */
  sceneJson?: string;
  workers?: number;
  /** Timed frames after the warm-up frames. */
  runs?: number;
  warmup?: number;
  simd?: "auto" | WasmBuild;
  /** Also return the last frame as a PNG data URL. */
  image?: boolean;
  /** Tiles each worker holds at once (as the app: 2). */
  inFlight?: number;
  /** Draw each tile as it arrives, as the app does (default true); false times the tracing alone
   *  (ignored when `image` is asked for). */
  paint?: boolean;
}

export interface BenchRun {
  ms: number;
  /** Per worker, the milliseconds it spent in `render_tile` (the rest of `ms` is waiting). */
  busyMs: number[];
  rays: number;
  counts: [number, number, number, number];
  tiles: number;
}

export interface BenchResult {
  build: string;
  workers: number;
  width: number;
  height: number;
  loadMs: number;
  warmup: BenchRun[];
  runs: BenchRun[];
  medianMs: number;
  image?: string;
  hardwareConcurrency: number;
  userAgent: string;
}

const canvas = document.getElementById("image") as HTMLCanvasElement;
const out = document.getElementById("result") as HTMLPreElement;

function frame(
  pool: RenderPool,
  sceneId: number,
  width: number,
  height: number,
  ctx: CanvasRenderingContext2D,
  paint: boolean,
) {
  return new Promise<RenderStats>((resolve, reject) => {
    pool.render(
      { sceneId, options: "{}", camera: null, tiles: balancedTiles(width, height, { workers: pool.size }) },
      {
        tile(t, rgba) {
          if (paint)
            ctx.putImageData(new ImageData(rgba as Uint8ClampedArray<ArrayBuffer>, t.w, t.h), t.x, t.y);
        },
        progress() {},
        done: resolve,
        error: (m) => reject(new Error(m)),
      },
    );
  });
}

const median = (xs: number[]) => {
  const s = [...xs].sort((a, b) => a - b);
  const m = s.length >> 1;
  return s.length % 2 ? (s[m] ?? 0) : ((s[m - 1] ?? 0) + (s[m] ?? 0)) / 2;
};

export async function run(req: BenchRequest = {}): Promise<BenchResult> {
  const workers = Math.max(1, Math.floor(req.workers ?? 2));
  const runs = Math.max(1, Math.floor(req.runs ?? 3));
  const warmupRuns = Math.max(0, Math.floor(req.warmup ?? 1));
  const sceneJson = req.sceneJson ?? classroomScene;
  const name = workerName("raytree-bench", req.simd ?? "auto");
  const pool = new RenderPool(
    {
      size: workers,
      make: () => tracerWorker(name),
    },
    () => performance.now(),
    { inFlight: req.inFlight ?? 2 },
  );
  try {
    const t0 = performance.now();
    const info = JSON.parse(await pool.load(1, sceneJson)) as { camera: { width: number; height: number } };
    const loadMs = performance.now() - t0;
    const { width, height } = info.camera;
    canvas.width = width;
    canvas.height = height;
    const ctx = canvas.getContext("2d") as CanvasRenderingContext2D;
    const toRun = (s: RenderStats): BenchRun => ({
      ms: s.ms,
      busyMs: s.busyMs,
      rays: s.rays,
      counts: s.counts,
      tiles: s.tiles,
    });
    const paint = req.image === true || req.paint !== false;
    const warmup: BenchRun[] = [];
    for (let i = 0; i < warmupRuns; i++) warmup.push(toRun(await frame(pool, 1, width, height, ctx, paint)));
    const timed: BenchRun[] = [];
    let build = pool.build;
    for (let i = 0; i < runs; i++) {
      const s = await frame(pool, 1, width, height, ctx, paint);
      build = s.build;
      timed.push(toRun(s));
    }
    const result: BenchResult = {
      build,
      workers,
      width,
      height,
      loadMs,
      warmup,
      runs: timed,
      medianMs: median(timed.map((r) => r.ms)),
      hardwareConcurrency: navigator.hardwareConcurrency,
      userAgent: navigator.userAgent,
    };
    if (req.image) result.image = canvas.toDataURL("image/png");
    out.textContent = JSON.stringify({ ...result, image: result.image ? "(png)" : undefined }, null, 2);
    return result;
  } finally {
    pool.terminate();
  }
}

Object.assign(window, { rayTreeBench: { run, ready: true } });

// Opened by hand with ?workers=N: render the default lesson and show the figures.
const q = new URLSearchParams(location.search);
if (q.has("workers")) {
  void run({
    workers: Number(q.get("workers")),
    runs: Number(q.get("runs") ?? 3),
    simd: simdPreference(location.search),
  }).catch((e: Error) => {
    out.textContent = `failed: ${e.message}`;
  });
}
