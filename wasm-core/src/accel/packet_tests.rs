//! The packet traversal (`bvh4_packet.rs`) against the single-ray one (`bvh4_trace.rs`): every
//! lane must report, bit for bit, what `Bvh4::closest` reports for its ray alone.

use super::bvh4_packet::LEFT_PACKET;
use super::{Bvh4, LaneHit};
use crate::geometry::{Prim, Ray, Shape};
use crate::meshgen::{icosphere, torus};
use crate::real::{unit, Real, V3};
use crate::scene::load;

fn triangle(p: [V3; 3], i: usize) -> Prim {
    let n = (p[1] - p[0]).cross(p[2] - p[0]);
    let normal = if n.length() > 0.0 { unit(n) } else { V3::Z };
    Prim {
        shape: Shape::Triangle { p, normal },
        object: 0,
        triangle: i as u32,
    }
}

/// A random scene of about `n` primitives and the points worth aiming at (vertices). `kind` 0:
/// a soup of triangles (one in eight degenerate, one in six an exact copy of an earlier one, so
/// two shapes are hit at exactly the same `t`) and spheres (mostly in mixed leaves, without
/// packs); 3: spheres only (leaves of sphere packs), one in six an exact copy of another; 1: closed
/// meshes (an icosphere and a torus: rays through shared edges and vertices), one of them present
/// twice, exactly, so every ray that hits it meets two triangles at the same `t`; 2: overlapping
/// triangles in planes of constant z (ties between leaves).
fn random_scene(rng: &mut crate::test_rng::Rng, kind: usize, n: usize) -> (Vec<Prim>, Vec<V3>) {
    let mut rnd = || rng.signed() as Real;
    let mut prims = Vec::new();
    let mut points = Vec::new();
    if kind == 0 {
        for i in 0..n {
            let c = V3::new(rnd(), rnd(), rnd()) * 4.0;
            if i % 5 == 4 {
                prims.push(Prim {
                    shape: Shape::Sphere {
                        center: c,
                        radius: 0.05 + rnd().abs() * 0.4,
                    },
                    object: 0,
                    triangle: u32::MAX,
                });
                continue;
            }
            if i % 6 == 5 {
                if let Some(&copy) = prims
                    .iter()
                    .rev()
                    .find(|p: &&Prim| matches!(p.shape, Shape::Triangle { .. }))
                {
                    prims.push(copy);
                    continue;
                }
            }
            let size = 0.1 + rnd().abs();
            let mut p = [0; 3].map(|_| c + V3::new(rnd(), rnd(), rnd()) * size);
            if i % 8 == 3 {
                p[2] = p[1];
            }
            points.extend(p);
            prims.push(triangle(p, i));
        }
    } else if kind == 3 {
        for i in 0..n {
            let shape = match prims.last() {
                Some(&Prim { shape, .. }) if i % 6 == 5 => shape,
                _ => Shape::Sphere {
                    center: V3::new(rnd(), rnd(), rnd()) * 4.0,
                    radius: 0.05 + rnd().abs() * 0.6,
                },
            };
            if let Shape::Sphere { center, radius } = shape {
                points.push(center + V3::new(radius, 0.0, 0.0));
            }
            prims.push(Prim {
                shape,
                object: 0,
                triangle: u32::MAX,
            });
        }
    } else if kind == 2 {
        // Overlapping triangles in three planes z = const (vertex z exact): where they overlap,
        // a ray meets several at the same `t` to the bit, in different leaves.
        for i in 0..n {
            let z = [-1.0, 0.0, 1.5][i % 3] as Real;
            let c = V3::new(rnd() * 3.0, rnd() * 3.0, z);
            let size = 0.3 + rnd().abs() * 1.5;
            let p = [0; 3].map(|_| c + V3::new(rnd(), rnd(), 0.0) * size);
            points.extend(p);
            prims.push(triangle(p, i));
        }
    } else {
        let s = (n as f64 / 400.0).sqrt().max(0.3);
        let meshes = [
            icosphere(
                if n > 1000 { 3 } else { 1 },
                [rnd() as f64, rnd() as f64, 0.0],
                1.2,
            ),
            torus(
                [2.0, 0.0, rnd() as f64],
                1.3,
                0.4,
                (24.0 * s) as usize,
                (10.0 * s) as usize,
            ),
        ];
        let twice = (rnd() > 0.0) as usize;
        for (m, (pos, tris)) in meshes.iter().enumerate() {
            let v: Vec<V3> = pos
                .iter()
                .map(|p| V3::new(p[0] as Real, p[1] as Real, p[2] as Real))
                .collect();
            points.extend(&v);
            for _ in 0..1 + (m == twice) as usize {
                for t in tris {
                    let i = prims.len();
                    prims.push(triangle([v[t[0]], v[t[1]], v[t[2]]], i));
                }
            }
        }
    }
    (prims, points)
}

/// Orthonormal vectors across `d` (unit).
fn across(d: V3) -> (V3, V3) {
    let a = if d.x.abs() < 0.9 { V3::X } else { V3::Y };
    let u = unit(d.cross(a));
    (u, d.cross(u))
}

/// A lane's result as bits (an f32 widened to f64 keeps its bits distinct; the f64 build is f64).
#[allow(clippy::unnecessary_cast)]
fn key(h: LaneHit) -> Option<(u32, u64, [u64; 3])> {
    let bits = |x: Real| (x as f64).to_bits();
    h.map(|(c, p)| (p, bits(c.t), c.b.map(bits)))
}

/// Random coherent 2×2 blocks (from pixel-sized spreads to wide ones whose lanes diverge),
/// aimed at random points and at vertices (ties), with rays that miss, rays with a zero
/// direction component, a non-finite ray, per-lane `t_max` (infinite, random, exactly the
/// lane's own hit distance, 0) and random active masks: each lane equals the single path.
#[test]
fn every_lane_of_a_packet_reports_what_the_single_path_reports() {
    let mut rng = crate::test_rng::Rng::new(0x009A_C4E7_u64);
    let (mut checked, mut hits, mut blocks) = (0usize, 0usize, 0usize);
    let left_before = LEFT_PACKET.with(|c| c.get());
    for scene in 0..32 {
        let n = [9, 40, 300, 2000][scene % 4];
        let (prims, points) = random_scene(&mut rng, scene / 4 % 4, n);
        let bvh = Bvh4::build(&prims);
        for i in 0..3000 {
            let mut rnd = || rng.signed() as Real;
            let eye = V3::new(rnd(), rnd(), rnd() + 2.0) * 8.0;
            let target = if i % 2 == 0 || points.is_empty() {
                V3::new(rnd(), rnd(), rnd()) * 3.0
            } else {
                points[(rnd().abs() * points.len() as Real) as usize % points.len()]
            };
            let d = unit(target - eye);
            let (u, v) = across(d);
            // A pixel's angle from 10⁻⁵ (rays nearly equal) to 0.3 (lanes part at once).
            let spread = [1e-5, 1e-3, 3e-3, 0.03, 0.3][i % 5] as Real;
            let mut rays: [Ray; 4] = std::array::from_fn(|l| {
                let (x, y) = ((l % 2) as Real - 0.5, (l / 2) as Real - 0.5);
                Ray {
                    origin: eye,
                    dir: unit(d + (u * x + v * y) * spread),
                }
            });
            // Bounce-like blocks: origins apart too.
            if i % 7 == 3 {
                for r in &mut rays {
                    r.origin += V3::new(rnd(), rnd(), rnd()) * 0.05;
                }
            }
            let odd = (rnd().abs() * 4.0) as usize % 4;
            match i % 13 {
                1 => rays[odd].dir = -rays[odd].dir, // away from the scene: mostly a miss
                2 => rays[odd].dir = unit(V3::new(0.0, rays[odd].dir.y, rays[odd].dir.z)),
                3 => rays[odd].dir.z = 0.0,
                4 => rays[odd].origin.x = Real::NAN,
                5 => rays = [rays[0]; 4], // four equal rays
                _ => {}
            }
            for conservative in [true, false] {
                let alone: [LaneHit; 4] =
                    std::array::from_fn(|l| bvh.closest(&rays[l], Real::INFINITY, conservative));
                let t_max: [Real; 4] = std::array::from_fn(|l| match (i + l) % 5 {
                    0 | 1 => Real::INFINITY,
                    2 => alone[l].map_or(Real::INFINITY, |(c, _)| c.t),
                    3 => rnd().abs() * 20.0,
                    _ => {
                        if i % 3 == 0 {
                            0.0
                        } else {
                            Real::INFINITY
                        }
                    }
                });
                let active = if i % 4 == 0 {
                    (rnd().abs() * 16.0) as u32 & 0xF
                } else {
                    0xF
                };
                let got = bvh.closest4(&rays, t_max, active, conservative);
                blocks += 1;
                for l in 0..4 {
                    let want = if active & (1 << l) != 0 {
                        bvh.closest(&rays[l], t_max[l], conservative)
                    } else {
                        None
                    };
                    assert_eq!(
                        key(got[l]),
                        key(want),
                        "scene {scene} block {i} lane {l} active {active:#b} conservative \
                         {conservative} t_max {:?} rays {rays:?}",
                        t_max[l]
                    );
                    checked += 1;
                    hits += want.is_some() as usize;
                }
            }
        }
    }
    let left = LEFT_PACKET.with(|c| c.get()) - left_before;
    eprintln!("{hits} hits of {checked} lanes, {left} lanes left a packet in {blocks} blocks");
    assert!(
        hits > checked / 8,
        "too few hits ({hits} of {checked}) to test anything"
    );
    // Lanes that left the packet (their order of children differed) must have been exercised.
    assert!(
        left > blocks / 50,
        "only {left} lanes left a packet in {blocks} blocks"
    );
}

/// The scene-level query: `closest_hit4` gives every lane `closest_hit`'s hit, all its fields
/// bit for bit, on a scene with a plane outside the BVH (tested lane by lane first), spheres and
/// meshes, for a camera's 2×2 pixel blocks.
#[test]
fn the_scene_packet_gives_each_pixel_its_own_hit() {
    let scene = load(&super::tests::scene_json()).unwrap().scene;
    assert!(scene.bvh.is_some() && !scene.loose.is_empty());
    let cam = scene.make_camera(crate::camera::CameraSpec {
        width: 64,
        height: 48,
        ..scene.camera.spec
    });
    let bits = |h: Option<(crate::geometry::GeomHit, u32)>| {
        h.map(|(g, i)| {
            let v = |v: V3| v.to_array().map(|x| x.to_bits());
            (
                i,
                g.t.to_bits(),
                v(g.point),
                v(g.p_error),
                v(g.front_normal),
            )
        })
    };
    let mut hits = 0;
    for y in (0..48).step_by(2) {
        for x in (0..64).step_by(2) {
            let rays: [Ray; 4] =
                std::array::from_fn(|l| cam.primary_ray(x + (l % 2) as u32, y + (l / 2) as u32));
            let got = scene.closest_hit4(&rays, [Real::INFINITY; 4], 0xF);
            for l in 0..4 {
                let want = scene.closest_hit(&rays[l], Real::INFINITY);
                assert_eq!(bits(got[l]), bits(want), "pixel block ({x}, {y}) lane {l}");
                hits += want.is_some() as usize;
            }
        }
    }
    assert!(hits > 1000, "too few hits ({hits})");
}
