//! The five terms of the lecture's shading model and shadows, each on an analytic scene: the
//! expected colour is computed by hand (in f64) from the geometry and compared with the rendered
//! 8-bit pixel and the ray tree's `terms`.
//!
//! The base scene: eye (0,0,5) looking at the origin, a 9×9 image, so the primary ray through the
//! centre pixel (4,4) is exactly −z and hits the unit sphere at the origin in P = (0,0,1) with
//! N = V = (0,0,1).

mod common;

use common::*;
use glam::DVec3;
use serde_json::{json, Value};

const C: u32 = 4; // centre pixel of the 9×9 image
const P: DVec3 = DVec3::new(0.0, 0.0, 1.0);
const N: DVec3 = DVec3::new(0.0, 0.0, 1.0);

fn camera() -> Value {
    json!({"eye": [0, 0, 5], "target": [0, 0, 0], "up": [0, 1, 0], "fov_y_deg": 40, "width": 9, "height": 9})
}

/// One unit sphere at the origin with `material`, and `lights`.
fn sphere_scene(material: Value, lights: Value, background: [f64; 3]) -> Value {
    json!({
        "camera": camera(),
        "background": background,
        "ambient": [0.2, 0.3, 0.4],
        "lights": lights,
        "materials": {"m": material},
        "objects": [{"type": "sphere", "center": [0, 0, 0], "radius": 1, "material": "m"}],
        "render": {"max_depth": 5, "min_contribution": 0.001}
    })
}

fn one_light() -> Value {
    json!([{"position": [2, 3, 4], "color": [0.9, 0.8, 0.6]}])
}

const LIGHT: DVec3 = DVec3::new(2.0, 3.0, 4.0);
const II: DVec3 = DVec3::new(0.9, 0.8, 0.6);

/// Renders the scene and traces the centre pixel; checks the pixel against `expected` (computed
/// by hand) and that the tree agrees. Returns the tree.
fn check_centre(scene: &Value, expected: DVec3) -> raytree::tree::Node {
    let mut s = session(scene);
    let img = render(&mut s);
    let want = expect8(expected.to_array());
    assert_eq!(pixel(&img, 9, C, C), want, "rendered centre pixel");
    let t = tree(&s, C, C);
    assert_eq!(t.rgb8, Some(want), "tree rgb8");
    assert_vclose(t.color, expected, 1e-5, "tree colour");
    let h = t.hit.as_ref().expect("the primary ray hits the sphere");
    assert_vclose(h.point, P, 1e-6, "hit point");
    assert_vclose(h.normal, N, 1e-6, "hit normal");
    assert_close(h.t, 4.0, 1e-5, "hit t");
    t
}

fn terms(n: &raytree::tree::Node) -> &raytree::tree::TermsNode {
    n.terms.as_ref().expect("a hit has terms")
}

#[test]
fn emission_term_is_the_material_emission() {
    let e = DVec3::new(0.2, 0.45, 0.66);
    let t = check_centre(
        &sphere_scene(json!({"emission": e.to_array()}), one_light(), [0.0; 3]),
        e,
    );
    let tm = terms(&t);
    assert_vclose(tm.emission, e, 1e-7, "terms.emission");
    for z in [
        tm.ambient,
        tm.diffuse,
        tm.specular,
        tm.reflected,
        tm.transmitted,
    ] {
        assert_vclose(z, DVec3::ZERO, 0.0, "other terms");
    }
}

#[test]
fn ambient_term_is_ka_times_ia() {
    let ka = DVec3::new(0.6, 0.7, 0.9);
    let ia = DVec3::new(0.2, 0.3, 0.4);
    let expected = ka * ia; // 0.12, 0.21, 0.36
    let t = check_centre(
        &sphere_scene(json!({"ambient": ka.to_array()}), one_light(), [0.0; 3]),
        expected,
    );
    assert_vclose(terms(&t).ambient, expected, 1e-6, "terms.ambient");
    assert_vclose(terms(&t).emission, DVec3::ZERO, 0.0, "no emission");
}

#[test]
fn diffuse_term_is_kd_ii_n_dot_l() {
    let kd = DVec3::new(0.8, 0.6, 0.4);
    let l = (LIGHT - P).normalize(); // (2,3,3)/√22
    let n_dot_l = N.dot(l);
    assert_close(n_dot_l, 3.0 / 22f64.sqrt(), 1e-12, "hand N·L");
    let expected = kd * II * n_dot_l;
    let t = check_centre(
        &sphere_scene(json!({"diffuse": kd.to_array()}), one_light(), [0.0; 3]),
        expected,
    );
    assert_vclose(terms(&t).diffuse, expected, 1e-6, "terms.diffuse");
    assert_vclose(terms(&t).specular, DVec3::ZERO, 0.0, "no specular");
    // One unblocked shadow ray toward light 0, carrying the light's colour.
    assert_eq!(t.children.len(), 1, "{:?}", t.children);
    let sh = &t.children[0];
    assert_eq!(sh.kind, "shadow");
    assert_eq!(sh.light, Some(0));
    assert_eq!(sh.blocked, Some(false));
    assert!(sh.hit.is_none() && sh.pruned.is_none());
    assert_eq!(sh.depth, 0, "shadow rays of a depth-0 hit are depth 0");
    assert_vclose(sh.color, II, 1e-6, "light arriving");
    assert_vclose(
        sh.direction.unwrap(),
        l,
        1e-5,
        "shadow ray toward the light",
    );
}

#[test]
fn specular_term_is_ks_ii_r_dot_v_to_the_n() {
    let ks = 0.5;
    let shininess = 2.0;
    let l = (LIGHT - P).normalize();
    let r = 2.0 * N.dot(l) * N - l;
    let v = N; // V = −d = +z
    let expected = ks * II * r.dot(v).max(0.0).powf(shininess);
    // A black background: the mirror term adds nothing, so the pixel is the highlight alone.
    let t = check_centre(
        &sphere_scene(
            json!({"specular": ks, "shininess": shininess}),
            one_light(),
            [0.0; 3],
        ),
        expected,
    );
    assert_vclose(terms(&t).specular, expected, 1e-6, "terms.specular");
    assert_vclose(terms(&t).reflected, DVec3::ZERO, 0.0, "reflection of black");
    assert_vclose(terms(&t).diffuse, DVec3::ZERO, 0.0, "no diffuse");
}

#[test]
fn specular_exponent_matters() {
    // The same scene with shininess 2 and 20: (R·V)^n must change the pixel by the hand ratio.
    let l = (LIGHT - P).normalize();
    let rv = (2.0 * N.dot(l) * N - l).dot(N);
    for n in [1.0, 2.0, 20.0] {
        let mut s = session(&sphere_scene(
            json!({"specular": 0.9, "shininess": n}),
            one_light(),
            [0.0; 3],
        ));
        let t = tree(&s, C, C);
        assert_vclose(
            terms(&t).specular,
            0.9 * II * rv.powf(n),
            1e-6,
            &format!("shininess {n}"),
        );
        let img = render(&mut s);
        assert!(pixel_matches(
            pixel(&img, 9, C, C),
            (0.9 * II * rv.powf(n)).to_array()
        ));
    }
}

#[test]
fn reflected_term_is_ks_times_the_reflected_colour() {
    // No lights; the mirror's reflected ray (+z) misses and returns the background.
    let ks = DVec3::new(0.5, 0.6, 0.7);
    let bg = DVec3::new(0.3, 0.5, 0.1);
    let ia = DVec3::new(0.2, 0.3, 0.4);
    let expected = 0.2 * ia + ks * bg; // 0.19, 0.36, 0.15
    let t = check_centre(
        &sphere_scene(
            json!({"ambient": 0.2, "specular": ks.to_array()}),
            json!([]),
            bg.to_array(),
        ),
        expected,
    );
    assert_vclose(terms(&t).reflected, ks * bg, 1e-6, "terms.reflected");
    let r = child(&t, "reflected");
    assert!(r.hit.is_none(), "the reflected ray misses");
    assert!(r.terms.is_none(), "a miss has no terms");
    assert_vclose(r.color, bg, 1e-7, "a miss returns the background");
    assert_vclose(
        r.direction.unwrap(),
        DVec3::Z,
        1e-6,
        "mirror of −z about +z",
    );
}

#[test]
fn transmitted_term_is_kt_times_the_transmitted_colour() {
    // Normal incidence through a glass sphere with no lights: the primary enters at z=1, its
    // transmitted child leaves at z=−1, and that one's child misses. By hand:
    //   c2 = ka·Ia + kt·bg, c1 = ka·Ia + kt·c2.
    let kt = DVec3::new(0.5, 0.6, 0.7);
    let bg = DVec3::new(0.3, 0.5, 0.1);
    let a = 0.2 * DVec3::new(0.2, 0.3, 0.4);
    let c2 = a + kt * bg;
    let c1 = a + kt * c2;
    let t = check_centre(
        &sphere_scene(
            json!({"ambient": 0.2, "transmission": kt.to_array(), "ior": 1.5}),
            json!([]),
            bg.to_array(),
        ),
        c1,
    );
    assert_vclose(terms(&t).transmitted, kt * c2, 1e-6, "terms.transmitted");
    let t1 = child(&t, "transmitted");
    assert_vclose(t1.color, c2, 1e-6, "inner ray colour");
    assert_vclose(t1.weight, kt, 1e-7, "inner ray weight");
    let h1 = t1.hit.as_ref().unwrap();
    assert_vclose(h1.point, DVec3::new(0.0, 0.0, -1.0), 1e-5, "exit point");
    let t2 = child(t1, "transmitted");
    assert!(t2.hit.is_none());
    assert_vclose(t2.color, bg, 1e-7, "outgoing ray sees the background");
    assert_vclose(t2.weight, kt * kt, 1e-6, "weight kt²");
    assert!(
        t2.children.is_empty(),
        "a miss has no children: {:?}",
        t2.children
    );
}

#[test]
fn colour_is_clamped_only_in_the_pixel() {
    let e = DVec3::new(2.0, 1.2, 0.2);
    let mut s = session(&sphere_scene(
        json!({"emission": e.to_array()}),
        json!([]),
        [0.0; 3],
    ));
    let img = render(&mut s);
    assert_eq!(pixel(&img, 9, C, C), [255, 255, 51]);
    let t = tree(&s, C, C);
    assert_vclose(t.color, e, 1e-6, "the tree keeps the unclamped colour");
    assert_eq!(t.rgb8, Some([255, 255, 51]));
}

#[test]
fn a_miss_returns_the_background() {
    // Pixel (0,0) looks 20°·√2 off axis; the sphere subtends asin(1/5) ≈ 11.5°.
    let bg = DVec3::new(0.32, 0.52, 0.13);
    let mut s = session(&sphere_scene(
        json!({"ambient": 1, "diffuse": 1}),
        one_light(),
        bg.to_array(),
    ));
    let img = render(&mut s);
    assert_eq!(pixel(&img, 9, 0, 0), expect8(bg.to_array()));
    let t = tree(&s, 0, 0);
    assert!(t.hit.is_none() && t.terms.is_none() && t.children.is_empty());
    assert_vclose(t.color, bg, 1e-7, "background");
}

/// Every pixel of the 9×9 image against an f64 reference of all five terms (reflections of a lone
/// convex sphere miss, so the recursive term is ks·background).
#[test]
fn all_terms_match_an_f64_reference_at_every_pixel() {
    let e = DVec3::new(0.05, 0.02, 0.0);
    let ka = DVec3::new(0.3, 0.2, 0.1);
    let kd = DVec3::new(0.6, 0.5, 0.4);
    let ks = DVec3::new(0.3, 0.3, 0.4);
    let shininess = 7.0;
    let bg = DVec3::new(0.1, 0.2, 0.3);
    let ia = DVec3::new(0.2, 0.3, 0.4);
    let lights = [
        (DVec3::new(2.0, 3.0, 4.0), DVec3::new(0.9, 0.8, 0.6)),
        (DVec3::new(-4.0, -1.0, 2.0), DVec3::new(0.3, 0.4, 0.5)),
    ];
    let scene = sphere_scene(
        json!({"emission": e.to_array(), "ambient": ka.to_array(), "diffuse": kd.to_array(),
               "specular": ks.to_array(), "shininess": shininess}),
        json!([{"position": lights[0].0.to_array(), "color": lights[0].1.to_array()},
               {"position": lights[1].0.to_array(), "color": lights[1].1.to_array()}]),
        bg.to_array(),
    );
    let mut s = session(&scene);
    let img = render(&mut s);
    let eye = DVec3::new(0.0, 0.0, 5.0);
    let mut hits = 0;
    for y in 0..9 {
        for x in 0..9 {
            let d = primary_dir(&scene["camera"], x, y);
            let t = tree(&s, x, y);
            let Some(th) = sphere_t(eye, d, DVec3::ZERO, 1.0) else {
                assert!(t.hit.is_none(), "pixel {x},{y} should miss");
                assert_eq!(pixel(&img, 9, x, y), rgb8(bg.to_array()));
                continue;
            };
            let p = eye + th * d;
            let n = p.normalize();
            if -d.dot(n) < 0.05 {
                continue; // too close to the silhouette for f32 to agree on hit/miss
            }
            hits += 1;
            let view = -d;
            let (mut diffuse, mut specular) = (DVec3::ZERO, DVec3::ZERO);
            for (lp, lc) in lights {
                let l = (lp - p).normalize();
                let nl = n.dot(l);
                if nl <= 0.0 {
                    continue;
                }
                diffuse += kd * lc * nl;
                let r = 2.0 * nl * n - l;
                specular += ks * lc * r.dot(view).max(0.0).powf(shininess);
            }
            let reflected = ks * bg;
            let total = e + ka * ia + diffuse + specular + reflected;
            let h = t.hit.as_ref().unwrap_or_else(|| panic!("{x},{y} hits"));
            let what = |s: &str| format!("pixel {x},{y} {s}");
            assert_close(h.t, th, 1e-5, &what("t"));
            assert_vclose(h.normal, n, 1e-5, &what("normal"));
            let tm = terms(&t);
            assert_vclose(tm.emission, e, 1e-6, &what("emission"));
            assert_vclose(tm.ambient, ka * ia, 1e-6, &what("ambient"));
            assert_vclose(tm.diffuse, diffuse, 2e-5, &what("diffuse"));
            assert_vclose(tm.specular, specular, 2e-5, &what("specular"));
            assert_vclose(tm.reflected, reflected, 1e-6, &what("reflected"));
            assert_vclose(t.color, total, 5e-5, &what("colour"));
            assert!(
                pixel_matches(pixel(&img, 9, x, y), total.to_array()),
                "{}: {:?} vs {:?}",
                what("pixel"),
                pixel(&img, 9, x, y),
                total
            );
        }
    }
    assert!(hits >= 9, "the sphere covers several pixels ({hits})");
}

/// The shadow scene: the diffuse sphere, a light at (4,0,5) and an occluder sphere of radius 0.5
/// halfway between P = (0,0,1) and the light, off the primary ray's axis.
fn shadow_scene(occluder_center: [f64; 3], extra_light: bool) -> Value {
    let mut lights = vec![json!({"position": [4, 0, 5], "color": [0.9, 0.8, 0.6]})];
    if extra_light {
        lights.push(json!({"position": [-4, 0, 5], "color": [0.5, 0.4, 0.3]}));
    }
    json!({
        "camera": camera(),
        "background": [0, 0, 0],
        "ambient": [0.2, 0.3, 0.4],
        "lights": lights,
        "materials": {"m": {"ambient": 0.55, "diffuse": [0.8, 0.6, 0.4], "specular": 0.4, "shininess": 3},
                      "occ": {"diffuse": 1}},
        "objects": [{"type": "sphere", "center": [0, 0, 0], "radius": 1, "material": "m"},
                    {"type": "sphere", "center": occluder_center, "radius": 0.5, "material": "occ"}],
    })
}

#[test]
fn an_occluder_between_point_and_light_casts_a_shadow() {
    let scene = shadow_scene([2.0, 0.0, 3.0], false);
    // Only ambient remains; the reflected ray (+z) misses into the black background.
    let expected = 0.55 * DVec3::new(0.2, 0.3, 0.4);
    let t = check_centre(&scene, expected);
    let tm = terms(&t);
    assert_vclose(tm.diffuse, DVec3::ZERO, 0.0, "no diffuse in shadow");
    assert_vclose(tm.specular, DVec3::ZERO, 0.0, "no specular in shadow");
    let sh = child(&t, "shadow");
    assert_eq!(sh.blocked, Some(true));
    assert!(sh.pruned.is_none(), "a blocked shadow ray was cast");
    let bh = sh.hit.as_ref().expect("the blocker is recorded");
    assert_eq!(bh.object, 1, "the occluder blocks");
    // The ray from P toward the light meets the occluder at |C − P| − r.
    let expect_t = (DVec3::new(2.0, 0.0, 3.0) - P).length() - 0.5;
    assert_close(bh.t, expect_t, 1e-4, "blocker distance");
    assert_vclose(sh.color, DVec3::ZERO, 0.0, "no light arrives");
}

#[test]
fn an_object_beyond_the_light_does_not_block() {
    // The same sphere moved past the light along the shadow ray's line.
    let scene = shadow_scene([6.0, 0.0, 7.0], false);
    let l = (DVec3::new(4.0, 0.0, 5.0) - P).normalize();
    let li = DVec3::new(0.9, 0.8, 0.6);
    let r = 2.0 * N.dot(l) * N - l;
    let expected = 0.55 * DVec3::new(0.2, 0.3, 0.4)
        + DVec3::new(0.8, 0.6, 0.4) * li * N.dot(l)
        + 0.4 * li * r.dot(N).max(0.0).powi(3);
    let t = check_centre(&scene, expected);
    let sh = child(&t, "shadow");
    assert_eq!(sh.blocked, Some(false));
    assert!(sh.hit.is_none());
    assert_close(
        sh.light_distance.unwrap(),
        (DVec3::new(4.0, 0.0, 5.0) - P).length(),
        1e-3,
        "light distance",
    );
}

#[test]
fn with_two_lights_only_the_blocked_one_is_lost() {
    let scene = shadow_scene([2.0, 0.0, 3.0], true);
    let p2 = DVec3::new(-4.0, 0.0, 5.0);
    let c2 = DVec3::new(0.5, 0.4, 0.3);
    let l = (p2 - P).normalize();
    let r = 2.0 * N.dot(l) * N - l;
    let diffuse = DVec3::new(0.8, 0.6, 0.4) * c2 * N.dot(l);
    let specular = 0.4 * c2 * r.dot(N).max(0.0).powi(3);
    let expected = 0.55 * DVec3::new(0.2, 0.3, 0.4) + diffuse + specular;
    let t = check_centre(&scene, expected);
    assert_vclose(terms(&t).diffuse, diffuse, 1e-6, "only light 1's diffuse");
    assert_vclose(
        terms(&t).specular,
        specular,
        1e-6,
        "only light 1's specular",
    );
    let shadows: Vec<_> = t.children.iter().filter(|c| c.kind == "shadow").collect();
    assert_eq!(shadows.len(), 2);
    assert_eq!(
        (shadows[0].light, shadows[0].blocked),
        (Some(0), Some(true))
    );
    assert_eq!(
        (shadows[1].light, shadows[1].blocked),
        (Some(1), Some(false))
    );
}

#[test]
fn shadows_off_makes_the_occluder_irrelevant() {
    let scene = shadow_scene([2.0, 0.0, 3.0], false);
    let mut s = session(&scene);
    s.set_options(r#"{"terms": {"shadows": false}}"#).unwrap();
    let l = (DVec3::new(4.0, 0.0, 5.0) - P).normalize();
    let li = DVec3::new(0.9, 0.8, 0.6);
    let r = 2.0 * N.dot(l) * N - l;
    let expected = 0.55 * DVec3::new(0.2, 0.3, 0.4)
        + DVec3::new(0.8, 0.6, 0.4) * li * N.dot(l)
        + 0.4 * li * r.dot(N).max(0.0).powi(3);
    let img = render(&mut s);
    assert_eq!(pixel(&img, 9, C, C), expect8(expected.to_array()));
    let t = tree(&s, C, C);
    assert!(of_kind(&t, "shadow").is_empty(), "no shadow rays cast");
    assert_eq!(s.last_counts.shadow, 0);
}
