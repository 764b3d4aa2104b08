//! A far light (issue 11, item 5): a light ~2e19 away lit nothing, because the squared distance
//! to it overflows f32 (the tree showed `light_distance: null`); at 1e19 it worked. Distances to
//! lights are now computed without overflow, so every distance a scene can state lights the
//! surface as a near light in the same direction does, and the tree shows the distance.

mod common;

use common::*;
use serde_json::{json, Value};

/// A matte floor (diffuse 0.5) seen from straight above, lit by one white light at `light`.
fn floor_lit_from(light: [f64; 3]) -> Value {
    json!({
        "camera": {"eye": [0, 2, 0], "target": [0, 0, 0], "up": [0, 0, -1], "fov_y_deg": 30,
                   "width": 3, "height": 3},
        "lights": [{"position": light, "color": 1}],
        "materials": {"matte": {"diffuse": 0.5}},
        "objects": [{"type": "plane", "point": [0, 0, 0], "normal": [0, 1, 0], "material": "matte"}],
    })
}

/// The distances asked for, and the largest coordinate the scene format accepts (the largest
/// finite f32, unless validation refuses it: then the largest power of ten it accepts).
fn distances() -> Vec<f64> {
    let largest = std::iter::once(f32::MAX as f64)
        .chain((0..=38).rev().map(|k| 10f64.powi(k)))
        .find(|&d| raytree::validate(&floor_lit_from([0.0, d, 0.0]).to_string()).ok)
        .unwrap();
    vec![1e19, 2e19, 1e30, largest]
}

/// The centre pixel and the tree of the centre pixel of the floor lit from `light`; `None` when
/// validation refuses the light, which it may only do naming the light's position.
fn centre(light: [f64; 3]) -> Option<([u8; 3], raytree::tree::Node)> {
    let src = floor_lit_from(light).to_string();
    let report = raytree::validate(&src);
    if !report.ok {
        assert!(
            report
                .errors
                .iter()
                .all(|d| d.path.starts_with("lights[0].position")),
            "{light:?}: {:?}",
            report.errors
        );
        return None;
    }
    let mut s = session_str(&src);
    let img = render(&mut s);
    Some((pixel(&img, 3, 1, 1), tree(&s, 1, 1)))
}

#[test]
fn a_light_straight_above_lights_the_floor_at_every_distance() {
    // N·L = 1: the floor's diffuse term is 0.5, as under a near light straight above.
    let (near, _) = centre([0.0, 10.0, 0.0]).unwrap();
    assert_eq!(near, [128, 128, 128]);
    for d in distances() {
        let Some((px, t)) = centre([0.0, d, 0.0]) else {
            continue;
        };
        assert_eq!(px, near, "light at {d:e}");
        let shadow = child(&t, "shadow");
        assert_eq!(shadow.blocked, Some(false), "light at {d:e}");
        assert_eq!(shadow.color, [1.0; 3], "light at {d:e}");
        let dist = shadow.light_distance.expect("a distance, not null");
        assert!(
            (dist / d - 1.0).abs() < 1e-6,
            "light at {d:e}: distance {dist:e}"
        );
        assert!(
            t.terms.as_ref().unwrap().diffuse[0] == 0.5,
            "light at {d:e}"
        );
    }
}

/// Along a diagonal the distance itself (√3 times the coordinate) can be past f32's range; the
/// light still lights the floor (N·L = 1/√3) and the tree gives the distance in f64.
#[test]
fn a_diagonal_light_lights_the_floor_at_every_distance() {
    let (near, _) = centre([10.0, 10.0, 10.0]).unwrap();
    let expect = to8(0.5 / 3f64.sqrt());
    assert!(near.iter().all(|&c| c.abs_diff(expect) <= 1), "{near:?}");
    for d in distances() {
        let Some((px, t)) = centre([d, d, d]) else {
            continue;
        };
        assert_eq!(px, [expect; 3], "light at {d:e}");
        let shadow = child(&t, "shadow");
        assert_eq!(shadow.blocked, Some(false), "light at {d:e}");
        let dist = shadow.light_distance.expect("a distance, not null");
        let want = d * 3f64.sqrt();
        assert!((dist / want - 1.0).abs() < 1e-6, "light at {d:e}: {dist:e}");
    }
}

/// Below the floor, the far light is behind the surface, as a near one is.
#[test]
fn a_far_light_below_the_floor_is_behind_it() {
    for d in distances() {
        let Some((px, t)) = centre([0.0, -d, 0.0]) else {
            continue;
        };
        assert_eq!(px, [0, 0, 0], "light at {:e}", -d);
        assert_eq!(child(&t, "shadow").pruned, Some("light_behind_surface"));
    }
}
