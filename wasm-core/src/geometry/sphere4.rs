//! The sphere test (`sphere.rs`) on four spheres at once, for the BVH's leaves of spheres stored
//! as structure-of-arrays packs (`Sphere4`). Built where triangle packs are (`ENABLED`: SSE2
//! natively on x86-64, v128 in the `+simd128` wasm build; never in the f64 build); elsewhere the
//! leaves are tested sphere by sphere.
//!
//! Each lane computes the scalar test's quadratic up to its discriminant — `f = o − c`,
//! `b_half = −(f·d)`, `perp = f + (b_half/a)·d`, `disc = r² − perp·perp`, every dot product as
//! glam's `(x·x + y·y) + z·z` and the negation a sign flip, not `0 − x` — so the lanes that pass
//! `disc ≥ 0` are exactly those the scalar test does not reject there. A passing lane continues
//! in the scalar code (`sphere::accept`, on the lane's own values) with the best distance at its
//! turn, lanes in order, so a leaf reports what the sphere-by-sphere loop reports, candidate for
//! candidate. Most rays miss most spheres of a leaf: for them the pack is the whole test.

use super::sphere::{accept, Quadratic};
use super::{Candidate, Ray};
use crate::real::{Real, V3};

/// Whether packs are built and used on this target (the same targets as triangle packs).
pub const ENABLED: bool = super::triangle4::ENABLED;

/// Four spheres: `c[axis][lane]`, `r[lane]` and `r2[lane] = r·r` (rounded as the scalar test
/// rounds it). An unused lane has `r2 = −∞`, so its discriminant is never ≥ 0.
#[derive(Debug, Clone, Copy)]
#[repr(C, align(16))]
pub struct Sphere4 {
    pub c: [[Real; 4]; 3],
    pub r: [Real; 4],
    pub r2: [Real; 4],
}

impl Sphere4 {
    /// The pack of up to four spheres (centre, radius).
    pub fn new(spheres: &[(V3, Real)]) -> Sphere4 {
        let mut pack = Sphere4 {
            c: [[0.0; 4]; 3],
            r: [0.0; 4],
            r2: [Real::NEG_INFINITY; 4],
        };
        for (lane, &(center, radius)) in spheres.iter().take(4).enumerate() {
            for axis in 0..3 {
                pack.c[axis][lane] = center[axis];
            }
            pack.r[lane] = radius;
            pack.r2[lane] = radius * radius;
        }
        pack
    }

    fn center(&self, lane: usize) -> V3 {
        V3::new(self.c[0][lane], self.c[1][lane], self.c[2][lane])
    }
}

/// The lanes' quadratics, and the mask of lanes (among those asked for) whose discriminant is
/// not negative; made only when there is one.
struct Front {
    pass: u32,
    f: [[Real; 4]; 3],
    b_half: [Real; 4],
    disc: [Real; 4],
}

/// The lanes of `pack` among `lanes` (a mask) that the ray hits nearer than the best so far, in
/// lane order: `on_hit(lane, candidate)` is called for each and returns the new best distance
/// (`None` for any-hit, which stops at the first; `test` then returns true).
#[inline(always)]
pub fn test<F: FnMut(usize, Candidate) -> Option<Real>>(
    pack: &Sphere4,
    lanes: u32,
    ray: &Ray,
    mut t_max: Real,
    conservative: bool,
    mut on_hit: F,
) -> bool {
    let d = ray.dir;
    let a = d.dot(d);
    // The scalar test's first rejection, the same for every lane.
    if !(a > 0.0) || !a.is_finite() {
        return false;
    }
    // Most packs have no lane that passes: they return before any lane's values are stored.
    let Some(f) = front(pack, ray, a, lanes) else {
        return false;
    };
    let mut bits = f.pass;
    while bits != 0 {
        let lane = bits.trailing_zeros() as usize;
        bits &= bits - 1;
        let quad = Quadratic {
            f: V3::new(f.f[0][lane], f.f[1][lane], f.f[2][lane]),
            a,
            b_half: f.b_half[lane],
            disc: f.disc[lane],
        };
        debug_assert_eq!(quad.f, ray.origin - pack.center(lane));
        if let Some(c) = accept(d, &quad, pack.r[lane], pack.r2[lane], t_max, conservative) {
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
fn front(pack: &Sphere4, ray: &Ray, a: Real, lanes: u32) -> Option<Front> {
    use core::arch::x86_64::*;
    let (o, d) = (ray.origin, ray.dir);
    // SAFETY: SSE is part of the x86-64 baseline; every load and store is of a whole
    // `[f32; 4]` (unaligned forms).
    unsafe {
        let ld = |v: &[f32; 4]| _mm_loadu_ps(v.as_ptr());
        let (dx, dy, dz) = (_mm_set1_ps(d.x), _mm_set1_ps(d.y), _mm_set1_ps(d.z));
        let fx = _mm_sub_ps(_mm_set1_ps(o.x), ld(&pack.c[0]));
        let fy = _mm_sub_ps(_mm_set1_ps(o.y), ld(&pack.c[1]));
        let fz = _mm_sub_ps(_mm_set1_ps(o.z), ld(&pack.c[2]));
        let dot = |ax: __m128, ay: __m128, az: __m128, bx: __m128, by: __m128, bz: __m128| {
            _mm_add_ps(
                _mm_add_ps(_mm_mul_ps(ax, bx), _mm_mul_ps(ay, by)),
                _mm_mul_ps(az, bz),
            )
        };
        let b_half = _mm_xor_ps(dot(fx, fy, fz, dx, dy, dz), _mm_set1_ps(-0.0));
        let s = _mm_div_ps(b_half, _mm_set1_ps(a));
        let px = _mm_add_ps(fx, _mm_mul_ps(s, dx));
        let py = _mm_add_ps(fy, _mm_mul_ps(s, dy));
        let pz = _mm_add_ps(fz, _mm_mul_ps(s, dz));
        let disc = _mm_sub_ps(ld(&pack.r2), dot(px, py, pz, px, py, pz));
        let pass = _mm_movemask_ps(_mm_cmpge_ps(disc, _mm_setzero_ps())) as u32 & lanes;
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
            f: [unpack(fx), unpack(fy), unpack(fz)],
            b_half: unpack(b_half),
            disc: unpack(disc),
        })
    }
}

#[cfg(lanes_v128)]
#[inline(always)]
fn front(pack: &Sphere4, ray: &Ray, a: Real, lanes: u32) -> Option<Front> {
    use core::arch::wasm32::*;
    let (o, d) = (ray.origin, ray.dir);
    // SAFETY: each load reads one whole `[f32; 4]`; `v128_load` needs no alignment.
    let ld = |v: &[f32; 4]| unsafe { v128_load(v.as_ptr() as *const v128) };
    let (dx, dy, dz) = (f32x4_splat(d.x), f32x4_splat(d.y), f32x4_splat(d.z));
    let fx = f32x4_sub(f32x4_splat(o.x), ld(&pack.c[0]));
    let fy = f32x4_sub(f32x4_splat(o.y), ld(&pack.c[1]));
    let fz = f32x4_sub(f32x4_splat(o.z), ld(&pack.c[2]));
    let dot = |ax: v128, ay: v128, az: v128, bx: v128, by: v128, bz: v128| {
        f32x4_add(
            f32x4_add(f32x4_mul(ax, bx), f32x4_mul(ay, by)),
            f32x4_mul(az, bz),
        )
    };
    let b_half = f32x4_neg(dot(fx, fy, fz, dx, dy, dz));
    let s = f32x4_div(b_half, f32x4_splat(a));
    let px = f32x4_add(fx, f32x4_mul(s, dx));
    let py = f32x4_add(fy, f32x4_mul(s, dy));
    let pz = f32x4_add(fz, f32x4_mul(s, dz));
    let disc = f32x4_sub(ld(&pack.r2), dot(px, py, pz, px, py, pz));
    let pass = i32x4_bitmask(f32x4_ge(disc, f32x4_splat(0.0))) as u32 & lanes;
    if pass == 0 {
        return None;
    }
    let unpack = |v: v128| {
        let mut a = [0.0f32; 4];
        // SAFETY: the store writes one whole `[f32; 4]`; `v128_store` needs no alignment.
        unsafe { v128_store(a.as_mut_ptr() as *mut v128, v) };
        a
    };
    Some(Front {
        pass,
        f: [unpack(fx), unpack(fy), unpack(fz)],
        b_half: unpack(b_half),
        disc: unpack(disc),
    })
}

/// Targets without packs never call `test` (`ENABLED` is false); this keeps them compiling.
#[cfg(not(lanes4))]
#[inline(always)]
fn front(_: &Sphere4, _: &Ray, _: Real, _: u32) -> Option<Front> {
    unreachable!("sphere packs are not built on this target")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::sphere::candidate;

    /// A pack reports what the sphere-by-sphere loop reports (each sphere tested with the best
    /// distance so far; the first of equals kept), candidate for candidate, on random packs with
    /// equal, nested, tiny and huge spheres and rays starting on their surfaces, grazing them and
    /// with a signed-zero `b_half` (a ray through the centre's plane).
    #[test]
    fn a_pack_reports_what_the_scalar_loop_reports() {
        if !ENABLED {
            return;
        }
        let mut rng = crate::test_rng::Rng::new(0x5EED_5F4E_u64);
        let mut rnd = || rng.signed() as Real;
        let (mut hits, mut checked) = (0, 0);
        for i in 0..60_000 {
            let c = V3::new(rnd(), rnd(), rnd());
            let mut spheres: Vec<(V3, Real)> = (0..4)
                .map(|_| (c + V3::new(rnd(), rnd(), rnd()), 0.05 + rnd().abs()))
                .collect();
            match i % 6 {
                0 => spheres[2] = spheres[0],
                1 => spheres[1].1 = 0.0,
                2 => spheres[3].1 = 1e-4,
                3 => spheres[1] = (spheres[0].0, spheres[0].1 * 0.5),
                4 => spheres[0].1 = 1e4,
                _ => {}
            }
            let n = 1 + i % 4;
            let k = i / 4 % n;
            let (sc, sr) = spheres[k];
            let on = |v: V3| sc + crate::real::unit(v) * sr;
            let origin = match i % 5 {
                // From the surface of one of them (a spawned ray), inward or outward.
                0 | 1 => on(V3::new(rnd(), rnd(), rnd())),
                2 => V3::new(rnd(), 0.0, rnd()) * 4.0 + V3::new(0.0, sc.y, 0.0),
                _ => V3::new(rnd(), rnd(), rnd()) * 4.0,
            };
            let target = match i % 3 {
                // Grazing: aimed at the sphere's rim as seen from the origin's side.
                0 => on(V3::new(rnd(), rnd(), rnd())),
                1 => sc,
                _ => c + V3::new(rnd(), rnd(), rnd()) * 2.0,
            };
            let ray = Ray {
                origin,
                dir: crate::real::unit(target - origin),
            };
            let t0 = if i % 2 == 0 {
                Real::INFINITY
            } else {
                rnd().abs() * 5.0
            };
            for conservative in [true, false] {
                let mut want = None;
                let mut t_best = t0;
                for (k, &(center, radius)) in spheres[..n].iter().enumerate() {
                    if let Some(h) = candidate(&ray, center, radius, t_best, conservative) {
                        t_best = h.t;
                        want = Some((k, h.t));
                    }
                }
                let mut got = None;
                let pack = Sphere4::new(&spheres[..n]);
                test(&pack, (1 << n) - 1, &ray, t0, conservative, |k, h| {
                    got = Some((k, h.t));
                    Some(h.t)
                });
                assert_eq!(
                    got, want,
                    "case {i}, {n} lanes, conservative {conservative}"
                );
                // Any-hit: a hit exactly when the loop finds one below t0.
                let any = test(&pack, (1 << n) - 1, &ray, t0, conservative, |_, _| None);
                assert_eq!(any, want.is_some(), "case {i}, any-hit");
                hits += want.is_some() as usize;
                checked += 1;
            }
        }
        assert!(
            hits > 30_000,
            "too few hits ({hits} of {checked}) to test anything"
        );
    }

    /// Rays the scalar test rejects before its discriminant (zero, NaN or infinite direction)
    /// are rejected by the pack too.
    #[test]
    fn degenerate_rays_hit_nothing() {
        if !ENABLED {
            return;
        }
        let pack = Sphere4::new(&[(V3::ZERO, 1.0), (V3::X, 2.0)]);
        for dir in [
            V3::ZERO,
            V3::splat(Real::NAN),
            V3::new(Real::INFINITY, 0.0, 0.0),
        ] {
            let ray = Ray {
                origin: V3::new(0.0, 0.0, -5.0),
                dir,
            };
            assert!(!test(&pack, 0b11, &ray, Real::INFINITY, true, |_, _| Some(
                0.0
            )));
        }
    }
}
