//! Watertight ray–triangle intersection (Woop, Benthin and Wald 2013, as in pbrt-v4): the ray is
//! sheared so it runs along +z, and the edge functions are evaluated on the same sheared vertices
//! for every triangle sharing an edge, so a ray through a shared edge or vertex can never slip
//! between two triangles. No epsilon on the determinant; a degenerate triangle (det 0) is never hit,
//! and the `t > 0` test is conservative by the error bound of pbrt-v4 §6.8.

use super::{Candidate, GeomHit, Ray};
use crate::real::{gamma, max_elem, vmax, Real, V3};

#[inline]
fn permute(v: V3, kx: usize, ky: usize, kz: usize) -> V3 {
    V3::new(v[kx], v[ky], v[kz])
}

/// `a*b − c*d` accurate to about an ulp. In f32 the products are exact in f64 (24-bit
/// significands make 48-bit products), so one f64 subtraction and one rounding suffice: this
/// avoids `mul_add`, which neither baseline x86-64 nor wasm32 has in hardware (it was a libm call
/// and 10 % of a frame).
#[cfg(not(feature = "f64"))]
#[inline]
fn difference_of_products(a: Real, b: Real, c: Real, d: Real) -> Real {
    (a as f64 * b as f64 - c as f64 * d as f64) as Real
}

/// `a*b − c*d` with the product error compensated (Kahan's algorithm via FMA); the f64 reference
/// build has no wider type to fall back on.
#[cfg(feature = "f64")]
#[inline]
fn difference_of_products(a: Real, b: Real, c: Real, d: Real) -> Real {
    let cd = c * d;
    let err = (-c).mul_add(d, cd);
    let dop = a.mul_add(b, -cd);
    dop + err
}

/// The per-ray part of the watertight test: which axis the ray runs along most (it becomes z),
/// and the shear that maps the direction to +z. The same for every triangle a ray is tested
/// against, so the BVH makes it once per ray (three divisions saved per triangle test).
#[derive(Debug, Clone, Copy)]
pub struct Shear {
    kx: usize,
    ky: usize,
    kz: usize,
    sx: Real,
    sy: Real,
    sz: Real,
}

impl Shear {
    /// The axes that become x, y and z, and the shear `(sx, sy, sz)`: for the 4-wide test, so
    /// unused where triangle packs are not built (`triangle4::ENABLED` false).
    #[inline(always)]
    #[cfg_attr(not(lanes4), allow(dead_code))]
    pub(crate) fn axes(&self) -> ([usize; 3], [Real; 3]) {
        ([self.kx, self.ky, self.kz], [self.sx, self.sy, self.sz])
    }

    #[inline]
    pub fn new(dir: V3) -> Shear {
        let d_abs = dir.abs();
        // Largest component of the direction becomes z; NaN directions fall through to a reject
        // in the test.
        let kz = if d_abs.x > d_abs.y {
            if d_abs.x > d_abs.z {
                0
            } else {
                2
            }
        } else if d_abs.y > d_abs.z {
            1
        } else {
            2
        };
        let kx = (kz + 1) % 3;
        let ky = (kx + 1) % 3;
        let d = permute(dir, kx, ky, kz);
        Shear {
            kx,
            ky,
            kz,
            sx: -d.x / d.z,
            sy: -d.y / d.z,
            sz: 1.0 / d.z,
        }
    }
}

/// `conservative`: reject hits within t's rounding error of 0 (see `Shape::intersect_with`).
/// The ray parameter and barycentrics; `finish` makes the hit (closest-hit loops call it once).
/// `shear` is `Shear::new(ray.dir)`, made by the caller once per ray.
#[inline(always)]
pub fn candidate_sheared(
    ray: &Ray,
    shear: &Shear,
    p: &[V3; 3],
    t_max: Real,
    conservative: bool,
) -> Option<Candidate> {
    let Shear {
        kx,
        ky,
        kz,
        sx,
        sy,
        sz,
    } = *shear;
    let mut p0t = permute(p[0] - ray.origin, kx, ky, kz);
    let mut p1t = permute(p[1] - ray.origin, kx, ky, kz);
    let mut p2t = permute(p[2] - ray.origin, kx, ky, kz);

    p0t.x += sx * p0t.z;
    p0t.y += sy * p0t.z;
    p1t.x += sx * p1t.z;
    p1t.y += sy * p1t.z;
    p2t.x += sx * p2t.z;
    p2t.y += sy * p2t.z;

    let mut e0 = difference_of_products(p1t.x, p2t.y, p1t.y, p2t.x);
    let mut e1 = difference_of_products(p2t.x, p0t.y, p2t.y, p0t.x);
    let mut e2 = difference_of_products(p0t.x, p1t.y, p0t.y, p1t.x);
    // On an edge exactly, redo the edge functions in f64 so the sign is exact (pbrt-v4).
    if e0 == 0.0 || e1 == 0.0 || e2 == 0.0 {
        let w = |a: Real, b: Real, c: Real, e: Real| a as f64 * b as f64 - c as f64 * e as f64;
        e0 = w(p1t.x, p2t.y, p1t.y, p2t.x) as Real;
        e1 = w(p2t.x, p0t.y, p2t.y, p0t.x) as Real;
        e2 = w(p0t.x, p1t.y, p0t.y, p1t.x) as Real;
    }
    if (e0 < 0.0 || e1 < 0.0 || e2 < 0.0) && (e0 > 0.0 || e1 > 0.0 || e2 > 0.0) {
        return None;
    }
    let det = e0 + e1 + e2;
    if !(det != 0.0) {
        return None;
    }

    p0t.z *= sz;
    p1t.z *= sz;
    p2t.z *= sz;
    let t_scaled = e0 * p0t.z + e1 * p1t.z + e2 * p2t.z;
    if !within(t_scaled, det, t_max) {
        return None;
    }
    accept(
        ray,
        p,
        &Sheared {
            p: [p0t, p1t, p2t],
            e: [e0, e1, e2],
            det,
            t_scaled,
        },
        conservative,
    )
}

/// The `0 < t < t_max` test on the scaled `t` (before the division by `det`). For a fixed
/// `t_scaled` and `det` it passes for every `t_max` above one that passes (rounding is monotone),
/// which lets the 4-wide test (`triangle4.rs`) pre-filter with the best distance before a leaf
/// and re-check each lane with the best distance at its turn.
#[inline(always)]
pub(crate) fn within(t_scaled: Real, det: Real, t_max: Real) -> bool {
    !(det < 0.0 && !(t_scaled < 0.0 && t_scaled > t_max * det))
        && !(det > 0.0 && !(t_scaled > 0.0 && t_scaled < t_max * det))
}

/// A triangle that passed the edge tests for a ray: its vertices in the sheared frame (x and y
/// sheared, z scaled by `sz`), the edge functions, `det` (their sum) and the scaled `t`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Sheared {
    pub p: [V3; 3],
    pub e: [Real; 3],
    pub det: Real,
    pub t_scaled: Real,
}

/// The rest of the watertight test once `within(t_scaled, det, t_max)` holds: the division by
/// `det`, the degenerate-triangle test and, if `conservative`, the conservative `t > 0` test.
/// `p` are the triangle's vertices (for `certainly_ahead`).
#[inline(always)]
pub(crate) fn accept(ray: &Ray, p: &[V3; 3], s: &Sheared, conservative: bool) -> Option<Candidate> {
    let [p0t, p1t, p2t] = s.p;
    let [e0, e1, e2] = s.e;
    let (det, t_scaled) = (s.det, s.t_scaled);
    let inv_det = 1.0 / det;
    let (b0, b1, b2) = (e0 * inv_det, e1 * inv_det, e2 * inv_det);
    let t = t_scaled * inv_det;

    // pbrt-v4's bounds (§6.8.4) on the rounding error of the sheared coordinates and of each
    // edge function.
    let max_zt = max_elem(V3::new(p0t.z, p1t.z, p2t.z).abs());
    let delta_z = gamma(3) * max_zt;
    let max_xt = max_elem(V3::new(p0t.x, p1t.x, p2t.x).abs());
    let max_yt = max_elem(V3::new(p0t.y, p1t.y, p2t.y).abs());
    let delta_x = gamma(5) * (max_xt + max_zt);
    let delta_y = gamma(5) * (max_yt + max_zt);
    let delta_e = 2.0 * (gamma(2) * max_xt * max_yt + delta_y * max_xt + delta_x * max_yt);
    // A triangle whose projected area `det` is within the edge functions' rounding error is
    // degenerate as far as this ray can tell (coincident or collinear vertices, or seen exactly
    // edge-on): the signs of its edge functions are noise. Without this test the plain `t > 0`
    // mode hit exactly collinear triangles for rays passing through their segment (hard case 5:
    // 11860 of 324000 rays). Not an epsilon: the bound scales with the coordinates. The
    // conservative test below implies it (t ≤ max_zt, so t > delta_t needs |det| > 3·delta_e),
    // so it changes nothing there, and the plain mode's self-hits on real triangles still show.
    if !(det.abs() > 3.0 * delta_e) {
        return None;
    }

    // Conservative t > 0: reject hits closer than the bound on t's rounding error.
    if !conservative {
        return (t > 0.0).then_some(Candidate { t, b: [b0, b1, b2] });
    }
    let max_e = max_elem(V3::new(e0, e1, e2).abs());
    let delta_t =
        3.0 * (gamma(3) * max_e * max_zt + delta_e * max_zt + delta_z * max_e) * inv_det.abs();
    // pbrt's bound grows with the triangle's extent along the ray, so a long face seen nearly
    // edge-on loses true hits close to the origin (a ray inside a glass rod escaped through its
    // side). Such a hit is still certain when the origin is certainly off the triangle's plane
    // on the side the ray heads from: then the exact edge tests above already placed it inside.
    if !(t > delta_t || (t > 0.0 && certainly_ahead(ray, p))) {
        return None;
    }

    Some(Candidate { t, b: [b0, b1, b2] })
}

/// Whether the triangle's plane is certainly ahead of the ray: the origin's signed distance to
/// the plane (measured from the nearest vertex) and `d·n` both exceed their rounding-error bounds
/// and have the signs of a ray moving toward the plane. A ray spawned from the triangle itself
/// moves away from its plane, so this never admits a self-intersection.
#[inline]
fn certainly_ahead(ray: &Ray, p: &[V3; 3]) -> bool {
    let (o, d) = (ray.origin, ray.dir);
    let normal = crate::real::unit((p[1] - p[0]).cross(p[2] - p[0]));
    let mut near = p[0];
    for &v in &p[1..] {
        if (v - o).length_squared() < (near - o).length_squared() {
            near = v;
        }
    }
    let a = near - o;
    let dist = a.dot(normal);
    // The rounded normal tilts the plane by about an ulp across the triangle's extent.
    let extent = max_elem(vmax(
        (p[0] - near).abs(),
        vmax((p[1] - near).abs(), (p[2] - near).abs()),
    ));
    let dist_err = gamma(5) * a.abs().dot(normal.abs()) + gamma(4) * extent;
    let den = d.dot(normal);
    let den_err = gamma(3) * d.abs().dot(normal.abs());
    dist.abs() > dist_err && den.abs() > den_err && (dist > 0.0) == (den > 0.0)
}

/// The hit point from barycentrics, with pbrt-v4's bound on its error.
#[inline]
pub fn finish(p: &[V3; 3], normal: V3, c: &Candidate) -> GeomHit {
    let (t, [b0, b1, b2]) = (c.t, c.b);
    let point = b0 * p[0] + b1 * p[1] + b2 * p[2];
    let p_error = gamma(7) * ((b0 * p[0]).abs() + (b1 * p[1]).abs() + (b2 * p[2]).abs());
    GeomHit {
        t,
        point,
        p_error,
        front_normal: normal,
    }
}
