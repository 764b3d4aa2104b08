// Which wasm build a tracer worker runs: the one compiled with +simd128 when the browser supports
// wasm SIMD, the plain one otherwise. `?simd=0` on the page (passed to the worker in its name)
// forces the plain build; `?simd=1` forces SIMD (and fails where it is unsupported).

export type WasmBuild = "simd" | "plain";

/**
 * The smallest module using a v128 instruction: (func (result v128) i32.const 0 i8x16.splat
 * i8x16.popcnt). WebAssembly.validate accepts it only where wasm SIMD is supported.
 */
export const SIMD_PROBE = new Uint8Array([
  0, 97, 115, 109, 1, 0, 0, 0, 1, 5, 1, 96, 0, 1, 123, 3, 2, 1, 0, 10, 10, 1, 8, 0, 65, 0, 253, 15, 253, 98,
  11,
]);

export function simdSupported(): boolean {
  try {
    return typeof WebAssembly === "object" && WebAssembly.validate(SIMD_PROBE);
  } catch {
    return false;
  }
}

/** The preference in a page query string: "0"/"off"/"false" → plain, "1"/"on"/"true" → simd, else auto. */
export function simdPreference(search: string): "auto" | WasmBuild {
  const v = new URLSearchParams(search).get("simd");
  if (v === null) return "auto";
  if (["0", "off", "false", "no", "plain"].includes(v)) return "plain";
  if (["1", "on", "true", "yes", "simd"].includes(v)) return "simd";
  return "auto";
}

/** The worker name that carries a preference into the worker (workers cannot see the page URL). */
export function workerName(base: string, pref: "auto" | WasmBuild): string {
  return pref === "auto" ? base : `${base} simd=${pref === "simd" ? 1 : 0}`;
}

/** Decides the build from the worker's name and (unless forced) feature detection. */
export function chooseBuild(name: string, supported: () => boolean = simdSupported): WasmBuild {
  const m = /\bsimd=(\d)/.exec(name);
  if (m?.[1] === "0") return "plain";
  if (m?.[1] === "1") return "simd";
  return supported() ? "simd" : "plain";
}
