//! The slab test of four rays against one child box of a `Node4`, as one 4-lane operation with a
//! ray per lane (the packet traversal's node test, `bvh4_packet.rs`; `slab4.rs` has one ray
//! against four boxes). SSE natively on x86-64, v128 in the `+simd128` wasm build, four scalar
//! lanes elsewhere. Each lane computes, operation for operation and with the same operand order,
//! what `slab4::entries` computes for its ray and that box, so the entry distances and hits are
//! the single path's bit for bit (invariant 9); for rays with a finite `inv_dir` only.

use super::slab4::Boxes4;
use crate::real::{self, gamma, Real, V3};

/// Four rays, one per lane: `origin[axis][lane]`, `inv_dir[axis][lane]`.
#[derive(Debug, Clone, Copy)]
#[repr(C, align(16))]
pub struct Rays4 {
    pub origin: [[Real; 4]; 3],
    pub inv_dir: [[Real; 4]; 3],
}

impl Rays4 {
    /// Lane `l` holds `origin[l]` and `inv_dir[l]`.
    #[inline(always)]
    pub fn new(origin: [V3; 4], inv_dir: [V3; 4]) -> Rays4 {
        let axis = |v: &[V3; 4], a: usize| [v[0][a], v[1][a], v[2][a], v[3][a]];
        Rays4 {
            origin: [axis(&origin, 0), axis(&origin, 1), axis(&origin, 2)],
            inv_dir: [axis(&inv_dir, 0), axis(&inv_dir, 1), axis(&inv_dir, 2)],
        }
    }
}

/// `1 + 2γ(3)`: the far distance's widening factor (`slab4.rs`).
#[inline(always)]
fn widen() -> Real {
    1.0 + 2.0 * gamma(3)
}

/// Box `c` of `b` against the four rays, lane `l` with `t_max[l]`: the mask of rays that enter
/// it and each ray's entry distance (meaningful where the ray enters).
#[inline(always)]
#[allow(dead_code)]
pub fn entries_scalar(b: &Boxes4, c: usize, r: &Rays4, t_max: &[Real; 4]) -> (u32, [Real; 4]) {
    let mut hit = 0;
    let mut t = [0.0; 4];
    for lane in 0..4 {
        let mut t_near = Real::NEG_INFINITY;
        let mut t_far = Real::INFINITY;
        for axis in 0..3 {
            let t0 = (b.min[axis][c] - r.origin[axis][lane]) * r.inv_dir[axis][lane];
            let t1 = (b.max[axis][c] - r.origin[axis][lane]) * r.inv_dir[axis][lane];
            let near = real::min_r(t0, t1);
            let far = real::max_r(t0, t1) * widen();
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
        let t_far = real::min_r(t_far, t_max[lane]);
        t[lane] = t_near;
        hit |= ((t_near <= t_far) as u32) << lane;
    }
    (hit, t)
}

/// SSE: `minps`/`maxps` are `min_r`/`max_r`, as in `slab4::entries`.
#[cfg(lanes_sse)]
#[inline(always)]
pub fn entries(b: &Boxes4, c: usize, r: &Rays4, t_max: &[Real; 4]) -> (u32, [Real; 4]) {
    use core::arch::x86_64::*;
    // SAFETY: SSE is part of the x86-64 baseline; every load and store is of a whole
    // `[f32; 4]` (unaligned forms).
    unsafe {
        let ld = |a: &[f32; 4]| _mm_loadu_ps(a.as_ptr());
        let w = _mm_set1_ps(widen());
        let slab = |axis: usize| {
            let o = ld(&r.origin[axis]);
            let inv = ld(&r.inv_dir[axis]);
            let t0 = _mm_mul_ps(_mm_sub_ps(_mm_set1_ps(b.min[axis][c]), o), inv);
            let t1 = _mm_mul_ps(_mm_sub_ps(_mm_set1_ps(b.max[axis][c]), o), inv);
            (_mm_min_ps(t0, t1), _mm_mul_ps(_mm_max_ps(t0, t1), w))
        };
        let (nx, fx) = slab(0);
        let (ny, fy) = slab(1);
        let (nz, fz) = slab(2);
        let t_near = _mm_max_ps(_mm_max_ps(_mm_max_ps(nx, ny), nz), _mm_setzero_ps());
        let t_far = _mm_min_ps(_mm_min_ps(_mm_min_ps(fx, fy), fz), ld(t_max));
        let hit = _mm_movemask_ps(_mm_cmple_ps(t_near, t_far)) as u32;
        let mut t = [0.0f32; 4];
        _mm_storeu_ps(t.as_mut_ptr(), t_near);
        (hit, t)
    }
}

/// v128: `f32x4_pmin(b, a)` is `min_r(a, b)`, `f32x4_pmax(b, a)` is `max_r(a, b)`.
#[cfg(lanes_v128)]
#[inline(always)]
pub fn entries(b: &Boxes4, c: usize, r: &Rays4, t_max: &[Real; 4]) -> (u32, [Real; 4]) {
    use core::arch::wasm32::*;
    // SAFETY: each load reads one whole `[f32; 4]`; `v128_load` needs no alignment.
    let ld = |a: &[f32; 4]| unsafe { v128_load(a.as_ptr() as *const v128) };
    let min_r = |a: v128, b: v128| f32x4_pmin(b, a);
    let max_r = |a: v128, b: v128| f32x4_pmax(b, a);
    let w = f32x4_splat(widen());
    let slab = |axis: usize| {
        let o = ld(&r.origin[axis]);
        let inv = ld(&r.inv_dir[axis]);
        let t0 = f32x4_mul(f32x4_sub(f32x4_splat(b.min[axis][c]), o), inv);
        let t1 = f32x4_mul(f32x4_sub(f32x4_splat(b.max[axis][c]), o), inv);
        (min_r(t0, t1), f32x4_mul(max_r(t0, t1), w))
    };
    let (nx, fx) = slab(0);
    let (ny, fy) = slab(1);
    let (nz, fz) = slab(2);
    let t_near = max_r(max_r(max_r(nx, ny), nz), f32x4_splat(0.0));
    let t_far = min_r(min_r(min_r(fx, fy), fz), ld(t_max));
    let hit = i32x4_bitmask(f32x4_le(t_near, t_far)) as u32;
    let t = [
        f32x4_extract_lane::<0>(t_near),
        f32x4_extract_lane::<1>(t_near),
        f32x4_extract_lane::<2>(t_near),
        f32x4_extract_lane::<3>(t_near),
    ];
    (hit, t)
}

/// Targets without a 4-lane unit (and the f64 reference build): lane by lane.
#[cfg(not(lanes4))]
#[inline(always)]
pub fn entries(b: &Boxes4, c: usize, r: &Rays4, t_max: &[Real; 4]) -> (u32, [Real; 4]) {
    entries_scalar(b, c, r, t_max)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::accel::slab4::{self, SlabRay};

    /// Each lane equals `slab4::entries` for its ray and the box, bit for bit (entry distances
    /// of entered boxes, and which rays enter), on random boxes (flat ones too) and rays (aimed
    /// at a box's face planes, with their own `t_max`).
    #[test]
    fn each_lane_computes_what_the_one_ray_test_computes() {
        let mut rng = crate::test_rng::Rng::new(0x51AB_0044_u64);
        let mut rnd = || rng.signed() as Real;
        let mut hits = 0;
        for i in 0..50_000 {
            let mut b = Boxes4 {
                min: [[0.0; 4]; 3],
                max: [[0.0; 4]; 3],
            };
            for lane in 0..4 {
                for axis in 0..3 {
                    let c = rnd() * 4.0;
                    let h = if (i + lane + axis) % 8 == 0 {
                        0.0
                    } else {
                        rnd().abs()
                    };
                    b.min[axis][lane] = c - h;
                    b.max[axis][lane] = c + h;
                }
            }
            let eye = V3::new(rnd(), rnd(), rnd()) * 5.0;
            let mut o = [eye; 4];
            let mut inv = [V3::ONE; 4];
            let mut t_max = [0.0; 4];
            for l in 0..4 {
                if i % 3 == 0 {
                    o[l] += V3::new(rnd(), rnd(), rnd()) * 0.1;
                }
                let d = if (i + l) % 2 == 0 {
                    V3::new(rnd(), rnd(), rnd())
                } else {
                    V3::new(b.min[0][l], b.max[1][l], rnd()) - o[l]
                };
                inv[l] = V3::ONE / d;
                t_max[l] = if (i + l) % 3 == 0 {
                    Real::INFINITY
                } else {
                    rnd().abs() * 8.0
                };
            }
            if !inv.iter().all(|v| v.is_finite()) {
                continue;
            }
            let r = Rays4::new(o, inv);
            let one: [_; 4] =
                std::array::from_fn(|l| slab4::entries(&b, &SlabRay::new(o[l], inv[l]), t_max[l]));
            for c in 0..4 {
                let (hit, t) = entries(&b, c, &r, &t_max);
                assert_eq!(
                    (hit, t),
                    entries_scalar(&b, c, &r, &t_max),
                    "case {i} box {c}"
                );
                for l in 0..4 {
                    let want = one[l].hit >> c & 1;
                    assert_eq!(hit >> l & 1, want, "case {i} box {c} ray {l}");
                    if want != 0 {
                        assert_eq!(t[l].to_bits(), one[l].t[c].to_bits(), "case {i} box {c}");
                        hits += 1;
                    }
                }
            }
        }
        assert!(
            hits > 20_000,
            "too few entered boxes ({hits}) to test anything"
        );
    }
}
