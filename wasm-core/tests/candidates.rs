//! Rejected candidate hits (issue 13, item 9): each ray of a tree lists the other surfaces it
//! crosses (`candidates`: object, type, material, t, and why the closest-hit search did not
//! return it), so the ray-casting lesson's "passes through both spheres" can be checked in the
//! tree. The list is made by the tree recorder alone; the image does not change (golden tests).

mod common;

use common::*;
use raytree::real::Real;
use raytree::tree::{CandidateNode, Node};
use serde_json::{json, Value};

fn lesson_pixel(id: &str) -> (String, u32, u32) {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../lessons")
        .join(id);
    let l: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("lesson.json")).unwrap()).unwrap();
    let px = |i: usize| l["pixel"][i].as_u64().unwrap() as u32;
    (
        std::fs::read_to_string(dir.join("scene.json")).unwrap(),
        px(0),
        px(1),
    )
}

fn candidates(n: &Node) -> &[CandidateNode] {
    n.candidates.as_deref().expect("candidates recorded")
}

/// The lesson's primary ray hits the red sphere first and then passes through the blue one: its
/// candidates show the red sphere's far side, then the blue sphere at t ≈ 7.2 and its far side,
/// all `farther` than the hit; nothing nearer is missing.
#[test]
fn the_ray_casting_lessons_ray_passes_through_both_spheres() {
    let (src, x, y) = lesson_pixel("ray-casting");
    let s = session_str(&src);
    let t = tree(&s, x, y);
    let hit = t.hit.as_ref().unwrap();
    assert_eq!((hit.object, hit.material.as_str()), (1, "red"));
    let c = candidates(&t);
    let ahead: Vec<_> = c.iter().filter(|c| c.t > 0.0).collect();
    assert!(
        ahead.iter().all(|c| c.rejected == "farther" && c.t > hit.t),
        "{c:?}"
    );
    let red: Vec<_> = ahead.iter().filter(|c| c.object == 1).collect();
    assert_eq!(red.len(), 1, "the red sphere's far side: {c:?}");
    assert!(!red[0].entering);
    let blue: Vec<_> = ahead.iter().filter(|c| c.object == 0).collect();
    assert_eq!(blue.len(), 2, "into and out of the blue sphere: {c:?}");
    assert!(
        (blue[0].t - 7.2).abs() < 0.05,
        "the blue sphere at t ≈ 7.2: {}",
        blue[0].t
    );
    assert!(blue[0].entering && !blue[1].entering);
    assert_eq!(
        (blue[0].object_type, blue[0].material.as_str()),
        ("sphere", "blue")
    );
    assert!(blue[0].triangle.is_none());
    // Sorted by t; each point is on the ray.
    assert!(c.windows(2).all(|w| w[0].t <= w[1].t));
    let (o, d) = (v(t.origin), v(t.direction.unwrap()));
    for k in c {
        assert_vclose(k.point, o + d * k.t, 1e-4, "candidate point");
    }
    assert!(t.candidates_left_off.is_none());
    // The candidates' t are the tracer's own: for each other primitive, its intersector's
    // nearest positive t is the nearest candidate of that object in front of the origin.
    let ray = s.scene.camera.primary_ray(x, y);
    for (i, p) in s.scene.prims.iter().enumerate() {
        let Some(k) = p.shape.candidate(&ray, Real::INFINITY, true) else {
            continue;
        };
        if i == 1 {
            continue; // the hit
        }
        let nearest = ahead
            .iter()
            .find(|c| c.object == p.object as usize)
            .unwrap();
        assert!(
            (nearest.t - k.t as f64).abs() <= 1e-5 * nearest.t,
            "object {}: {} vs {}",
            p.object,
            nearest.t,
            k.t
        );
    }
}

/// The surface a secondary ray leaves lies behind its (offset) origin; a shadow ray's crossings
/// past its light are `beyond_light`; the blocker is the shadow ray's hit, not a candidate.
#[test]
fn secondary_and_shadow_rays_list_what_they_leave_and_what_lies_past_the_light() {
    let scene = json!({
        "camera": {"eye": [0, 1, 4], "target": [0, 0, 0], "up": [0, 1, 0], "fov_y_deg": 30,
                   "width": 5, "height": 5},
        "lights": [{"position": [0, 3, 0], "color": 1}],
        "materials": {"mirror": {"diffuse": 0.2, "specular": 0.5}, "grey": {"diffuse": 0.5}},
        "objects": [
            {"type": "plane", "point": [0, 0, 0], "normal": [0, 1, 0], "material": "mirror"},
            {"type": "sphere", "center": [0, 6, 0], "radius": 1, "material": "grey"},
            {"type": "sphere", "center": [0, 1.5, 0], "radius": 0.3, "material": "grey"}
        ],
    });
    let s = session(&scene);
    let (mut checked, mut beyond) = (0, 0);
    for y in 0..5 {
        for x in 0..5 {
            let t = tree(&s, x, y);
            if t.hit.as_ref().map(|h| h.object) != Some(0) {
                continue;
            }
            let refl = child(&t, "reflected");
            let c = candidates(refl);
            let own: Vec<_> = c.iter().filter(|c| c.object == 0).collect();
            assert_eq!(own.len(), 1, "{c:?}");
            assert_eq!(own[0].rejected, "behind_origin");
            assert!(own[0].t <= 0.0 && own[0].t > -1e-4, "{}", own[0].t);
            let sh = child(&t, "shadow");
            let c = candidates(sh);
            // Past the light, both sides of the big sphere (when the line meets it).
            let big: Vec<_> = c.iter().filter(|c| c.object == 1).collect();
            assert!(big.len() == 2 || big.is_empty(), "{c:?}");
            assert!(big
                .iter()
                .all(|c| c.rejected == "beyond_light" && c.t > 3.0));
            beyond += big.len();
            if sh.blocked == Some(true) {
                let b = sh.hit.as_ref().unwrap();
                assert_eq!(b.object, 2);
                let small: Vec<_> = c.iter().filter(|c| c.object == 2).collect();
                assert_eq!(small.len(), 1, "the blocker's far side only: {c:?}");
                assert_eq!(small[0].rejected, "farther");
                assert!(small[0].t > b.t);
            }
            checked += 1;
        }
    }
    assert!(checked > 5 && beyond > 0, "{checked} {beyond}");
}

/// At most 16 candidates a ray, the nearest in front of its origin first, and how many were left
/// off; at most 4,096 over a tree.
#[test]
fn candidates_are_bounded() {
    let spheres: Vec<Value> = (0..40)
        .map(|i| {
            json!({"type": "sphere", "center": [0, 0, -2.0 * i as f64], "radius": 0.5,
                        "material": "m"})
        })
        .collect();
    let scene = json!({
        "camera": {"eye": [0, 0, 5], "target": [0, 0, 0], "up": [0, 1, 0], "fov_y_deg": 10,
                   "width": 1, "height": 1},
        "materials": {"m": {"ambient": 1}},
        "objects": spheres,
    });
    let s = session(&scene);
    let t = tree(&s, 0, 0);
    let c = candidates(&t);
    assert_eq!(c.len(), 16);
    assert_eq!(t.candidates_left_off, Some(80 - 1 - 16));
    // The first sphere's far side, then the next spheres in order.
    assert_eq!(c[0].object, 0);
    assert!(c.iter().all(|c| c.object <= 8 && c.rejected == "farther"));
    // A tree of many rays: the first 4,096 candidates are recorded, the rest of the rays have
    // none, and the primary ray (recorded first) always has its own.
    let room = json!({
        "camera": {"eye": [0, 0, 3], "target": [0, 0, 0], "up": [0, 1, 0], "fov_y_deg": 50,
                   "width": 1, "height": 1},
        "lights": [{"position": [1, 3, 2], "color": 0.8}],
        "materials": {"mirror": {"diffuse": 0.1, "specular": 1},
                      "both": {"specular": 1, "transmission": 1, "ior": 1}},
        "objects": [
            {"type": "plane", "point": [0, -5, 0], "normal": [0, 1, 0], "material": "mirror"},
            {"type": "plane", "point": [0, 5, 0], "normal": [0, -1, 0], "material": "mirror"},
            {"type": "plane", "point": [0, 0, -5], "normal": [0, 0, 1], "material": "mirror"},
            {"type": "plane", "point": [0, 0, 5], "normal": [0, 0, -1], "material": "mirror"},
            {"type": "sphere", "center": [0, 0, 0], "radius": 1, "material": "both"}
        ],
        "render": {"max_depth": 30},
    });
    let s = session(&room);
    let t = tree(&s, 0, 0);
    let total: usize = t
        .walk()
        .iter()
        .filter_map(|n| n.candidates.as_ref())
        .map(Vec::len)
        .sum();
    assert_eq!(total, 4096);
    assert!(t
        .walk()
        .iter()
        .any(|n| n.pruned.is_none() && n.candidates.is_none()));
    assert!(!candidates(&t).is_empty());
}

/// Every cast ray of every lesson's tree has candidates that agree with its hit: none in front
/// of the origin and nearer than the hit, except within rounding of the origin.
#[test]
fn every_lesson_rays_candidates_agree_with_its_hit() {
    for (id, src) in lessons() {
        let (_, x, y) = lesson_pixel(&id);
        let s = session_str(&src);
        let t = tree(&s, x, y);
        for n in t.walk() {
            if n.pruned.is_some() {
                assert!(
                    n.candidates.is_none(),
                    "{id}: a ray not cast crosses nothing"
                );
                continue;
            }
            let c = candidates(n);
            let hit_t = n.hit.as_ref().map(|h| h.t);
            for k in c {
                match k.rejected {
                    "behind_origin" => assert!(k.t <= 0.0),
                    "farther" => assert!(k.t >= hit_t.unwrap(), "{id}: {k:?}"),
                    "beyond_light" => assert_eq!(n.kind, "shadow"),
                    "too_close" => {
                        assert!(k.t > 0.0 && k.t < 1e-3, "{id}: {k:?}")
                    }
                    other => panic!("{other}"),
                }
            }
        }
    }
}

/// The recorder's own findings don't touch the colour: the tree's pixel is the render's.
#[test]
fn recording_candidates_changes_no_pixel() {
    for (id, src) in lessons() {
        let (_, x, y) = lesson_pixel(&id);
        let mut s = session_str(&src);
        let img = render(&mut s);
        let t = tree(&s, x, y);
        assert_eq!(t.rgb8, Some(pixel(&img, s.width(), x, y)), "{id}");
    }
}

/// A secondary ray that re-finds the surface it left is flagged `self_hit` in the tree exactly
/// where the epsilon lab's mask marks the pixel (the tree used to flag only shadow blockers).
#[test]
fn a_secondary_rays_self_hit_is_flagged_in_the_tree_as_in_the_mask() {
    // No lights, so no shadow rays: only reflected rays can self-intersect; a large mirror sphere
    // far from the eye, with no offset, re-finds itself.
    let scene = json!({
        "camera": {"eye": [0, 1800, 7000], "target": [0, 0, 0], "up": [0, 1, 0], "fov_y_deg": 36,
                   "width": 24, "height": 18},
        "background": 0.2,
        "materials": {"mirror": {"emission": 0.1, "specular": 0.8},
                      "floor": {"emission": [0.1, 0.5, 0.1]}},
        "objects": [
            {"type": "sphere", "center": [0, 0, 0], "radius": 1000, "material": "mirror"},
            {"type": "plane", "point": [0, -1000, 0], "normal": [0, 1, 0], "material": "floor"}
        ],
        "render": {"offset": "none", "max_depth": 3},
    });
    let s = session(&scene);
    let mask = s.self_hit_mask(0, 0, 24, 18);
    let mut flagged = 0;
    for y in 0..18 {
        for x in 0..24 {
            let t = tree(&s, x, y);
            let in_tree = t
                .walk()
                .iter()
                .any(|n| n.hit.as_ref().is_some_and(|h| h.self_hit));
            assert_eq!(in_tree, mask[(y * 24 + x) as usize] == 1, "pixel {x},{y}");
            flagged += in_tree as usize;
        }
    }
    assert!(
        flagged > 0,
        "offset none makes some reflected rays re-hit the floor"
    );
}
