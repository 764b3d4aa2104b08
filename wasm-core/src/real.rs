//! The tracer's floating-point precision, chosen at build time.
//!
//! The default build traces in `f32` (what the browser build ships); the `f64` cargo feature builds
//! the identical code in `f64` as the accuracy reference. Everything numeric in the tracer goes
//! through `Real` and `V3` so the two builds cannot drift apart.

/// Natively on x86-64 and in the `+simd128` wasm build, `V3` is glam's 16-byte `Vec3A`: each
/// vector step one SSE / v128 operation where the 12-byte `Vec3` takes three scalar ones (native
/// frames ×1.1–1.4 faster, −16 % instructions per ray on the classroom; wasm SIMD −15–19 %
/// instructions, docs/performance-notes.md). Its operations are `Vec3`'s IEEE operations in the
/// same order (`dot` as (x·x′ + y·y′) + z·z′, `cross`, `length`, `element_sum`), so the images
/// stay bit for bit those of `Vec3` (the plain wasm build), except `normalize`, which divides
/// where `Vec3`'s multiplies by the reciprocal: `unit` is the tracer's (clippy.toml forbids the
/// other). SSE's `min`/`max` are `Vec3`'s compare-and-select, v128's (`pmin`/`pmax`) take the
/// operands the other way round (another answer on ±0 and NaN), so the tracer takes per-component
/// minima and maxima with `vmin`/`vmax`/`min_elem`/`max_elem` below. Other targets keep `Vec3`.
#[cfg(lanes4)]
mod imp {
    pub type Real = f32;
    pub type V3 = glam::Vec3A;
}
#[cfg(all(not(lanes4), not(feature = "f64")))]
mod imp {
    pub type Real = f32;
    pub type V3 = glam::Vec3;
}
#[cfg(feature = "f64")]
mod imp {
    pub type Real = f64;
    pub type V3 = glam::DVec3;
}
pub use imp::{Real, V3};

/// The vector type of the binary BVH's boxes and slab test (`accel/bvh.rs`, which the 4-wide
/// BVH is built from): glam's `Vec3A` in the wasm build with simd128 (each step of the test one
/// v128 operation, `entry_fast`'s first form), `V3` elsewhere (the scalar-select form).
#[cfg(lanes_v128)]
pub type BoxV = glam::Vec3A;
#[cfg(not(lanes_v128))]
pub type BoxV = V3;

/// World coordinates as read from the scene file (always f64, before re-centring on the camera).
pub type WorldV3 = glam::DVec3;

/// Unit roundoff `u` of `Real` (half an ulp of 1).
pub const UNIT_ROUNDOFF: Real = Real::EPSILON * 0.5;

/// `γ(n) = n·u / (1 − n·u)`: the bound on the relative error of `n` chained roundings
/// (Higham; pbrt-v4 §6.8). Valid for the small `n` used here.
#[inline]
pub fn gamma(n: i32) -> Real {
    let nu = n as Real * UNIT_ROUNDOFF;
    nu / (1.0 - nu)
}

/// Converts an f64 world vector to the tracer's precision.
#[inline]
pub fn to_v3(v: WorldV3) -> V3 {
    V3::new(v.x as Real, v.y as Real, v.z as Real)
}

/// Converts a tracer vector back to f64 (for reports and tree output).
#[inline]
pub fn to_world(v: V3) -> WorldV3 {
    WorldV3::new(v.x as f64, v.y as f64, v.z as f64)
}

/// The next representable value above `x` (towards +∞). NaN and +∞ are returned unchanged.
#[inline]
pub fn next_up(x: Real) -> Real {
    x.next_up()
}

/// The next representable value below `x` (towards −∞).
#[inline]
pub fn next_down(x: Real) -> Real {
    x.next_down()
}

// Minimum and maximum as a compare and a select. `f32::min`/`max` (IEEE minNum, NaN-ignoring) have
// no wasm32 instruction and compile to calls of `fminf`/`fmaxf` there; the hot paths use these
// instead. With a NaN operand `min_r`/`max_r` return the second argument; the component
// reductions are for NaN-free vectors (with a NaN they return some component or NaN).

/// `a` if `a < b`, else `b`.
#[inline(always)]
pub fn min_r(a: Real, b: Real) -> Real {
    if a < b {
        a
    } else {
        b
    }
}

/// `a` if `a > b`, else `b`.
#[inline(always)]
pub fn max_r(a: Real, b: Real) -> Real {
    if a > b {
        a
    } else {
        b
    }
}

/// The largest component.
#[inline(always)]
pub fn max_elem(v: V3) -> Real {
    max_r(max_r(v.x, v.y), v.z)
}

/// `v` made unit length as `v · (1/|v|)`: glam's `Vec3::normalize`, bit for bit, whatever
/// vector type `V3` is (`Vec3A::normalize` divides by `|v|` instead, which rounds differently).
#[inline(always)]
pub fn unit(v: V3) -> V3 {
    v * (1.0 / v.length())
}

/// The smallest component.
#[inline(always)]
pub fn min_elem(v: V3) -> Real {
    min_r(min_r(v.x, v.y), v.z)
}

/// Per-component `min_r`.
#[inline(always)]
pub fn vmin(a: V3, b: V3) -> V3 {
    V3::new(min_r(a.x, b.x), min_r(a.y, b.y), min_r(a.z, b.z))
}

/// Per-component `max_r`.
#[inline(always)]
pub fn vmax(a: V3, b: V3) -> V3 {
    V3::new(max_r(a.x, b.x), max_r(a.y, b.y), max_r(a.z, b.z))
}
