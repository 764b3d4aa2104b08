// The tracer's wasm, compiled once per page and build, for every tracer worker of the page.
//
// Each worker used to fetch and compile the module itself, so a pool of N workers compiled it N
// times, and a replaced worker (a trap, a timeout) compiled it again. A WebAssembly.Module can be
// posted to a worker, which instantiates it without compiling. Measured on a freshly loaded page
// (2 SIMD workers, the classroom, 12 alternating samples; docs/performance-notes.md, ninth pass):
// the scene load went 90 → 60 ms; the first frame did not change measurably.
//
// No ?url import here, so unit tests can load this file: tracerWorker.ts supplies the URLs.

import type { WasmBuild } from "./simd";

/** What compiling needs from the page (tests pass fakes). */
export interface CompileDeps {
  fetch(url: string): Promise<Response>;
  compileStreaming(source: Response): Promise<WebAssembly.Module>;
  compile(bytes: ArrayBuffer): Promise<WebAssembly.Module>;
}

const pageDeps = (): CompileDeps => ({
  fetch: (url) => fetch(url),
  compileStreaming: (source) => WebAssembly.compileStreaming(source),
  compile: (bytes) => WebAssembly.compile(bytes),
});

/**
 * Compiles the module at `url`: streaming (compiled while it downloads) when the server sends it as
 * application/wasm, else from its bytes (a host with another Content-Type makes compileStreaming
 * throw a TypeError before it reads the body).
 */
export async function compileModule(
  url: string,
  deps: CompileDeps = pageDeps(),
): Promise<WebAssembly.Module> {
  const res = await deps.fetch(url);
  if (!res.ok) throw new Error(`${url}: HTTP ${res.status}`);
  if ((res.headers.get("Content-Type") ?? "").split(";")[0]?.trim() === "application/wasm")
    return deps.compileStreaming(res);
  return deps.compile(await res.arrayBuffer());
}

/**
 * One compile per build and page: the module for `build` (fetched from `urls[build]`), or null when
 * it could not be compiled here. A worker given null fetches and compiles its build itself and so
 * reports the failure in its own words, as it did before the page compiled for it (worker.ts).
 */
export class ModuleCache {
  private readonly modules = new Map<WasmBuild, Promise<WebAssembly.Module | null>>();

  constructor(
    private readonly urls: Record<WasmBuild, string>,
    private readonly deps: CompileDeps = pageDeps(),
  ) {}

  get(build: WasmBuild): Promise<WebAssembly.Module | null> {
    let m = this.modules.get(build);
    if (!m) {
      m = compileModule(this.urls[build], this.deps).catch(() => null);
      this.modules.set(build, m);
    }
    return m;
  }
}
