// Test support (not used by the app): a WorkerLike that keeps worker.ts's contract without wasm. It
// answers every message in order, one reply each (errors through protocol.ts failureFor), after a
// macrotask like a real worker; with `manual` it answers only when told, so a test can hold tiles in
// flight. Its "tracer" is a formula: a tile's pixel (x, y) is [x, y, generation, 255] (bytes).
// `fault` makes it fail as real workers do: hang on a message (a runaway tile: nothing after it is
// answered either), trap on it (a "fatal" instead of the reply, as worker.ts after a wasm trap), or
// crash on it (an error event).
import { type FromWorker, failureFor, type ToWorker, type WorkerLike } from "./protocol";

/** The load error a scene text containing "bad" gets (shaped like the core's JSON error text). */
export const SCENE_ERROR = '{"errors":[{"path":"objects[0].radius","message":"must be > 0"}],"warnings":[]}';
/** The tile error options containing "bad" get. */
export const OPTIONS_ERROR = '{"errors":[{"path":"max_depth","message":"must be at most 64"}],"warnings":[]}';

/** The text a fake's trap reports (as worker.ts's trapText). */
export const TRAP_TEXT = "the wasm tracer trapped (RuntimeError: unreachable)";

/**
 * How a fake fails on a message: never answers it, traps on it, raises an error event, or answers
 * it only after `delayMs` of (fake) time, like a costly tile.
 */
export type Fault = "hang" | "trap" | "crash" | { delayMs: number };

export interface FakeWorkerOptions {
  /** Answer only on answer() instead of on its own. */
  manual?: boolean;
  /** Sent as "ready" right after construction (after a macrotask, even when manual). */
  build?: "simd" | "plain";
  /** The scene info a load answers with (by default `{"scene": id}`). */
  info?: (sceneJson: string, sceneId: number) => string;
  /** The tree a trace answers with (by default `{"x", "y"}`). */
  tree?: (x: number, y: number, options: string) => string;
  /** How this worker fails on a message, if it does (null: it answers normally). */
  fault?: (msg: ToWorker) => Fault | null;
  /** Sent as "fatal" right after construction instead of "ready": a worker whose wasm cannot start. */
  startError?: string;
}

export class FakeTracerWorker implements WorkerLike {
  onmessage: ((ev: MessageEvent<FromWorker>) => void) | null = null;
  onerror: ((ev: ErrorEvent) => void) | null = null;
  /** Every message posted, in order. */
  readonly posted: ToWorker[] = [];
  /** Messages not answered yet, oldest first. */
  readonly queue: ToWorker[] = [];
  /** The most tile and mask-tile messages this worker has held at once. */
  maxTilesHeld = 0;
  /** Milliseconds of tracing each tile reported, summed. */
  tileMs = 0;
  terminated = false;
  /** It hangs on the oldest message: nothing is answered any more. */
  hung = false;
  /** It trapped: like worker.ts, every later message fails without touching the "tracer". */
  broken = false;
  private scene = -1;
  /** Slow messages whose delay has been started (answered when it ends). */
  private readonly delayed = new WeakSet<ToWorker>();
  private readonly manual: boolean;
  private readonly opts: FakeWorkerOptions;

  constructor(opts: FakeWorkerOptions = {}) {
    this.opts = opts;
    this.manual = opts.manual ?? false;
    const build = opts.build;
    const startError = opts.startError;
    if (startError !== undefined) setTimeout(() => this.emit({ type: "fatal", error: startError }), 0);
    else if (build) setTimeout(() => this.emit({ type: "ready", build }), 0);
  }

  postMessage(message: ToWorker): void {
    if (this.terminated) throw new Error("posted to a terminated worker");
    this.posted.push(message);
    this.queue.push(message);
    this.maxTilesHeld = Math.max(this.maxTilesHeld, this.tilesHeld());
    if (!this.manual) setTimeout(() => this.answer(), 0);
  }

  terminate(): void {
    this.terminated = true;
  }

  /** Tile and mask-tile messages posted and not answered yet. */
  tilesHeld(): number {
    return this.queue.filter((m) => m.type === "tile" || m.type === "mask-tile" || m.type === "stats-tile")
      .length;
  }

  /** The messages of one type posted so far. */
  sent<T extends ToWorker["type"]>(type: T): Extract<ToWorker, { type: T }>[] {
    return this.posted.filter((m): m is Extract<ToWorker, { type: T }> => m.type === type);
  }

  /** Delivers a message from the "worker" to the pool. */
  emit(msg: FromWorker): void {
    if (!this.terminated) this.onmessage?.({ data: msg } as MessageEvent<FromWorker>);
  }

  /** Answers the oldest message; false when there is none, or the worker hangs or is gone. */
  answer(): boolean {
    const first = this.queue[0];
    // One that could not start answers nothing (it reported that once).
    if (!first || this.terminated || this.hung || this.opts.startError !== undefined) return false;
    let fault = this.broken ? null : (this.opts.fault?.(first) ?? null);
    if (typeof fault === "object" && fault !== null) {
      if (!this.delayed.has(first)) {
        this.delayed.add(first);
        setTimeout(() => this.answer(), fault.delayMs);
        return false;
      }
      fault = null;
    }
    if (fault === "hang") {
      this.hung = true;
      return false;
    }
    const msg = this.queue.shift() as ToWorker;
    if (fault === "trap") {
      this.broken = true;
      this.emit({ type: "fatal", error: TRAP_TEXT });
      return true;
    }
    if (fault === "crash") {
      if (!this.terminated) this.onerror?.({ message: "the worker crashed" } as ErrorEvent);
      return true;
    }
    if (this.broken) {
      this.emit(failureFor(msg, TRAP_TEXT));
      return true;
    }
    let reply: FromWorker;
    try {
      reply = this.reply(msg);
    } catch (e) {
      reply = failureFor(msg, (e as Error).message);
    }
    this.emit(reply);
    return true;
  }

  private reply(msg: ToWorker): FromWorker {
    if (msg.type === "load") {
      if (msg.sceneJson.includes("bad")) throw new Error(SCENE_ERROR);
      this.scene = msg.sceneId;
      return {
        type: "loaded",
        sceneId: msg.sceneId,
        info: this.opts.info?.(msg.sceneJson, msg.sceneId) ?? JSON.stringify({ scene: msg.sceneId }),
        warnings: "[]",
      };
    }
    // The guard every other message passes in worker.ts.
    if (msg.sceneId !== this.scene) throw new Error(`scene ${msg.sceneId} is not loaded in this worker`);
    switch (msg.type) {
      case "tile": {
        if (msg.options.includes("bad")) throw new Error(OPTIONS_ERROR);
        const { w, h } = msg.tile;
        const ms = w * h * 0.01;
        this.tileMs += ms;
        const rgba = pixels(msg.tile.x, msg.tile.y, w, h, msg.generation);
        return {
          type: "tile",
          generation: msg.generation,
          tile: msg.tile,
          rgba,
          counts: [w * h, 1, 0, 2],
          ms,
        };
      }
      case "mask-tile": {
        if (msg.options.includes("bad")) throw new Error(OPTIONS_ERROR);
        const { x, y, w, h } = msg.tile;
        // One self-hit per tile column.
        const rgba = pixels(x, y, w, h, msg.generation);
        return { type: "mask-tile", generation: msg.generation, tile: msg.tile, rgba, count: w, ms: 1 };
      }
      case "stats-tile": {
        if (msg.options.includes("bad")) throw new Error(OPTIONS_ERROR);
        const { x, y, w, h } = msg.tile;
        // Pixel (x, y): x rays (1 primary, the rest shadow), depth y % 4, x + 1 nodes, no stops,
        // and the fake image's colour.
        const words = new Uint32Array(w * h * 10);
        const rgba = new Uint32Array(pixels(x, y, w, h, msg.generation));
        for (let j = 0; j < h; j++)
          for (let i = 0; i < w; i++) {
            const k = j * w + i;
            words.set([1, 0, 0, x + i, (y + j) % 4, x + i + 2, 0, 0, 0, rgba[k] ?? 0], k * 10);
          }
        return {
          type: "stats-tile",
          generation: msg.generation,
          tile: msg.tile,
          words: words.buffer,
          counts: [w * h, 0, 0, 0],
          ms: 1,
        };
      }
      case "trace":
        return {
          type: "trace",
          requestId: msg.requestId,
          tree: this.opts.tree?.(msg.x, msg.y, msg.options) ?? JSON.stringify({ x: msg.x, y: msg.y }),
        };
      case "info":
        return { type: "info", requestId: msg.requestId, info: JSON.stringify({ camera: msg.camera }) };
      case "sweep-render": {
        if (msg.options.includes("bad")) throw new Error(OPTIONS_ERROR);
        const cam = JSON.parse(msg.camera) as { width: number; height: number };
        const runs = Math.max(1, msg.runs);
        return {
          type: "sweep-render",
          requestId: msg.requestId,
          rgba: pixels(0, 0, cam.width, cam.height, 0),
          counts: [cam.width * cam.height, 0, 0, 0],
          times: Array.from({ length: runs }, (_, i) => i + 1),
        };
      }
    }
  }
}

/** The fake tracer's image: pixel (x, y) of generation g is the bytes [x, y, g, 255]. */
export function pixels(x0: number, y0: number, w: number, h: number, generation: number): ArrayBuffer {
  const rgba = new Uint8Array(w * h * 4);
  for (let y = 0; y < h; y++) {
    for (let x = 0; x < w; x++) rgba.set([x0 + x, y0 + y, generation, 255], (y * w + x) * 4);
  }
  return rgba.buffer;
}

/** Waits until no fake has a message left to answer (at most `rounds` macrotasks). */
export async function drain(workers: FakeTracerWorker[], rounds = 10_000): Promise<void> {
  for (let i = 0; i < rounds; i++) {
    await new Promise((r) => setTimeout(r, 0));
    if (workers.every((w) => w.queue.length === 0)) return;
  }
  throw new Error("the fake workers did not go quiet");
}
