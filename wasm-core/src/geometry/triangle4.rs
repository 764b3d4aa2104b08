//! The watertight triangle test (`triangle.rs`) on four triangles at once, for the BVH's leaves of
//! triangles stored as structure-of-arrays packs (`Tri4`). Built only where there is a 4-lane
//! unit (`ENABLED`: SSE2 natively on x86-64, v128 in the `+simd128` wasm build; never in the f64
//! build); elsewhere the leaves are tested triangle by triangle.
//!
//! Each lane runs the scalar test's operations on its triangle, in the same order and precision
//! (the edge functions' products in f64, as `difference_of_products`), up to and including the
//! `t < t_max` test on the scaled `t`; a lane that passes then continues in the scalar code
//! (`triangle::accept`, on the lane's own values), so the candidate is the scalar test's bit for
//! bit. The scalar test's re-computation of an edge function that is exactly 0 is the same
//! expression in f32 builds, so it is not repeated here. The lanes share one `t_max` (the best
//! distance before the pack); a passing lane is re-checked with the best distance at its turn,
//! lanes in order, so a leaf reports what the triangle-by-triangle loop reports (`within`).

use super::triangle::{accept, within, Shear, Sheared};
use super::{Candidate, Ray};
use crate::real::{Real, V3};

/// Whether packs are built and used on this target.
pub const ENABLED: bool = cfg!(lanes4);

/// Four triangles: `v[vertex][axis][lane]`. Unused lanes hold a triangle with three equal
/// vertices, which no ray hits (`det` is exactly 0).
#[derive(Debug, Clone, Copy)]
#[repr(C, align(16))]
pub struct Tri4 {
    pub v: [[[Real; 4]; 3]; 3],
}

impl Tri4 {
    /// The pack of up to four triangles (vertices counter-clockwise from the front).
    pub fn new(tris: &[[V3; 3]]) -> Tri4 {
        let mut v = [[[0.0; 4]; 3]; 3];
        for (lane, p) in tris.iter().take(4).enumerate() {
            for (i, vertex) in p.iter().enumerate() {
                for axis in 0..3 {
                    v[i][axis][lane] = vertex[axis];
                }
            }
        }
        Tri4 { v }
    }
}

/// The lanes' values up to the `t_max` test, and the mask of lanes (among those asked for) that
/// passed it; made only when one did.
struct Front {
    pass: u32,
    /// `[vertex][axis][lane]` in the sheared frame (axes permuted: x, y, z).
    p: [[[Real; 4]; 3]; 3],
    e: [[Real; 4]; 3],
    det: [Real; 4],
    t_scaled: [Real; 4],
}

/// The lanes of `pack` among `lanes` (a mask) that the ray hits nearer than the best so far, in
/// lane order: `on_hit(lane, candidate)` is called for each and returns the new best distance
/// (`t_max` for any-hit, which stops at the first). `tris(lane)` gives the lane's vertices.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub fn test<F: FnMut(usize, Candidate) -> Option<Real>>(
    pack: &Tri4,
    lanes: u32,
    ray: &Ray,
    shear: &Shear,
    mut t_max: Real,
    conservative: bool,
    tris: impl Fn(usize) -> [V3; 3],
    mut on_hit: F,
) -> bool {
    // Most packs have no lane that passes: they return before any lane's values are stored.
    let Some(f) = front(pack, ray, shear, t_max, lanes) else {
        return false;
    };
    let mut bits = f.pass;
    while bits != 0 {
        let lane = bits.trailing_zeros() as usize;
        bits &= bits - 1;
        if !within(f.t_scaled[lane], f.det[lane], t_max) {
            continue;
        }
        let at = |i: usize| V3::new(f.p[i][0][lane], f.p[i][1][lane], f.p[i][2][lane]);
        let s = Sheared {
            p: [at(0), at(1), at(2)],
            e: [f.e[0][lane], f.e[1][lane], f.e[2][lane]],
            det: f.det[lane],
            t_scaled: f.t_scaled[lane],
        };
        if let Some(c) = accept(ray, &tris(lane), &s, conservative) {
            match on_hit(lane, c) {
                Some(t) => t_max = t,
                None => return true,
            }
        }
    }
    false
}

#[cfg(lanes_sse)]
#[inline(always)]
fn front(pack: &Tri4, ray: &Ray, shear: &Shear, t_max: Real, lanes: u32) -> Option<Front> {
    use core::arch::x86_64::*;
    let ([kx, ky, kz], [sx, sy, sz]) = shear.axes();
    let o = ray.origin;
    // SAFETY: SSE2 is part of the x86-64 baseline; every load and store is of a whole
    // `[f32; 4]` (unaligned forms).
    unsafe {
        let ld = |a: &[f32; 4]| _mm_loadu_ps(a.as_ptr());
        let (ox, oy, oz) = (_mm_set1_ps(o[kx]), _mm_set1_ps(o[ky]), _mm_set1_ps(o[kz]));
        let (vsx, vsy, vsz) = (_mm_set1_ps(sx), _mm_set1_ps(sy), _mm_set1_ps(sz));
        // p − o, permuted, then x += sx·z, y += sy·z (the scalar test's order).
        let vert = |i: usize| {
            let v = &pack.v[i];
            let z = _mm_sub_ps(ld(&v[kz]), oz);
            let x = _mm_add_ps(_mm_sub_ps(ld(&v[kx]), ox), _mm_mul_ps(vsx, z));
            let y = _mm_add_ps(_mm_sub_ps(ld(&v[ky]), oy), _mm_mul_ps(vsy, z));
            (x, y, z)
        };
        let (p0x, p0y, p0z) = vert(0);
        let (p1x, p1y, p1z) = vert(1);
        let (p2x, p2y, p2z) = vert(2);
        // a·b − c·d in f64, rounded once to f32: four lanes at a time where the CPU has AVX
        // (the native build for the building machine), else two. The same IEEE operations on
        // each lane either way: an exact widening, an f64 product each, an f64 difference, one
        // rounding to f32.
        #[cfg(target_feature = "avx")]
        let dop = |a: __m128, b: __m128, c: __m128, d: __m128| {
            let ab = _mm256_mul_pd(_mm256_cvtps_pd(a), _mm256_cvtps_pd(b));
            let cd = _mm256_mul_pd(_mm256_cvtps_pd(c), _mm256_cvtps_pd(d));
            _mm256_cvtpd_ps(_mm256_sub_pd(ab, cd))
        };
        #[cfg(not(target_feature = "avx"))]
        let dop = |a: __m128, b: __m128, c: __m128, d: __m128| {
            let half = |a: __m128, b: __m128, c: __m128, d: __m128| {
                let ab = _mm_mul_pd(_mm_cvtps_pd(a), _mm_cvtps_pd(b));
                let cd = _mm_mul_pd(_mm_cvtps_pd(c), _mm_cvtps_pd(d));
                _mm_cvtpd_ps(_mm_sub_pd(ab, cd))
            };
            let hi = |x: __m128| _mm_movehl_ps(x, x);
            _mm_movelh_ps(half(a, b, c, d), half(hi(a), hi(b), hi(c), hi(d)))
        };
        let e0 = dop(p1x, p2y, p1y, p2x);
        let e1 = dop(p2x, p0y, p2y, p0x);
        let e2 = dop(p0x, p1y, p0y, p1x);
        let zero = _mm_setzero_ps();
        let or3 = |a: __m128, b: __m128, c: __m128| _mm_or_ps(_mm_or_ps(a, b), c);
        let neg = or3(
            _mm_cmplt_ps(e0, zero),
            _mm_cmplt_ps(e1, zero),
            _mm_cmplt_ps(e2, zero),
        );
        let pos = or3(
            _mm_cmpgt_ps(e0, zero),
            _mm_cmpgt_ps(e1, zero),
            _mm_cmpgt_ps(e2, zero),
        );
        let det = _mm_add_ps(_mm_add_ps(e0, e1), e2);
        let (p0z, p1z, p2z) = (
            _mm_mul_ps(p0z, vsz),
            _mm_mul_ps(p1z, vsz),
            _mm_mul_ps(p2z, vsz),
        );
        let ts = _mm_add_ps(
            _mm_add_ps(_mm_mul_ps(e0, p0z), _mm_mul_ps(e1, p1z)),
            _mm_mul_ps(e2, p2z),
        );
        let tm = _mm_mul_ps(_mm_set1_ps(t_max), det);
        // det < 0 needs ts < 0 and ts > t_max·det; det > 0 needs ts > 0 and ts < t_max·det.
        let bad_neg = _mm_andnot_ps(
            _mm_and_ps(_mm_cmplt_ps(ts, zero), _mm_cmpgt_ps(ts, tm)),
            _mm_cmplt_ps(det, zero),
        );
        let bad_pos = _mm_andnot_ps(
            _mm_and_ps(_mm_cmpgt_ps(ts, zero), _mm_cmplt_ps(ts, tm)),
            _mm_cmpgt_ps(det, zero),
        );
        let bad = or3(
            _mm_and_ps(neg, pos),
            _mm_cmpeq_ps(det, zero),
            _mm_or_ps(bad_neg, bad_pos),
        );
        let pass = !(_mm_movemask_ps(bad) as u32) & lanes & 0xF;
        if pass == 0 {
            return None;
        }
        let unpack = |v: __m128| {
            let mut a = [0.0f32; 4];
            _mm_storeu_ps(a.as_mut_ptr(), v);
            a
        };
        Some(Front {
            pass,
            p: [
                [unpack(p0x), unpack(p0y), unpack(p0z)],
                [unpack(p1x), unpack(p1y), unpack(p1z)],
                [unpack(p2x), unpack(p2y), unpack(p2z)],
            ],
            e: [unpack(e0), unpack(e1), unpack(e2)],
            det: unpack(det),
            t_scaled: unpack(ts),
        })
    }
}

#[cfg(lanes_v128)]
#[inline(always)]
fn front(pack: &Tri4, ray: &Ray, shear: &Shear, t_max: Real, lanes: u32) -> Option<Front> {
    use core::arch::wasm32::*;
    let ([kx, ky, kz], [sx, sy, sz]) = shear.axes();
    let o = ray.origin;
    // SAFETY: each load reads one whole `[f32; 4]`; `v128_load` needs no alignment.
    let ld = |a: &[f32; 4]| unsafe { v128_load(a.as_ptr() as *const v128) };
    let (ox, oy, oz) = (f32x4_splat(o[kx]), f32x4_splat(o[ky]), f32x4_splat(o[kz]));
    let (vsx, vsy, vsz) = (f32x4_splat(sx), f32x4_splat(sy), f32x4_splat(sz));
    let vert = |i: usize| {
        let v = &pack.v[i];
        let z = f32x4_sub(ld(&v[kz]), oz);
        let x = f32x4_add(f32x4_sub(ld(&v[kx]), ox), f32x4_mul(vsx, z));
        let y = f32x4_add(f32x4_sub(ld(&v[ky]), oy), f32x4_mul(vsy, z));
        (x, y, z)
    };
    let (p0x, p0y, p0z) = vert(0);
    let (p1x, p1y, p1z) = vert(1);
    let (p2x, p2y, p2z) = vert(2);
    let dop = |a: v128, b: v128, c: v128, d: v128| {
        let half = |a: v128, b: v128, c: v128, d: v128| {
            let w = f64x2_promote_low_f32x4;
            f32x4_demote_f64x2_zero(f64x2_sub(f64x2_mul(w(a), w(b)), f64x2_mul(w(c), w(d))))
        };
        let hi = |x: v128| i32x4_shuffle::<2, 3, 2, 3>(x, x);
        i32x4_shuffle::<0, 1, 4, 5>(half(a, b, c, d), half(hi(a), hi(b), hi(c), hi(d)))
    };
    let e0 = dop(p1x, p2y, p1y, p2x);
    let e1 = dop(p2x, p0y, p2y, p0x);
    let e2 = dop(p0x, p1y, p0y, p1x);
    let zero = f32x4_splat(0.0);
    let or3 = |a: v128, b: v128, c: v128| v128_or(v128_or(a, b), c);
    let neg = or3(f32x4_lt(e0, zero), f32x4_lt(e1, zero), f32x4_lt(e2, zero));
    let pos = or3(f32x4_gt(e0, zero), f32x4_gt(e1, zero), f32x4_gt(e2, zero));
    let det = f32x4_add(f32x4_add(e0, e1), e2);
    let (p0z, p1z, p2z) = (
        f32x4_mul(p0z, vsz),
        f32x4_mul(p1z, vsz),
        f32x4_mul(p2z, vsz),
    );
    let ts = f32x4_add(
        f32x4_add(f32x4_mul(e0, p0z), f32x4_mul(e1, p1z)),
        f32x4_mul(e2, p2z),
    );
    let tm = f32x4_mul(f32x4_splat(t_max), det);
    let bad_neg = v128_andnot(
        f32x4_lt(det, zero),
        v128_and(f32x4_lt(ts, zero), f32x4_gt(ts, tm)),
    );
    let bad_pos = v128_andnot(
        f32x4_gt(det, zero),
        v128_and(f32x4_gt(ts, zero), f32x4_lt(ts, tm)),
    );
    let bad = or3(
        v128_and(neg, pos),
        f32x4_eq(det, zero),
        v128_or(bad_neg, bad_pos),
    );
    let pass = !(i32x4_bitmask(bad) as u32) & lanes & 0xF;
    if pass == 0 {
        return None;
    }
    let unpack = |v: v128| {
        [
            f32x4_extract_lane::<0>(v),
            f32x4_extract_lane::<1>(v),
            f32x4_extract_lane::<2>(v),
            f32x4_extract_lane::<3>(v),
        ]
    };
    Some(Front {
        pass,
        p: [
            [unpack(p0x), unpack(p0y), unpack(p0z)],
            [unpack(p1x), unpack(p1y), unpack(p1z)],
            [unpack(p2x), unpack(p2y), unpack(p2z)],
        ],
        e: [unpack(e0), unpack(e1), unpack(e2)],
        det: unpack(det),
        t_scaled: unpack(ts),
    })
}

/// Targets without packs never call `test` (`ENABLED` is false); this keeps them compiling.
#[cfg(not(lanes4))]
#[inline(always)]
fn front(_: &Tri4, _: &Ray, _: &Shear, _: Real, _: u32) -> Option<Front> {
    unreachable!("triangle packs are not built on this target")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::triangle::candidate_sheared;

    /// A pack reports what the triangle-by-triangle loop reports (each triangle tested with the
    /// best distance so far; the first of equals kept), candidate for candidate, on random packs
    /// with degenerate triangles and rays aimed at their vertices and edges.
    #[test]
    fn a_pack_reports_what_the_scalar_loop_reports() {
        if !ENABLED {
            return;
        }
        let mut rng = crate::test_rng::Rng::new(0x7A14_u64);
        let mut rnd = || rng.signed() as Real;
        let mut hits = 0;
        for i in 0..50_000 {
            let c = V3::new(rnd(), rnd(), rnd());
            let mut tris: Vec<[V3; 3]> = (0..4)
                .map(|_| [0; 3].map(|_| c + V3::new(rnd(), rnd(), rnd()) * 0.7))
                .collect();
            if i % 7 == 0 {
                tris[1][2] = tris[1][0];
            }
            if i % 5 == 0 {
                tris[2] = tris[0];
            }
            let n = 1 + i % 4;
            let origin = V3::new(rnd(), rnd(), rnd()) * 4.0;
            let target = match i % 3 {
                0 => tris[0][1],
                1 => (tris[1][0] + tris[1][2]) * 0.5,
                _ => c + V3::new(rnd(), rnd(), rnd()) * 0.5,
            };
            let ray = Ray {
                origin,
                dir: crate::real::unit(target - origin),
            };
            let shear = Shear::new(ray.dir);
            let t0 = if i % 2 == 0 {
                Real::INFINITY
            } else {
                rnd().abs() * 5.0
            };
            for conservative in [true, false] {
                let mut want = None;
                let mut t_best = t0;
                for (k, p) in tris[..n].iter().enumerate() {
                    if let Some(h) = candidate_sheared(&ray, &shear, p, t_best, conservative) {
                        t_best = h.t;
                        want = Some((k, h.t, h.b));
                    }
                }
                let mut got = None;
                let pack = Tri4::new(&tris[..n]);
                test(
                    &pack,
                    (1 << n) - 1,
                    &ray,
                    &shear,
                    t0,
                    conservative,
                    |k| tris[k],
                    |k, h| {
                        got = Some((k, h.t, h.b));
                        Some(h.t)
                    },
                );
                assert_eq!(
                    got, want,
                    "case {i}, {n} lanes, conservative {conservative}"
                );
                hits += want.is_some() as usize;
            }
        }
        assert!(hits > 10_000, "too few hits ({hits}) to test anything");
    }
}
