// B's scene when the A/B comparison compares two scene revisions (ab=scene:original|pinned). A
// worker holds one scene, and the image's workers hold A's, so B's scene is loaded into workers of
// its own, made when a scene A/B is first asked for: its statistics renders (the image and every
// pixel's figures, as for A) and the selected pixel's B tree are computed there by the core, never
// in the page. A new text is loaded once under a new scene id; asking again for the text in use
// shares its load.

import type { SceneInfo } from "../core/types";
import type { LoadedScene } from "../inspect/host";
import type { RenderPool } from "../render/pool";
import type { StatsImage } from "./stats";
import { type StatsRun, StatsService } from "./statsRender";

export class SceneB {
  private pool: RenderPool | null = null;
  private service: StatsService | null = null;
  private current: { text: string; loaded: Promise<LoadedScene> } | null = null;
  private seq = 0;

  /** `makePool`: B's workers (called once, on first use). */
  constructor(private readonly makePool: () => RenderPool) {}

  private workers(): { pool: RenderPool; service: StatsService } {
    if (!this.pool || !this.service) {
      this.pool = this.makePool();
      this.service = new StatsService(this.pool);
    }
    return { pool: this.pool, service: this.service };
  }

  /**
   * Loads `text` as B's scene (once per text): resolves with its id and scene_info, rejects with the
   * core's error text (the same CoreError JSON as any scene load) when it does not load.
   */
  load(text: string): Promise<LoadedScene> {
    if (this.current?.text === text) return this.current.loaded;
    const { pool, service } = this.workers();
    const id = ++this.seq;
    service.reset();
    pool.cancel();
    const loaded = pool.load(id, text).then((info) => ({ id, info: JSON.parse(info) as SceneInfo }));
    this.current = { text, loaded };
    // A text that failed to load is tried again when asked for again (its errors may be shown).
    loaded.catch(() => {
      if (this.current?.loaded === loaded) this.current = null;
    });
    return loaded;
  }

  /** The statistics render of B's loaded scene `run.sceneId` (cached like A's). */
  stats(run: StatsRun): Promise<StatsImage> {
    return this.workers().service.get(run);
  }

  /** The ray tree JSON of B's pixel (x, y), traced by B's first worker. */
  trace(sceneId: number, options: string, x: number, y: number): Promise<string> {
    return this.workers().pool.trace(sceneId, options, x, y);
  }

  terminate(): void {
    this.pool?.terminate();
    this.pool = null;
    this.service = null;
    this.current = null;
  }
}

/** The camera fields two revisions may differ in, named as the scene file names them. */
const CAMERA_FIELDS = ["eye", "target", "up", "fov_y_deg"] as const;

/**
 * How two scenes' cameras compare: `size` when their images differ in size (their pixels cannot be
 * compared one to one), else the names of the camera fields that differ (the same pixel then looks
 * along another ray in B), else none.
 */
export function compareCameras(
  a: SceneInfo["camera"],
  b: SceneInfo["camera"],
): { size: boolean; fields: string[] } {
  if (a.width !== b.width || a.height !== b.height) return { size: true, fields: ["width", "height"] };
  const same = (x: unknown, y: unknown) => JSON.stringify(x) === JSON.stringify(y);
  return { size: false, fields: CAMERA_FIELDS.filter((f) => !same(a[f], b[f])) };
}
