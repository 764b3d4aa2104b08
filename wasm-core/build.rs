//! Names for the targets' 4-lane units, so the SIMD forms of the slab, triangle and sphere tests
//! and `real::V3` are chosen by one short `cfg` each instead of the same long one repeated:
//! - `lanes_sse`: SSE on x86-64 (part of its baseline);
//! - `lanes_v128`: wasm's v128, in the build compiled with `+simd128` (scripts/build-wasm.sh);
//! - `lanes4`: either of them.
//!
//! The f64 reference build has none: it keeps the scalar forms everywhere.
use cfg_aliases::cfg_aliases;

fn main() {
    cfg_aliases! {
        lanes_sse: { all(target_arch = "x86_64", not(feature = "f64")) },
        lanes_v128: { all(target_arch = "wasm32", target_feature = "simd128", not(feature = "f64")) },
        lanes4: { any(lanes_sse, lanes_v128) },
    }
}
