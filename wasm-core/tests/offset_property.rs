//! A seeded property test of the `robust` offset: from random hits on spheres and boxes of very
//! different sizes and distances, the reflected, shadow and transmitted rays the tracer would spawn
//! never find their own surface point again (and transmitted rays never leak out of the object).
//! About 10^5 secondary rays; the hard-case suite runs the 10^6 version.

mod common;

use common::*;
use glam::DVec3;
use raytree::geometry::{GeomHit, Ray};
use raytree::offset::offset_origin;
use raytree::optics::{reflect, refract};
use raytree::options::OffsetMethod;
use raytree::real::{Real, V3};
use raytree::scene::{load, Scene};
use serde_json::json;

fn v3(p: DVec3) -> V3 {
    V3::new(p.x as Real, p.y as Real, p.z as Real)
}

fn d3(p: V3) -> DVec3 {
    DVec3::new(p.x as f64, p.y as f64, p.z as f64)
}

#[derive(Debug)]
enum Shape {
    Sphere { c: DVec3, r: f64 },
    Box { lo: DVec3, hi: DVec3 },
}

impl Shape {
    fn size(&self) -> f64 {
        match self {
            Shape::Sphere { r, .. } => *r,
            Shape::Box { lo, hi } => (*hi - *lo).min_element(),
        }
    }

    fn center(&self) -> DVec3 {
        match self {
            Shape::Sphere { c, .. } => *c,
            Shape::Box { lo, hi } => (*lo + *hi) * 0.5,
        }
    }

    /// A random point on the surface.
    fn surface_point(&self, rng: &mut Rng) -> DVec3 {
        match self {
            Shape::Sphere { c, r } => *c + *r * rng.unit(),
            Shape::Box { lo, hi } => {
                let mut p = DVec3::new(
                    rng.range(lo.x, hi.x),
                    rng.range(lo.y, hi.y),
                    rng.range(lo.z, hi.z),
                );
                let k = rng.below(3);
                p[k] = if rng.f64() < 0.5 { lo[k] } else { hi[k] };
                p
            }
        }
    }
}

/// A scene with the one object, the eye at the world origin (so local = world coordinates).
fn world(rng: &mut Rng) -> (Scene, Shape) {
    let dist = rng.log_range(0.5, 2000.0);
    let shape = if rng.f64() < 0.5 {
        let r = rng.log_range(0.01, 100.0);
        let c = rng.unit() * (dist + r * 1.5);
        Shape::Sphere { c, r }
    } else {
        let half = DVec3::new(
            rng.log_range(0.005, 50.0),
            rng.log_range(0.005, 50.0),
            rng.log_range(0.005, 50.0),
        );
        let c = rng.unit() * (dist + half.length() * 1.5);
        Shape::Box {
            lo: c - half,
            hi: c + half,
        }
    };
    let object = match &shape {
        Shape::Sphere { c, r } => {
            json!({"type": "sphere", "center": c.to_array(), "radius": r, "material": "glass"})
        }
        Shape::Box { lo, hi } => {
            json!({"type": "box", "min": lo.to_array(), "max": hi.to_array(), "material": "glass"})
        }
    };
    let ior = rng.range(1.1, 2.4);
    let scene = json!({
        "camera": {"eye": [0, 0, 0], "target": shape.center().to_array(), "up": [0.3, 1, 0.1],
                   "fov_y_deg": 30, "width": 4, "height": 4},
        "materials": {"glass": {"specular": 0.5, "transmission": 0.5, "ior": ior}},
        "objects": [object],
    });
    let loaded = load(&scene.to_string()).unwrap_or_else(|r| panic!("{:?}", r.errors));
    (loaded.scene, shape)
}

#[derive(Default, Debug)]
struct Tally {
    rays: usize,
    /// Rays that found their own surface point again (the property under test).
    failures: Vec<String>,
    self_hits: usize,
    /// Rays inside a closed object that met no surface at all (a separate bug, see below).
    leak_examples: Vec<String>,
    leaks: usize,
    /// Leaks from spawn points within rounding distance of a box edge: there the true exit, through
    /// the adjacent face, is closer than the error bound of the hit itself (not well posed in f32).
    edge_leaks: usize,
}

impl Tally {
    fn fail(&mut self, what: String) {
        self.self_hits += 1;
        if self.failures.len() < 10 {
            self.failures.push(what);
        }
    }

    fn leak(&mut self, what: String) {
        self.leaks += 1;
        if self.leak_examples.len() < 5 {
            self.leak_examples.push(what);
        }
    }
}

/// Whether hit `h` of a ray spawned at `hit0` is the ray finding its own surface again. For a box,
/// a ray that left a face can never legitimately meet the same face plane; for a sphere the far
/// side is at least ~0.8 r away (ior ≤ 2.4), its own point within a hair of 0.
fn is_self(shape: &Shape, hit0: &GeomHit, h: &GeomHit) -> bool {
    match shape {
        Shape::Sphere { r, .. } => (h.t as f64) < 1e-3 * r,
        Shape::Box { .. } => h.front_normal == hit0.front_normal,
    }
}

/// The rays spawned at one hit, checked. `outside`: the hit was made from outside the object.
fn spawn_and_check(
    scene: &Scene,
    shape: &Shape,
    ray: &Ray,
    hit: &GeomHit,
    rng: &mut Rng,
    t: &mut Tally,
) -> Option<(Ray, GeomHit)> {
    let d = ray.dir;
    let (entering, n) = hit.facing(d);
    let ior = scene.materials[0].ior;
    let (n_in, n_out) = if entering { (1.0, ior) } else { (ior, 1.0) };
    let p = hit.point;
    // Within 64 error bounds of a second face plane: an edge, where "inside" is not well posed.
    let at_edge = match shape {
        Shape::Box { lo, hi } => {
            let band = 64.0 * raytree::real::max_elem(hit.p_error) as f64;
            let pd = d3(p);
            (0..3)
                .filter(|&k| (pd[k] - lo[k]).abs() < band || (pd[k] - hi[k]).abs() < band)
                .count()
                >= 2
        }
        Shape::Sphere { .. } => false,
    };
    let ctx = |kind: &str, r: &Ray, h: Option<&GeomHit>| {
        format!(
            "{kind} ray from {:?} (surface {:?}, {:?}) dir {:?}: {:?}",
            r.origin,
            p,
            shape,
            r.dir,
            h.map(|h| (h.t, h.point))
        )
    };

    // Reflected: leaves on the side of N.
    let rr = Ray {
        origin: offset_origin(p, hit.p_error, n, OffsetMethod::Robust, 0.0),
        dir: reflect(d, n),
    };
    t.rays += 1;
    let rh = scene.closest_hit(&rr, Real::INFINITY).map(|x| x.0);
    if entering {
        // Outside a convex object, going away from it: nothing to hit.
        if let Some(h) = rh {
            t.fail(ctx("reflected (outside)", &rr, Some(&h)));
        }
    } else {
        // An internal reflection meets the far side, never its own point.
        match rh {
            None if at_edge => t.edge_leaks += 1,
            None => t.leak(ctx("reflected (inside) leaked", &rr, None)),
            Some(h) if is_self(shape, hit, &h) => t.fail(ctx("reflected (inside)", &rr, Some(&h))),
            _ => {}
        }
    }

    // Shadow (outside hits only): toward a random light on the side of N.
    if entering {
        let nd = d3(n);
        let mut u = rng.unit();
        if u.dot(nd) < 0.0 {
            u = -u;
        }
        if u.dot(nd) > 0.05 {
            let light = d3(p) + u * shape.size() * rng.log_range(0.01, 100.0);
            let origin = offset_origin(p, hit.p_error, n, OffsetMethod::Robust, 0.0);
            let to = v3(light) - origin;
            let dist = to.length();
            let sr = Ray {
                origin,
                dir: to / dist,
            };
            // A light within rounding distance of the surface may round to below the offset
            // origin; then the ray points into the object and the case says nothing.
            if sr.dir.dot(n) >= 0.05 {
                t.rays += 1;
                if let Some((h, _)) = scene.closest_hit(&sr, dist * (1.0 - 1e-4)) {
                    t.fail(ctx("shadow", &sr, Some(&h)));
                }
            }
        }
    }

    // Transmitted: leaves on the far side.
    let refr = refract(d, n, n_in, n_out);
    let dir = refr.dir?;
    let tr = Ray {
        origin: offset_origin(p, hit.p_error, -n, OffsetMethod::Robust, 0.0),
        dir,
    };
    t.rays += 1;
    let th = scene.closest_hit(&tr, Real::INFINITY).map(|x| x.0);
    if entering {
        match th {
            None if at_edge => t.edge_leaks += 1,
            None => t.leak(ctx("transmitted (in) leaked", &tr, None)),
            Some(h) if is_self(shape, hit, &h) => t.fail(ctx("transmitted (in)", &tr, Some(&h))),
            Some(h) => return Some((tr, h)),
        }
    } else if let Some(h) = th {
        t.fail(ctx("transmitted (out)", &tr, Some(&h)));
    }
    None
}

fn run(seed: u64, worlds: usize, per_world: usize) -> Tally {
    let mut rng = Rng::new(seed);
    let mut t = Tally::default();
    for _ in 0..worlds {
        let (scene, shape) = world(&mut rng);
        for _ in 0..per_world {
            // From the eye, or from a random point outside the object.
            let origin = if rng.f64() < 0.5 {
                DVec3::ZERO
            } else {
                shape.center() + rng.unit() * shape.size() * rng.log_range(3.0, 300.0) * 2.0
            };
            let target = shape.surface_point(&mut rng);
            let ray = Ray {
                origin: v3(origin),
                dir: v3((target - origin).normalize()),
            };
            let Some((hit, _)) = scene.closest_hit(&ray, Real::INFINITY) else {
                continue;
            };
            // Grazing hits are left out: there the reflected direction itself is ambiguous.
            if ray.dir.dot(hit.front_normal).abs() < 1e-3 {
                continue;
            }
            if let Some((inner, exit)) =
                spawn_and_check(&scene, &shape, &ray, &hit, &mut rng, &mut t)
            {
                if inner.dir.dot(exit.front_normal).abs() >= 1e-3 {
                    spawn_and_check(&scene, &shape, &inner, &exit, &mut rng, &mut t);
                }
            }
        }
    }
    t
}

#[test]
fn robust_offsets_never_rehit_their_own_surface() {
    let t = run(0x5EED, 150, 300);
    assert!(t.rays >= 100_000, "only {} rays", t.rays);
    assert!(
        t.failures.is_empty(),
        "{} of {} rays re-hit their surface:\n{}",
        t.self_hits,
        t.rays,
        t.failures.join("\n")
    );
}

#[test]
fn rays_inside_a_closed_object_always_meet_its_surface() {
    let t = run(0x5EED, 150, 300);
    println!(
        "rays inside closed objects: {} leaks, {} more from spawn points at a box edge (not asserted)",
        t.leaks, t.edge_leaks
    );
    assert!(
        t.leaks == 0,
        "{} of {} rays leaked out of a closed object:\n{}",
        t.leaks,
        t.rays,
        t.leak_examples.join("\n")
    );
}

#[test]
fn the_check_catches_self_intersection_without_an_offset() {
    // The same kind of rays with no offset and the plain t > 0 test (what `none` does) do find
    // their own surface: the property above is not vacuous.
    let mut rng = Rng::new(11);
    let mut rehits = 0;
    let mut tried = 0;
    for _ in 0..20 {
        let (scene, shape) = world(&mut rng);
        for _ in 0..200 {
            let target = shape.surface_point(&mut rng);
            let ray = Ray {
                origin: V3::ZERO,
                dir: v3(target.normalize()),
            };
            let Some((hit, _)) = scene.closest_hit(&ray, Real::INFINITY) else {
                continue;
            };
            let (_, n) = hit.facing(ray.dir);
            let sr = Ray {
                origin: hit.point,
                dir: reflect(ray.dir, n),
            };
            tried += 1;
            if scene.closest_hit_with(&sr, Real::INFINITY, false).is_some() {
                rehits += 1;
            }
        }
    }
    assert!(tried > 1000);
    assert!(rehits > 0, "no self-intersection in {tried} un-offset rays");
}
