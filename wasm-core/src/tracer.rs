//! The lecture's recursive ray tracer: `getColor(R, depth, weight)`.
//!
//! One function computes a ray's colour, generic over a `Recorder`: the render instantiates it
//! with `NoRecorder`, the inspector with `TreeRecorder`. Colour of a hit, per channel: emission,
//! plus ambient·Ia, plus for each unblocked light diffuse·Ii·max(0,N·L) and
//! specular·Ii·max(0,R·V)^shininess, plus specular·colour(reflected) and
//! transmission·colour(transmitted). A ray kind is cast only when its coefficient is non-zero
//! and its term is switched on.

use crate::camera::Camera;
use crate::geometry::Ray;
use crate::offset::offset_origin;
use crate::optics::{reflect, refract};
use crate::options::{OffsetMethod, RenderOptions};
use crate::phong::specular_power;
use crate::real::{max_elem, max_r, Real, V3};
use crate::recorder::{
    HitEvent, PruneReason, PrunedEvent, RayEvent, RayKind, Recorder, ShadowEvent, Spawn, Terms,
};
use crate::scene::Scene;
use crate::stats::RayCounts;

/// A shadow ray stops this fraction short of its light, so a surface right at the light's
/// position cannot block it (pbrt's `ShadowEpsilon`, relative to the distance).
const SHADOW_STOP_SHORT: Real = 1e-4;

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

impl<'a> Tracer<'a> {
    pub fn new(scene: &'a Scene, opts: &'a RenderOptions) -> Self {
        Tracer {
            scene,
            opts,
            conservative: opts.offset == OffsetMethod::Robust,
        }
    }

    /// The colour of pixel (x, y) seen by `camera`, unclamped.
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
        self.get_color(&ray, RayKind::Primary, 0, V3::ONE, None, rec, counts)
    }

    /// Why a child of a ray at `depth` with weight `w` is not cast, if it is not.
    #[inline]
    fn stop_reason(&self, depth: u32, w: V3) -> Option<PruneReason> {
        if depth >= self.opts.max_depth {
            Some(PruneReason::MaxDepth)
        } else if max_elem(w) < self.opts.min_contribution {
            Some(PruneReason::MinContribution)
        } else {
            None
        }
    }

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
        let scene = self.scene;
        let opts = self.opts;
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
        let Some((hit, prim_index)) =
            scene.closest_hit_with(ray, Real::INFINITY, self.conservative)
        else {
            rec.end(scene.background, None);
            return scene.background;
        };
        let prim = &scene.prims[prim_index as usize];
        let object = &scene.objects[prim.object as usize];
        let m = &scene.materials[object.material as usize];
        let d = ray.dir;
        // The lecture's two rules at every hit: the normal toward the ray's start, and `entering`.
        let (entering, n) = hit.facing(d);
        let (n_in, n_out) = if entering { (1.0, m.ior) } else { (m.ior, 1.0) };
        let transmits = opts.terms.transmission && any_positive(m.transmission);
        let refraction = transmits.then(|| refract(d, n, n_in, n_out));
        if R::ENABLED {
            rec.hit(&HitEvent {
                hit,
                normal: n,
                prim: prim_index,
                entering,
                n_in,
                n_out,
                refraction,
            });
        }

        let p = hit.point;
        // Every secondary ray of this hit leaves from `p`; the record says from where and how.
        let spawn = Spawn {
            surface_point: p,
            method: opts.offset,
            prim: prim_index,
        };
        let mut terms = Terms::default();
        if opts.terms.emission {
            terms.emission = m.emission;
        }
        if opts.terms.ambient {
            terms.ambient = m.ambient * scene.ambient;
        }
        let use_diffuse = opts.terms.diffuse && any_positive(m.diffuse);
        let use_specular = opts.terms.specular && any_positive(m.specular);
        let reflects = opts.terms.reflection && any_positive(m.specular);
        // Shadow and reflected rays leave on the same side, so they share one offset origin.
        let casts_shadows =
            opts.terms.shadows && (use_diffuse || use_specular) && !scene.lights.is_empty();
        let front_origin = if casts_shadows || reflects {
            offset_origin(p, hit.p_error, n, opts.offset, opts.epsilon)
        } else {
            p
        };
        if use_diffuse || use_specular {
            let v = -d;
            let shadow_origin = if opts.terms.shadows { front_origin } else { p };
            for (i, light) in scene.lights.iter().enumerate() {
                let to_light = light.position - p;
                let dist = to_light.length();
                let l = to_light / dist;
                let n_dot_l = n.dot(l);
                if !(n_dot_l > 0.0) {
                    // The light is behind the surface: no diffuse or specular from it, no ray needed.
                    if R::ENABLED && opts.terms.shadows {
                        rec.shadow(&ShadowEvent {
                            light: i,
                            depth,
                            origin: shadow_origin,
                            dir: l,
                            spawn,
                            light_distance: dist,
                            blocker: None,
                            arriving: V3::ZERO,
                            pruned: Some(PruneReason::LightBehindSurface),
                        });
                    }
                    continue;
                }
                let mut visible = true;
                if opts.terms.shadows {
                    let to = light.position - shadow_origin;
                    let s_dist = to.length();
                    let s_ray = Ray {
                        origin: shadow_origin,
                        dir: to / s_dist,
                    };
                    let t_max = s_dist * (1.0 - SHADOW_STOP_SHORT);
                    counts.shadow += 1;
                    if R::ENABLED {
                        // The inspector wants the nearest blocker to draw; `blocked` is the same
                        // predicate as the render's any-hit test.
                        let blocker = scene.closest_hit_with(&s_ray, t_max, self.conservative);
                        visible = blocker.is_none();
                        rec.shadow(&ShadowEvent {
                            light: i,
                            depth,
                            origin: shadow_origin,
                            dir: s_ray.dir,
                            spawn,
                            light_distance: s_dist,
                            blocker,
                            arriving: if visible { light.color } else { V3::ZERO },
                            pruned: None,
                        });
                    } else {
                        visible = !scene.any_hit_with(&s_ray, t_max, self.conservative);
                    }
                }
                if visible {
                    if use_diffuse {
                        terms.diffuse += m.diffuse * light.color * n_dot_l;
                    }
                    if use_specular {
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
        }

        // The recursive term: reflected, then transmitted.
        if reflects {
            let w = weight * m.specular;
            let dir = reflect(d, n);
            let origin = front_origin;
            match self.stop_reason(depth, w) {
                Some(reason) => {
                    if R::ENABLED {
                        rec.pruned(&PrunedEvent {
                            kind: RayKind::Reflected,
                            depth: depth + 1,
                            origin,
                            dir: Some(dir),
                            spawn,
                            weight: w,
                            reason,
                        });
                    }
                }
                None => {
                    counts.reflected += 1;
                    let child = Ray { origin, dir };
                    let c = self.get_color(
                        &child,
                        RayKind::Reflected,
                        depth + 1,
                        w,
                        Some(spawn),
                        rec,
                        counts,
                    );
                    terms.reflected = m.specular * c;
                }
            }
        }
        if let Some(refr) = refraction {
            let w = weight * m.transmission;
            // The transmitted ray leaves on the far side of the surface.
            let origin = offset_origin(p, hit.p_error, -n, opts.offset, opts.epsilon);
            let reason = match refr.dir {
                None => Some(PruneReason::TotalInternalReflection),
                Some(_) => self.stop_reason(depth, w),
            };
            match (reason, refr.dir) {
                (None, Some(dir)) => {
                    counts.transmitted += 1;
                    let child = Ray { origin, dir };
                    let c = self.get_color(
                        &child,
                        RayKind::Transmitted,
                        depth + 1,
                        w,
                        Some(spawn),
                        rec,
                        counts,
                    );
                    terms.transmitted = m.transmission * c;
                }
                (reason, dir) => {
                    if R::ENABLED {
                        rec.pruned(&PrunedEvent {
                            kind: RayKind::Transmitted,
                            depth: depth + 1,
                            origin,
                            dir,
                            spawn,
                            weight: w,
                            reason: reason.unwrap_or(PruneReason::TotalInternalReflection),
                        });
                    }
                }
            }
        }
        let color = terms.sum();
        rec.end(color, Some(&terms));
        color
    }
}
