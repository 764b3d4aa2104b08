//! What the recursive tracer tells an observer while it computes a ray's colour.
//!
//! The image render uses `NoRecorder`, whose methods are empty and whose `ENABLED` is false, so the
//! compiler removes every recording call and the event construction guarded by it: the render
//! pays nothing. The inspector uses `TreeRecorder` (see `tree.rs`) on the very same code path,
//! which is why the tree a student sees is the computation that produced the pixel.

use crate::geometry::GeomHit;
use crate::optics::Refraction;
use crate::options::OffsetMethod;
use crate::real::{Real, V3};

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(test, derive(ts_rs::TS), ts(rename_all = "snake_case"))]
pub enum RayKind {
    Primary,
    Reflected,
    Transmitted,
    Shadow,
}

impl RayKind {
    pub fn name(self) -> &'static str {
        match self {
            RayKind::Primary => "primary",
            RayKind::Reflected => "reflected",
            RayKind::Transmitted => "transmitted",
            RayKind::Shadow => "shadow",
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(test, derive(ts_rs::TS), ts(rename_all = "snake_case"))]
pub enum PruneReason {
    MaxDepth,
    MinContribution,
    TotalInternalReflection,
    /// A shadow ray not cast because the light is behind the surface (N·L ≤ 0).
    LightBehindSurface,
    /// A ray not cast because its pixel had cast its whole ray budget
    /// (`render.max_rays_per_pixel`, or its share of `render.max_rays_per_frame`).
    RayBudget,
}

impl PruneReason {
    pub fn name(self) -> &'static str {
        match self {
            PruneReason::MaxDepth => "max_depth",
            PruneReason::MinContribution => "min_contribution",
            PruneReason::TotalInternalReflection => "total_internal_reflection",
            PruneReason::LightBehindSurface => "light_behind_surface",
            PruneReason::RayBudget => "ray_budget",
        }
    }
}

/// Where a secondary ray starts: the un-offset surface point and the offset method used.
#[derive(Debug, Clone, Copy)]
pub struct Spawn {
    pub surface_point: V3,
    pub method: OffsetMethod,
    /// The primitive the ray leaves (to recognise a self-intersection).
    pub prim: u32,
}

/// A primary, reflected or transmitted ray about to be traced.
#[derive(Debug, Clone, Copy)]
pub struct RayEvent {
    pub kind: RayKind,
    pub depth: u32,
    pub origin: V3,
    pub dir: V3,
    pub spawn: Option<Spawn>,
    pub weight: V3,
}

/// The closest hit of the current ray, after the normal was turned toward the ray's start.
#[derive(Debug, Clone, Copy)]
pub struct HitEvent {
    pub hit: GeomHit,
    /// Unit normal facing the ray's start (`normal · dir ≤ 0`).
    pub normal: V3,
    pub prim: u32,
    pub entering: bool,
    pub n_in: Real,
    pub n_out: Real,
    /// Snell's law at this hit, when the material transmits.
    pub refraction: Option<Refraction>,
}

/// A shadow ray toward one light, cast or not (`pruned`: the light is behind the surface, or the
/// pixel's ray budget is spent).
#[derive(Debug, Clone, Copy)]
pub struct ShadowEvent {
    pub light: usize,
    pub depth: u32,
    pub origin: V3,
    pub dir: V3,
    pub spawn: Spawn,
    pub light_distance: Real,
    /// The closest blocker before the light, if any.
    pub blocker: Option<(GeomHit, u32)>,
    /// The light's colour reaching the point along this ray (zero when blocked or not cast).
    pub arriving: V3,
    pub pruned: Option<PruneReason>,
}

/// A reflected or transmitted child that was not cast.
#[derive(Debug, Clone, Copy)]
pub struct PrunedEvent {
    pub kind: RayKind,
    pub depth: u32,
    pub origin: V3,
    /// `None` under total internal reflection (there is no transmitted direction).
    pub dir: Option<V3>,
    pub spawn: Spawn,
    pub weight: V3,
    pub reason: PruneReason,
}

/// The amounts summed into a ray's colour.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Terms {
    pub emission: V3,
    pub ambient: V3,
    pub diffuse: V3,
    pub specular: V3,
    pub reflected: V3,
    pub transmitted: V3,
}

impl Terms {
    pub fn sum(&self) -> V3 {
        self.emission
            + self.ambient
            + self.diffuse
            + self.specular
            + self.reflected
            + self.transmitted
    }
}

/// An observer of the recursion. Calls come in evaluation order: `begin` for a ray, then `hit`
/// (unless it misses), then its `shadow` rays, then its children (each a nested `begin … end`, or
/// a `pruned`), then `end` with the colour it returns.
pub trait Recorder {
    /// False for a recorder that ignores everything, so the tracer can skip building events.
    const ENABLED: bool;
    fn begin(&mut self, e: &RayEvent);
    fn hit(&mut self, e: &HitEvent);
    fn shadow(&mut self, e: &ShadowEvent);
    fn pruned(&mut self, e: &PrunedEvent);
    /// `terms` is `None` for a ray that missed (its colour is the background).
    fn end(&mut self, color: V3, terms: Option<&Terms>);
}

/// The render's recorder: records nothing, costs nothing.
pub struct NoRecorder;

impl Recorder for NoRecorder {
    const ENABLED: bool = false;
    #[inline(always)]
    fn begin(&mut self, _: &RayEvent) {}
    #[inline(always)]
    fn hit(&mut self, _: &HitEvent) {}
    #[inline(always)]
    fn shadow(&mut self, _: &ShadowEvent) {}
    #[inline(always)]
    fn pruned(&mut self, _: &PrunedEvent) {}
    #[inline(always)]
    fn end(&mut self, _: V3, _: Option<&Terms>) {}
}
