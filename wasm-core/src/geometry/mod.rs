//! Geometric primitives and their ray intersection. Every intersector returns `None` for NaN or
//! infinite rays and for a zero direction: each reject test is written so that NaN fails it.

pub mod plane;
pub mod sphere;
pub mod sphere4;
pub mod triangle;
pub mod triangle4;

use crate::real::{Real, V3};

/// A ray in the tracer's local (camera-centred) frame. `dir` is unit length for every ray the
/// tracer casts; the intersectors do not rely on it.
#[derive(Debug, Clone, Copy)]
pub struct Ray {
    pub origin: V3,
    pub dir: V3,
}

/// Where a ray met a primitive, before shading.
#[derive(Debug, Clone, Copy)]
pub struct GeomHit {
    /// Ray parameter of the hit (distance, for a unit direction).
    pub t: Real,
    /// The hit point, refined onto the surface where the shape allows it.
    pub point: V3,
    /// A per-component bound on the absolute floating-point error of `point`.
    pub p_error: V3,
    /// The unit geometric normal on the primitive's front side (outward for thick objects).
    pub front_normal: V3,
}

impl GeomHit {
    /// The lecture's two rules at a hit, for a ray of direction `d`: `entering` (the ray meets
    /// the front side: `d·N_front < 0`) and the normal turned toward the ray's start.
    #[inline]
    pub fn facing(&self, d: V3) -> (bool, V3) {
        let entering = d.dot(self.front_normal) < 0.0;
        let n = if entering {
            self.front_normal
        } else {
            -self.front_normal
        };
        (entering, n)
    }
}

/// A hit found but not yet made: the ray parameter and, for triangles, the barycentrics.
/// Closest-hit search keeps only the nearest candidate and finishes it once.
#[derive(Debug, Clone, Copy)]
pub struct Candidate {
    pub t: Real,
    pub b: [Real; 3],
}

/// One intersectable shape, in local coordinates.
#[derive(Debug, Clone, Copy)]
pub enum Shape {
    Sphere {
        center: V3,
        radius: Real,
    },
    /// `normal` is unit length and points to the plane's front.
    Plane {
        point: V3,
        normal: V3,
    },
    /// Counter-clockwise seen from the front; `normal` is the unit front normal.
    Triangle {
        p: [V3; 3],
        normal: V3,
    },
}

/// A shape tagged with the scene object it belongs to.
#[derive(Debug, Clone, Copy)]
pub struct Prim {
    pub shape: Shape,
    /// Index into the scene's `objects`.
    pub object: u32,
    /// Index of the triangle within its mesh or box; `u32::MAX` for non-mesh shapes.
    pub triangle: u32,
}

impl Shape {
    /// The closest hit with `0 < t < t_max`, where `t > 0` is tested conservatively: a hit
    /// closer than the bound on t's rounding error is rejected (pbrt-v4).
    #[inline]
    pub fn intersect(&self, ray: &Ray, t_max: Real) -> Option<GeomHit> {
        self.intersect_with(ray, t_max, true)
    }

    /// As `intersect`; with `conservative` false, `t > 0` is tested plainly, as a tracer that
    /// relies on the lecture's epsilon offset alone does (so its failures can be shown).
    #[inline]
    pub fn intersect_with(&self, ray: &Ray, t_max: Real, conservative: bool) -> Option<GeomHit> {
        self.candidate(ray, t_max, conservative)
            .and_then(|c| self.finish(ray, &c))
    }

    /// The nearest `t` in `(0, t_max)` (conservatively tested or not), without making the hit.
    #[inline]
    pub fn candidate(&self, ray: &Ray, t_max: Real, conservative: bool) -> Option<Candidate> {
        self.candidate_sheared(ray, &mut None, t_max, conservative)
    }

    /// `candidate` for loops over many shapes: the ray's triangle `Shear` is made at the first
    /// triangle and kept in `shear` (start with `None`) for the others.
    #[inline(always)]
    pub fn candidate_sheared(
        &self,
        ray: &Ray,
        shear: &mut Option<triangle::Shear>,
        t_max: Real,
        conservative: bool,
    ) -> Option<Candidate> {
        match *self {
            Shape::Sphere { center, radius } => {
                sphere::candidate(ray, center, radius, t_max, conservative)
            }
            Shape::Plane { point, normal } => {
                plane::candidate(ray, point, normal, t_max, conservative)
            }
            Shape::Triangle { ref p, .. } => {
                let shear = shear.get_or_insert_with(|| triangle::Shear::new(ray.dir));
                triangle::candidate_sheared(ray, shear, p, t_max, conservative)
            }
        }
    }

    /// Makes the hit of a candidate this shape produced for `ray`.
    #[inline]
    pub fn finish(&self, ray: &Ray, c: &Candidate) -> Option<GeomHit> {
        match *self {
            Shape::Sphere { center, radius } => sphere::finish(ray, center, radius, c.t),
            Shape::Plane { point, normal } => Some(plane::finish(ray, point, normal, c.t)),
            Shape::Triangle { ref p, normal } => Some(triangle::finish(p, normal, c)),
        }
    }
}
