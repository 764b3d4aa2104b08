//! The acceleration structure's tests: the 4-wide BVH (through the scene's `closest_hit` and
//! `any_hit`) against brute force and against the binary tree's own traversal.

use super::{Bvh, Bvh4};
use crate::geometry::{Prim, Ray, Shape};
use crate::meshgen::{icosphere, torus};
use crate::real::{Real, V3};
use crate::scene::load;

pub(super) fn scene_json() -> String {
    let (p, t) = icosphere(3, [0.0, 0.0, 0.0], 1.0);
    let (p2, t2) = torus([2.5, 0.0, 0.0], 1.0, 0.3, 32, 12);
    let spheres: Vec<String> = (0..40)
        .map(|i| {
            let a = i as f64 * 0.7;
            format!(
                r#"{{"type":"sphere","center":[{},{},{}],"radius":0.2,"material":"m"}}"#,
                3.0 * a.cos(),
                (i % 5) as f64 - 2.0,
                3.0 * a.sin()
            )
        })
        .collect();
    format!(
        r#"{{"camera":{{"eye":[0,0,8],"target":[0,0,0],"up":[0,1,0],"fov_y_deg":40,"width":8,"height":8}},
        "materials":{{"m":{{"diffuse":0.5}}}},
        "objects":[{{"type":"mesh","positions":{},"triangles":{},"material":"m"}},
                   {{"type":"mesh","positions":{},"triangles":{},"material":"m"}},
                   {{"type":"plane","point":[0,-3,0],"normal":[0,1,0],"material":"m"}},{}]}}"#,
        serde_json::to_string(&p).unwrap(),
        serde_json::to_string(&t).unwrap(),
        serde_json::to_string(&p2).unwrap(),
        serde_json::to_string(&t2).unwrap(),
        spheres.join(",")
    )
}

/// The BVH must give exactly the brute-force answer: same primitive, same t, same any-hit.
#[test]
fn bvh_agrees_with_brute_force_on_random_rays() {
    let mut scene = load(&scene_json()).unwrap().scene;
    assert!(scene.bvh.is_some(), "this scene is large enough for a BVH");
    let with_bvh = scene.clone();
    scene.bvh = None;
    scene.loose = (0..scene.prims.len() as u32).collect();
    let mut rng = crate::test_rng::Rng::new(0x9E3779B97F4A7C15u64);
    let mut rnd = || rng.signed();
    let mut hits = 0;
    for _ in 0..20_000 {
        let o = V3::new(rnd() as Real, rnd() as Real, rnd() as Real) * 6.0 - V3::new(0.0, 0.0, 8.0);
        let d = crate::real::unit(V3::new(rnd() as Real, rnd() as Real, rnd() as Real));
        let ray = Ray { origin: o, dir: d };
        let a = scene.closest_hit(&ray, Real::INFINITY);
        let b = with_bvh.closest_hit(&ray, Real::INFINITY);
        assert_eq!(
            a.map(|h| (h.1, h.0.t)),
            b.map(|h| (h.1, h.0.t)),
            "ray {ray:?}"
        );
        assert_eq!(
            scene.any_hit(&ray, 5.0),
            with_bvh.any_hit(&ray, 5.0),
            "ray {ray:?}"
        );
        hits += a.is_some() as usize;
    }
    assert!(hits > 2_000, "too few hits ({hits}) to test anything");
}

/// Rays with exact zero direction components (infinite `1/d`) whose origins lie exactly on
/// box planes (vertex and sphere-bound coordinates): the slab test's 0·∞ case must not cull.
#[test]
fn bvh_agrees_with_brute_force_on_axis_parallel_rays_on_box_planes() {
    use crate::geometry::Shape;
    let mut scene = load(&scene_json()).unwrap().scene;
    let with_bvh = scene.clone();
    scene.bvh = None;
    scene.loose = (0..scene.prims.len() as u32).collect();
    // Coordinates of box planes: every vertex coordinate and sphere bound.
    let mut planes: Vec<V3> = Vec::new();
    for p in &scene.prims {
        match p.shape {
            Shape::Triangle { p, .. } => planes.extend(p),
            Shape::Sphere { center, radius } => {
                planes.push(center - V3::splat(radius));
                planes.push(center + V3::splat(radius));
            }
            Shape::Plane { .. } => {}
        }
    }
    let dirs = [
        V3::X,
        -V3::X,
        V3::Y,
        -V3::Y,
        V3::Z,
        -V3::Z,
        crate::real::unit(V3::new(1.0, 1.0, 0.0)),
        crate::real::unit(V3::new(0.0, -1.0, 1.0)),
        crate::real::unit(V3::new(1.0, 0.0, -1.0)),
    ];
    let mut hits = 0;
    for (i, v) in planes.iter().enumerate().step_by(7) {
        for (k, &dir) in dirs.iter().enumerate() {
            // Start well outside along the ray so it crosses the geometry, keeping the plane
            // coordinate(s) of the zero direction components exact.
            let origin = *v - dir * 10.0;
            let origin = V3::new(
                if dir.x == 0.0 { v.x } else { origin.x },
                if dir.y == 0.0 { v.y } else { origin.y },
                if dir.z == 0.0 { v.z } else { origin.z },
            );
            let ray = Ray { origin, dir };
            let a = scene.closest_hit(&ray, Real::INFINITY);
            let b = with_bvh.closest_hit(&ray, Real::INFINITY);
            // Through a shared vertex several triangles are hit at the same point
            // (watertight), each t rounded its own way: which one is reported may differ,
            // by an ulp or two of t; that a hit is found may not.
            match (a, b) {
                (Some((ha, _)), Some((hb, _))) => {
                    assert!(
                        (ha.t - hb.t).abs() <= 4.0 * Real::EPSILON * ha.t,
                        "ray {ray:?}: {a:?} vs {b:?}"
                    )
                }
                (a, b) => assert_eq!(a.is_some(), b.is_some(), "ray {i}/{k} {ray:?}"),
            }
            assert_eq!(
                scene.any_hit(&ray, 30.0),
                with_bvh.any_hit(&ray, 30.0),
                "ray {ray:?}"
            );
            hits += a.is_some() as usize;
        }
    }
    assert!(hits > 100, "too few hits ({hits}) to test anything");
}

/// A random scene of `n` triangles (one in eight degenerate: two coincident vertices, or three
/// collinear) and spheres, as primitives, with the vertices' positions for aiming rays at. With
/// `spheres_only`, `n` spheres (leaves of sphere packs): one in six an exact copy of an earlier
/// one (ties), one in seven inside an earlier one with the same centre; the points are centres
/// and points on the surfaces (rays aimed there graze or cross a copy's surface).
fn random_prims(
    rng: &mut crate::test_rng::Rng,
    n: usize,
    spheres_only: bool,
) -> (Vec<Prim>, Vec<V3>) {
    let mut rnd = || rng.signed() as Real;
    let mut prims = Vec::new();
    let mut points = Vec::new();
    for i in 0..n {
        let c = V3::new(rnd(), rnd(), rnd()) * 4.0;
        if spheres_only {
            let radius = 0.05 + rnd().abs() * 0.6;
            let earlier = prims.last().map(|p: &Prim| p.shape);
            let shape = match (i % 6, i % 7, earlier) {
                (5, _, Some(copy)) => copy,
                (_, 6, Some(Shape::Sphere { center, radius })) => Shape::Sphere {
                    center,
                    radius: radius * 0.5,
                },
                _ => Shape::Sphere { center: c, radius },
            };
            if let Shape::Sphere { center, radius } = shape {
                let on = center + crate::real::unit(V3::new(rnd(), rnd(), rnd())) * radius;
                // In threes, as the aiming below pairs point k with another of its three.
                points.extend([center, on, on]);
            }
            prims.push(Prim {
                shape,
                object: 0,
                triangle: u32::MAX,
            });
            continue;
        }
        let shape = if i % 5 == 4 {
            Shape::Sphere {
                center: c,
                radius: 0.05 + rnd().abs() * 0.4,
            }
        } else {
            let size = 0.1 + rnd().abs();
            let mut p = [0; 3].map(|_| c + V3::new(rnd(), rnd(), rnd()) * size);
            match i % 16 {
                3 => p[2] = p[1],
                11 => p[2] = p[0] + (p[1] - p[0]) * 0.5,
                _ => {}
            }
            points.extend(p);
            let n = (p[1] - p[0]).cross(p[2] - p[0]);
            let normal = if n.length() > 0.0 {
                crate::real::unit(n)
            } else {
                V3::Z
            };
            Shape::Triangle { p, normal }
        };
        prims.push(Prim {
            shape,
            object: 0,
            triangle: i as u32,
        });
    }
    (prims, points)
}

/// The 4-wide tree reports what the binary tree reports: the same primitive at the same t for
/// closest hits, the same any-hit answer, on random scenes (degenerate triangles included) and
/// rays both random and aimed exactly at vertices and edge midpoints (grazing rays, which meet
/// shared points of several triangles). Where two triangles are hit at the same point, the one
/// reported may differ only if both trees see the same t for it: they visit leaves in another
/// order, and the first of equally near shapes is kept.
#[test]
fn the_4_wide_tree_agrees_with_the_binary_tree() {
    let mut rng = crate::test_rng::Rng::new(0xB45EED_u64);
    let (mut hits, mut ties) = (0, 0);
    // Scenes 12 to 15: spheres only, so leaves of sphere packs (`sphere4.rs`).
    for scene in 0..16 {
        let n = [9, 40, 300, 2000][scene % 4];
        let spheres_only = scene >= 12;
        let (prims, points) = random_prims(&mut rng, n, spheres_only);
        let bin = Bvh::build(&prims);
        let wide = Bvh4::collapse(bin.clone());
        assert!(wide.node_count() <= bin.node_count().div_ceil(2) + 1);
        if spheres_only && n >= 40 && crate::geometry::sphere4::ENABLED {
            assert!(
                !wide.spheres.is_empty(),
                "scene {scene} has no sphere packs"
            );
        }
        for i in 0..4000 {
            let mut rnd = || rng.signed() as Real;
            let origin = V3::new(rnd(), rnd(), rnd()) * 9.0;
            let target = if i % 2 == 0 || points.is_empty() {
                V3::new(rnd(), rnd(), rnd()) * 4.0
            } else {
                let k = (rnd().abs() * points.len() as Real) as usize % points.len();
                let (a, b) = (points[k], points[k - k % 3 + (k + 1) % 3]);
                if i % 4 == 1 {
                    a
                } else {
                    a + (b - a) * 0.5
                }
            };
            let dir = crate::real::unit(target - origin);
            // Some rays along an axis (a zero direction component: the careful slab test).
            let dir = if i % 16 == 15 {
                crate::real::unit(V3::new(0.0, dir.y, dir.z))
            } else {
                dir
            };
            let ray = Ray { origin, dir };
            for conservative in [true, false] {
                let a = bin.closest(&ray, Real::INFINITY, conservative);
                let b = wide.closest(&ray, Real::INFINITY, conservative);
                match (a, b) {
                    (Some((ca, pa)), Some((cb, pb))) if pa != pb => {
                        assert_eq!(ca.t, cb.t, "scene {scene} ray {i} {ray:?}");
                        ties += 1;
                    }
                    _ => assert_eq!(
                        a.map(|(c, p)| (p, c.t, c.b)),
                        b.map(|(c, p)| (p, c.t, c.b)),
                        "scene {scene} ray {i} {ray:?}"
                    ),
                }
                hits += a.is_some() as usize;
                let t_max = rnd().abs() * 12.0;
                assert_eq!(
                    bin.any_hit(&ray, t_max, conservative),
                    wide.any_hit(&ray, t_max, conservative),
                    "scene {scene} ray {i} {ray:?} any-hit to {t_max}"
                );
            }
        }
    }
    assert!(hits > 30_000, "too few hits ({hits}) to test anything");
    assert!(ties < hits / 100, "{ties} ties");
}
