//! Bad input: malformed scenes are rejected with an error naming the JSON path and the problem
//! (`Diagnostic`'s Display is `path: message`, plus ` (line N)` when located), warnings are raised
//! for thin surfaces with an ior, open or flipped meshes and unused materials, and nothing panics,
//! not even on truncated or mutated text.

mod common;

use common::*;
use raytree::diagnostics::Diagnostic;
use raytree::scene::load;
use raytree::{validate, Session};
use serde_json::{json, Value};

/// A valid scene using every object type; the table below breaks it one way at a time.
fn base() -> Value {
    json!({
        "camera": {"eye": [0, 1, 6], "target": [0, 0, 0], "up": [0, 1, 0], "fov_y_deg": 45, "width": 8, "height": 6},
        "background": [0.1, 0.1, 0.2],
        "ambient": [0.2, 0.2, 0.2],
        "lights": [{"position": [3, 5, 4], "color": [0.8, 0.8, 0.8]}],
        "materials": {
            "glass": {"specular": 0.1, "transmission": 0.9, "ior": 1.5},
            "red": {"ambient": [0.5, 0.1, 0.1], "diffuse": [0.8, 0.2, 0.2], "specular": 0.2, "shininess": 20},
            "floor": {"ambient": 0.3, "diffuse": 0.6}
        },
        "objects": [
            {"type": "plane", "point": [0, -1, 0], "normal": [0, 1, 0], "material": "floor"},
            {"type": "sphere", "center": [1, 0, 0], "radius": 1, "material": "glass"},
            {"type": "box", "min": [-2, -1, -1], "max": [-1, 0, 0], "material": "red"},
            {"type": "sphere", "center": [-1, 0.5, -2], "radius": 0.5, "material": "red"},
            {"type": "mesh", "positions": [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]],
             "triangles": [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]], "material": "glass"},
            {"type": "triangle", "vertices": [[2, 0, -2], [3, 0, -2], [2, 1, -2]], "material": "red"}
        ],
        "render": {"max_depth": 4, "min_contribution": 0.004, "epsilon": 0.0001}
    })
}

fn with(f: impl FnOnce(&mut Value)) -> String {
    let mut v = base();
    f(&mut v);
    serde_json::to_string_pretty(&v).unwrap()
}

fn remove(v: &mut Value, key: &str) {
    v.as_object_mut().unwrap().remove(key);
}

fn errors_of(src: &str) -> Vec<Diagnostic> {
    match load(src) {
        Ok(_) => panic!("scene accepted:\n{src}"),
        Err(r) => {
            assert!(!r.ok);
            assert!(!r.errors.is_empty());
            r.errors
        }
    }
}

#[test]
fn the_base_scene_is_valid_and_clean() {
    let loaded = load(&with(|_| {})).expect("valid");
    assert!(loaded.warnings.is_empty(), "{:?}", loaded.warnings);
    let r = validate(&with(|_| {}));
    assert!(r.ok && r.errors.is_empty());
}

#[test]
fn malformed_scenes_are_rejected_with_path_and_message() {
    let f64_build = cfg!(feature = "f64");
    #[allow(clippy::type_complexity)]
    let cases: Vec<(&str, String, &str)> = vec![
        ("missing camera", with(|v| remove(v, "camera")), "camera: required field is missing"),
        ("missing objects", with(|v| remove(v, "objects")), "objects: required field is missing"),
        (
            "unknown top-level field",
            with(|v| v["lightz"] = json!([])),
            "lightz: unknown field (expected one of: camera, background, ambient, lights, materials, objects, render)",
        ),
        (
            "typo in a material field",
            with(|v| v["materials"]["red"]["difuse"] = json!(0.5)),
            "materials.red.difuse: unknown field (expected one of: emission, ambient, diffuse, specular, transmission, shininess, ior)",
        ),
        (
            "typo in an object field",
            with(|v| {
                let o = v["objects"][3].as_object_mut().unwrap();
                let c = o.remove("center").unwrap();
                o.insert("centre".into(), c);
            }),
            "objects[3].centre: unknown field (expected one of: type, material, center, radius)",
        ),
        ("zero radius", with(|v| v["objects"][3]["radius"] = json!(0)), "objects[3].radius: must be > 0"),
        ("negative radius", with(|v| v["objects"][1]["radius"] = json!(-1)), "objects[1].radius: must be > 0"),
        (
            "string instead of number",
            with(|v| v["objects"][3]["radius"] = json!("1")),
            "objects[3].radius: must be a number, found a string",
        ),
        (
            "1e39 does not fit in f32",
            if f64_build { String::new() } else { with(|v| v["objects"][3]["radius"] = json!(1e39)) },
            "objects[3].radius: must be a finite number (too large)",
        ),
        (
            "huge width",
            with(|v| v["camera"]["width"] = json!(1_000_000_000u64)),
            "camera.width: must be an integer from 1 to 4096, found 1000000000",
        ),
        ("zero width", with(|v| v["camera"]["width"] = json!(0)), "camera.width: must be an integer from 1 to 4096, found 0"),
        (
            "fractional height",
            with(|v| v["camera"]["height"] = json!(10.5)),
            "camera.height: must be an integer, found 10.5",
        ),
        (
            "max_depth 10^9",
            with(|v| v["render"]["max_depth"] = json!(1_000_000_000u64)),
            "render.max_depth: must be an integer from 0 to 64, found 1000000000",
        ),
        (
            "negative min_contribution",
            with(|v| v["render"]["min_contribution"] = json!(-0.1)),
            "render.min_contribution: must be from 0 to 1, found -0.1",
        ),
        (
            "negative epsilon",
            with(|v| v["render"]["epsilon"] = json!(-1)),
            "render.epsilon: must be from 0 to 1e6, found -1",
        ),
        (
            "bad offset string",
            with(|v| v["render"]["offset"] = json!("tiny")),
            "render.offset: must be \"robust\", \"fixed\" or \"none\", found \"tiny\"",
        ),
        (
            "bad terms switch type",
            with(|v| v["render"]["terms"] = json!({"shadows": "no"})),
            "render.terms.shadows: must be true or false, found a string",
        ),
        (
            "unknown terms switch",
            with(|v| v["render"]["terms"] = json!({"shadow": false})),
            "render.terms.shadow: unknown field (expected one of: emission, ambient, diffuse, specular, shadows, reflection, transmission)",
        ),
        (
            "unknown material name",
            with(|v| v["objects"][3]["material"] = json!("glas")),
            "objects[3].material: no material named \"glas\"; did you mean \"glass\"? (defined: floor, glass, red)",
        ),
        (
            "mesh index out of range",
            with(|v| v["objects"][4]["triangles"][1] = json!([0, 1, 9])),
            "objects[4].triangles[1][2]: index 9 is out of range (positions has 4)",
        ),
        (
            "negative mesh index",
            with(|v| v["objects"][4]["triangles"][0] = json!([-1, 1, 2])),
            "objects[4].triangles[0][0]: must be a non-negative integer index",
        ),
        (
            "mesh triangle of two indices",
            with(|v| v["objects"][4]["triangles"][2] = json!([0, 1])),
            "objects[4].triangles[2]: must be [i, j, k]: three indices into positions",
        ),
        (
            "empty mesh positions",
            with(|v| v["objects"][4]["positions"] = json!([])),
            "objects[4].positions: must have from 3 to 4000000 positions, found 0",
        ),
        (
            "empty mesh triangles",
            with(|v| v["objects"][4]["triangles"] = json!([])),
            "objects[4].triangles: must have from 1 to 4000000 triangles, found 0",
        ),
        (
            "mesh of degenerate triangles only",
            with(|v| v["objects"][4]["triangles"] = json!([[0, 1, 1], [2, 2, 2]])),
            "objects[4].triangles: every triangle is degenerate",
        ),
        (
            "degenerate lone triangle",
            with(|v| v["objects"][5]["vertices"] = json!([[0, 0, 0], [1, 1, 1], [2, 2, 2]])),
            "objects[5].vertices: the triangle is degenerate (its vertices are collinear or repeated)",
        ),
        (
            "triangle with four vertices",
            with(|v| v["objects"][5]["vertices"] = json!([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]])),
            "objects[5].vertices: must have 3 vertices, found 4",
        ),
        (
            "box with min >= max",
            with(|v| v["objects"][2]["max"] = json!([-1, -1, 0])),
            "objects[2].max: must be greater than min in every coordinate",
        ),
        (
            "plane zero normal",
            with(|v| v["objects"][0]["normal"] = json!([0, 0, 0])),
            "objects[0].normal: must not be the zero vector",
        ),
        (
            "camera eye == target",
            with(|v| v["camera"]["target"] = json!([0, 1, 6])),
            "camera.target: must differ from camera.eye",
        ),
        (
            "up parallel to view",
            with(|v| v["camera"]["up"] = json!([0, -1, -6])),
            "camera.up: must not be parallel to the view direction (target − eye)",
        ),
        ("zero up", with(|v| v["camera"]["up"] = json!([0, 0, 0])), "camera.up: must not be the zero vector"),
        (
            "fov 0",
            with(|v| v["camera"]["fov_y_deg"] = json!(0)),
            "camera.fov_y_deg: must be from 0.01 to 179 degrees, found 0",
        ),
        (
            "fov 180",
            with(|v| v["camera"]["fov_y_deg"] = json!(180)),
            "camera.fov_y_deg: must be from 0.01 to 179 degrees, found 180",
        ),
        ("wrong vec length", with(|v| v["camera"]["eye"] = json!([0, 1])), "camera.eye: must have 3 numbers, found 2"),
        (
            "vec of strings",
            with(|v| v["lights"][0]["position"] = json!(["a", 1, 2])),
            "lights[0].position[0]: must be a number, found a string",
        ),
        ("camera null", with(|v| v["camera"] = Value::Null), "camera: must be an object, found null"),
        (
            "non-object object",
            with(|v| v["objects"][1] = json!(5)),
            "objects[1]: must be an object with a \"type\"",
        ),
        (
            "unknown object type",
            with(|v| v["objects"][1]["type"] = json!("cube")),
            "objects[1].type: must be one of \"sphere\", \"plane\", \"triangle\", \"mesh\", \"box\"",
        ),
        (
            "object without type",
            with(|v| remove(&mut v["objects"][0], "type")),
            "objects[0].type: required field is missing",
        ),
        ("objects not an array", with(|v| v["objects"] = json!({})), "objects: must be an array of objects"),
        ("lights not an array", with(|v| v["lights"] = json!({"position": [0, 0, 0]})), "lights: must be an array of lights"),
        (
            "light without colour",
            with(|v| remove(&mut v["lights"][0], "color")),
            "lights[0].color: required field is missing",
        ),
        (
            "materials not an object",
            with(|v| v["materials"] = json!([])),
            "materials: must be an object mapping names to materials",
        ),
        (
            "negative colour",
            with(|v| v["materials"]["red"]["diffuse"] = json!([0.5, -0.5, 0.5])),
            "materials.red.diffuse: must not be negative",
        ),
        (
            "colour as a string",
            with(|v| v["background"] = json!("red")),
            "background: must be a number or [r, g, b], found a string",
        ),
        ("colour of two numbers", with(|v| v["ambient"] = json!([0.1, 0.2])), "ambient: must have 3 numbers, found 2"),
        (
            "ior 0",
            with(|v| v["materials"]["glass"]["ior"] = json!(0)),
            "materials.glass.ior: must be from 0.01 to 100, found 0",
        ),
        (
            "negative shininess",
            with(|v| v["materials"]["red"]["shininess"] = json!(-1)),
            "materials.red.shininess: must be from 0 to 100000, found -1",
        ),
        ("not an object at all", "[1, 2, 3]".to_string(), "scene: must be an object, found an array"),
        ("NaN-like text", with(|_| {}).replace("\"radius\": 0.5", "\"radius\": NaN"), "scene: invalid JSON"),
        ("Infinity text", with(|_| {}).replace("\"width\": 8", "\"width\": Infinity"), "scene: invalid JSON"),
        ("empty text", String::new(), "scene: invalid JSON"),
    ];
    assert!(cases.len() >= 25);
    let mut checked = 0;
    for (name, src, want) in &cases {
        if src.is_empty() && *name != "empty text" {
            continue; // not applicable to this build
        }
        let errors = errors_of(src);
        let shown: Vec<String> = errors.iter().map(|d| d.to_string()).collect();
        assert!(
            shown.iter().any(|s| s == want
                || s.starts_with(&format!("{want} (line "))
                || (want.ends_with("invalid JSON") && s.starts_with(want))),
            "{name}: expected an error `{want}`, got {shown:#?}"
        );
        checked += 1;
    }
    assert!(checked >= 25, "{checked} cases checked");
}

#[test]
fn errors_point_at_their_line() {
    let src = with(|v| v["objects"][3]["radius"] = json!(-2));
    let line = src
        .lines()
        .position(|l| l.contains("\"radius\": -2"))
        .unwrap()
        + 1;
    let errors = errors_of(&src);
    let d = errors
        .iter()
        .find(|d| d.path == "objects[3].radius")
        .unwrap();
    assert_eq!(d.message, "must be > 0");
    assert_eq!(d.line, Some(line));
    assert_eq!(
        d.to_string(),
        format!("objects[3].radius: must be > 0 (line {line})")
    );
    // A missing field is placed at its parent.
    let src = with(|v| remove(&mut v["lights"][0], "color"));
    let errors = errors_of(&src);
    let d = errors.iter().find(|d| d.path == "lights[0].color").unwrap();
    let line = src.lines().position(|l| l.contains("\"lights\"")).unwrap() + 2;
    assert_eq!(d.line, Some(line), "{src}");
    // Without a located line, Display is exactly `path: message`.
    assert_eq!(
        Diagnostic::new("objects[3].radius", "must be > 0").to_string(),
        "objects[3].radius: must be > 0"
    );
    assert_eq!(Diagnostic::new("", "x").to_string(), "scene: x");
}

#[test]
fn every_error_is_reported_not_only_the_first() {
    let src = with(|v| {
        v["objects"][1]["radius"] = json!(0);
        v["objects"][3]["radius"] = json!(-1);
        v["materials"]["red"]["ior"] = json!(1000);
        v["render"]["offset"] = json!("x");
        v["lights"][0]["color"] = json!(-1);
    });
    let paths: Vec<String> = errors_of(&src).into_iter().map(|d| d.path).collect();
    for p in [
        "objects[1].radius",
        "objects[3].radius",
        "materials.red.ior",
        "render.offset",
        "lights[0].color",
    ] {
        assert!(paths.iter().any(|x| x == p), "{p} missing from {paths:?}");
    }
}

#[test]
fn a_bad_camera_does_not_hide_object_errors() {
    let src = with(|v| {
        v["objects"][3]["radius"] = json!(-1);
        v["camera"]["fov_y_deg"] = json!(0);
    });
    let paths: Vec<String> = errors_of(&src).into_iter().map(|d| d.path).collect();
    assert!(paths.iter().any(|x| x == "camera.fov_y_deg"), "{paths:?}");
    assert!(paths.iter().any(|x| x == "objects[3].radius"), "{paths:?}");
}

fn warnings_of(src: &str) -> Vec<String> {
    let loaded = load(src).unwrap_or_else(|r| panic!("rejected: {:?}", r.errors));
    let r = validate(src);
    assert!(r.ok);
    assert_eq!(r.warnings.len(), loaded.warnings.len());
    loaded.warnings.iter().map(|d| d.to_string()).collect()
}

fn has(ws: &[String], prefix: &str) -> bool {
    ws.iter().any(|w| w.starts_with(prefix))
}

#[test]
fn warnings_for_thin_surfaces_meshes_and_unused_materials() {
    // An open mesh (the tetrahedron without its last face) with ior 1.5.
    let ws = warnings_of(&with(|v| {
        v["objects"][4]["triangles"] = json!([[0, 2, 1], [0, 1, 3], [0, 3, 2]]);
    }));
    assert!(
        has(&ws, "objects[4]: open mesh (3 boundary edge(s))"),
        "{ws:?}"
    );
    assert!(
        has(&ws, "objects[4]: a thin surface (open mesh) with ior 1.5"),
        "{ws:?}"
    );
    // A flipped triangle.
    let ws = warnings_of(&with(|v| {
        v["objects"][4]["triangles"][3] = json!([1, 3, 2])
    }));
    assert!(has(&ws, "objects[4]: inconsistent winding"), "{ws:?}");
    assert!(
        ws.iter()
            .any(|w| w.starts_with("objects[4]: a thin surface (") && w.contains(") with ior 1.5")),
        "{ws:?}"
    );
    // Every face flipped: closed but inside out.
    let ws = warnings_of(&with(|v| {
        v["objects"][4]["triangles"] = json!([[0, 1, 2], [0, 3, 1], [0, 2, 3], [1, 3, 2]]);
    }));
    assert!(
        has(
            &ws,
            "objects[4]: the triangles are clockwise seen from outside"
        ),
        "{ws:?}"
    );
    // An unused material.
    let ws = warnings_of(&with(|v| v["materials"]["unused"] = json!({"diffuse": 1})));
    assert_eq!(ws.len(), 1, "{ws:?}");
    assert!(
        has(&ws, "materials.unused: not used by any object"),
        "{ws:?}"
    );
    // A plane and a lone triangle with ior ≠ 1.
    let ws = warnings_of(&with(|v| {
        v["objects"][0]["material"] = json!("glass");
        v["objects"][5]["material"] = json!("glass");
    }));
    assert!(
        has(&ws, "objects[0]: a thin surface (plane) with ior 1.5"),
        "{ws:?}"
    );
    assert!(
        has(&ws, "objects[5]: a thin surface (triangle) with ior 1.5"),
        "{ws:?}"
    );
    // A degenerate triangle inside a mesh is skipped with a warning.
    let ws = warnings_of(&with(|v| {
        v["objects"][4]["positions"][3] = json!([0, 0, 1]);
        v["objects"][4]["triangles"] =
            json!([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3], [0, 0, 1]]);
    }));
    assert!(
        has(
            &ws,
            "objects[4].triangles: 1 degenerate triangle(s) (zero area) skipped: 4"
        ),
        "{ws:?}"
    );
    // No objects at all.
    let ws = warnings_of(&with(|v| v["objects"] = json!([])));
    assert!(has(&ws, "objects: the scene has no objects"), "{ws:?}");
    // Glass on thick objects (sphere, box, closed mesh) is fine.
    assert!(warnings_of(&with(|v| v["objects"][2]["material"] = json!("glass"))).is_empty());
}

#[test]
fn truncated_scenes_fail_with_a_line_number_and_never_panic() {
    for src in [with(|_| {}), base().to_string()] {
        let src = src.trim_end();
        let lines = src.lines().count();
        for (i, _) in src.char_indices() {
            let prefix = &src[..i];
            match load(prefix) {
                Ok(_) => panic!("a prefix of {i} bytes was accepted"),
                Err(r) => {
                    let d = &r.errors[0];
                    assert!(d.to_string().starts_with("scene: invalid JSON"), "{d}");
                    let line = d.line.expect("a parse error has a line");
                    assert!(line >= 1 && line <= lines, "line {line} of {lines}");
                    assert!(d.column.is_some());
                }
            }
        }
    }
}

#[test]
fn mutated_scenes_never_panic() {
    // Random single-character edits of the valid scene: each is either rejected with errors or
    // loads, and then renders a tiny image and traces a pixel without panicking.
    let src = with(|_| {});
    let bytes = src.as_bytes();
    let alphabet = b"0123456789-.e,:[]{}\" ntfa";
    let mut rng = Rng::new(7);
    let mut loaded = 0;
    for _ in 0..3000 {
        let mut b = bytes.to_vec();
        for _ in 0..1 + rng.below(3) {
            let k = rng.below(b.len());
            b[k] = alphabet[rng.below(alphabet.len())];
        }
        let Ok(text) = String::from_utf8(b) else {
            continue;
        };
        match Session::new(&text) {
            Err(r) => assert!(!r.errors.is_empty()),
            Ok(mut s) => {
                loaded += 1;
                s.set_camera(r#"{"eye": [0, 1, 6], "target": [0, 0, 0], "up": [0, 1, 0], "fov_y_deg": 45, "width": 4, "height": 3}"#)
                    .unwrap();
                let img = s.render_tile(0, 0, 4, 3);
                assert_eq!(img.len(), 4 * 3 * 4);
                let t = s.trace_pixel(1, 1).unwrap();
                assert_eq!(t.rgb8.unwrap(), pixel(&img, 4, 1, 1));
            }
        }
    }
    assert!(
        loaded > 30,
        "some mutations are still valid scenes ({loaded})"
    );
}

#[test]
fn bad_options_and_pixels_are_errors_too() {
    let mut s = session_str(&with(|_| {}));
    let e = s.set_options("{not json").unwrap_err();
    assert!(
        e[0].to_string().starts_with("options: invalid JSON"),
        "{e:?}"
    );
    let e = s.set_options(r#"{"max_depth": -1}"#).unwrap_err();
    assert_eq!(
        e[0].to_string(),
        "max_depth: must be an integer from 0 to 64, found -1"
    );
    let e = s.set_options(r#"{"terms": {"diffuse": 1}}"#).unwrap_err();
    assert_eq!(
        e[0].to_string(),
        "terms.diffuse: must be true or false, found a number"
    );
    let e = s.set_options(r#"{"maxdepth": 3}"#).unwrap_err();
    assert!(
        e[0].to_string().starts_with("maxdepth: unknown field"),
        "{e:?}"
    );
    let e = s.set_camera(r#"{"eye": [0, 0, 0], "target": [0, 0, 0], "up": [0, 1, 0], "fov_y_deg": 45, "width": 4, "height": 3}"#)
        .unwrap_err();
    assert_eq!(
        e[0].to_string(),
        "camera.target: must differ from camera.eye"
    );
    let e = s.trace_pixel(8, 0).unwrap_err();
    assert_eq!(e.to_string(), "pixel.x: must be below the image width 8");
    let e = s.trace_pixel(0, 6).unwrap_err();
    assert_eq!(e.to_string(), "pixel.y: must be below the image height 6");
    // A failed set_options leaves the previous options in place.
    s.set_options(r#"{"max_depth": 1}"#).unwrap();
    assert!(s.set_options(r#"{"max_depth": 100}"#).is_err());
    assert_eq!(s.options.max_depth, 1);
}
