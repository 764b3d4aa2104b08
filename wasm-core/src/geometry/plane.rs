//! Ray–plane intersection. The hit point is projected back onto the plane, so its error along
//! the normal is a few ulps of the coordinates involved.

use super::{Candidate, GeomHit, Ray};
use crate::real::{gamma, Real, V3};

/// `conservative`: reject hits within t's rounding error of 0 (see `Shape::intersect_with`).
/// Only the ray parameter is computed here; `finish` makes the hit (closest-hit loops call it once).
#[inline(always)]
pub fn candidate(
    ray: &Ray,
    point: V3,
    normal: V3,
    t_max: Real,
    conservative: bool,
) -> Option<Candidate> {
    let denom = ray.dir.dot(normal);
    // Parallel rays (denom 0) and NaN both fail `!= 0`. The conservative test also asks that
    // the sign of `d·n` be certain, i.e. that it exceed its rounding error (two products and two
    // sums): below that the ray is parallel as far as the arithmetic can tell, and a wrong sign
    // turns a ray leaving the plane at grazing into a far-away hit of the same plane.
    let denom_floor = if conservative {
        gamma(3) * ray.dir.abs().dot(normal.abs())
    } else {
        0.0
    };
    if !(denom != 0.0 && denom.abs() > denom_floor) {
        return None;
    }
    let a = point - ray.origin;
    let t = a.dot(normal) / denom;
    // The numerator's rounding error is bounded by the terms it sums, |(point − origin)ᵢ·nᵢ|
    // (one rounded subtraction, one product, two sums: γ(4); γ(5) allows for the rounded |aᵢ|),
    // so a `t` above that bound has the right sign. The bound used to be
    // γ(4)·(|point| + |origin|)·|n|, proportional to the absolute coordinates: far from the local
    // frame's origin (10^4 in f32) it rejected true hits up to ~0.02/|cos| away, so rays starting
    // near a plane passed through it (hard case 2: plane 10^-3 and 1 at 10^4).
    let t_err = if conservative {
        gamma(5) * a.abs().dot(normal.abs()) / denom.abs()
    } else {
        0.0
    };
    if !(t > t_err && t < t_max) {
        return None;
    }
    Some(Candidate { t, b: [0.0; 3] })
}

/// The hit at `t`, projected back onto the plane.
#[inline]
pub fn finish(ray: &Ray, point: V3, normal: V3, t: Real) -> GeomHit {
    let p = ray.origin + t * ray.dir;
    let p = p - (p - point).dot(normal) * normal;
    let p_error = gamma(8) * (p.abs() + point.abs());
    GeomHit {
        t,
        point: p,
        p_error,
        front_normal: normal,
    }
}
