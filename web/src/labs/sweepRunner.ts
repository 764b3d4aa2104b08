// Runs the speed-vs-error sweep in lab workers: the reference first (robust, max_depth 32,
// min_contribution 0), then every setting of the grid, spread over the workers, each timed as the
// median of `runs` renders. The main thread only compares the small images (sweep.ts).

import type { CameraSpec, TracerOptions } from "../core/types";
import { LabPool } from "../render/labPool";
import type { LabHost } from "./labHost";
import {
  type GridSpec,
  imageError,
  makeRow,
  markPareto,
  REFERENCE_SETTING,
  type SweepRow,
  type SweepSetting,
  sizedCamera,
  sweepGrid,
} from "./sweep";

export interface SweepOutcome {
  rows: SweepRow[];
  reference: { ms: number; rays: number };
  camera: CameraSpec;
  workers: number;
  /** Wall time of the whole sweep, ms. */
  wallMs: number;
}

export interface SweepCallbacks {
  progress(done: number, total: number, row: SweepRow | null): void;
}

export class SweepRun {
  private pool: LabPool | null = null;
  private cancelled = false;

  constructor(
    private readonly host: LabHost,
    private readonly grid: GridSpec,
  ) {}

  cancel(): void {
    this.cancelled = true;
    this.pool?.terminate();
    this.pool = null;
  }

  get isCancelled(): boolean {
    return this.cancelled;
  }

  async run(cb: SweepCallbacks): Promise<SweepOutcome> {
    const info = this.host.info();
    if (!info) throw new Error("no scene loaded");
    const started = performance.now();
    const base: TracerOptions = { ...this.host.options() };
    const optionsFor = (s: SweepSetting) =>
      JSON.stringify({
        ...base,
        max_depth: s.max_depth,
        min_contribution: s.min_contribution,
        offset: s.offset,
      });
    const camera = sizedCamera(info.scene_camera ?? info.camera, this.grid.maxSide);
    const cameraJson = JSON.stringify(camera);
    const n = Math.max(1, Math.min(4, this.host.workerCount));
    const pool = new LabPool({ size: n, make: () => this.host.makeWorker() });
    this.pool = pool;
    const sceneId = this.host.sceneId();
    await pool.ensureScene(sceneId, this.host.sceneJson());
    const settings = sweepGrid(this.grid);
    const total = settings.length + 1;
    cb.progress(0, total, null);
    // The reference is by far the slowest render: split over every worker (its time is the sum).
    const ref = await pool.renderSplit(
      sceneId,
      optionsFor(REFERENCE_SETTING),
      cameraJson,
      camera.width,
      camera.height,
    );
    const refRays = ref.counts[0] + ref.counts[1] + ref.counts[2] + ref.counts[3];
    const reference = { ms: ref.ms, rays: refRays };
    let done = 1;
    cb.progress(done, total, null);
    const rows: SweepRow[] = new Array(settings.length);
    let next = 0;
    const worker = async () => {
      while (!this.cancelled && next < settings.length) {
        const i = next++;
        const s = settings[i] as SweepSetting;
        const r = await pool.sweepRender(sceneId, optionsFor(s), cameraJson, this.grid.runs);
        const row = makeRow(s, r.times, r.counts, imageError(r.rgba, ref.rgba));
        rows[i] = row;
        done++;
        cb.progress(done, total, row);
      }
    };
    await Promise.all(Array.from({ length: n }, worker));
    pool.terminate();
    this.pool = null;
    if (this.cancelled) throw new Error("cancelled");
    return { rows: markPareto(rows), reference, camera, workers: n, wallMs: performance.now() - started };
  }
}
