//! Issue 4, "Hard cases": the numerical-robustness suite of the tracer core. Each test is seeded
//! (PCG32 from `hard_common`), writes its pass criterion next to the assertion, and prints one
//! summary line; run with `cargo test --release --test hard_cases -- --nocapture` to see them.
//! The criteria hold in the default f32 build and in the f64 build (`--features f64`).

mod hard_common;

use glam::DVec3;
use hard_common::*;
use raytree::geometry::{Ray, Shape};
use raytree::real::{Real, V3};

const INF: Real = Real::INFINITY;

// ---------------------------------------------------------------------------------------------
// 1. A small sphere far away.
// ---------------------------------------------------------------------------------------------

/// Criterion: for spheres of radius 10^-3, 1 and 10^3 at 10^2, 10^3 and 10^4 radii from the ray
/// origin, every ray whose line (the rounded ray as the tracer holds it, measured in f64) passes
/// within 0.9 r of the centre hits, at a `t` within 10^-5 of the distance of the f64 root, and
/// no ray whose line passes farther than 1.001 r hits. Both frames are tried: the eye at the
/// origin with the sphere far away (what re-centring produces) and the sphere at the origin seen
/// from far away.
#[test]
fn hard_case_01_small_sphere_far_away() {
    let mut rng = Pcg::new(0x01);
    let (mut inside, mut outside, mut missed, mut false_hits, mut bad_t) = (0u64, 0u64, 0, 0, 0);
    let mut worst_t = 0.0f64;
    for &r in &[1e-3, 1.0, 1e3] {
        for &dist in &[1e2, 1e3, 1e4] {
            for frame_kind in 0..2 {
                for _ in 0..20_000 {
                    let axis = rng.unit();
                    let (origin, c) = if frame_kind == 0 {
                        (DVec3::ZERO, axis * dist * r)
                    } else {
                        (-axis * dist * r, DVec3::ZERO)
                    };
                    let (tu, tv) = frame(axis);
                    let phi = rng.range(0.0, std::f64::consts::TAU);
                    let k = if rng.f64() < 0.5 {
                        0.9 * rng.f64().sqrt()
                    } else {
                        rng.range(1.001, 1.2)
                    };
                    let target = c + (tu * phi.cos() + tv * phi.sin()) * k * r;
                    let ray = ray_to(origin, target);
                    let center = v(c);
                    let radius = r as Real;
                    let shape = Shape::Sphere { center, radius };
                    let rr = radius as f64;
                    let line = line_distance(&ray, d(center)) / rr;
                    let hit = shape.intersect(&ray, INF);
                    if line < 0.9 {
                        inside += 1;
                        match hit {
                            None => missed += 1,
                            Some(h) => {
                                let tc = closest_t(&ray, d(center));
                                let half = (rr * rr - (line * rr).powi(2)).sqrt();
                                let len = d(ray.dir).length();
                                let t_ref = tc - half / len;
                                let err = (h.t as f64 - t_ref).abs() / (dist * r);
                                worst_t = worst_t.max(err);
                                if !(err < 1e-5) {
                                    bad_t += 1;
                                }
                            }
                        }
                    } else if line > 1.001 {
                        outside += 1;
                        if hit.is_some() {
                            false_hits += 1;
                        }
                    }
                }
            }
        }
    }
    println!(
        "hard case 1: {inside} rays inside 0.9 r: {missed} missed, {bad_t} with t off by > 1e-5 \
         (worst {worst_t:.2e} of the distance); {outside} rays outside 1.001 r: {false_hits} false hits"
    );
    assert_eq!(missed, 0, "rays aimed inside 0.9 r must hit");
    assert_eq!(bad_t, 0, "hits must be at the f64 root");
    assert_eq!(false_hits, 0, "rays outside 1.001 r must not hit");
}

// ---------------------------------------------------------------------------------------------
// 2. Re-intersection of spawned rays with the primitive they leave.
// ---------------------------------------------------------------------------------------------

use raytree::offset::offset_origin;
use raytree::optics::{reflect, refract};
use raytree::options::OffsetMethod;
use raytree::real::UNIT_ROUNDOFF;

const METHODS: [OffsetMethod; 3] = [
    OffsetMethod::Robust,
    OffsetMethod::Fixed,
    OffsetMethod::None,
];
/// The `fixed` offset the lecture uses (the default `render.epsilon`).
const FIXED_EPSILON: Real = 1e-4;

/// What a spawned ray must do with the primitive it leaves.
#[derive(Clone, Copy, PartialEq)]
enum Expect {
    /// Leaves a convex or flat surface on its outer side: any hit of the same primitive is a
    /// self-intersection.
    NoHit,
    /// Crosses a sphere's inside: it must hit the far side, at least `min_dist` from the spawn
    /// point; a hit nearer is a self-intersection, no hit at all is a lost ray.
    FarSide { min_dist: f64 },
}

#[derive(Default, Clone, Copy)]
struct Tally {
    rays: u64,
    self_hits: u64,
    lost: u64,
}

/// Casts the ray spawned at `hit` (leaving toward `side`, direction `dir`) with each method and
/// tallies self-intersections.
fn spawn_check(
    shape: &Shape,
    hit: &raytree::geometry::GeomHit,
    side: V3,
    dir: V3,
    expect: Expect,
    tallies: &mut [Tally; 3],
) {
    for (mi, &m) in METHODS.iter().enumerate() {
        let origin = offset_origin(hit.point, hit.p_error, side, m, FIXED_EPSILON);
        let ray = Ray { origin, dir };
        // As the tracer does: robust offsets pair with the conservative `t > 0` test, the
        // lecture's `fixed` and `none` with the plain one.
        let again = shape.intersect_with(&ray, INF, m == OffsetMethod::Robust);
        let t = &mut tallies[mi];
        t.rays += 1;
        match (expect, again) {
            (Expect::NoHit, Some(_)) => t.self_hits += 1,
            (Expect::NoHit, None) => {}
            (Expect::FarSide { min_dist }, Some(h)) => {
                if (d(h.point) - d(hit.point)).length() < min_dist {
                    t.self_hits += 1;
                }
            }
            (Expect::FarSide { .. }, None) => t.lost += 1,
        }
    }
}

/// Whether a primitive of `size` placed at distance `pos` from the origin spans enough ulps for
/// a ray to be continued through it at all: at least 100 ulps of the position. (In f32 a
/// 10^-3 sphere at 10^4 is about one ulp wide: the error bound of any point on it exceeds its
/// radius, so a transmitted ray offset past that bound leaves it on the far side.)
fn well_posed(size: f64, pos: f64) -> bool {
    size >= 100.0 * UNIT_ROUNDOFF as f64 * pos
}

/// Criterion: across spheres, triangles (and planes) of size 10^-3, 1 and 10^4, at the origin
/// and offset by 10^4, at least 10^6 reflected, transmitted and shadow rays spawned from random
/// hits (from outside and, for spheres, from inside; every incidence angle down to grazing):
/// zero self-intersections with `robust`, and zero lost transmitted rays wherever the sphere spans
/// at least 100 ulps (`well_posed`). The `fixed` (epsilon 10^-4) and `none` counts are
/// printed; `none` must show self-hits, so the test demonstrably detects them. The primary rays
/// themselves, aimed at a sphere's disc or a plane, must hit wherever well posed.
#[test]
fn hard_case_02_no_self_intersection() {
    let mut rng = Pcg::new(0x02);
    let offset_dir = DVec3::new(1.0, 0.5, -0.75).normalize();
    let mut total = [Tally::default(); 3];
    let mut lost_ill_posed = [0u64; 3];
    let mut lines = Vec::new();
    let mut primary_misses = 0u64;
    let mut misses_well_posed = 0u64;
    let samples = 20_000;
    for kind in ["sphere", "triangle", "plane"] {
        for &size in &[1e-3, 1.0, 1e4] {
            for &pos in &[0.0, 1e4] {
                let c = offset_dir * pos;
                let mut tallies = [Tally::default(); 3];
                let misses_before = primary_misses;
                for _ in 0..samples {
                    match kind {
                        "sphere" => {
                            let center = v(c);
                            let radius = size as Real;
                            let shape = Shape::Sphere { center, radius };
                            // From outside, aimed anywhere on the disc (grazing included).
                            let o = d(center) + rng.unit() * size * rng.range(1.5, 10.0);
                            let axis = (d(center) - o).normalize();
                            let (tu, tv) = frame(axis);
                            let phi = rng.range(0.0, std::f64::consts::TAU);
                            let k = rng.f64().sqrt() * 0.999;
                            let target = d(center) + (tu * phi.cos() + tv * phi.sin()) * k * size;
                            let ray = ray_to(o, target);
                            let Some(h) = shape.intersect(&ray, INF) else {
                                primary_misses += 1;
                                continue;
                            };
                            let (_, n) = h.facing(ray.dir);
                            let r = reflect(ray.dir, n);
                            spawn_check(&shape, &h, n, r, Expect::NoHit, &mut tallies);
                            let s = v(rng.in_cone(d(n), std::f64::consts::FRAC_PI_2));
                            if d(s).dot(d(n)) > 0.0 {
                                let s = raytree::real::unit(s);
                                spawn_check(&shape, &h, n, s, Expect::NoHit, &mut tallies);
                            }
                            if let Some(t) = refract(ray.dir, n, 1.0, 1.5).dir {
                                let e = Expect::FarSide {
                                    min_dist: 0.5 * size,
                                };
                                spawn_check(&shape, &h, -n, t, e, &mut tallies);
                            }
                            // From inside (within 0.5 r of the centre, so chords are >= 1.7 r).
                            let o = d(center) + rng.unit() * size * 0.5 * rng.f64();
                            let ray = Ray {
                                origin: v(o),
                                dir: raytree::real::unit(v(rng.unit())),
                            };
                            let Some(h) = shape.intersect(&ray, INF) else {
                                primary_misses += 1;
                                continue;
                            };
                            let (_, n) = h.facing(ray.dir);
                            let r = reflect(ray.dir, n);
                            let e = Expect::FarSide {
                                min_dist: 0.5 * size,
                            };
                            spawn_check(&shape, &h, n, r, e, &mut tallies);
                            if let Some(t) = refract(ray.dir, n, 1.5, 1.0).dir {
                                spawn_check(&shape, &h, -n, t, Expect::NoHit, &mut tallies);
                            }
                        }
                        _ => {
                            let shape = if kind == "triangle" {
                                let p =
                                    [0, 1, 2].map(|_| c + rng.unit() * size * rng.range(0.3, 1.0));
                                match triangle(p) {
                                    Some((s, _)) => s,
                                    None => continue,
                                }
                            } else {
                                Shape::Plane {
                                    point: v(c),
                                    normal: raytree::real::unit(v(rng.unit())),
                                }
                            };
                            let target = match shape {
                                Shape::Triangle { p, .. } => {
                                    let (a, b) = (rng.f64(), rng.f64());
                                    let (a, b) = if a + b > 1.0 {
                                        (1.0 - a, 1.0 - b)
                                    } else {
                                        (a, b)
                                    };
                                    d(p[0]) + (d(p[1]) - d(p[0])) * a + (d(p[2]) - d(p[0])) * b
                                }
                                Shape::Plane { point, normal } => {
                                    let (tu, tv) = frame(d(normal));
                                    d(point)
                                        + tu * rng.range(-size, size)
                                        + tv * rng.range(-size, size)
                                }
                                Shape::Sphere { .. } => unreachable!(),
                            };
                            let o = target + rng.unit() * size * rng.range(0.5, 5.0);
                            let ray = ray_to(o, target);
                            let Some(h) = shape.intersect(&ray, INF) else {
                                primary_misses += 1;
                                continue;
                            };
                            let (_, n) = h.facing(ray.dir);
                            let r = reflect(ray.dir, n);
                            spawn_check(&shape, &h, n, r, Expect::NoHit, &mut tallies);
                            let s = v(rng.in_cone(d(n), std::f64::consts::FRAC_PI_2));
                            if d(s).dot(d(n)) > 0.0 {
                                let s = raytree::real::unit(s);
                                spawn_check(&shape, &h, n, s, Expect::NoHit, &mut tallies);
                            }
                            if let Some(t) = refract(ray.dir, n, 1.0, 1.5).dir {
                                spawn_check(&shape, &h, -n, t, Expect::NoHit, &mut tallies);
                            }
                        }
                    }
                }
                let wp = kind == "triangle" || well_posed(size, pos);
                if kind != "triangle" && wp {
                    misses_well_posed += primary_misses - misses_before;
                }
                for mi in 0..3 {
                    total[mi].rays += tallies[mi].rays;
                    total[mi].self_hits += tallies[mi].self_hits;
                    if wp {
                        total[mi].lost += tallies[mi].lost;
                    } else {
                        lost_ill_posed[mi] += tallies[mi].lost;
                    }
                }
                lines.push(format!(
                    "  {kind:8} size {size:>6.0e} at {pos:>5.0e}: {} rays; self-hits robust {} \
                     fixed {} none {}; lost robust {} fixed {} none {}; {} primary misses{}",
                    tallies[0].rays,
                    tallies[0].self_hits,
                    tallies[1].self_hits,
                    tallies[2].self_hits,
                    tallies[0].lost,
                    tallies[1].lost,
                    tallies[2].lost,
                    primary_misses - misses_before,
                    if wp { "" } else { " (not well posed)" }
                ));
            }
        }
    }
    for l in &lines {
        println!("{l}");
    }
    println!(
        "hard case 2: robust {} self-hits of {}; fixed {}; none {}; lost transmitted rays \
         robust {} fixed {} none {} (and {} / {} / {} where not well posed); {} primary misses ({} on well-posed spheres and planes)",
        total[0].self_hits,
        total[0].rays,
        total[1].self_hits,
        total[2].self_hits,
        total[0].lost,
        total[1].lost,
        total[2].lost,
        lost_ill_posed[0],
        lost_ill_posed[1],
        lost_ill_posed[2],
        primary_misses,
        misses_well_posed
    );
    assert!(total[0].rays >= 1_000_000, "at least 10^6 spawned rays");
    assert_eq!(total[0].self_hits, 0, "robust: zero self-intersections");
    assert_eq!(
        total[0].lost, 0,
        "robust: no transmitted ray lost where well posed"
    );
    assert!(
        total[2].self_hits > 0,
        "the test must detect self-hits (none)"
    );
    // Aimed inside a sphere's disc or at a plane, the ray must find it (a target near a
    // triangle's edge may round off it, so triangles are only reported).
    assert_eq!(
        misses_well_posed, 0,
        "spheres and planes: no primary misses where well posed"
    );
}

// ---------------------------------------------------------------------------------------------
// 3. A thin glass plate.
// ---------------------------------------------------------------------------------------------

use raytree::render::trace_tree;
use raytree::tree::Node;
use serde_json::json;

/// A glass box `width` wide and `width/1000` thick centred at `center`, seen from above.
fn plate_scene(width: f64, center: DVec3, eye_height: f64, px: u32) -> serde_json::Value {
    let h = width / 1000.0;
    let c = center;
    json!({
        "camera": {"eye": [c.x + 0.05 * width, c.y + eye_height, c.z + 0.03 * width],
                   "target": [c.x, c.y, c.z], "up": [0, 0, -1], "fov_y_deg": 30,
                   "width": px, "height": px},
        "background": [0.1, 0.2, 0.3],
        "materials": {"glass": {"specular": 0.1, "transmission": 0.9, "ior": 1.5}},
        "objects": [{"type": "box", "material": "glass",
                     "min": [c.x - width / 2.0, c.y - h / 2.0, c.z - width / 2.0],
                     "max": [c.x + width / 2.0, c.y + h / 2.0, c.z + width / 2.0]}],
        "render": {"max_depth": 4, "min_contribution": 0, "epsilon": 1e-4}
    })
}

/// Criterion: for plates 10^-3, 1 and 10^4 wide (1000 times their thickness), at the world
/// origin and at 10^4, seen from 2 widths above (the scene is re-centred on that eye), and for
/// the 1-wide plate also seen from 10^3 away: 20000 rays per plate aimed at the middle of the
/// top face hit it entering; their refracted ray (robust offset) hits the bottom face from inside
/// (`entering` false) within 1% of the thickness (plus 4 ulps) of the bottom face as the scene
/// holds it; the ray refracted out of
/// the bottom hits nothing. Zero leaks with `robust`; `fixed` (10^-4) and `none` are counted.
/// Then, through the tracer itself: in `trace_tree` of every pixel of a 9×9 view, each primary
/// hit on the top has a transmitted child that hits the bottom with `entering` false.
#[test]
fn hard_case_03_thin_glass_plate() {
    let mut rng = Pcg::new(0x03);
    let mut leaks = [0u64; 3];
    let mut rays = 0u64;
    let mut lines = Vec::new();
    let mut tree_checks = 0;
    for &w in &[1e-3, 1.0, 1e4] {
        for &(t_off, eye_h) in &[(0.0, 2.0), (1e4, 2.0), (0.0, 1e3)] {
            if eye_h > 2.0 && w != 1.0 {
                continue;
            }
            let c = DVec3::new(1.0, -0.5, 0.75) * t_off;
            let sj = plate_scene(w, c, eye_h * w, 9);
            let scene = load_scene(&sj);
            let origin_w = scene.origin;
            let h = w / 1000.0;
            // The bottom face as the scene holds it: in the local frame, rounded to `Real` (seen
            // from 10^3 away, the 10^-3 thick plate's faces move by a few % of its thickness).
            let bottom_y = (c.y - h / 2.0 - origin_w.y) as Real as f64;
            let tol = 0.01 * h + 4.0 * UNIT_ROUNDOFF as f64 * bottom_y.abs();
            let mut l = [0u64; 3];
            for _ in 0..20_000 {
                let target_w =
                    c + DVec3::new(rng.range(-0.3, 0.3) * w, h / 2.0, rng.range(-0.3, 0.3) * w);
                let ray = ray_to(DVec3::ZERO, target_w - origin_w);
                let (hit, _) = scene
                    .closest_hit(&ray, INF)
                    .expect("primary ray hits the plate");
                assert!(ray.dir.dot(hit.front_normal) < 0.0 && hit.front_normal.y > 0.99);
                rays += 1;
                let n = hit.front_normal;
                let t = refract(ray.dir, n, 1.0, 1.5).dir.expect("no TIR entering");
                for (mi, &m) in METHODS.iter().enumerate() {
                    let conservative = m == OffsetMethod::Robust;
                    let o = offset_origin(hit.point, hit.p_error, -n, m, FIXED_EPSILON);
                    let inner = Ray { origin: o, dir: t };
                    let Some((h2, _)) = scene.closest_hit_with(&inner, INF, conservative) else {
                        l[mi] += 1;
                        continue;
                    };
                    let ok = t.dot(h2.front_normal) > 0.0
                        && h2.front_normal.y < -0.99
                        && (d(h2.point).y - bottom_y).abs() < tol;
                    if !ok {
                        l[mi] += 1;
                        continue;
                    }
                    let nb = -h2.front_normal;
                    let out = refract(t, nb, 1.5, 1.0)
                        .dir
                        .expect("parallel faces: no TIR");
                    let o2 = offset_origin(h2.point, h2.p_error, -nb, m, FIXED_EPSILON);
                    let below = Ray {
                        origin: o2,
                        dir: out,
                    };
                    if scene.closest_hit_with(&below, INF, conservative).is_some() {
                        l[mi] += 1;
                    }
                }
            }
            for mi in 0..3 {
                leaks[mi] += l[mi];
            }
            lines.push(format!(
                "  plate {w:.0e} wide at {t_off:.0e}, eye {eye_h} widths above: leaks robust {} fixed {} none {} of 20000",
                l[0], l[1], l[2]
            ));
            // Through the tracer: every pixel's tree.
            let opts = raytree::options::RenderOptions {
                max_depth: 4,
                min_contribution: 0.0,
                ..Default::default()
            };
            for y in 0..9 {
                for x in 0..9 {
                    let tree = trace_tree(&scene, &opts, &scene.camera, x, y);
                    let Some(hit) = &tree.hit else { continue };
                    if !(hit.entering && hit.normal[1] > 0.99) {
                        continue;
                    }
                    let tr: Vec<&Node> = tree
                        .children
                        .iter()
                        .filter(|n| n.kind == "transmitted")
                        .collect();
                    assert_eq!(tr.len(), 1, "one transmitted child at pixel {x},{y}");
                    let h2 = tr[0].hit.as_ref().unwrap_or_else(|| {
                        panic!("transmitted ray leaked at pixel {x},{y} (plate {w})")
                    });
                    assert!(
                        !h2.entering,
                        "the bottom is hit from inside at pixel {x},{y}"
                    );
                    assert!(
                        (h2.point[1] - origin_w.y - bottom_y).abs() < tol,
                        "bottom face at pixel {x},{y}: {:?}",
                        h2.point
                    );
                    tree_checks += 1;
                }
            }
        }
    }
    for l in &lines {
        println!("{l}");
    }
    println!(
        "hard case 3: thin plates: leaks robust {} of {rays}; fixed {}; none {}; {tree_checks} pixel trees checked",
        leaks[0], leaks[1], leaks[2]
    );
    assert_eq!(
        leaks[0], 0,
        "robust: every refracted ray meets the bottom from inside"
    );
    assert!(tree_checks > 0);
}

// ---------------------------------------------------------------------------------------------
// 4. Watertightness.
// ---------------------------------------------------------------------------------------------

/// Scene JSON for a mesh given in world coordinates, seen from `eye`.
fn mesh_scene(eye: DVec3, target: DVec3, pos: &[DVec3], tris: &[[usize; 3]]) -> serde_json::Value {
    let positions: Vec<[f64; 3]> = pos.iter().map(|p| p.to_array()).collect();
    json!({
        "camera": {"eye": eye.to_array(), "target": target.to_array(), "up": [0, 1, 0],
                   "fov_y_deg": 40, "width": 8, "height": 8},
        "materials": {"m": {"diffuse": 0.8}},
        "objects": [{"type": "mesh", "material": "m", "positions": positions, "triangles": tris}]
    })
}

/// Criterion: rays aimed exactly at the shared vertices and at points on the shared edges of a
/// closed icosphere (5120 triangles, radius 1), entering it at most 60° from the normal, all hit
/// it at the aimed point (within 10^-3 of the radius plus 8 ulps of its position), through the
/// scene's own `closest_hit` (BVH included): with the mesh near the local origin, at 10^4 with
/// the rays starting near it, and at 10^4 with the rays starting at the eye 10^4 away. And rays
/// aimed at the diagonal of a two-triangle quad (size 10^-3, 1, 10^4, at 0 and at 10^4), from
/// either side, hit it. Zero misses in 10^6 rays (the 10^-3 quad at 10^4, one f32 ulp wide, is
/// reported on top, not counted: see `well_posed`).
#[test]
fn hard_case_04_watertight() {
    let mut rng = Pcg::new(0x04);
    let (unit_pos, tris) = icosphere(4);
    let far = DVec3::new(0.6, -0.48, 0.64) * 1e4 / 1.0;
    let mut total = 0u64;
    let mut misses = 0u64;
    let mut ill_posed_misses = 0u64;
    let mut lines = Vec::new();
    for placement in 0..3 {
        let (centre, eye) = match placement {
            0 => (DVec3::new(0.0, 0.0, -3.0), DVec3::ZERO),
            _ => (far, DVec3::ZERO),
        };
        let pos: Vec<DVec3> = unit_pos.iter().map(|&p| centre + p).collect();
        let scene = load_scene(&mesh_scene(eye, centre, &pos, &tris));
        // Local (tracer) coordinates of every vertex, exactly as the scene's triangles hold them.
        let local: Vec<V3> = pos.iter().map(|&p| v(p - scene.origin)).collect();
        let c_local = d(v(centre - scene.origin));
        let mut m = 0u64;
        let mut n = 0u64;
        while n < 250_000 {
            let f = tris[rng.below(tris.len())];
            let target = if rng.f64() < 0.5 {
                d(local[f[rng.below(3)]])
            } else {
                let k = rng.below(3);
                let (a, b) = (d(local[f[k]]), d(local[f[(k + 1) % 3]]));
                d(v(a + (b - a) * rng.f64()))
            };
            let outward = (target - c_local).normalize();
            let origin = if placement == 2 {
                // From the eye: only where the eye sees the point at most 60° off the normal.
                let to_eye = (DVec3::ZERO - target).normalize();
                if to_eye.dot(outward) < 0.5 {
                    continue;
                }
                DVec3::ZERO
            } else {
                target + rng.in_cone(outward, 60f64.to_radians()) * rng.range(1.0, 3.0)
            };
            let ray = ray_to(origin, target);
            n += 1;
            let tol = 1e-3 + 8.0 * UNIT_ROUNDOFF as f64 * 2.0 * target.abs().max_element();
            match scene.closest_hit(&ray, INF) {
                Some((h, _)) if (d(h.point) - target).length() < tol => {}
                _ => m += 1,
            }
        }
        lines.push(format!(
            "  icosphere {}: {m} misses of {n}",
            [
                "near the origin",
                "at 1e4, rays from nearby",
                "at 1e4, rays from the eye"
            ][placement]
        ));
        total += n;
        misses += m;
    }
    for &size in &[1e-3, 1.0, 1e4] {
        for &at in &[0.0, 1e4] {
            let c = DVec3::new(-0.36, 0.8, 0.48) * at;
            let (e1, e2) = (
                DVec3::new(1.0, 0.2, -0.3).normalize(),
                DVec3::new(0.1, 0.3, 1.0),
            );
            let e2 = (e2 - e1 * e2.dot(e1)).normalize();
            let nq = e1.cross(e2);
            let pos = [c, c + e1 * size, c + (e1 + e2) * size, c + e2 * size];
            // The eye on the quad's normal, 3 sizes away; at 1e4 the local frame is the eye's, so
            // also put the eye at the origin for a local-frame quad at 1e4.
            let eye = if at > 0.0 && size < 1e4 {
                DVec3::ZERO
            } else {
                c + nq * 3.0 * size
            };
            let scene = load_scene(&mesh_scene(eye, c, &pos, &[[0, 1, 2], [0, 2, 3]]));
            let (p0, p2) = (d(v(pos[0] - scene.origin)), d(v(pos[2] - scene.origin)));
            let mut m = 0u64;
            let n = 50_000;
            for _ in 0..n {
                let target = d(v(p0 + (p2 - p0) * rng.range(1e-3, 1.0 - 1e-3)));
                let side = if rng.f64() < 0.5 { nq } else { -nq };
                let origin =
                    target + rng.in_cone(side, 80f64.to_radians()) * size * rng.range(0.5, 3.0);
                let ray = ray_to(origin, target);
                let tol =
                    1e-3 * size + 8.0 * UNIT_ROUNDOFF as f64 * 2.0 * target.abs().max_element();
                match scene.closest_hit(&ray, INF) {
                    Some((h, _)) if (d(h.point) - target).length() < tol => {}
                    _ => m += 1,
                }
            }
            // In f32 a 10^-3 quad at 10^4 spans about one ulp: its corners, the aimed points and
            // the ray origins all round by a good part of its size (not asserted, reported).
            let wp = well_posed(size, at);
            lines.push(format!(
                "  quad diagonal size {size:.0e} at {at:.0e}: {m} misses of {n}{}",
                if wp { "" } else { " (not well posed)" }
            ));
            if wp {
                total += n;
                misses += m;
            } else {
                ill_posed_misses += m;
            }
        }
    }
    for l in &lines {
        println!("{l}");
    }
    println!(
        "hard case 4: watertight: {misses} misses of {total} rays at shared vertices and edges \
         (and {ill_posed_misses} on the quad that is not well posed)"
    );
    assert!(total >= 1_000_000);
    assert_eq!(misses, 0, "no ray slips through a shared vertex or edge");
}

// ---------------------------------------------------------------------------------------------
// 5. Degenerate, duplicate-vertex and needle triangles.
// ---------------------------------------------------------------------------------------------

fn finite_hit(h: &raytree::geometry::GeomHit) -> bool {
    h.t.is_finite() && finite(h.point) && finite(h.p_error) && finite(h.front_normal)
}

/// Criterion, direct intersector: triangles whose vertices (as `Real`) are all equal, have two
/// equal, or are exactly collinear are never hit, by rays aimed at their vertices, along their
/// segment, through it in every direction, or lying along it, with any normal passed (unit, zero
/// or NaN); needle triangles (one edge 10^-2 … 10^-7 of the other two, or a vertex 10^-7 from
/// another) hit only rays whose line passes within a few ulps of them (distance in f64), every
/// hit is finite with its point on the triangle, and every ray crossing a needle 100 tolerances
/// inside its edges hits it (with both `t > 0` tests). Scene path: a mesh with degenerate faces
/// loads, the degenerate faces are skipped, and every tree is finite.
#[test]
fn hard_case_05_degenerate_triangles() {
    let mut rng = Pcg::new(0x05);
    let normals = [V3::Z, V3::ZERO, V3::splat(Real::NAN)];
    let (mut deg_rays, mut deg_hits) = (0u64, 0u64);
    let (mut needle_rays, mut needle_hits, mut false_hits, mut non_finite, mut off_triangle) =
        (0u64, 0u64, 0u64, 0u64, 0u64);
    let (mut clear_rays, mut clear_misses) = (0u64, 0u64);
    for &at in &[0.0, 1.0, 1e4] {
        for &size in &[1e-3f64, 1.0, 1e3] {
            let base = DVec3::new(0.3, -0.7, 0.5) * at;
            // Exactly representable vertices: the step is a power of two at least 16 ulps of the
            // base and the base a multiple of 1/16 of it, so b + e/2, b + e and b + 2e are exact
            // and collinear (far from the origin the 10^-3 step grows to a few 10^-2 in f32).
            let m = base.abs().max_element() as Real;
            let ulp = (m.next_up() - m) as f64;
            let step = (2f64).powi(size.max(16.0 * ulp).log2().ceil() as i32);
            let q = step / 16.0;
            let b = (base / q).round() * q;
            let e = DVec3::new(0.75, -0.5, 0.375) * step;
            let degenerate: [[DVec3; 3]; 6] = [
                [b, b, b],
                [b, b, b + e],
                [b + e, b, b],
                [b, b + e, b],
                [b, b + e, b + e * 2.0],
                [b + e * 2.0, b, b + e * 0.5],
            ];
            for p in degenerate {
                let pv = p.map(v);
                assert!(
                    pv.iter().zip(p.iter()).all(|(a, b)| d(*a) == *b),
                    "exact vertices"
                );
                for normal in normals {
                    let shape = Shape::Triangle { p: pv, normal };
                    for _ in 0..2_000 {
                        let target = match rng.below(3) {
                            0 => p[rng.below(3)],
                            1 => b + e * rng.range(-0.5, 2.5),
                            _ => b + e * rng.f64() + rng.unit() * size * 1e-6,
                        };
                        let origin = match rng.below(4) {
                            // Along the segment's own line.
                            0 => b - e * rng.range(1.0, 5.0),
                            _ => target + rng.unit() * size * rng.range(0.5, 5.0),
                        };
                        let ray = ray_to(origin, target);
                        deg_rays += 1;
                        let h1 = shape.intersect(&ray, INF);
                        let h2 = shape.intersect_with(&ray, INF, false);
                        if h1.is_some() || h2.is_some() {
                            deg_hits += 1;
                        }
                    }
                }
            }
            // Needles.
            for k in 2..=7 {
                let w = size * 10f64.powi(-k);
                let (t1, t2) = frame(e.normalize());
                let needles = [
                    [base, base + e, base + e * 0.5 + t1 * w],
                    [base, base + e, base + t2 * w],
                    [base, base + t1 * w, base + e],
                ];
                for p in needles {
                    let Some((shape, pd)) = triangle(p) else {
                        continue;
                    };
                    let scale = pd.iter().map(|q| q.abs().max_element()).fold(0.0, f64::max);
                    // A few ulps of the coordinates, plus what the f64 reference itself can resolve
                    // on a needle (its plane normal loses ~size/w of f64's precision): nothing in
                    // f32, dominant in the f64 build.
                    let tol = 16.0 * UNIT_ROUNDOFF as f64 * (scale + size)
                        + 16.0 * f64::EPSILON * (scale + size) * (size / w);
                    for _ in 0..2_000 {
                        let (a, c) = (rng.range(-0.2, 1.2), rng.range(-0.5, 1.5));
                        let target = pd[0]
                            + (pd[1] - pd[0]) * a
                            + (pd[2] - pd[0]) * c * a.abs()
                            + rng.unit() * w * rng.range(0.0, 2.0);
                        let origin = target + rng.unit() * size * rng.range(0.5, 5.0);
                        let ray = ray_to(origin, target);
                        needle_rays += 1;
                        let dist = line_triangle_distance(&ray, &pd);
                        // A clear hit: the f64 line crosses the triangle at least 100 tolerances
                        // inside every edge, and well in front of the origin.
                        let clear = match tri_ref(&ray, &pd) {
                            Some((t, u, w))
                                if t > 0.01 * size
                                    && (0.0..=1.0).contains(&u)
                                    && (0.0..=1.0).contains(&w)
                                    && u + w <= 1.0 =>
                            {
                                let x = d(ray.origin) + d(ray.dir) * t;
                                (0..3).all(|k| {
                                    segment_point_distance(pd[k], pd[(k + 1) % 3], x) > 100.0 * tol
                                })
                            }
                            _ => false,
                        };
                        clear_rays += u64::from(clear);
                        for conservative in [true, false] {
                            if let Some(h) = shape.intersect_with(&ray, INF, conservative) {
                                needle_hits += 1;
                                if !finite_hit(&h) {
                                    non_finite += 1;
                                }
                                if dist > tol {
                                    false_hits += 1;
                                }
                                if point_triangle_distance(d(h.point), &pd) > tol {
                                    off_triangle += 1;
                                }
                            } else if clear {
                                clear_misses += 1;
                            }
                        }
                    }
                }
            }
        }
    }
    // Scene path: degenerate faces in a mesh are skipped at load and never hit.
    let sj = json!({
        "camera": {"eye": [0.3, 0.2, 3], "target": [0.3, 0.2, 0], "up": [0, 1, 0],
                   "fov_y_deg": 60, "width": 24, "height": 24},
        "lights": [{"position": [1, 2, 3], "color": [1, 1, 1]}],
        "materials": {"m": {"ambient": 0.2, "diffuse": 0.7, "specular": 0.3, "transmission": 0.2, "ior": 1.3}},
        "objects": [{"type": "mesh", "material": "m",
            "positions": [[0, 0, 0], [1, 0, 0], [0, 1, 0], [2, 0, 0], [0.5, 1e-7, 0], [1, 1, 0]],
            "triangles": [[0, 1, 2], [0, 0, 2], [0, 1, 3], [1, 4, 0], [1, 5, 2], [2, 2, 2]]}]
    });
    let loaded = raytree::scene::load(&sj.to_string()).expect("the mesh loads");
    let scene = loaded.scene;
    let kept: Vec<u32> = scene.prims.iter().map(|p| p.triangle).collect();
    let opts = raytree::options::RenderOptions::default();
    let mut trees = 0;
    for y in 0..24 {
        for x in 0..24 {
            let tree = trace_tree(&scene, &opts, &scene.camera, x, y);
            for n in tree.walk() {
                assert!(
                    n.color.iter().all(|c| c.is_finite()),
                    "finite colour at {x},{y}"
                );
                if let Some(h) = &n.hit {
                    assert!(h.point.iter().chain(h.normal.iter()).all(|c| c.is_finite()));
                    let tri = h.triangle.expect("a mesh triangle");
                    assert!(
                        ![1, 2, 5].contains(&tri),
                        "degenerate face {tri} hit at {x},{y}"
                    );
                }
            }
            trees += 1;
        }
    }
    println!(
        "hard case 5: degenerate triangles: {deg_hits} hits of {deg_rays} rays; needles: \
         {needle_hits} hits of {needle_rays} rays (both t tests), {false_hits} false (line farther \
         than a few ulps), {off_triangle} points off the triangle, {non_finite} non-finite, \
         {clear_misses} misses of {clear_rays} clear hits; \
         scene mesh kept faces {kept:?}, warnings {}, {trees} finite trees",
        loaded.warnings.len()
    );
    assert_eq!(deg_hits, 0, "degenerate triangles are never hit");
    assert_eq!(non_finite, 0, "no NaN or infinity in a hit");
    assert_eq!(false_hits, 0, "needles: no hit where the ray misses");
    assert_eq!(
        off_triangle, 0,
        "needles: the hit point lies on the triangle"
    );
    assert_eq!(
        clear_misses, 0,
        "needles: a ray through the clear inside hits"
    );
    assert!(!kept.contains(&1) && !kept.contains(&2) && !kept.contains(&5));
}

// ---------------------------------------------------------------------------------------------
// 6. Critical angle and grazing incidence.
// ---------------------------------------------------------------------------------------------

/// The reference TIR predicate `β²(1 − cos²) > 1`, evaluated from the `Real` values the
/// implementation decided on (its `beta` and its clamped `cos_in`), in double-f64 arithmetic
/// (TwoSum, FMA residuals). In the f32 build that is exact (β², cos² exact; checked against
/// integer arithmetic by `tir_exact`); in the f64 build it is good to ~2^-100, which no f64 input
/// grid resolves, but it is not independently checked there.
fn tir_reference(beta: Real, cos_in: Real) -> bool {
    // Double-f64 arithmetic: (hi, lo) pairs from FMA residuals and TwoSum.
    let (b, c) = (beta as f64, cos_in as f64);
    let (b2, b2_lo) = (b * b, b.mul_add(b, -(b * b)));
    let (c2, c2_lo) = (c * c, c.mul_add(c, -(c * c)));
    let s = 1.0 - c2;
    let bb = s - 1.0;
    let s_lo = ((1.0 - (s - bb)) + (-c2 - bb)) - c2_lo;
    let p = b2 * s;
    let p_lo = b2.mul_add(s, -p) + b2 * s_lo + b2_lo * s;
    (p - 1.0) + p_lo > 0.0
}

/// The same predicate in exact integer arithmetic for f32 inputs (`β = mb·2^eb`, `cos = mc·2^ec`:
/// `β²(1 − cos²) > 1 ⇔ mb²·(2^E − mc²) > 2^(E − 2eb)` with `E = −2ec`), when it fits in u128
/// (cos ≥ 2^-16); `None` otherwise. It checks `tir_reference` itself.
#[cfg(not(feature = "f64"))]
fn tir_exact(beta: f32, c: f32) -> Option<bool> {
    fn decode(x: f32) -> (u128, i32) {
        let bits = x.to_bits();
        let exp = ((bits >> 23) & 0xff) as i32;
        let frac = (bits & 0x7f_ffff) as u128;
        if exp == 0 {
            (frac, -149)
        } else {
            (frac | 0x80_0000, exp - 150)
        }
    }
    if !(beta > 1.0) || c >= 1.0 {
        return Some(false);
    }
    if c < 2f32.powi(-16) {
        return None;
    }
    let (mb, eb) = decode(beta);
    let (mc, ec) = decode(c);
    let e = -2 * ec;
    let rhs = e - 2 * eb;
    if !(0..=80).contains(&e) || !(0..=127).contains(&rhs) {
        return None;
    }
    Some(mb * mb * ((1u128 << e) - mc * mc) > (1u128 << rhs))
}

#[cfg(feature = "f64")]
fn tir_exact(_beta: f64, _c: f64) -> Option<bool> {
    None
}

/// Criterion: for β = n_in/n_out of 1.5, 1.33, 2.42, 1.0001 (TIR possible), 1 and 1/1.5, and
/// cosines of the critical angle ±2000 ulps, ±0, tiny, 1, just above 1 (1 + 1…1000 ulps, a
/// slightly long direction) and slightly negative, with the normal along an axis (so
/// `cos_in` is exactly the cosine given) and along random unit normals: no NaN anywhere;
/// `cos_in` is in [0, 1]; there is no transmitted direction exactly when `tir_reference` says
/// `β²(1 − cos²θin) > 1` for the implementation's own `beta` and `cos_in` (in f32, with the
/// reference itself checked against exact integer arithmetic wherever that fits), and then
/// `sin2_out > 1`; a transmitted direction is unit (within 8 ulps), on the far side
/// (`t·n ≤ 8 ulps`) and obeys Snell (`|sin θout − β sin θin| ≤ 10^-5`, in f64).
#[test]
fn hard_case_06_critical_angle_and_grazing() {
    let mut rng = Pcg::new(0x06);
    let pairs: [(Real, Real); 6] = [
        (1.5, 1.0),
        (1.33, 1.0),
        (2.42, 1.0),
        (1.0001, 1.0),
        (1.0, 1.0),
        (1.0, 1.5),
    ];
    let eps = Real::EPSILON;
    let (mut cases, mut nan, mut tir_wrong, mut not_unit, mut wrong_side, mut snell_off) =
        (0u64, 0u64, 0u64, 0u64, 0u64, 0u64);
    let mut tir_count = 0u64;
    let mut exact_checked = 0u64;
    for (n_in, n_out) in pairs {
        let beta = n_in / n_out;
        let mut cosines: Vec<Real> = vec![0.0, -0.0, Real::MIN_POSITIVE, 1e-30, 1.0, -1e-7, -1e-30];
        let mut c = 1.0 as Real;
        for _ in 0..1000 {
            c = c.next_up();
            cosines.push(c);
        }
        if beta > 1.0 {
            let crit = (1.0 - 1.0 / (beta as f64 * beta as f64)).sqrt() as Real;
            let (mut lo, mut hi) = (crit, crit);
            cosines.push(crit);
            for _ in 0..2000 {
                lo = lo.next_down();
                hi = hi.next_up();
                cosines.push(lo);
                cosines.push(hi);
            }
        }
        for &cos in &cosines {
            for variant in 0..3 {
                // The normal: +Y exactly, or a random unit vector (twice).
                let n = if variant == 0 {
                    V3::Y
                } else {
                    raytree::real::unit(v(rng.unit()))
                };
                let (tu, _) = frame(d(n));
                let tu = v(tu);
                let sin = (1.0 - (cos as f64).powi(2)).max(0.0).sqrt() as Real;
                let dir = if variant == 0 {
                    V3::new(sin, -cos, 0.0)
                } else {
                    -cos * n + sin * tu
                };
                let r = refract(dir, n, n_in, n_out);
                cases += 1;
                if r.beta.is_nan() || r.cos_in.is_nan() || r.sin2_out.is_nan() {
                    nan += 1;
                    continue;
                }
                assert!(
                    (0.0..=1.0).contains(&r.cos_in),
                    "cos_in {} in [0, 1]",
                    r.cos_in
                );
                if variant == 0 && (0.0..=1.0).contains(&cos) {
                    assert_eq!(r.cos_in, cos, "an axis normal gives cos_in exactly");
                }
                let tir = tir_reference(r.beta, r.cos_in);
                if let Some(exact) = tir_exact(r.beta, r.cos_in) {
                    exact_checked += 1;
                    assert_eq!(exact, tir, "the f64 reference agrees with exact arithmetic");
                }
                if tir != r.dir.is_none() {
                    tir_wrong += 1;
                }
                match r.dir {
                    None => {
                        tir_count += 1;
                        assert!(r.sin2_out > 1.0, "TIR reports sin2_out > 1");
                    }
                    Some(t) => {
                        if !finite(t) {
                            nan += 1;
                            continue;
                        }
                        if (d(t).length() - 1.0).abs() > 8.0 * eps as f64 {
                            not_unit += 1;
                        }
                        // A direction arriving from slightly behind (cos < 0, clamped to grazing)
                        // may keep that tiny forward component.
                        if t.dot(n) > 8.0 * eps + dir.dot(n).max(0.0) {
                            wrong_side += 1;
                        }
                        let (dd, nd, td) = (d(dir).normalize(), d(n).normalize(), d(t).normalize());
                        let sin_in = dd.cross(nd).length();
                        let sin_out = td.cross(nd).length();
                        if (sin_out - beta as f64 * sin_in).abs() > 1e-5 {
                            snell_off += 1;
                        }
                    }
                }
            }
        }
    }
    println!(
        "hard case 6: {cases} refractions: {nan} NaN, {tir_wrong} TIR decisions differing from \
         beta^2(1 - cos^2) > 1 ({tir_count} TIR), {not_unit} non-unit, {wrong_side} on the wrong \
         side, {snell_off} off Snell's law; the reference checked in exact integer arithmetic on \
         {exact_checked}"
    );
    assert_eq!(nan, 0, "no NaN");
    assert_eq!(tir_wrong, 0, "TIR exactly when beta^2 (1 - cos^2) > 1");
    assert_eq!(not_unit, 0, "unit refracted directions");
    assert_eq!(wrong_side, 0, "refracted directions on the far side");
    assert_eq!(snell_off, 0, "Snell's law");
}

// ---------------------------------------------------------------------------------------------
// 7. A ray starting inside a sphere; rays tangent to a sphere.
// ---------------------------------------------------------------------------------------------

/// f64 roots of the (exactly represented) ray against the sphere, for the ray's own direction.
fn sphere_roots(ray: &Ray, c: DVec3, r: f64) -> Option<(f64, f64)> {
    let o = d(ray.origin);
    let dd = d(ray.dir);
    let f = o - c;
    let a = dd.dot(dd);
    let tc = -f.dot(dd) / a;
    let perp = f + dd * tc;
    let disc = r * r - perp.dot(perp);
    if disc < 0.0 {
        return None;
    }
    let h = disc.sqrt() / a.sqrt();
    Some((tc - h, tc + h))
}

/// Criterion: spheres of radius 10^-3, 1, 10^4 at the origin and at 10^4 (where well posed).
/// Rays from inside (the exact centre, anywhere, or 10^-4 … 10^-1 of the radius below the surface,
/// judged after rounding): always a hit, at the far root (|t − t1| ≤ 10^-5 r + 8 ulps), leaving
/// (`d·n > 0`). Rays along lines at r(1 ± 10^-k), k = 1…7, and exactly tangent: no NaN; a hit
/// only on a line within 1 + 10^-5 of r, at the near root (within 4√u·r, the conditioning of a
/// double root) and on the sphere; every line inside 1 − 10^-5 hits. Rays from outside pointing
/// away never hit.
#[test]
fn hard_case_07_inside_and_tangent() {
    let mut rng = Pcg::new(0x07);
    let u = UNIT_ROUNDOFF as f64;
    let (mut inside_rays, mut inside_bad, mut tangent_rays, mut tangent_bad, mut away_hits) =
        (0u64, 0u64, 0u64, 0u64, 0u64);
    let mut nan = 0u64;
    for &r in &[1e-3, 1.0, 1e4] {
        for &at in &[0.0, 1e4] {
            if !well_posed(r, at) {
                continue;
            }
            let c = d(v(DVec3::new(-0.48, 0.6, 0.64) * at));
            let rr = r as Real as f64;
            let shape = Shape::Sphere {
                center: v(c),
                radius: rr as Real,
            };
            let pos_ulps = 8.0 * u * (c.abs().max_element() + r);
            for i in 0..20_000 {
                // Inside.
                let k = match i % 4 {
                    0 => 0.0,
                    1 => rng.f64().cbrt(),
                    _ => 1.0 - 10f64.powf(-rng.range(1.0, 4.0)),
                };
                let origin = c + rng.unit() * rr * k;
                let ray = Ray {
                    origin: v(origin),
                    dir: raytree::real::unit(v(rng.unit())),
                };
                let depth = 1.0 - (d(ray.origin) - c).length() / rr;
                if depth >= 1e-4 {
                    inside_rays += 1;
                    let (_, t1) = sphere_roots(&ray, c, rr).expect("a line from inside");
                    match shape.intersect(&ray, INF) {
                        Some(h) if !finite_hit(&h) => nan += 1,
                        Some(h)
                            if (h.t as f64 - t1).abs() <= 1e-5 * r + pos_ulps
                                && ray.dir.dot(h.front_normal) > 0.0 => {}
                        _ => inside_bad += 1,
                    }
                }
                // Tangent and nearly tangent lines, from outside.
                let dir = rng.unit();
                let (w, _) = frame(dir);
                let kk = rng.below(8);
                let rel = if kk == 0 {
                    0.0
                } else {
                    let s = if rng.f64() < 0.5 { -1.0 } else { 1.0 };
                    s * 10f64.powi(-(kk as i32))
                };
                let touch = c + w * rr * (1.0 + rel);
                let ray = ray_to(touch - dir * rr * rng.range(1.5, 10.0), touch);
                tangent_rays += 1;
                let line = line_distance(&ray, c) / rr;
                let hit = shape.intersect(&ray, INF);
                if let Some(h) = &hit {
                    if !finite_hit(h) {
                        nan += 1;
                        continue;
                    }
                }
                let ok = match (hit, sphere_roots(&ray, c, rr)) {
                    (None, _) => line >= 1.0 - 1e-5,
                    (Some(_), None) => line <= 1.0 + 1e-5,
                    (Some(h), Some((t0, _))) => {
                        let on_sphere = ((d(h.point) - c).length() - rr).abs() <= pos_ulps;
                        let near_root = (h.t as f64 - t0).abs() <= 4.0 * u.sqrt() * r + pos_ulps;
                        on_sphere && near_root
                    }
                };
                if !ok {
                    tangent_bad += 1;
                }
                // From outside, pointing away.
                let o = c + rng.unit() * rr * rng.range(1.01, 10.0);
                let away = (o - c).normalize() + rng.unit() * 0.5;
                let ray = Ray {
                    origin: v(o),
                    dir: v(away.normalize()),
                };
                if d(ray.dir).dot(d(ray.origin) - c) > 0.0 && shape.intersect(&ray, INF).is_some() {
                    away_hits += 1;
                }
            }
        }
    }
    println!(
        "hard case 7: {inside_rays} rays from inside: {inside_bad} without the far root; \
         {tangent_rays} tangent and near-tangent rays: {tangent_bad} wrong; {away_hits} hits \
         pointing away; {nan} non-finite"
    );
    assert_eq!(nan, 0, "no NaN");
    assert_eq!(inside_bad, 0, "from inside: the far root");
    assert_eq!(
        tangent_bad, 0,
        "tangent: the near root or no hit, as the line says"
    );
    assert_eq!(away_hits, 0, "pointing away: no hit");
}

// ---------------------------------------------------------------------------------------------
// 8. A sphere resting on a plane; a light just above a plane.
// ---------------------------------------------------------------------------------------------

/// Whether the f64 segment from `p` to `light` is clearly blocked (`Some(true)`), clearly free
/// (`Some(false)`) or within 10^-4 r of grazing the sphere (`None`).
fn occluded(p: DVec3, light: DVec3, c: DVec3, r: f64) -> Option<bool> {
    let dist = segment_point_distance(p, light, c);
    if dist < r * (1.0 - 1e-4) {
        Some(true)
    } else if dist > r * (1.0 + 1e-4) {
        Some(false)
    } else {
        None
    }
}

/// Criterion, at scales 10^-3, 1, 10^4, at the origin and translated by 10^4 (scene JSON,
/// re-centred on the eye). Sphere of radius S resting on the plane y = 0, light at
/// (1.5, 4, 0.5)·S: (a) 40000 plane points at 10^-6 … 2 S from the contact point (log-uniform), each
/// found by a ray hitting the plane and shadowed as the tracer does (offset from the hit, shadow
/// ray to the light stopping 10^-4 short, `Scene::any_hit_with`): no point that the f64 segment
/// says is blocked is lit (no leak into the contact shadow) and none it says is free is blocked;
/// (b) in `trace_tree` of a 32×24 view of the contact from the shadow side, every primary hit
/// on the plane has its shadow ray blocked exactly when the f64 segment is. Light 10^-2, 10^-3
/// and 10^-4 S above an empty plane: (c) 10000 plane points within 10 heights of the foot of the
/// light are lit, and (d) the pixel looking straight down at the foot of the light is lit in its
/// `trace_tree` (shadow ray not blocked, diffuse > 0). All with `robust`; `fixed` (10^-4) and
/// `none` counts are printed.
#[test]
fn hard_case_08_contact_shadow_and_low_light() {
    let mut rng = Pcg::new(0x08);
    let mut leaks = [0u64; 3];
    let mut acne = [0u64; 3];
    let mut dark_under_light = [0u64; 3];
    let (mut points, mut low_points, mut tree_pixels, mut tree_wrong) = (0u64, 0u64, 0u64, 0u64);
    let mut lit_trees = 0u64;
    for &s in &[1e-3, 1.0, 1e4] {
        for &at in &[0.0, 1e4] {
            let t = DVec3::new(0.8, -0.6, 0.36) * at;
            let centre = t + DVec3::new(0.0, s, 0.0);
            let light = t + DVec3::new(1.5, 4.0, 0.5) * s;
            let eye = t + DVec3::new(-4.0, 0.6, -0.3) * s;
            let sj = json!({
                "camera": {"eye": eye.to_array(), "target": (t + DVec3::new(-0.8, 0.0, 0.0) * s).to_array(),
                           "up": [0, 1, 0], "fov_y_deg": 40, "width": 32, "height": 24},
                "ambient": [0.1, 0.1, 0.1],
                "lights": [{"position": light.to_array(), "color": [1, 1, 1]}],
                "materials": {"m": {"ambient": 0.2, "diffuse": 0.7}},
                "objects": [
                    {"type": "plane", "point": t.to_array(), "normal": [0, 1, 0], "material": "m"},
                    {"type": "sphere", "center": centre.to_array(), "radius": s, "material": "m"}],
                "render": {"max_depth": 1, "min_contribution": 0, "epsilon": 1e-4}
            });
            let scene = load_scene(&sj);
            let o = scene.origin;
            let plane = scene.prims[0].shape;
            let light_l = v(light - o);
            let (cl, ll) = (centre - o, light - o);
            // (a) Points near the contact, shadowed as the tracer does.
            for _ in 0..40_000 {
                let rho = rng.log_range(1e-6, 2.0) * s;
                let phi = rng.range(0.0, std::f64::consts::TAU);
                let target = t - o + DVec3::new(rho * phi.cos(), 0.0, rho * phi.sin());
                let from = target + DVec3::new(0.3, 1.0, -0.2).normalize() * s * 0.5;
                let ray = ray_to(from, target);
                let Some(h) = plane.intersect(&ray, INF) else {
                    continue;
                };
                let Some(truth) = occluded(d(h.point), ll, cl, s) else {
                    continue;
                };
                points += 1;
                let n = h.front_normal;
                for (mi, &m) in METHODS.iter().enumerate() {
                    let so = offset_origin(h.point, h.p_error, n, m, FIXED_EPSILON);
                    let to = light_l - so;
                    let dist = to.length();
                    let sray = Ray {
                        origin: so,
                        dir: to / dist,
                    };
                    let blocked =
                        scene.any_hit_with(&sray, dist * (1.0 - 1e-4), m == OffsetMethod::Robust);
                    if truth && !blocked {
                        leaks[mi] += 1;
                    }
                    if !truth && blocked {
                        acne[mi] += 1;
                    }
                }
            }
            // (b) The tracer's own trees.
            let opts = raytree::options::RenderOptions {
                max_depth: 1,
                ..Default::default()
            };
            for y in 0..24 {
                for x in 0..32 {
                    let tree = trace_tree(&scene, &opts, &scene.camera, x, y);
                    let Some(hit) = &tree.hit else { continue };
                    if hit.object != 0 {
                        continue;
                    }
                    let p = DVec3::from(hit.point) - o;
                    let Some(truth) = occluded(p, ll, cl, s) else {
                        continue;
                    };
                    let sh = tree
                        .children
                        .iter()
                        .find(|c| c.kind == "shadow")
                        .expect("a shadow ray");
                    tree_pixels += 1;
                    if sh.blocked != Some(truth) {
                        tree_wrong += 1;
                    }
                }
            }
            // (c), (d) A light just above an empty plane.
            for &hk in &[1e-2, 1e-3, 1e-4] {
                let h = hk * s;
                let foot = t + DVec3::new(0.2, 0.0, -0.1) * s;
                let lamp = foot + DVec3::new(0.0, h, 0.0);
                let eye = foot + DVec3::new(0.0, 2.0 * s, 0.0);
                let sj = json!({
                    "camera": {"eye": eye.to_array(), "target": foot.to_array(), "up": [0, 0, -1],
                               "fov_y_deg": 10, "width": 5, "height": 5},
                    "lights": [{"position": lamp.to_array(), "color": [1, 1, 1]}],
                    "materials": {"m": {"diffuse": 0.7}},
                    "objects": [{"type": "plane", "point": t.to_array(), "normal": [0, 1, 0], "material": "m"}],
                    "render": {"max_depth": 1, "min_contribution": 0, "epsilon": 1e-4}
                });
                let scene = load_scene(&sj);
                let o = scene.origin;
                let plane = scene.prims[0].shape;
                let lamp_l = v(lamp - o);
                for _ in 0..10_000 {
                    let rho = if rng.f64() < 0.1 {
                        0.0
                    } else {
                        rng.f64() * 10.0 * h
                    };
                    let phi = rng.range(0.0, std::f64::consts::TAU);
                    let target = foot - o + DVec3::new(rho * phi.cos(), 0.0, rho * phi.sin());
                    let ray = ray_to(DVec3::ZERO, target);
                    let Some(hit) = plane.intersect(&ray, INF) else {
                        continue;
                    };
                    low_points += 1;
                    for (mi, &m) in METHODS.iter().enumerate() {
                        let so = offset_origin(
                            hit.point,
                            hit.p_error,
                            hit.front_normal,
                            m,
                            FIXED_EPSILON,
                        );
                        let to = lamp_l - so;
                        let dist = to.length();
                        let sray = Ray {
                            origin: so,
                            dir: to / dist,
                        };
                        if scene.any_hit_with(&sray, dist * (1.0 - 1e-4), m == OffsetMethod::Robust)
                        {
                            dark_under_light[mi] += 1;
                        }
                    }
                }
                let tree = trace_tree(&scene, &scene.render, &scene.camera, 2, 2);
                let sh = tree
                    .children
                    .iter()
                    .find(|c| c.kind == "shadow")
                    .expect("a shadow ray");
                let diffuse = tree.terms.as_ref().expect("terms").diffuse;
                assert_eq!(
                    sh.blocked,
                    Some(false),
                    "the foot of a light {hk} S above is lit (S = {s}, at {at})"
                );
                assert!(diffuse[0] > 0.0, "diffuse light at the foot of the lamp");
                lit_trees += 1;
            }
        }
    }
    println!(
        "hard case 8: contact shadow: {points} plane points: leaks robust {} fixed {} none {}; \
         false shadows robust {} fixed {} none {}; trees: {tree_wrong} wrong of {tree_pixels} \
         plane pixels; low light: {low_points} points, dark robust {} fixed {} none {}; \
         {lit_trees} lamp-foot trees lit",
        leaks[0],
        leaks[1],
        leaks[2],
        acne[0],
        acne[1],
        acne[2],
        dark_under_light[0],
        dark_under_light[1],
        dark_under_light[2]
    );
    assert_eq!(
        leaks[0], 0,
        "robust: no light leaks into the contact shadow"
    );
    assert_eq!(acne[0], 0, "robust: no false shadow near the contact");
    assert_eq!(
        tree_wrong, 0,
        "trees: shadow rays blocked exactly where the segment is"
    );
    assert_eq!(
        dark_under_light[0], 0,
        "robust: the plane under a low light is lit"
    );
}

// ---------------------------------------------------------------------------------------------
// 9. NaN and infinite rays, zero directions.
// ---------------------------------------------------------------------------------------------

/// Criterion: every intersector (sphere, plane, triangle; both `t > 0` tests) and the scene's
/// `closest_hit`/`any_hit` (brute force and BVH) return no hit for every ray whose origin or
/// direction has a NaN or infinite component (each component and every pair of them, of both
/// signs) or whose direction is zero (±0); and rays with denormal-sized directions return no
/// hit or a finite one.
#[test]
fn hard_case_09_nan_and_infinite_rays() {
    let specials = [Real::NAN, Real::INFINITY, Real::NEG_INFINITY];
    let shapes = [
        Shape::Sphere {
            center: V3::new(0.0, 0.0, -3.0),
            radius: 1.0,
        },
        Shape::Plane {
            point: V3::new(0.0, -1.0, 0.0),
            normal: V3::Y,
        },
        Shape::Plane {
            point: V3::new(0.0, -1.0, 0.0),
            normal: raytree::real::unit(V3::new(1.0, 1.0, 1.0)),
        },
        Shape::Triangle {
            p: [
                V3::new(-1.0, -1.0, -3.0),
                V3::new(1.0, -1.0, -3.0),
                V3::new(0.0, 1.0, -3.0),
            ],
            normal: V3::Z,
        },
    ];
    // A scene with enough triangles for a BVH, plus a plane and a sphere.
    let (pos, tris) = icosphere(2);
    let pos: Vec<DVec3> = pos
        .iter()
        .map(|p| *p + DVec3::new(0.0, 0.0, -3.0))
        .collect();
    let mut sj = mesh_scene(DVec3::ZERO, DVec3::new(0.0, 0.0, -3.0), &pos, &tris);
    let objs = sj["objects"].as_array_mut().expect("objects");
    objs.push(json!({"type": "plane", "point": [0, -1, 0], "normal": [0, 1, 0], "material": "m"}));
    objs.push(json!({"type": "sphere", "center": [2, 0, -3], "radius": 1, "material": "m"}));
    let scene = load_scene(&sj);
    assert!(scene.accel_info().0 == "bvh", "the scene uses its BVH");

    let good_o = V3::new(0.1, 0.05, 0.0);
    let good_d = raytree::real::unit(V3::new(0.01, -0.02, -1.0));
    let mut rays = Vec::new();
    for &a in &specials {
        for i in 0..3 {
            for &b in &specials {
                for j in 0..3 {
                    let mut o = good_o;
                    o[i] = a;
                    if j != i {
                        o[j] = b;
                    }
                    rays.push(Ray {
                        origin: o,
                        dir: good_d,
                    });
                    let mut dd = good_d;
                    dd[i] = a;
                    if j != i {
                        dd[j] = b;
                    }
                    rays.push(Ray {
                        origin: good_o,
                        dir: dd,
                    });
                    rays.push(Ray { origin: o, dir: dd });
                }
            }
        }
    }
    for z in [V3::ZERO, -V3::ZERO, V3::new(0.0, -0.0, 0.0)] {
        rays.push(Ray {
            origin: good_o,
            dir: z,
        });
    }
    let mut hits = 0u64;
    let mut tested = 0u64;
    for ray in &rays {
        for shape in &shapes {
            for conservative in [true, false] {
                tested += 1;
                if shape.intersect_with(ray, INF, conservative).is_some() {
                    hits += 1;
                }
            }
        }
        for conservative in [true, false] {
            tested += 2;
            if scene.closest_hit_with(ray, INF, conservative).is_some() {
                hits += 1;
            }
            if scene.any_hit_with(ray, INF, conservative) {
                hits += 1;
            }
        }
    }
    // Denormal-sized directions: no hit or a finite hit.
    let mut tiny_bad = 0u64;
    for scale in [
        Real::MIN_POSITIVE,
        Real::MIN_POSITIVE * Real::EPSILON,
        1e-30,
    ] {
        let ray = Ray {
            origin: good_o,
            dir: good_d * scale,
        };
        for shape in &shapes {
            if let Some(h) = shape.intersect(&ray, INF) {
                if !finite_hit(&h) {
                    tiny_bad += 1;
                }
            }
        }
        if let Some((h, _)) = scene.closest_hit(&ray, INF) {
            if !finite_hit(&h) {
                tiny_bad += 1;
            }
        }
    }
    println!(
        "hard case 9: {} NaN/infinite/zero rays, {tested} intersections: {hits} hits; \
         denormal directions: {tiny_bad} non-finite hits",
        rays.len()
    );
    assert_eq!(hits, 0, "no hit for NaN, infinite or zero rays");
    assert_eq!(tiny_bad, 0, "denormal directions: no non-finite hit");
}

// ---------------------------------------------------------------------------------------------
// 10. Scale and translation invariance of the lesson scenes.
// ---------------------------------------------------------------------------------------------

/// Renders a scene JSON at 96×72 with the given offset method; returns RGBA8.
fn render_json(mut sj: serde_json::Value, method: &str) -> Vec<u8> {
    sj["camera"]["width"] = json!(96);
    sj["camera"]["height"] = json!(72);
    if sj.get("render").is_none() {
        sj["render"] = json!({});
    }
    sj["render"]["offset"] = json!(method);
    let scene = load_scene(&sj);
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get().min(8));
    raytree::render::render_image(&scene, &scene.render, &scene.camera, threads).0
}

/// Share of pixels whose channels all differ by at most one 8-bit level.
fn within_one_level(a: &[u8], b: &[u8]) -> f64 {
    let px = a.len() / 4;
    let ok = a
        .chunks(4)
        .zip(b.chunks(4))
        .filter(|(p, q)| (0..3).all(|k| p[k].abs_diff(q[k]) <= 1))
        .count();
    ok as f64 / px as f64
}

/// Criterion: every `lessons/*/scene.json` (read at run time, rendered at 96×72 with its own
/// render settings but `offset` forced to `robust`), with every position, centre, point, vertex,
/// min/max, eye, target and light position mapped by p ↦ 10^-3·p, p ↦ 10^4·p and
/// p ↦ p + (10^4, 10^4, 10^4), and both 10^-3 and + 10^4 at once (radii and `epsilon` scaled
/// too), renders within one 8-bit level
/// of the untransformed scene on at least 99.9 % of its pixels. The same share with `fixed`
/// (epsilon scaled with the scene) is printed for comparison.
#[test]
fn hard_case_10_scale_and_translation_invariance() {
    let lessons = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../lessons");
    let mut files: Vec<_> = std::fs::read_dir(&lessons)
        .expect("lessons/")
        .filter_map(|e| e.ok())
        .map(|e| e.path().join("scene.json"))
        .filter(|p| p.is_file())
        .collect();
    files.sort();
    assert!(!files.is_empty(), "lesson scenes found");
    let transforms: [(&str, f64, [f64; 3]); 4] = [
        ("x1e-3", 1e-3, [0.0; 3]),
        ("x1e4", 1e4, [0.0; 3]),
        ("+1e4", 1.0, [1e4; 3]),
        ("x1e-3+1e4", 1e-3, [1e4; 3]),
    ];
    let mut worst = 1.0f64;
    let mut worst_fixed = 1.0f64;
    let mut lines = Vec::new();
    let mut failures = Vec::new();
    for f in &files {
        let name = f
            .parent()
            .and_then(|p| p.file_name())
            .map_or_else(String::new, |n| n.to_string_lossy().into_owned());
        let text = std::fs::read_to_string(f).expect("scene.json");
        let original: serde_json::Value = serde_json::from_str(&text).expect("JSON");
        let base = render_json(original.clone(), "robust");
        let base_fixed = render_json(original.clone(), "fixed");
        let mut line = format!("  {name:26}");
        for (label, s, t) in transforms {
            let mut sj = original.clone();
            transform_scene(&mut sj, s, t);
            let share = within_one_level(&base, &render_json(sj.clone(), "robust"));
            let share_fixed = within_one_level(&base_fixed, &render_json(sj, "fixed"));
            worst = worst.min(share);
            worst_fixed = worst_fixed.min(share_fixed);
            line += &format!(
                " {label}: {:.2}% (fixed {:.2}%)",
                100.0 * share,
                100.0 * share_fixed
            );
            if share < 0.999 {
                failures.push(format!("{name} {label}: {:.3}%", 100.0 * share));
            }
        }
        lines.push(line);
    }
    for l in &lines {
        println!("{l}");
    }
    println!(
        "hard case 10: {} lesson scenes x 4 transforms: worst share within one level robust \
         {:.3}% (fixed, epsilon scaled, {:.3}%)",
        files.len(),
        100.0 * worst,
        100.0 * worst_fixed
    );
    assert!(failures.is_empty(), "below 99.9 %: {failures:?}");
}

// ---------------------------------------------------------------------------------------------
// 11. The accepted extremes of scale and position (docs/scene-format.md, Scale).
// ---------------------------------------------------------------------------------------------

/// What `scene::limits` measures of a scene JSON: the farthest point of its geometry from the
/// eye (per coordinate, a sphere widened by its radius), its smallest size (a sphere's radius, a
/// box's longest side, a triangle's longest edge) and the largest ratio of an object's farthest
/// coordinate from the world origin to its size.
fn extents(sj: &serde_json::Value) -> (f64, f64, f64) {
    let p3 = |v: &serde_json::Value| {
        DVec3::new(
            v[0].as_f64().unwrap(),
            v[1].as_f64().unwrap(),
            v[2].as_f64().unwrap(),
        )
    };
    let eye = p3(&sj["camera"]["eye"]);
    let (mut far, mut small, mut ratio) = (0.0f64, f64::INFINITY, 0.0f64);
    let mut point = |p: DVec3, r: f64| far = far.max((p - eye).abs().max_element() + r);
    let edge =
        |a: DVec3, b: DVec3, c: DVec3| (a - b).length().max((b - c).length()).max((c - a).length());
    for o in sj["objects"].as_array().unwrap() {
        match o["type"].as_str().unwrap() {
            "sphere" => {
                let (c, r) = (p3(&o["center"]), o["radius"].as_f64().unwrap());
                point(c, r);
                small = small.min(r);
                ratio = ratio.max((c.abs().max_element() + r) / r);
            }
            "plane" => point(p3(&o["point"]), 0.0),
            "box" => {
                let (lo, hi) = (p3(&o["min"]), p3(&o["max"]));
                point(lo, 0.0);
                point(hi, 0.0);
                let size = (hi - lo).max_element();
                small = small.min(size);
                ratio = ratio.max(lo.abs().max(hi.abs()).max_element() / size);
            }
            kind => {
                let key = if kind == "triangle" {
                    "vertices"
                } else {
                    "positions"
                };
                let ps: Vec<DVec3> = o[key].as_array().unwrap().iter().map(p3).collect();
                let tris: Vec<[usize; 3]> = if kind == "triangle" {
                    vec![[0, 1, 2]]
                } else {
                    serde_json::from_value(o["triangles"].clone()).unwrap()
                };
                let (mut lo, mut hi) = (DVec3::INFINITY, DVec3::NEG_INFINITY);
                for &p in &ps {
                    point(p, 0.0);
                    lo = lo.min(p);
                    hi = hi.max(p);
                }
                let mut longest = 0.0f64;
                for t in tris {
                    let e = edge(ps[t[0]], ps[t[1]], ps[t[2]]);
                    small = small.min(e);
                    longest = longest.max(e);
                }
                let size = if kind == "triangle" {
                    longest
                } else {
                    (hi - lo).max_element()
                };
                ratio = ratio.max(lo.abs().max(hi.abs()).max_element() / size);
            }
        }
    }
    (far, small, ratio)
}

/// Criterion: every lesson scene scaled by the largest factor the limits accept (its farthest
/// geometry at 0.999 × `MAX_DISTANCE` from the eye), by the smallest (its smallest size at
/// 1.001 × `MIN_SIZE`), and translated as far from the world origin as they accept (its least
/// placeable object at 0.99 × `MAX_POSITION_RATIO` times its size), renders within one 8-bit
/// level of the untransformed scene on at least 99.9 % of its pixels (as case 10, `robust`,
/// 96×72); and 1 % beyond each limit (2× for the position) it is refused with the error of that
/// limit (a mesh whose smallest triangles fall below the size while others do not loads with
/// the warning that they were skipped). (Before the limits, a lesson scaled by 10^12 lost objects and meshes scaled by 10^-12
/// were refused as degenerate.)
#[test]
fn hard_case_11_the_accepted_extremes_of_scale_and_position() {
    use raytree::scene::limits::{MAX_DISTANCE, MAX_POSITION_RATIO, MIN_SIZE};
    let lessons = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../lessons");
    let mut files: Vec<_> = std::fs::read_dir(&lessons)
        .expect("lessons/")
        .filter_map(|e| e.ok())
        .map(|e| e.path().join("scene.json"))
        .filter(|p| p.is_file())
        .collect();
    files.sort();
    assert!(!files.is_empty(), "lesson scenes found");
    // The fixed offset is not used (robust is forced); its epsilon must stay within its range.
    let transformed = |sj: &serde_json::Value, s: f64, t: f64| {
        let mut sj = sj.clone();
        transform_scene(&mut sj, s, [t; 3]);
        if let Some(e) = sj.pointer_mut("/render/epsilon") {
            *e = json!(e.as_f64().unwrap().min(1e6));
        }
        sj
    };
    // Refused with the limit's error at a path; or, for the triangles of a mesh that fall below
    // the smallest size while others do not, loaded with the warning that they were skipped.
    let refused = |sj: &serde_json::Value, want: &str| -> Result<(), String> {
        let named = |ds: &[raytree::diagnostics::Diagnostic]| {
            ds.iter()
                .any(|d| d.message.contains(want) && !d.path.is_empty())
        };
        match raytree::scene::load(&sj.to_string()) {
            Ok(l) if named(&l.warnings) && want == "1e-10" => Ok(()),
            Ok(_) => Err("accepted".into()),
            Err(r) if named(&r.errors) => Ok(()),
            Err(r) => Err(format!("{:?}", r.errors)),
        }
    };
    let mut failures = Vec::new();
    let mut worst = 1.0f64;
    for f in &files {
        let name = f
            .parent()
            .unwrap()
            .file_name()
            .unwrap()
            .to_string_lossy()
            .into_owned();
        let original: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(f).expect("scene.json")).expect("JSON");
        let base = render_json(original.clone(), "robust");
        let (far, small, _) = extents(&original);
        let largest = 0.999 * MAX_DISTANCE / far;
        let smallest = 1.001 * MIN_SIZE / small;
        // Translated by t in every coordinate: an object's farthest coordinate grows by at most t.
        let objects = original["objects"].as_array().unwrap().len();
        let mut t_max = f64::INFINITY;
        for i in 0..objects {
            let mut one = original.clone();
            one["objects"] = json!([original["objects"][i].clone()]);
            let (_, size, r) = extents(&one);
            if size.is_finite() {
                t_max = t_max.min(0.99 * (MAX_POSITION_RATIO - r) * size);
            }
        }
        let mut line = format!("  {name:26} x{largest:.3e} x{smallest:.3e} +{t_max:.3e}:");
        for (label, s, t, beyond, want) in [
            (
                "largest",
                largest,
                0.0,
                (1.01 * largest, 0.0),
                "from camera.eye",
            ),
            ("smallest", smallest, 0.0, (0.99 * smallest, 0.0), "1e-10"),
            (
                "farthest",
                1.0,
                t_max,
                (1.0, 2.0 * t_max),
                "from the world origin",
            ),
        ] {
            let sj = transformed(&original, s, t);
            let share = match raytree::scene::load(&sj.to_string()) {
                Ok(_) => within_one_level(&base, &render_json(sj, "robust")),
                Err(r) => {
                    failures.push(format!("{name} {label}: refused: {:?}", r.errors));
                    continue;
                }
            };
            worst = worst.min(share);
            line += &format!(" {label} {:.2}%", 100.0 * share);
            if share < 0.999 {
                failures.push(format!("{name} {label}: {:.3}%", 100.0 * share));
            }
            if let Err(e) = refused(&transformed(&original, beyond.0, beyond.1), want) {
                failures.push(format!("{name} beyond {label}: {e}"));
            }
        }
        println!("{line}");
    }
    println!(
        "hard case 11: {} lesson scenes at their largest and smallest accepted scale and farthest \
         accepted position: worst share within one level {:.3}%",
        files.len(),
        100.0 * worst
    );
    assert!(failures.is_empty(), "{failures:#?}");
}
