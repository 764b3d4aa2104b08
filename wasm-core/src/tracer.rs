//! The lecture's recursive ray tracer: `getColor(R, depth, weight)`.
//!
//! One function computes a ray's colour, generic over a `Recorder`: the render instantiates it
//! with `NoRecorder`, the inspector with `TreeRecorder`. Colour of a hit, per channel: emission,
//! plus ambient·Ia, plus for each unblocked light diffuse·Ii·max(0,N·L) and
//! specular·Ii·max(0,R·V)^shininess, plus specular·colour(reflected) and
//! transmission·colour(transmitted). A ray kind is cast only when its coefficient is non-zero
//! and its term is switched on.
//!
//! `get_color` is the lecture's pseudo-code; its phases, in evaluation order (the order of the
//! recorder's events):
//! - `orient_hit`: at the closest hit, the normal toward the ray's start, `entering`, n_in/n_out,
//!   Snell's law when the material transmits, and which rays this hit casts;
//! - `shade_local`: emission + ambient, and per light diffuse + specular where the light is in
//!   front of the surface and, with shadows on, its `cast_shadow_ray` is unblocked;
//! - `cast_child`, for the reflected then the transmitted child: the stop test, the recursive
//!   `get_color` from the offset origin, and the weighting by the child's coefficient.
//!
//! Every ray a pixel casts, of any kind, takes one ray from the pixel's budget
//! (`RenderOptions::pixel_budget`); once it is spent, the shadow rays and children still to come
//! are not cast (pruned `ray_budget`: a shadow ray's light then adds nothing, a child's colour is
//! zero) and the pixel keeps the colour it has. The evaluation order is fixed, so a pixel always
//! spends its budget on the same rays: its colour and its tree do not depend on anything else.
//!
//! The phases are `#[inline(always)]`: the render compiles to one function per recorder, as if
//! they were written out in `get_color`.

use crate::camera::Camera;
use crate::geometry::{GeomHit, Ray};
use crate::offset::offset_origin;
use crate::optics::{reflect, refract, Refraction};
use crate::options::{OffsetMethod, RenderOptions};
use crate::phong::specular_power;
use crate::real::{max_elem, max_r, Real, V3};
use crate::recorder::{
    HitEvent, PruneReason, PrunedEvent, RayEvent, RayKind, Recorder, ShadowEvent, Spawn, Terms,
};
use crate::scene::{Light, Material, Scene};
use crate::stats::RayCounts;

/// A shadow ray stops this fraction short of its light, so a surface right at the light's
/// position cannot block it (pbrt's `ShadowEpsilon`, relative to the distance).
pub const SHADOW_STOP_SHORT: Real = 1e-4;

/// The length of `v` and `v` made unit length: `v.length()` and `v / length`, bit for bit, for
/// every distance whose square f32 can hold (below 1.8e19); past that (a light 2e19 or 1e30
/// away), `v` is scaled by its largest component first, so the light keeps its direction and a
/// finite distance (infinite only past f32's range, 3.4e38).
#[inline(always)]
pub fn length_and_unit(v: V3) -> (Real, V3) {
    let len = v.length();
    if len < Real::INFINITY {
        (len, v / len)
    } else {
        scaled_length_and_unit(v)
    }
}

/// `length_and_unit` for a vector whose squared length overflows.
#[cold]
#[inline(never)]
fn scaled_length_and_unit(v: V3) -> (Real, V3) {
    let m = max_elem(v.abs());
    let s = v / m;
    let ls = s.length();
    (m * ls, s / ls)
}

pub struct Tracer<'a> {
    pub scene: &'a Scene,
    pub opts: &'a RenderOptions,
    /// Robust offsets pair with conservative `t > 0` tests (pbrt-v4); the lecture's `fixed`
    /// epsilon and `none` use the plain test, so what they get wrong shows.
    conservative: bool,
}

#[inline]
fn any_positive(c: V3) -> bool {
    max_elem(c) > 0.0
}

/// A hit after the lecture's rules (`orient_hit`): what every term of the ray's colour is
/// computed from. Local frame.
struct Shading<'a> {
    /// The ray's (unit) direction.
    d: V3,
    /// The hit point and its per-component error bound.
    p: V3,
    p_error: V3,
    /// Unit normal toward the ray's start (`n · d ≤ 0`).
    n: V3,
    m: &'a Material,
    /// Where this hit's secondary rays are recorded as leaving from.
    spawn: Spawn,
    /// Snell's law at the hit, when the material transmits and the term is on.
    refraction: Option<Refraction>,
    use_diffuse: bool,
    use_specular: bool,
    /// A reflected child is cast or pruned (specular non-zero, reflection on).
    reflects: bool,
    /// `p` offset to the side of `n`, where shadow and reflected rays leave (they share it);
    /// `p` itself when neither is cast.
    front_origin: V3,
}

/// A reflected or transmitted child of a hit, before the stop test.
struct Child {
    kind: RayKind,
    /// The child's coefficient: specular for the reflected child, transmission for the
    /// transmitted one. The child's weight is the parent's times `k`; its colour is scaled by `k`.
    k: V3,
    /// Its start, already offset to its side of the surface.
    origin: V3,
    /// `None` under total internal reflection.
    dir: Option<V3>,
}

impl<'a> Tracer<'a> {
    pub fn new(scene: &'a Scene, opts: &'a RenderOptions) -> Self {
        Tracer {
            scene,
            opts,
            conservative: opts.offset == OffsetMethod::Robust,
        }
    }

    /// The colour of pixel (x, y) seen by `camera`, unclamped, within the pixel's ray budget
    /// (`RenderOptions::pixel_budget` of the camera's image); `counts.budget_pixels` counts it
    /// if it spent the budget.
    #[inline]
    pub fn pixel<R: Recorder>(
        &self,
        camera: &Camera,
        x: u32,
        y: u32,
        rec: &mut R,
        counts: &mut RayCounts,
    ) -> V3 {
        let ray = camera.primary_ray(x, y);
        counts.primary += 1;
        let pixels = camera.spec.width as u64 * camera.spec.height as u64;
        counts.begin_pixel(self.opts.pixel_budget(pixels));
        let c = self.get_color(&ray, RayKind::Primary, 0, V3::ONE, None, rec, counts);
        counts.end_pixel();
        c
    }

    /// The colour of `ray`, a ray of kind `kind` at recursion depth `depth` (0 for a primary ray)
    /// whose colour will be scaled by `weight` on its way to the pixel. Its secondary rays take
    /// from the budget `pixel` set in `counts` (unlimited outside `pixel`).
    #[allow(clippy::too_many_arguments)]
    pub fn get_color<R: Recorder>(
        &self,
        ray: &Ray,
        kind: RayKind,
        depth: u32,
        weight: V3,
        spawn: Option<Spawn>,
        rec: &mut R,
        counts: &mut RayCounts,
    ) -> V3 {
        if R::ENABLED {
            rec.begin(&RayEvent {
                kind,
                depth,
                origin: ray.origin,
                dir: ray.dir,
                spawn,
                weight,
            });
        }
        let scene = self.scene;
        // The closest intersection, if any; a miss is the background.
        let Some((hit, prim)) = scene.closest_hit_with(ray, Real::INFINITY, self.conservative)
        else {
            rec.end(scene.background, None);
            return scene.background;
        };
        // At the hit: N toward the ray's start, `entering`, Snell's law.
        let at = self.orient_hit(ray, hit, prim, rec);
        // Emission + ambient + diffuse and specular of every unblocked light.
        let mut terms = self.shade_local(&at, depth, rec, counts);
        // The recursive term: reflected, then transmitted.
        if at.reflects {
            let child = Child {
                kind: RayKind::Reflected,
                k: at.m.specular,
                origin: at.front_origin,
                dir: Some(reflect(at.d, at.n)),
            };
            terms.reflected = self.cast_child(child, &at, depth, weight, rec, counts);
        }
        if let Some(refr) = at.refraction {
            let child = Child {
                kind: RayKind::Transmitted,
                k: at.m.transmission,
                // The transmitted ray leaves on the far side of the surface.
                origin: self.offset(at.p, at.p_error, -at.n),
                dir: refr.dir,
            };
            terms.transmitted = self.cast_child(child, &at, depth, weight, rec, counts);
        }
        let color = terms.sum();
        rec.end(color, Some(&terms));
        color
    }

    /// The lecture's rules at the closest hit of `ray` (primitive `prim`): the normal toward the
    /// ray's start and `entering`, n_in/n_out (1 and the material's ior, swapped when leaving),
    /// Snell's law when the material transmits; records the hit. Then which rays the hit casts,
    /// and the offset origin its shadow and reflected rays share.
    #[inline(always)]
    fn orient_hit<R: Recorder>(
        &self,
        ray: &Ray,
        hit: GeomHit,
        prim: u32,
        rec: &mut R,
    ) -> Shading<'a> {
        let scene = self.scene;
        let opts = self.opts;
        let object = &scene.objects[scene.prims[prim as usize].object as usize];
        let m = &scene.materials[object.material as usize];
        let d = ray.dir;
        let (entering, n) = hit.facing(d);
        let (n_in, n_out) = if entering { (1.0, m.ior) } else { (m.ior, 1.0) };
        let transmits = opts.terms.transmission && any_positive(m.transmission);
        let refraction = transmits.then(|| refract(d, n, n_in, n_out));
        if R::ENABLED {
            rec.hit(&HitEvent {
                hit,
                normal: n,
                prim,
                entering,
                n_in,
                n_out,
                refraction,
            });
        }
        let p = hit.point;
        let use_diffuse = opts.terms.diffuse && any_positive(m.diffuse);
        let use_specular = opts.terms.specular && any_positive(m.specular);
        let reflects = opts.terms.reflection && any_positive(m.specular);
        // Shadow and reflected rays leave on the same side, so they share one offset origin.
        let casts_shadows =
            opts.terms.shadows && (use_diffuse || use_specular) && !scene.lights.is_empty();
        let front_origin = if casts_shadows || reflects {
            self.offset(p, hit.p_error, n)
        } else {
            p
        };
        Shading {
            d,
            p,
            p_error: hit.p_error,
            n,
            m,
            // Every secondary ray of this hit leaves from `p`; the record says from where and how.
            spawn: Spawn {
                surface_point: p,
                method: opts.offset,
                prim,
            },
            refraction,
            use_diffuse,
            use_specular,
            reflects,
            front_origin,
        }
    }

    /// The hit point `p` (error bound `p_error`) moved off the surface toward `side` (±n) by the
    /// render's offset method, so a secondary ray does not find `p` again.
    #[inline(always)]
    fn offset(&self, p: V3, p_error: V3, side: V3) -> V3 {
        offset_origin(p, p_error, side, self.opts.offset, self.opts.epsilon)
    }

    /// The local terms of a hit: emission, ambient, and for each light in front of the surface
    /// and unblocked (`cast_shadow_ray`, with shadows on) its diffuse and specular terms. A light
    /// behind the surface (N·L ≤ 0) contributes nothing and needs no shadow ray.
    #[inline(always)]
    fn shade_local<R: Recorder>(
        &self,
        at: &Shading,
        depth: u32,
        rec: &mut R,
        counts: &mut RayCounts,
    ) -> Terms {
        let scene = self.scene;
        let opts = self.opts;
        let m = at.m;
        let mut terms = Terms::default();
        if opts.terms.emission {
            terms.emission = m.emission;
        }
        if opts.terms.ambient {
            terms.ambient = m.ambient * scene.ambient;
        }
        if !(at.use_diffuse || at.use_specular) {
            return terms;
        }
        let (n, v) = (at.n, -at.d);
        for (i, light) in scene.lights.iter().enumerate() {
            let (dist, l) = length_and_unit(light.position - at.p);
            let n_dot_l = n.dot(l);
            if !(n_dot_l > 0.0) {
                // The light is behind the surface: no diffuse or specular from it, no ray needed.
                if R::ENABLED && opts.terms.shadows {
                    rec.shadow(&ShadowEvent {
                        light: i,
                        depth,
                        origin: at.front_origin,
                        dir: l,
                        spawn: at.spawn,
                        light_distance: dist,
                        blocker: None,
                        arriving: V3::ZERO,
                        pruned: Some(PruneReason::LightBehindSurface),
                    });
                }
                continue;
            }
            let visible =
                !opts.terms.shadows || self.cast_shadow_ray(at, i, light, depth, rec, counts);
            if visible {
                if at.use_diffuse {
                    terms.diffuse += m.diffuse * light.color * n_dot_l;
                }
                if at.use_specular {
                    let r = 2.0 * n_dot_l * n - l;
                    let r_dot_v = max_r(r.dot(v), 0.0);
                    // max(0, R·V)^shininess is 0 when R·V ≤ 0, except 0^0 = 1: skip only the
                    // power that cannot contribute.
                    if r_dot_v > 0.0 || m.shininess == 0.0 {
                        terms.specular +=
                            m.specular * light.color * specular_power(r_dot_v, m.shininess);
                    }
                }
            }
        }
        terms
    }

    /// Is light `i` visible from the hit? Casts the shadow ray from the front origin toward the
    /// light, stopping `SHADOW_STOP_SHORT` of its distance short of it, and records it. With the
    /// pixel's ray budget spent it casts nothing and the light is not seen (pruned `ray_budget`).
    #[inline(always)]
    fn cast_shadow_ray<R: Recorder>(
        &self,
        at: &Shading,
        i: usize,
        light: &Light,
        depth: u32,
        rec: &mut R,
        counts: &mut RayCounts,
    ) -> bool {
        let scene = self.scene;
        let origin = at.front_origin;
        let (s_dist, dir) = length_and_unit(light.position - origin);
        let s_ray = Ray { origin, dir };
        if !counts.take_ray() {
            if R::ENABLED {
                rec.shadow(&ShadowEvent {
                    light: i,
                    depth,
                    origin,
                    dir,
                    spawn: at.spawn,
                    light_distance: s_dist,
                    blocker: None,
                    arriving: V3::ZERO,
                    pruned: Some(PruneReason::RayBudget),
                });
            }
            return false;
        }
        let t_max = s_dist * (1.0 - SHADOW_STOP_SHORT);
        counts.shadow += 1;
        if R::ENABLED {
            // The inspector wants the nearest blocker to draw; `blocked` is the same predicate as
            // the render's any-hit test.
            let blocker = scene.closest_hit_with(&s_ray, t_max, self.conservative);
            let visible = blocker.is_none();
            rec.shadow(&ShadowEvent {
                light: i,
                depth,
                origin,
                dir: s_ray.dir,
                spawn: at.spawn,
                light_distance: s_dist,
                blocker,
                arriving: if visible { light.color } else { V3::ZERO },
                pruned: None,
            });
            visible
        } else {
            !scene.any_hit_with(&s_ray, t_max, self.conservative)
        }
    }

    /// The recursive term of one child of a ray at `depth` with weight `weight`: pruned (and
    /// recorded) under total internal reflection, at `max_depth`, below `min_contribution` or
    /// with the pixel's ray budget spent; otherwise `k · get_color(child, depth + 1, weight · k)`.
    /// Zero when pruned.
    #[inline(always)]
    fn cast_child<R: Recorder>(
        &self,
        child: Child,
        at: &Shading,
        depth: u32,
        weight: V3,
        rec: &mut R,
        counts: &mut RayCounts,
    ) -> V3 {
        let w = weight * child.k;
        let reason = match child.dir {
            None => Some(PruneReason::TotalInternalReflection),
            Some(_) => self.stop_reason(depth, w, counts),
        };
        match (reason, child.dir) {
            (None, Some(dir)) => {
                match child.kind {
                    RayKind::Reflected => counts.reflected += 1,
                    _ => counts.transmitted += 1,
                }
                let ray = Ray {
                    origin: child.origin,
                    dir,
                };
                let c = self.get_color(&ray, child.kind, depth + 1, w, Some(at.spawn), rec, counts);
                child.k * c
            }
            (reason, dir) => {
                if R::ENABLED {
                    rec.pruned(&PrunedEvent {
                        kind: child.kind,
                        depth: depth + 1,
                        origin: child.origin,
                        dir,
                        spawn: at.spawn,
                        weight: w,
                        reason: reason.unwrap_or(PruneReason::TotalInternalReflection),
                    });
                }
                V3::ZERO
            }
        }
    }

    /// Why a child of a ray at `depth` with weight `w` is not cast, if it is not: the lecture's
    /// two stopping conditions, then the pixel's ray budget (a child that passes takes its ray).
    #[inline]
    fn stop_reason(&self, depth: u32, w: V3, counts: &mut RayCounts) -> Option<PruneReason> {
        if depth >= self.opts.max_depth {
            Some(PruneReason::MaxDepth)
        } else if max_elem(w) < self.opts.min_contribution {
            Some(PruneReason::MinContribution)
        } else if !counts.take_ray() {
            Some(PruneReason::RayBudget)
        } else {
            None
        }
    }
}
