//! Ray–sphere intersection, the numerically stable form of Ray Tracing Gems ch. 7: the
//! discriminant from the perpendicular distance (no `b² − 4ac` cancellation for small or distant
//! spheres) and each root from the formula that avoids subtracting nearly equal numbers. The hit
//! point is projected back onto the sphere, so its error bound is a few ulps of its magnitude.

use super::{Candidate, GeomHit, Ray};
use crate::real::{gamma, max_elem, Real, V3};

/// The ray's quadratic against one sphere, up to the discriminant: what the 4-wide test
/// (`sphere4.rs`) computes per lane, operation for operation, before it hands a lane whose
/// discriminant is not negative to `accept`.
#[derive(Debug, Clone, Copy)]
pub struct Quadratic {
    /// `origin − center`.
    pub f: V3,
    /// `d · d` (1 for a unit direction, up to rounding).
    pub a: Real,
    /// `−f · d`.
    pub b_half: Real,
    /// `r² − |perp|²`, the squared half-chord times `a`'s scale: negative for a miss.
    pub disc: Real,
}

/// `conservative`: reject roots within their rounding error of 0 (see `Shape::intersect_with`).
/// Only the root is computed here; `finish` makes the hit (closest-hit loops call it once).
#[inline(always)]
pub fn candidate(
    ray: &Ray,
    center: V3,
    radius: Real,
    t_max: Real,
    conservative: bool,
) -> Option<Candidate> {
    let d = ray.dir;
    let f = ray.origin - center;
    let a = d.dot(d);
    if !(a > 0.0) || !a.is_finite() {
        return None;
    }
    let b_half = -f.dot(d);
    // Squared distance from the centre to the ray's line, computed from the perpendicular part of f.
    let perp = f + (b_half / a) * d;
    let r2 = radius * radius;
    let disc = r2 - perp.dot(perp);
    if !(disc >= 0.0) {
        return None;
    }
    accept(
        d,
        &Quadratic { f, a, b_half, disc },
        radius,
        r2,
        t_max,
        conservative,
    )
}

/// The rest of `candidate` for a quadratic whose discriminant is not negative (`quad.disc >= 0`),
/// `a` positive and finite: the nearer root past 0 (tested conservatively or not) and below
/// `t_max`. `r2` is `radius * radius`.
#[inline(always)]
pub fn accept(
    d: V3,
    quad: &Quadratic,
    radius: Real,
    r2: Real,
    t_max: Real,
    conservative: bool,
) -> Option<Candidate> {
    let Quadratic { f, a, b_half, disc } = *quad;
    let c = f.dot(f) - r2;
    let q = b_half + (a * disc).sqrt().copysign(b_half);
    let (mut t0, mut t1) = (c / q, q / a);
    if t0 > t1 {
        std::mem::swap(&mut t0, &mut t1);
    }
    // The roots carry a rounding error that grows with the distance to the sphere; a root inside
    // that band cannot be told from 0 and is rejected (pbrt's conservative `t > 0` test).
    let t = if !conservative {
        if t0 > 0.0 {
            t0
        } else if t1 > 0.0 {
            t1
        } else {
            return None;
        }
    } else {
        // `t_err = γ(8)(|f| + r)/√a` needs two square roots; most roots are far beyond it, which
        // a bound without roots shows (|f| ≤ |f|₁, √a ≥ max|dᵢ|; γ(9) covers this bound's own
        // rounding), so the exact bound is computed only for roots near 0. Same decisions.
        let d_max = max_elem(d.abs());
        let quick = gamma(9) * (f.abs().element_sum() + radius);
        let clear = |t: Real| t * d_max > quick;
        if clear(t0) {
            t0
        } else {
            let t_err = gamma(8) * (f.length() + radius) / a.sqrt();
            if t0 > t_err {
                t0
            } else if clear(t1) || t1 > t_err {
                t1
            } else {
                return None;
            }
        }
    };
    if !(t < t_max) {
        return None;
    }
    Some(Candidate { t, b: [0.0; 3] })
}

/// The hit at root `t`, projected back onto the sphere; `None` only if the hit is the centre.
#[inline]
pub fn finish(ray: &Ray, center: V3, radius: Real, t: Real) -> Option<GeomHit> {
    let d = ray.dir;
    let f = ray.origin - center;
    // The hit's offset from the centre, as `f + t·d` from the origin's offset `f` (computed once,
    // with the error of the small numbers near the sphere), not as `(origin + t·d) − center`:
    // for a sphere far from the local frame's origin that difference of two large coordinates
    // loses their precision, and for a sphere a few ulps wide (10^-3 at 10^4 in f32) it put the
    // normal, and so the projected hit point, on the wrong side of the sphere. Hard case 2.
    let local = f + t * d;
    let len = local.length();
    if !(len > 0.0) {
        return None;
    }
    let normal = local / len;
    let point = center + normal * radius;
    let p_error = gamma(6) * (center.abs() + (normal * radius).abs());
    Some(GeomHit {
        t,
        point,
        p_error,
        front_normal: normal,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The root-free bound must only ever skip the exact bound where the exact one agrees: the
    /// candidate must equal one that always computes `t_err` exactly.
    #[test]
    fn the_quick_bound_decides_as_the_exact_one() {
        fn reference(ray: &Ray, center: V3, radius: Real) -> Option<Real> {
            let d = ray.dir;
            let f = ray.origin - center;
            let a = d.dot(d);
            let b_half = -f.dot(d);
            let perp = f + (b_half / a) * d;
            let r2 = radius * radius;
            let disc = r2 - perp.dot(perp);
            if !(disc >= 0.0) {
                return None;
            }
            let c = f.dot(f) - r2;
            let q = b_half + (a * disc).sqrt().copysign(b_half);
            let (mut t0, mut t1) = (c / q, q / a);
            if t0 > t1 {
                std::mem::swap(&mut t0, &mut t1);
            }
            let t_err = gamma(8) * (f.length() + radius) / a.sqrt();
            [t0, t1].into_iter().find(|&t| t > t_err)
        }
        let mut rng = crate::test_rng::Rng::new(0x2545F4914F6CDD1Du64);
        let mut rnd = || rng.signed();
        let (mut hits, mut near_zero) = (0, 0);
        for i in 0..200_000 {
            let center = V3::new(rnd() as Real, rnd() as Real, rnd() as Real) * 3.0;
            let radius = (0.05 + rnd().abs() * 2.0) as Real;
            let dir = crate::real::unit(V3::new(rnd() as Real, rnd() as Real, rnd() as Real));
            // Half the rays start on the sphere (as spawned rays do), half anywhere.
            let origin = if i % 2 == 0 {
                center
                    + crate::real::unit(V3::new(rnd() as Real, rnd() as Real, rnd() as Real))
                        * radius
            } else {
                V3::new(rnd() as Real, rnd() as Real, rnd() as Real) * 4.0
            };
            let ray = Ray { origin, dir };
            let got = candidate(&ray, center, radius, Real::INFINITY, true).map(|c| c.t);
            let want = reference(&ray, center, radius);
            assert_eq!(got, want, "ray {ray:?}, sphere {center:?} r {radius}");
            hits += got.is_some() as usize;
            near_zero += (i % 2 == 0 && got.is_some()) as usize;
        }
        assert!(
            hits > 50_000 && near_zero > 20_000,
            "{hits} hits, {near_zero} from the surface"
        );
    }
}
