//! The slab test of one ray against the four child boxes of a `Node4`, as one 4-lane operation:
//! SSE natively on x86-64, v128 in the `+simd128` wasm build, four scalar lanes elsewhere (and in
//! the f64 reference build). Every lane computes, operation for operation, what the binary BVH's
//! scalar `entry_fast` computes for one box, so all three forms give the same entry distances and
//! the same hit lanes (invariant 9):
//!
//! - `t0 = (min − o)·inv`, `t1 = (max − o)·inv` per axis;
//! - `near = min_r(t0, t1)`, `far = max_r(t0, t1) · (1 + 2γ(3))` (pbrt-v4's widening, so a hit on
//!   a box boundary is never lost to rounding);
//! - `t_near = max_r(max_r(max_r(near_x, near_y), near_z), 0)`,
//!   `t_far = min_r(min_r(min_r(far_x, far_y), far_z), t_max)`; the lane is hit when
//!   `t_near ≤ t_far`.
//!
//! `min_r(a, b)` is `a < b ? a : b` (`real::min_r`): SSE's `minps a, b` is exactly that, and wasm's
//! `f32x4.pmin(b, a)` too (wasm has no IEEE minNum instruction; docs/performance-notes.md item 1).
//! These are for a ray whose `inv_dir` is finite (no slab distance is then NaN); a ray with a zero
//! direction component takes `entry_careful`, lane by lane.

use crate::real::{self, gamma, Real, V3};

/// Four boxes, one per lane: `min[axis][lane]`, `max[axis][lane]`, in the tracer's local frame.
/// An unused lane holds an empty box and is masked off by its node's child count.
#[derive(Debug, Clone, Copy)]
#[repr(C, align(16))]
pub struct Boxes4 {
    pub min: [[Real; 4]; 3],
    pub max: [[Real; 4]; 3],
}

/// The result of a node test: `t[lane]` is the entry distance (≥ 0) of a lane whose bit is set in
/// `hit`; other lanes' `t` are meaningless.
#[derive(Debug, Clone, Copy)]
pub struct Entries {
    pub hit: u32,
    pub t: [Real; 4],
}

/// The ray as the slab test reads it: origin and `1/dir` splatted per axis.
#[derive(Debug, Clone, Copy)]
#[repr(C, align(16))]
pub struct SlabRay {
    origin: [[Real; 4]; 3],
    inv_dir: [[Real; 4]; 3],
}

impl SlabRay {
    #[inline(always)]
    pub fn new(origin: V3, inv_dir: V3) -> SlabRay {
        SlabRay {
            origin: [[origin.x; 4], [origin.y; 4], [origin.z; 4]],
            inv_dir: [[inv_dir.x; 4], [inv_dir.y; 4], [inv_dir.z; 4]],
        }
    }
}

/// `1 + 2γ(3)`: the far distance's widening factor.
#[inline(always)]
fn widen() -> Real {
    1.0 + 2.0 * gamma(3)
}

/// The four lanes one by one: the reference form, used where there is no 4-lane unit.
#[inline(always)]
#[allow(dead_code)]
pub fn entries_scalar(b: &Boxes4, r: &SlabRay, t_max: Real) -> Entries {
    let mut out = Entries {
        hit: 0,
        t: [Real::INFINITY; 4],
    };
    for lane in 0..4 {
        let mut t_near = Real::NEG_INFINITY;
        let mut t_far = Real::INFINITY;
        for axis in 0..3 {
            let t0 = (b.min[axis][lane] - r.origin[axis][lane]) * r.inv_dir[axis][lane];
            let t1 = (b.max[axis][lane] - r.origin[axis][lane]) * r.inv_dir[axis][lane];
            let near = real::min_r(t0, t1);
            let far = real::max_r(t0, t1) * widen();
            // The reductions in the order of the SIMD forms (x, then y, then z).
            t_near = if axis == 0 {
                near
            } else {
                real::max_r(t_near, near)
            };
            t_far = if axis == 0 {
                far
            } else {
                real::min_r(t_far, far)
            };
        }
        let t_near = real::max_r(t_near, 0.0);
        let t_far = real::min_r(t_far, t_max);
        out.t[lane] = t_near;
        out.hit |= ((t_near <= t_far) as u32) << lane;
    }
    out
}

/// SSE: `minps`/`maxps` are `min_r`/`max_r` (the second operand when the first is not less or
/// greater), `cmpleps` the hit test.
#[cfg(lanes_sse)]
#[inline(always)]
pub fn entries(b: &Boxes4, r: &SlabRay, t_max: Real) -> Entries {
    use core::arch::x86_64::*;
    // SAFETY: SSE is part of the x86-64 baseline; every load and store is of a whole
    // `[f32; 4]` (unaligned forms: no alignment is assumed).
    unsafe {
        let ld = |a: &[f32; 4]| _mm_loadu_ps(a.as_ptr());
        let w = _mm_set1_ps(widen());
        let slab = |axis: usize| {
            let o = ld(&r.origin[axis]);
            let inv = ld(&r.inv_dir[axis]);
            let t0 = _mm_mul_ps(_mm_sub_ps(ld(&b.min[axis]), o), inv);
            let t1 = _mm_mul_ps(_mm_sub_ps(ld(&b.max[axis]), o), inv);
            (_mm_min_ps(t0, t1), _mm_mul_ps(_mm_max_ps(t0, t1), w))
        };
        let (nx, fx) = slab(0);
        let (ny, fy) = slab(1);
        let (nz, fz) = slab(2);
        let t_near = _mm_max_ps(_mm_max_ps(_mm_max_ps(nx, ny), nz), _mm_setzero_ps());
        let t_far = _mm_min_ps(_mm_min_ps(_mm_min_ps(fx, fy), fz), _mm_set1_ps(t_max));
        let hit = _mm_movemask_ps(_mm_cmple_ps(t_near, t_far)) as u32;
        let mut t = [0.0f32; 4];
        _mm_storeu_ps(t.as_mut_ptr(), t_near);
        Entries { hit, t }
    }
}

/// v128 (the `+simd128` wasm build): `f32x4_pmin(b, a)` is `a < b ? a : b`, i.e. `min_r(a, b)`;
/// `f32x4_pmax(b, a)` is `max_r(a, b)`.
#[cfg(lanes_v128)]
#[inline(always)]
pub fn entries(b: &Boxes4, r: &SlabRay, t_max: Real) -> Entries {
    use core::arch::wasm32::*;
    // SAFETY: each load reads one whole `[f32; 4]`; `v128_load` needs no alignment.
    let ld = |a: &[f32; 4]| unsafe { v128_load(a.as_ptr() as *const v128) };
    let min_r = |a: v128, b: v128| f32x4_pmin(b, a);
    let max_r = |a: v128, b: v128| f32x4_pmax(b, a);
    let w = f32x4_splat(widen());
    let slab = |axis: usize| {
        let o = ld(&r.origin[axis]);
        let inv = ld(&r.inv_dir[axis]);
        let t0 = f32x4_mul(f32x4_sub(ld(&b.min[axis]), o), inv);
        let t1 = f32x4_mul(f32x4_sub(ld(&b.max[axis]), o), inv);
        (min_r(t0, t1), f32x4_mul(max_r(t0, t1), w))
    };
    let (nx, fx) = slab(0);
    let (ny, fy) = slab(1);
    let (nz, fz) = slab(2);
    let t_near = max_r(max_r(max_r(nx, ny), nz), f32x4_splat(0.0));
    let t_far = min_r(min_r(min_r(fx, fy), fz), f32x4_splat(t_max));
    let hit = i32x4_bitmask(f32x4_le(t_near, t_far)) as u32;
    let t = [
        f32x4_extract_lane::<0>(t_near),
        f32x4_extract_lane::<1>(t_near),
        f32x4_extract_lane::<2>(t_near),
        f32x4_extract_lane::<3>(t_near),
    ];
    Entries { hit, t }
}

/// Targets without a 4-lane unit (and the f64 reference build): lane by lane.
#[cfg(not(lanes4))]
#[inline(always)]
pub fn entries(b: &Boxes4, r: &SlabRay, t_max: Real) -> Entries {
    entries_scalar(b, r, t_max)
}

/// The slab test for a ray with a zero direction component (an infinite `inv_dir` component),
/// lane by lane. On such an axis the ray never crosses a slab plane; when its origin lies exactly
/// on one, `0·∞` makes a slab distance NaN, and the axis must then not restrict the interval (the
/// ray runs inside the box's face plane and can touch what lies on it). The binary BVH's
/// `entry_careful`, per lane.
#[inline]
pub fn entries_careful(b: &Boxes4, origin: V3, inv_dir: V3, t_max: Real) -> Entries {
    let mut out = Entries {
        hit: 0,
        t: [Real::INFINITY; 4],
    };
    for lane in 0..4 {
        let mut t_near: Real = 0.0;
        let mut t_far = t_max;
        for axis in 0..3 {
            let t0 = (b.min[axis][lane] - origin[axis]) * inv_dir[axis];
            let t1 = (b.max[axis][lane] - origin[axis]) * inv_dir[axis];
            // Both comparisons fail only on NaN: then the axis leaves the interval as it is.
            let (lo, hi) = if t0 <= t1 {
                (t0, t1)
            } else if t1 < t0 {
                (t1, t0)
            } else {
                continue;
            };
            t_near = real::max_r(lo, t_near);
            t_far = real::min_r(hi * widen(), t_far);
        }
        out.t[lane] = t_near;
        out.hit |= ((t_near <= t_far) as u32) << lane;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The platform's 4-lane form equals the lane-by-lane reference bit for bit (entry
    /// distances of hit lanes, and which lanes are hit), on random boxes and rays including
    /// boxes the ray starts in, flat boxes and rays grazing a face.
    #[test]
    fn the_lanes_compute_what_the_scalar_reference_computes() {
        let mut rng = crate::test_rng::Rng::new(0x5EED_0004_u64);
        let mut rnd = || rng.signed() as Real;
        let mut hits = 0;
        for i in 0..100_000 {
            let mut b = Boxes4 {
                min: [[0.0; 4]; 3],
                max: [[0.0; 4]; 3],
            };
            for lane in 0..4 {
                for axis in 0..3 {
                    let c = rnd() * 4.0;
                    // Every eighth box flat on this axis.
                    let h = if (i + lane + axis) % 8 == 0 {
                        0.0
                    } else {
                        rnd().abs()
                    };
                    b.min[axis][lane] = c - h;
                    b.max[axis][lane] = c + h;
                }
            }
            let o = V3::new(rnd(), rnd(), rnd()) * 5.0;
            // Half the rays aimed at a box corner's plane (grazing a face).
            let d = if i % 2 == 0 {
                V3::new(rnd(), rnd(), rnd())
            } else {
                V3::new(b.min[0][0], b.max[1][0], rnd()) - o
            };
            let inv = V3::ONE / d;
            if !inv.is_finite() {
                continue;
            }
            let t_max = if i % 3 == 0 {
                Real::INFINITY
            } else {
                rnd().abs() * 8.0
            };
            let r = SlabRay::new(o, inv);
            let got = entries(&b, &r, t_max);
            let want = entries_scalar(&b, &r, t_max);
            assert_eq!(got.hit, want.hit, "case {i}");
            let careful = entries_careful(&b, o, inv, t_max);
            assert_eq!(careful.hit, want.hit, "case {i}: careful");
            for lane in 0..4 {
                if want.hit & (1 << lane) != 0 {
                    assert_eq!(got.t[lane], want.t[lane], "case {i} lane {lane}");
                    assert_eq!(careful.t[lane], want.t[lane], "case {i} lane {lane}");
                    hits += 1;
                }
            }
        }
        assert!(hits > 8_000, "too few hit lanes ({hits}) to test anything");
    }
}
