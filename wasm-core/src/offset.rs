//! Moving a secondary ray's origin off the surface it leaves, so that it does not find the same
//! point again ("offset R' slightly so it doesn't intersect at P").
//!
//! `side` is the unit normal pointing to the side the new ray leaves on: the normal facing the
//! incoming ray for reflected and shadow rays, its negation (the far side) for transmitted rays.

use crate::options::OffsetMethod;
use crate::real::{next_down, next_up, Real, V3};

/// The offset origin for a ray leaving `p` towards `side`.
/// `p_error` bounds the absolute error of `p` per component; `epsilon` is the fixed offset length.
#[inline]
pub fn offset_origin(p: V3, p_error: V3, side: V3, method: OffsetMethod, epsilon: Real) -> V3 {
    match method {
        OffsetMethod::None => p,
        OffsetMethod::Fixed => p + epsilon * side,
        OffsetMethod::Robust => robust(p, p_error, side),
    }
}

/// pbrt-v4's `OffsetRayOrigin`: move along the normal by the error bound projected on it, then
/// round each moved coordinate one more ulp away, so the rounding of `p + offset` cannot bring the
/// origin back inside the error box around the true point.
#[inline]
fn robust(p: V3, p_error: V3, side: V3) -> V3 {
    let d = side.abs().dot(p_error);
    let offset = d * side;
    let mut po = p + offset;
    for i in 0..3 {
        if offset[i] > 0.0 {
            po[i] = next_up(po[i]);
        } else if offset[i] < 0.0 {
            po[i] = next_down(po[i]);
        }
    }
    po
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_method_moves_to_the_requested_side() {
        let p = V3::new(1.0, 2.0, 3.0);
        let err = V3::splat(1e-6);
        let n = V3::Y;
        assert_eq!(offset_origin(p, err, n, OffsetMethod::None, 0.1), p);
        let f = offset_origin(p, err, -n, OffsetMethod::Fixed, 0.25);
        assert_eq!(f, V3::new(1.0, 1.75, 3.0));
        let r = offset_origin(p, err, n, OffsetMethod::Robust, 0.0);
        assert!(r.y > p.y && r.x == p.x && r.z == p.z, "{r:?}");
        let r = offset_origin(p, err, -n, OffsetMethod::Robust, 0.0);
        assert!(r.y < p.y, "{r:?}");
    }
}
