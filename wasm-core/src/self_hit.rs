//! Recognising a self-intersection: a secondary ray that finds the surface it just left, the
//! failure the lecture's epsilon offset exists to prevent (shadow acne, lost reflections).

use crate::geometry::Shape;
use crate::real::Real;
use crate::real::V3;
use crate::recorder::{HitEvent, PrunedEvent, RayEvent, Recorder, ShadowEvent, Spawn, Terms};
use crate::scene::Scene;

/// Fraction of a sphere's radius below which a re-hit of the same sphere counts as the ray
/// finding its own start point rather than the far side.
const SPHERE_SELF_FRACTION: Real = 1e-3;

/// Whether a ray that left `spawn` and hit primitive `hit_prim` at distance `t` hit its own
/// surface. A flat primitive (plane, triangle) can never be hit again by a ray leaving it, nor can
/// a sphere by a ray leaving its outside (it is convex); a ray into a sphere legitimately meets
/// its far side, so there only a hit within a tiny fraction of the radius counts.
pub fn is_self_hit(scene: &Scene, spawn: &Spawn, hit_prim: u32, t: Real) -> bool {
    if spawn.prim != hit_prim {
        return false;
    }
    match scene.prims[hit_prim as usize].shape {
        Shape::Sphere { radius, .. } => t < SPHERE_SELF_FRACTION * radius,
        Shape::Plane { .. } | Shape::Triangle { .. } => true,
    }
}

/// A recorder that only notes whether any ray of a pixel's tree self-intersected: the epsilon
/// lab's highlight of the pixels that go wrong.
pub struct SelfHitRecorder<'a> {
    scene: &'a Scene,
    spawns: Vec<Option<Spawn>>,
    pub found: bool,
}

impl<'a> SelfHitRecorder<'a> {
    pub fn new(scene: &'a Scene) -> Self {
        SelfHitRecorder {
            scene,
            spawns: Vec::new(),
            found: false,
        }
    }
}

impl Recorder for SelfHitRecorder<'_> {
    const ENABLED: bool = true;
    fn begin(&mut self, e: &RayEvent) {
        self.spawns.push(e.spawn);
    }
    fn hit(&mut self, e: &HitEvent) {
        if let Some(Some(s)) = self.spawns.last() {
            self.found |= is_self_hit(self.scene, s, e.prim, e.hit.t);
        }
    }
    fn shadow(&mut self, e: &ShadowEvent) {
        if let Some((h, prim)) = &e.blocker {
            self.found |= is_self_hit(self.scene, &e.spawn, *prim, h.t);
        }
    }
    fn pruned(&mut self, _: &PrunedEvent) {}
    fn end(&mut self, _: V3, _: Option<&Terms>) {
        self.spawns.pop();
    }
}
