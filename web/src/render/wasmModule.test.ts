import { describe, expect, it } from "vitest";
import { type CompileDeps, compileModule, ModuleCache } from "./wasmModule";

// A fake module per compile, so a test can tell compiles apart.
const fakeModule = (label: string) => ({ label }) as unknown as WebAssembly.Module;

function fakeDeps(type: string | null, status = 200) {
  const calls = { fetch: [] as string[], streaming: 0, bytes: 0 };
  const deps: CompileDeps = {
    async fetch(url) {
      calls.fetch.push(url);
      const headers: Record<string, string> = type === null ? {} : { "Content-Type": type };
      return new Response(new Uint8Array([0, 97, 115, 109]), { status, headers });
    },
    async compileStreaming() {
      calls.streaming += 1;
      return fakeModule(`streamed ${calls.streaming}`);
    },
    async compile(bytes) {
      calls.bytes += 1;
      expect(bytes.byteLength).toBe(4);
      return fakeModule(`compiled ${calls.bytes}`);
    },
  };
  return { deps, calls };
}

describe("the page's wasm module", () => {
  it("compiles while downloading when served as application/wasm", async () => {
    const { deps, calls } = fakeDeps("application/wasm; charset=binary");
    await compileModule("/a.wasm", deps);
    expect(calls).toEqual({ fetch: ["/a.wasm"], streaming: 1, bytes: 0 });
  });

  it("compiles from the bytes under another Content-Type (compileStreaming would refuse it)", async () => {
    for (const type of ["application/octet-stream", null]) {
      const { deps, calls } = fakeDeps(type);
      await compileModule("/a.wasm", deps);
      expect(calls).toMatchObject({ streaming: 0, bytes: 1 });
    }
  });

  it("fails on an HTTP error, naming the file and the status", async () => {
    const { deps } = fakeDeps("application/wasm", 404);
    await expect(compileModule("/a.wasm", deps)).rejects.toThrow("/a.wasm: HTTP 404");
  });

  it("compiles each build once for every worker, and gives null when it cannot", async () => {
    const { deps, calls } = fakeDeps("application/wasm");
    const cache = new ModuleCache({ plain: "/plain.wasm", simd: "/simd.wasm" }, deps);
    const [a, b] = await Promise.all([cache.get("simd"), cache.get("simd")]);
    expect(a).toBe(b);
    await cache.get("plain");
    expect(calls.fetch).toEqual(["/simd.wasm", "/plain.wasm"]);

    const failing = new ModuleCache(
      { plain: "/p.wasm", simd: "/s.wasm" },
      fakeDeps("application/wasm", 500).deps,
    );
    expect(await failing.get("plain")).toBeNull();
  });
});
