//! The scene under assembly: primitives, object records and the scene's bounds, kept in f64
//! world coordinates until each point is re-centred on the camera's eye and rounded to the
//! tracer's precision (`local`), so geometry far from the world origin keeps its precision where
//! the camera looks.

use crate::geometry::{Prim, Shape};
use crate::real::{to_v3, WorldV3, V3};
use crate::scene::limits::{longest_edge, Limits, MIN_SIZE};
use crate::scene::{Object, ObjectInfo};

/// The triangles `Builder::triangles` skipped, by index.
#[derive(Debug, Default)]
pub struct Skipped {
    /// No area, in world or in local precision: no normal, never hit.
    pub degenerate: Vec<usize>,
    /// Smaller than `MIN_SIZE` (its longest edge): below what the tracer's arithmetic resolves.
    pub tiny: Vec<usize>,
}

pub struct Builder {
    /// The camera's eye in world coordinates: the local frame's origin.
    pub origin: WorldV3,
    pub prims: Vec<Prim>,
    pub objects: Vec<Object>,
    pub info: Vec<ObjectInfo>,
    /// World-space bounds of everything added so far (the eye included).
    pub lo: WorldV3,
    pub hi: WorldV3,
    /// The range geometry must stay in (`scene::limits`).
    pub limits: Limits,
}

impl Builder {
    /// A builder re-centring on `origin`; `eye_known` when it is the camera's eye (not a stand-in
    /// for a camera that did not read), so distances from it can be checked.
    pub fn new(origin: WorldV3, eye_known: bool) -> Self {
        Builder {
            limits: Limits {
                eye: eye_known.then_some(origin),
            },
            origin,
            prims: Vec::new(),
            objects: Vec::new(),
            info: Vec::new(),
            lo: origin,
            hi: origin,
        }
    }

    /// A world point in the local (eye-centred) frame, subtracted in f64 before rounding.
    pub fn local(&self, p: [f64; 3]) -> V3 {
        to_v3(WorldV3::from(p) - self.origin)
    }

    /// Widens the scene's bounds to hold the world point `p`.
    pub fn grow(&mut self, p: [f64; 3]) {
        self.lo = self.lo.min(WorldV3::from(p));
        self.hi = self.hi.max(WorldV3::from(p));
    }

    /// Adds triangles `tris` (indices into `positions`, world coordinates) of object `object`;
    /// returns the indices of those skipped: a degenerate triangle (no area, in world or in local
    /// precision) has no normal and is never hit, and one smaller than `MIN_SIZE` is below what
    /// the tracer's arithmetic resolves.
    pub fn triangles(
        &mut self,
        object: u32,
        positions: &[[f64; 3]],
        tris: &[[usize; 3]],
    ) -> Skipped {
        let mut skipped = Skipped::default();
        for (ti, t) in tris.iter().enumerate() {
            let w = t.map(|i| WorldV3::from(positions[i]));
            let n = (w[1] - w[0]).cross(w[2] - w[0]);
            let p = t.map(|i| self.local(positions[i]));
            let n_local = (p[1] - p[0]).cross(p[2] - p[0]);
            // A component test, not `length() > 0`: the length squares the components, which
            // underflows f32 for a triangle of area below ~10^-38 that is not degenerate.
            if !(n.length() > 0.0) || !(crate::real::max_elem(n_local.abs()) > 0.0) {
                skipped.degenerate.push(ti);
                continue;
            }
            if !(longest_edge(w) >= MIN_SIZE) {
                skipped.tiny.push(ti);
                continue;
            }
            for &i in t {
                self.grow(positions[i]);
            }
            self.prims.push(Prim {
                shape: Shape::Triangle {
                    p,
                    normal: to_v3(n.normalize()),
                },
                object,
                triangle: ti as u32,
            });
        }
        skipped
    }
}
