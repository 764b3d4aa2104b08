//! Ray–plane intersection. The hit point is projected back onto the plane, so its error along
//! the normal is a few ulps of the coordinates involved.

use super::{GeomHit, Ray};
use crate::real::{gamma, Real, V3};

/// `conservative`: reject hits within t's rounding error of 0 (see `Shape::intersect_with`).
pub fn intersect(
    ray: &Ray,
    point: V3,
    normal: V3,
    t_max: Real,
    conservative: bool,
) -> Option<GeomHit> {
    let denom = ray.dir.dot(normal);
    // Parallel rays (denom 0) and NaN both fail `!= 0`.
    if !(denom != 0.0) {
        return None;
    }
    let t = (point - ray.origin).dot(normal) / denom;
    let t_err = if conservative {
        gamma(4) * (point.abs() + ray.origin.abs()).dot(normal.abs()) / denom.abs()
    } else {
        0.0
    };
    if !(t > t_err && t < t_max) {
        return None;
    }
    let p = ray.origin + t * ray.dir;
    let p = p - (p - point).dot(normal) * normal;
    let p_error = gamma(8) * (p.abs() + point.abs());
    Some(GeomHit {
        t,
        point: p,
        p_error,
        front_normal: normal,
    })
}
