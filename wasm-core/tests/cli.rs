//! The `raytree` command line: `render` writes a PNG (and `--stats` one JSON line), `tree` prints a
//! pixel's ray tree, the overrides take effect, and bad scenes or flags exit non-zero with the
//! error on stderr.

mod common;

use common::*;
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_raytree");

fn tmp(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("cli-tests");
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

fn scene_path(name: &str) -> String {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join(name)
        .to_string_lossy()
        .into_owned()
}

fn classroom() -> String {
    scene_path("../lessons/classroom/scene.json")
}

fn everything() -> String {
    scene_path("tests/scenes/everything.json")
}

fn run(args: &[&str]) -> Output {
    Command::new(BIN).args(args).output().expect("raytree runs")
}

fn ok(args: &[&str]) -> Output {
    let out = run(args);
    assert!(
        out.status.success(),
        "raytree {args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

fn fails(args: &[&str]) -> String {
    let out = run(args);
    assert!(!out.status.success(), "raytree {args:?} should fail");
    assert!(out.stdout.is_empty() || !String::from_utf8_lossy(&out.stdout).contains("\"rays\""));
    String::from_utf8(out.stderr).unwrap()
}

/// Decodes a PNG into (width, height, RGBA8).
fn read_png(path: &Path) -> (u32, u32, Vec<u8>) {
    let dec = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    let mut reader = dec.read_info().expect("a valid PNG");
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!(info.bit_depth, png::BitDepth::Eight);
    let rgba = match info.color_type {
        png::ColorType::Rgba => buf[..info.buffer_size()].to_vec(),
        png::ColorType::Rgb => buf[..info.buffer_size()]
            .chunks(3)
            .flat_map(|c| [c[0], c[1], c[2], 255])
            .collect(),
        other => panic!("unexpected colour type {other:?}"),
    };
    (info.width, info.height, rgba)
}

/// JSON equality with numbers compared to 1e-12 (printing and parsing may move the last digit).
fn same_json(a: &Value, b: &Value) -> bool {
    match (a, b) {
        (Value::Number(x), Value::Number(y)) => {
            let (x, y) = (x.as_f64().unwrap(), y.as_f64().unwrap());
            (x - y).abs() <= 1e-12 * (1.0 + x.abs())
        }
        (Value::Array(x), Value::Array(y)) => {
            x.len() == y.len() && x.iter().zip(y).all(|(p, q)| same_json(p, q))
        }
        (Value::Object(x), Value::Object(y)) => {
            x.len() == y.len()
                && x.iter()
                    .all(|(k, p)| y.get(k).is_some_and(|q| same_json(p, q)))
        }
        _ => a == b,
    }
}

fn stats_of(out: &Output) -> Value {
    let text = String::from_utf8(out.stdout.clone()).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 1, "one JSON line: {text:?}");
    serde_json::from_str(lines[0]).expect("stats are JSON")
}

#[test]
fn render_writes_the_png_the_library_renders() {
    let png = tmp("everything.png");
    let _ = std::fs::remove_file(&png);
    let out = ok(&["render", &everything(), "-o", png.to_str().unwrap()]);
    assert!(out.stdout.is_empty(), "no output without --stats");
    let (w, h, rgba) = read_png(&png);
    assert_eq!((w, h), (40, 30), "the scene's own size");
    let src = std::fs::read_to_string(everything()).unwrap();
    let mut s = session_str(&src);
    assert_eq!(
        rgba,
        render(&mut s),
        "the CLI and the library agree pixel for pixel"
    );
}

#[test]
fn stats_print_one_json_line_with_the_ray_counts() {
    let png = tmp("stats.png");
    let out = ok(&[
        "render",
        &classroom(),
        "-o",
        png.to_str().unwrap(),
        "--width",
        "30",
        "--height",
        "20",
        "--stats",
    ]);
    let st = stats_of(&out);
    assert_eq!(st["width"], 30);
    assert_eq!(st["height"], 20);
    let rays = &st["rays"];
    for k in ["primary", "reflected", "transmitted", "shadow"] {
        assert!(rays[k].is_u64(), "rays.{k} in {st}");
    }
    assert_eq!(rays["primary"], 600);
    assert!(st["seconds"].as_f64().unwrap() >= 0.0);
    assert!(st["mrays_per_s"].as_f64().unwrap() >= 0.0);
    // The counts are the library's for the same image.
    let src = resized(&std::fs::read_to_string(classroom()).unwrap(), 30, 20);
    let mut s = session_str(&src);
    let _ = render(&mut s);
    let c = s.last_counts;
    assert_eq!(rays["reflected"], c.reflected);
    assert_eq!(rays["transmitted"], c.transmitted);
    assert_eq!(rays["shadow"], c.shadow);
    assert!(c.reflected > 0 && c.transmitted > 0 && c.shadow > 0);
    let (w, h, _) = read_png(&png);
    assert_eq!((w, h), (30, 20));
}

#[test]
fn width_and_height_overrides_size_the_png() {
    let png = tmp("size.png");
    ok(&[
        "render",
        &classroom(),
        "-o",
        png.to_str().unwrap(),
        "--width",
        "33",
        "--height",
        "21",
    ]);
    assert_eq!(read_png(&png).0, 33);
    assert_eq!(read_png(&png).1, 21);
    ok(&[
        "render",
        &classroom(),
        "-o",
        png.to_str().unwrap(),
        "--width",
        "7",
    ]);
    let (w, h, _) = read_png(&png);
    assert_eq!((w, h), (7, 512), "only the width changes");
}

fn counts_with(extra: &[&str]) -> Value {
    let png = tmp("counts.png");
    let mut args = vec![
        "render",
        "",
        "-o",
        png.to_str().unwrap(),
        "--width",
        "24",
        "--height",
        "24",
        "--stats",
    ];
    let scene = classroom();
    args[1] = &scene;
    args.extend_from_slice(extra);
    stats_of(&ok(&args))["rays"].clone()
}

#[test]
fn max_depth_and_min_contribution_overrides_take_effect() {
    let base = counts_with(&[]);
    assert!(base["reflected"].as_u64().unwrap() > 0);
    assert!(base["transmitted"].as_u64().unwrap() > 0);
    let d0 = counts_with(&["--max-depth", "0"]);
    assert_eq!(d0["reflected"], 0);
    assert_eq!(d0["transmitted"], 0);
    assert_eq!(d0["primary"], base["primary"]);
    let d1 = counts_with(&["--max-depth", "1"]);
    assert!(d1["reflected"].as_u64() < base["reflected"].as_u64());
    assert!(d1["reflected"].as_u64().unwrap() > 0);
    // The mirror's 0.85 and the glass's 0.88 are below 0.9: no secondary ray is worth casting.
    let m = counts_with(&["--min-contribution", "0.9"]);
    assert_eq!(m["reflected"], 0);
    assert_eq!(m["transmitted"], 0);
    let m = counts_with(&["--min-contribution", "0.86"]);
    assert_eq!(m["reflected"], 0);
    assert!(m["transmitted"].as_u64().unwrap() > 0, "0.88 ≥ 0.86");
}

fn tree_of(extra: &[&str]) -> Value {
    let scene = classroom();
    let mut args = vec![
        "tree", &scene, "--pixel", "12,14", "--width", "24", "--height", "24",
    ];
    args.extend_from_slice(extra);
    let out = ok(&args);
    serde_json::from_slice(&out.stdout).expect("the tree is JSON")
}

#[test]
fn tree_prints_the_pixels_ray_tree() {
    let t = tree_of(&[]);
    assert_eq!(t["kind"], "primary");
    assert_eq!(t["pixel"], serde_json::json!([12, 14]));
    assert_eq!(t["depth"], 0);
    assert!(t["children"].is_array());
    // Its rgb8 is the rendered pixel.
    let png = tmp("tree.png");
    ok(&[
        "render",
        &classroom(),
        "-o",
        png.to_str().unwrap(),
        "--width",
        "24",
        "--height",
        "24",
    ]);
    let (w, _, rgba) = read_png(&png);
    let rgb8: Vec<u8> = t["rgb8"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_u64().unwrap() as u8)
        .collect();
    assert_eq!(rgb8, pixel(&rgba, w, 12, 14).to_vec());
    // And it is the library's tree.
    let src = resized(&std::fs::read_to_string(classroom()).unwrap(), 24, 24);
    let lib = serde_json::to_value(tree(&session_str(&src), 12, 14)).unwrap();
    assert!(same_json(&t, &lib), "CLI tree {t}\nlibrary tree {lib}");
}

#[test]
fn tree_overrides_take_effect() {
    let t = tree_of(&["--max-depth", "1", "--min-contribution", "0.2"]);
    assert_eq!(t["settings"]["max_depth"], 1);
    assert_close(
        t["settings"]["min_contribution"].as_f64().unwrap(),
        0.2,
        1e-7,
        "min_contribution",
    );
    let t = tree_of(&["--offset", "fixed", "--epsilon", "0.01"]);
    assert_eq!(t["settings"]["offset"], "fixed");
    assert_close(
        t["settings"]["epsilon"].as_f64().unwrap(),
        0.01,
        1e-9,
        "epsilon",
    );
    let mut lengths = Vec::new();
    fn walk(n: &Value, out: &mut Vec<f64>) {
        if let Some(l) = n["offset_length"].as_f64() {
            out.push(l);
        }
        for c in n["children"].as_array().unwrap() {
            walk(c, out);
        }
    }
    walk(&t, &mut lengths);
    assert!(!lengths.is_empty());
    for l in lengths {
        assert_close(l, 0.01, 2e-6, "every offset is epsilon long");
    }
}

#[test]
fn epsilon_override_changes_a_fixed_offset_render() {
    let a = tmp("eps-a.png");
    let b = tmp("eps-b.png");
    let common = ["--width", "32", "--height", "32", "--offset", "fixed"];
    let mut args = vec!["render", "", "-o", ""];
    let scene = classroom();
    args[1] = &scene;
    args[3] = a.to_str().unwrap();
    args.extend_from_slice(&common);
    ok(&[&args[..], &["--epsilon", "0.0001"]].concat());
    args[3] = b.to_str().unwrap();
    ok(&[&args[..], &["--epsilon", "0.5"]].concat());
    let (_, _, pa) = read_png(&a);
    let (_, _, pb) = read_png(&b);
    let differing = pa
        .chunks(4)
        .zip(pb.chunks(4))
        .filter(|(x, y)| x != y)
        .count();
    assert!(
        differing > 10,
        "a half-unit offset shows ({differing} pixels differ)"
    );
}

#[test]
fn a_bad_scene_exits_non_zero_with_the_error_on_stderr() {
    let bad = tmp("bad.json");
    std::fs::write(
        &bad,
        r#"{"camera": {"eye": [0, 0, 5], "target": [0, 0, 0], "up": [0, 1, 0], "fov_y_deg": 40, "width": 4, "height": 4},
  "materials": {"m": {}},
  "objects": [{"type": "sphere", "center": [0, 0, 0], "radius": -1, "material": "m"}]}"#,
    )
    .unwrap();
    let png = tmp("bad.png");
    let err = fails(&["render", bad.to_str().unwrap(), "-o", png.to_str().unwrap()]);
    assert!(
        err.contains("objects[0].radius: must be > 0 (line 3)"),
        "{err}"
    );
    let err = fails(&["tree", bad.to_str().unwrap(), "--pixel", "0,0"]);
    assert!(err.contains("objects[0].radius: must be > 0"), "{err}");
    let err = fails(&["validate", bad.to_str().unwrap()]);
    assert!(err.contains("objects[0].radius: must be > 0"), "{err}");
    // Unparseable JSON and a missing file.
    std::fs::write(&bad, "{\"camera\": ").unwrap();
    let err = fails(&["validate", bad.to_str().unwrap()]);
    assert!(err.contains("invalid JSON"), "{err}");
    let err = fails(&["validate", tmp("no-such-file.json").to_str().unwrap()]);
    assert!(err.contains("no-such-file.json"), "{err}");
}

#[test]
fn bad_flags_exit_non_zero_with_the_error_on_stderr() {
    let scene = classroom();
    let png = tmp("flags.png");
    let png = png.to_str().unwrap();
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (
            vec!["render", &scene, "-o", png, "--bogus"],
            "unknown flag '--bogus'",
        ),
        (
            vec!["render", &scene, "-o", png, "--max-depth", "abc"],
            "--max-depth: 'abc' is not a whole number",
        ),
        (
            vec!["render", &scene, "-o", png, "--max-depth", "100"],
            "max_depth: must be an integer from 0 to 64, found 100",
        ),
        (
            vec!["render", &scene, "-o", png, "--min-contribution", "2"],
            "min_contribution: must be from 0 to 1, found 2",
        ),
        (
            vec!["render", &scene, "-o", png, "--min-contribution", "nan"],
            "--min-contribution: 'nan' is not a finite number",
        ),
        (
            vec!["render", &scene, "-o", png, "--epsilon", "-1"],
            "epsilon: must be from 0 to 1e6, found -1",
        ),
        (
            vec!["render", &scene, "-o", png, "--offset", "tiny"],
            "offset: must be \"robust\", \"fixed\" or \"none\", found \"tiny\"",
        ),
        (
            vec!["render", &scene, "-o", png, "--width", "0"],
            "camera.width: must be an integer from 1 to 4096, found 0",
        ),
        (
            vec!["render", &scene, "-o", png, "--width", "-3"],
            "--width: '-3' is not a whole number",
        ),
        (
            vec!["render", &scene, "-o", png, "--height"],
            "--height needs a value",
        ),
        (vec!["render", &scene], "render needs -o"),
        (vec!["tree", &scene], "tree needs --pixel X,Y"),
        (
            vec!["tree", &scene, "--pixel", "3"],
            "--pixel: '3' is not X,Y",
        ),
        (
            vec!["tree", &scene, "--pixel", "600,0"],
            "--pixel: 600,0 is outside the 512x512 image",
        ),
        (vec!["paint", &scene], "unknown command 'paint'"),
        (vec![], "missing command"),
        (vec!["render", "-o", png], "missing SCENE.json"),
    ];
    for (args, want) in cases {
        let err = fails(&args);
        assert!(
            err.contains(want),
            "raytree {args:?}: expected `{want}` in stderr:\n{err}"
        );
    }
    assert_eq!(
        run(&["render", &scene, "-o", png, "--bogus"]).status.code(),
        Some(2)
    );
}

#[test]
fn warnings_go_to_stderr_and_do_not_fail() {
    let warn = tmp("warn.json");
    std::fs::write(
        &warn,
        r#"{"camera": {"eye": [0, 0, 5], "target": [0, 0, 0], "up": [0, 1, 0], "fov_y_deg": 40, "width": 4, "height": 4},
  "materials": {"glass": {"transmission": 0.9, "ior": 1.5}, "spare": {}},
  "objects": [{"type": "plane", "point": [0, -1, 0], "normal": [0, 1, 0], "material": "glass"}]}"#,
    )
    .unwrap();
    let out = ok(&["validate", warn.to_str().unwrap()]);
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(
        err.contains("warning: objects[0]: a thin surface (plane) with ior 1.5"),
        "{err}"
    );
    assert!(
        err.contains("warning: materials.spare: not used by any object"),
        "{err}"
    );
    assert!(String::from_utf8(out.stdout)
        .unwrap()
        .starts_with("ok: 1 objects, 0 lights"));
}
