//! Where a line crosses one primitive, in f64: what the tree's `candidates` (the other surfaces a
//! recorded ray crosses besides its hit) are found from, by brute force over the scene. Only the
//! tree recorder calls it, so the render is untouched by it.

use crate::geometry::Shape;
use crate::real::{to_world, WorldV3};

/// Calls `f(t, entering)` for each point where the line `o + t·d` (any t) crosses `shape`, in f64:
/// both crossings of a sphere (once where it only touches), one of a plane or triangle (none
/// when the line runs parallel to it). `entering`: crossing from the front (outward) side.
pub(super) fn crossings(shape: &Shape, o: WorldV3, d: WorldV3, mut f: impl FnMut(f64, bool)) {
    match *shape {
        Shape::Sphere { center, radius } => {
            let (c, r) = (to_world(center), radius as f64);
            let oc = o - c;
            let a = d.dot(d);
            let b = oc.dot(d);
            // The discriminant from the distance of the centre to the line (no cancellation
            // between |oc|² and r² for a small sphere far away).
            let f_perp = oc - d * (b / a);
            let disc = a * (r * r - f_perp.dot(f_perp));
            if !(disc >= 0.0) || !(a > 0.0) {
                return;
            }
            let q = -(b + disc.sqrt().copysign(b));
            let cc = oc.dot(oc) - r * r;
            let t0 = q / a;
            let t1 = if q != 0.0 { cc / q } else { t0 };
            let (t0, t1) = if t0 <= t1 { (t0, t1) } else { (t1, t0) };
            let entering = |t: f64| d.dot(o + d * t - c) < 0.0;
            f(t0, entering(t0));
            if t1 != t0 {
                f(t1, entering(t1));
            }
        }
        Shape::Plane { point, normal } => {
            let n = to_world(normal);
            let denom = n.dot(d);
            if denom != 0.0 && denom.is_finite() {
                f(n.dot(to_world(point) - o) / denom, denom < 0.0);
            }
        }
        Shape::Triangle { ref p, normal } => {
            // Möller–Trumbore, edges included.
            let (p0, p1, p2) = (to_world(p[0]), to_world(p[1]), to_world(p[2]));
            let (e1, e2) = (p1 - p0, p2 - p0);
            let pv = d.cross(e2);
            let det = e1.dot(pv);
            if !(det != 0.0) {
                return;
            }
            let tv = o - p0;
            let u = tv.dot(pv) / det;
            if !(0.0..=1.0).contains(&u) {
                return;
            }
            let qv = tv.cross(e1);
            let v = d.dot(qv) / det;
            if !(v >= 0.0 && u + v <= 1.0) {
                return;
            }
            f(e2.dot(qv) / det, d.dot(to_world(normal)) < 0.0);
        }
    }
}
