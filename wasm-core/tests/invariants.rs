//! The invariant the inspector rests on: for every pixel of every test scene, the ray tree's colour,
//! clamped and rounded, is the rendered pixel (and the root's `rgb8`). Along the way every node of
//! every tree is checked against the tree contract (depths, unit directions, normals facing the
//! ray's start, refractive indices, weights, terms adding up to the colour, children order), and
//! the term switches are shown to remove what they switch off.

mod common;

use common::*;
use glam::DVec3;
use raytree::options::TermSwitches;
use raytree::tree::Node;
use raytree::Session;
use serde_json::Value;
use std::collections::HashMap;
use std::path::PathBuf;

/// The coefficients the tree contract needs, read from the scene JSON (not from the tracer).
struct Mat {
    diffuse: DVec3,
    specular: DVec3,
    transmission: DVec3,
    ior: f64,
}

fn colour(v: Option<&Value>) -> DVec3 {
    match v {
        None => DVec3::ZERO,
        Some(Value::Number(x)) => DVec3::splat(x.as_f64().unwrap()),
        Some(Value::Array(a)) => DVec3::new(
            a[0].as_f64().unwrap(),
            a[1].as_f64().unwrap(),
            a[2].as_f64().unwrap(),
        ),
        Some(other) => panic!("not a colour: {other}"),
    }
}

fn materials(scene: &Value) -> HashMap<String, Mat> {
    scene["materials"]
        .as_object()
        .map(|m| {
            m.iter()
                .map(|(k, m)| {
                    (
                        k.clone(),
                        Mat {
                            diffuse: colour(m.get("diffuse")),
                            specular: colour(m.get("specular")),
                            transmission: colour(m.get("transmission")),
                            ior: m.get("ior").and_then(|x| x.as_f64()).unwrap_or(1.0),
                        },
                    )
                })
                .collect()
        })
        .unwrap_or_default()
}

fn close(a: [f64; 3], b: DVec3, rel: f64) -> bool {
    (v(a) - b).abs().max_element() <= rel * (1.0 + b.abs().max_element())
}

/// Checks one tree against the contract. `lights` is the number of lights; `on` the term switches.
fn check_tree(root: &Node, mats: &HashMap<String, Mat>, lights: usize, on: &TermSwitches) {
    assert_eq!(root.kind, "primary");
    assert_eq!(root.depth, 0);
    assert!(root.surface_point.is_none() && root.offset.is_none());
    assert_eq!(root.weight, [1.0; 3]);
    for (n, parent) in nodes_with_parent(root) {
        let ctx = || {
            format!(
                "{} node at depth {} of pixel {:?}",
                n.kind, n.depth, root.pixel
            )
        };
        if let Some(d) = n.direction {
            assert_close(v(d).length(), 1.0, 1e-5, &ctx());
        } else {
            assert_eq!(n.pruned, Some("total_internal_reflection"), "{}", ctx());
        }
        if let Some(p) = parent {
            match n.kind {
                "shadow" => assert_eq!(n.depth, p.depth, "{}", ctx()),
                "reflected" | "transmitted" => assert_eq!(n.depth, p.depth + 1, "{}", ctx()),
                k => panic!("unexpected kind {k} below the root"),
            }
            assert!(n.surface_point.is_some() && n.offset.is_some(), "{}", ctx());
        }
        if n.pruned.is_some() {
            assert!(n.hit.is_none() || n.kind == "shadow", "{}", ctx());
            assert!(n.children.is_empty(), "{}", ctx());
            assert!(n.terms.is_none(), "{}", ctx());
            continue;
        }
        if n.kind == "shadow" {
            assert_eq!(n.blocked, Some(n.hit.is_some()), "{}", ctx());
            assert!(n.children.is_empty());
            continue;
        }
        let Some(h) = &n.hit else {
            assert!(n.children.is_empty() && n.terms.is_none(), "{}", ctx());
            continue;
        };
        let d = v(n.direction.unwrap());
        let normal = v(h.normal);
        assert_close(normal.length(), 1.0, 1e-5, &ctx());
        assert!(
            normal.dot(d) <= 1e-6,
            "{}: normal {normal:?} faces away from the ray's start",
            ctx()
        );
        let m = &mats[&h.material];
        let (want_in, want_out) = if h.entering {
            (1.0, m.ior)
        } else {
            (m.ior, 1.0)
        };
        assert_close(h.n_in, want_in, 1e-6, &format!("{}: n_in", ctx()));
        assert_close(h.n_out, want_out, 1e-6, &format!("{}: n_out", ctx()));
        assert_eq!(
            h.refraction.is_some(),
            on.transmission && m.transmission.max_element() > 0.0,
            "{}",
            ctx()
        );
        let t = n.terms.as_ref().expect("a hit has terms");
        let sum = v(t.emission)
            + v(t.ambient)
            + v(t.diffuse)
            + v(t.specular)
            + v(t.reflected)
            + v(t.transmitted);
        assert!(
            close(n.color, sum, 1e-5),
            "{}: colour is the sum of the terms",
            ctx()
        );
        // Children: one shadow node per light (in order) when the hit needs them, then the
        // reflected child if ks > 0, then the transmitted child if kt > 0.
        let direct = (on.diffuse && m.diffuse.max_element() > 0.0)
            || (on.specular && m.specular.max_element() > 0.0);
        let want_shadows = if on.shadows && direct { lights } else { 0 };
        let kinds: Vec<&str> = n.children.iter().map(|c| c.kind).collect();
        let mut want: Vec<&str> = vec!["shadow"; want_shadows];
        if on.reflection && m.specular.max_element() > 0.0 {
            want.push("reflected");
        }
        if on.transmission && m.transmission.max_element() > 0.0 {
            want.push("transmitted");
        }
        assert_eq!(kinds, want, "{}", ctx());
        for (i, c) in n.children.iter().take(want_shadows).enumerate() {
            assert_eq!(c.light, Some(i));
        }
        for c in &n.children {
            let (k, term) = match c.kind {
                "reflected" => (m.specular, t.reflected),
                "transmitted" => (m.transmission, t.transmitted),
                _ => continue,
            };
            assert!(
                close(c.weight, v(n.weight) * k, 1e-6),
                "{}: child weight",
                ctx()
            );
            let contrib = if c.pruned.is_some() {
                DVec3::ZERO
            } else {
                k * v(c.color)
            };
            assert!(close(term, contrib, 1e-5), "{}: {} term", ctx(), c.kind);
        }
    }
}

/// Renders every pixel and checks each against its tree; returns the number of nodes seen.
fn check_scene(name: &str, src: &str, s: &mut Session) -> usize {
    let scene: Value = serde_json::from_str(src).unwrap();
    let mats = materials(&scene);
    let lights = scene["lights"].as_array().map_or(0, |a| a.len());
    let on = s.options.terms;
    let (w, h) = (s.width(), s.height());
    let img = render(s);
    let mut nodes = 0;
    for y in 0..h {
        for x in 0..w {
            let t = tree(s, x, y);
            let from_tree = rgb8(t.color);
            let rendered = pixel(&img, w, x, y);
            assert_eq!(
                from_tree, rendered,
                "{name}: pixel {x},{y}: tree colour {:?} vs rendered",
                t.color
            );
            assert_eq!(t.rgb8, Some(rendered), "{name}: pixel {x},{y}: rgb8");
            assert_eq!(t.pixel, Some([x, y]));
            check_tree(&t, &mats, lights, &on);
            nodes += t.walk().len();
        }
    }
    nodes
}

fn test_scenes() -> Vec<(String, String)> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/scenes");
    let mut out: Vec<(String, String)> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "json"))
        .map(|p| {
            (
                p.file_stem().unwrap().to_string_lossy().into_owned(),
                std::fs::read_to_string(&p).unwrap(),
            )
        })
        .collect();
    out.sort();
    out
}

#[test]
fn tree_colour_is_the_rendered_pixel_in_every_test_scene() {
    let scenes = test_scenes();
    assert!(scenes.len() >= 3);
    for (name, src) in scenes {
        let mut s = session_str(&src);
        let nodes = check_scene(&name, &src, &mut s);
        assert!(
            nodes > (s.width() * s.height()) as usize,
            "{name}: trees have children"
        );
    }
}

#[test]
fn tree_colour_is_the_rendered_pixel_in_every_lesson() {
    for (id, src) in lessons() {
        let small = resized(&src, 64, 48);
        let mut s = session_str(&small);
        check_scene(&id, &small, &mut s);
    }
}

#[test]
fn the_invariant_holds_for_every_offset_method() {
    let (_, src) = test_scenes()
        .into_iter()
        .find(|(n, _)| n == "everything")
        .unwrap();
    for o in [
        r#"{"offset": "fixed", "epsilon": 0.001}"#,
        r#"{"offset": "none"}"#,
        r#"{"offset": "robust", "max_depth": 2}"#,
    ] {
        let mut s = session_str(&src);
        s.set_options(o).unwrap();
        check_scene(o, &src, &mut s);
    }
}

#[test]
fn an_inspection_camera_keeps_the_invariant() {
    let (_, src) = test_scenes()
        .into_iter()
        .find(|(n, _)| n == "everything")
        .unwrap();
    let mut s = session_str(&src);
    s.set_camera(r#"{"eye": [3, 2, 4], "target": [0, 0, 0], "up": [0, 1, 0], "fov_y_deg": 40, "width": 20, "height": 16}"#)
        .unwrap();
    assert_eq!((s.width(), s.height()), (20, 16));
    check_scene("inspection camera", &src, &mut s);
    s.reset_camera();
    assert_eq!((s.width(), s.height()), (40, 30));
}

/// Everything the trees of the whole image contain, for the switch tests.
#[derive(Default, Debug)]
struct Census {
    kinds: HashMap<&'static str, usize>,
    emission: f64,
    ambient: f64,
    diffuse: f64,
    specular: f64,
    reflected: f64,
    transmitted: f64,
}

fn census(s: &Session) -> Census {
    let mut c = Census::default();
    for y in 0..s.height() {
        for x in 0..s.width() {
            let t = tree(s, x, y);
            for n in t.walk() {
                *c.kinds.entry(n.kind).or_default() += 1;
                if let Some(tm) = &n.terms {
                    let m = |a: [f64; 3]| v(a).max_element();
                    c.emission += m(tm.emission);
                    c.ambient += m(tm.ambient);
                    c.diffuse += m(tm.diffuse);
                    c.specular += m(tm.specular);
                    c.reflected += m(tm.reflected);
                    c.transmitted += m(tm.transmitted);
                }
            }
        }
    }
    c
}

#[test]
fn term_switches_remove_their_nodes_and_terms() {
    let (_, src) = test_scenes()
        .into_iter()
        .find(|(n, _)| n == "everything")
        .unwrap();
    let mut s = session_str(&src);
    let all = census(&s);
    let k = |c: &Census, kind: &str| c.kinds.get(kind).copied().unwrap_or(0);
    // The scene has something of everything to switch off.
    for (what, x) in [
        ("emission", all.emission),
        ("ambient", all.ambient),
        ("diffuse", all.diffuse),
        ("specular", all.specular),
        ("reflected", all.reflected),
        ("transmitted", all.transmitted),
    ] {
        assert!(x > 0.0, "the scene has {what}");
    }
    assert!(k(&all, "shadow") > 0 && k(&all, "reflected") > 0 && k(&all, "transmitted") > 0);

    let with = |s: &mut Session, json: &str| {
        s.set_options(json).unwrap();
        check_scene(json, &src, s);
        census(s)
    };
    let c = with(&mut s, r#"{"terms": {"emission": false}}"#);
    assert_eq!(c.emission, 0.0);
    assert!(c.ambient > 0.0 && c.diffuse > 0.0);
    let c = with(&mut s, r#"{"terms": {"ambient": false}}"#);
    assert_eq!(c.ambient, 0.0);
    assert!(c.emission > 0.0);
    let c = with(&mut s, r#"{"terms": {"diffuse": false}}"#);
    assert_eq!(c.diffuse, 0.0);
    assert!(c.specular > 0.0 && k(&c, "shadow") > 0);
    let c = with(&mut s, r#"{"terms": {"specular": false}}"#);
    assert_eq!(c.specular, 0.0);
    assert!(
        c.diffuse > 0.0 && k(&c, "reflected") > 0,
        "mirrors still reflect"
    );
    let c = with(
        &mut s,
        r#"{"terms": {"diffuse": false, "specular": false}}"#,
    );
    assert_eq!(k(&c, "shadow"), 0, "no direct light, no shadow rays");
    assert_eq!(s.last_counts.shadow, 0);
    let c = with(&mut s, r#"{"terms": {"shadows": false}}"#);
    assert_eq!(k(&c, "shadow"), 0);
    assert_eq!(s.last_counts.shadow, 0);
    assert!(c.diffuse > all.diffuse, "every light counts as visible");
    let c = with(&mut s, r#"{"terms": {"reflection": false}}"#);
    assert_eq!(k(&c, "reflected"), 0);
    assert_eq!(c.reflected, 0.0);
    assert_eq!(s.last_counts.reflected, 0);
    assert!(c.specular > 0.0, "highlights stay");
    let c = with(&mut s, r#"{"terms": {"transmission": false}}"#);
    assert_eq!(k(&c, "transmitted"), 0);
    assert_eq!(c.transmitted, 0.0);
    assert_eq!(s.last_counts.transmitted, 0);
    // Options replace, they do not accumulate: {} is the scene's own settings again.
    s.set_options("{}").unwrap();
    let back = census(&s);
    assert_eq!(back.kinds, all.kinds);
}

#[test]
fn switched_off_terms_change_the_pixels_as_expected() {
    // A lone emissive + ambient sphere: with emission off the pixel is ambient alone, and so on.
    let src = r#"{"camera": {"eye": [0, 0, 5], "target": [0, 0, 0], "up": [0, 1, 0], "fov_y_deg": 40, "width": 9, "height": 9},
      "ambient": [0.2, 0.3, 0.4], "materials": {"m": {"emission": [0.32, 0.22, 0.14], "ambient": 0.6}},
      "objects": [{"type": "sphere", "center": [0, 0, 0], "radius": 1, "material": "m"}]}"#;
    let mut s = session_str(src);
    let px = |s: &mut Session| {
        let img = render(s);
        pixel(&img, 9, 4, 4)
    };
    let e = [0.32, 0.22, 0.14];
    let a = [0.12, 0.18, 0.24];
    assert_eq!(px(&mut s), expect8([0.44, 0.40, 0.38]));
    s.set_options(r#"{"terms": {"emission": false}}"#).unwrap();
    assert_eq!(px(&mut s), expect8(a));
    s.set_options(r#"{"terms": {"ambient": false}}"#).unwrap();
    assert_eq!(px(&mut s), expect8(e));
    s.set_options(r#"{"terms": {"ambient": false, "emission": false}}"#)
        .unwrap();
    assert_eq!(px(&mut s), [0, 0, 0]);
}
