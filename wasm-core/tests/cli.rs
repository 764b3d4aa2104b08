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

// ------------------------------------------------------------------ the clap command line

fn stdout_of(out: &Output) -> String {
    String::from_utf8(out.stdout.clone()).unwrap()
}

fn stderr_of(out: &Output) -> String {
    String::from_utf8(out.stderr.clone()).unwrap()
}

#[test]
fn help_lists_every_command_and_its_flags() {
    let out = ok(&["--help"]);
    let help = stdout_of(&out);
    assert!(help.contains("Usage: raytree <COMMAND>"), "{help}");
    for c in [
        "render",
        "tree",
        "validate",
        "export-pov",
        "generate",
        "bench",
    ] {
        assert!(help.contains(&format!("\n  {c} ")), "{c} in\n{help}");
    }
    for s in ["Exit status", "--version", "--help"] {
        assert!(help.contains(s), "{s} in\n{help}");
    }
    assert_eq!(stdout_of(&ok(&["-h"])).lines().next(), help.lines().next());
    let overrides = [
        "--width <W>",
        "--height <H>",
        "--max-depth <N>",
        "--min-contribution <X>",
        "--epsilon <E>",
        "--offset <robust|fixed|none>",
    ];
    let cases: Vec<(&str, Vec<&str>)> = vec![
        (
            "render",
            [
                &[
                    "<SCENE.json>",
                    "-o, --output <OUT.png>",
                    "--threads <N>",
                    "--stats",
                ][..],
                &overrides,
            ]
            .concat(),
        ),
        (
            "tree",
            [
                &[
                    "<SCENE.json>",
                    "--pixel <X,Y>",
                    "--format <FORMAT>",
                    "[default: json]",
                    "text",
                ][..],
                &overrides,
            ]
            .concat(),
        ),
        ("validate", [&["<SCENE.json>"][..], &overrides].concat()),
        (
            "export-pov",
            [
                &["<SCENE.json>", "-o, --output <SCENE.pov>"][..],
                &overrides,
            ]
            .concat(),
        ),
        (
            "generate",
            vec![
                "<KIND>",
                "spheres",
                "icosphere",
                "torus",
                "--size <N>",
                "-o, --output <SCENE.json>",
            ],
        ),
        (
            "bench",
            vec![
                "<SCENE.json>...",
                "--size <MAX_SIDE>",
                "[default: 192]",
                "--runs <N>",
                "[default: 3]",
                "--threads <N>",
                "[default: 1]",
                "--max-depth <N>",
                "[default: 8]",
                "--with-f64 <PATH_TO_F64_RAYTREE>",
                "--reference-png <PNG>",
                "--json",
            ],
        ),
    ];
    for (command, flags) in cases {
        for help_flag in ["--help", "-h"] {
            let help = stdout_of(&ok(&[command, help_flag]));
            assert!(
                help.contains(&format!("Usage: raytree {command} ")),
                "{command} {help_flag}:\n{help}"
            );
            for f in &flags {
                assert!(
                    help.contains(f),
                    "`{f}` in raytree {command} {help_flag}:\n{help}"
                );
            }
        }
        assert_eq!(
            stdout_of(&ok(&["help", command])),
            stdout_of(&ok(&[command, "--help"]))
        );
    }
}

#[test]
fn version_prints_the_crate_version_and_precision() {
    for flag in ["--version", "-V"] {
        let out = ok(&[flag]);
        let v = stdout_of(&out);
        let precision = if cfg!(feature = "f64") { "f64" } else { "f32" };
        assert_eq!(
            v.trim_end(),
            format!("raytree {} ({precision})", env!("CARGO_PKG_VERSION"))
        );
    }
}

#[test]
fn usage_errors_exit_2_with_claps_message() {
    let scene = classroom();
    let png = tmp("usage.png");
    let png = png.to_str().unwrap();
    let out = run(&["render", &scene, "-o", png, "--bogus"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(out.stdout.is_empty());
    let err = stderr_of(&out);
    for want in [
        "error: unexpected argument '--bogus' found",
        "Usage: raytree render ",
        "For more information, try '--help'.",
    ] {
        assert!(err.contains(want), "`{want}` in\n{err}");
    }
    // A near miss gets clap's suggestion.
    let err = stderr_of(&run(&["render", &scene, "-o", png, "--stat"]));
    assert!(
        err.contains("a similar argument exists: '--stats'"),
        "{err}"
    );
    // Every subcommand, and every kind of usage error.
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (vec!["paint"], "error: unrecognized subcommand 'paint'"),
        (vec![], "error: 'raytree' requires a subcommand"),
        (
            vec!["--bogus"],
            "error: unexpected argument '--bogus' found",
        ),
        (
            vec!["tree", &scene, "--pixel", "1,1", "--format", "xml"],
            "error: invalid value 'xml' for '--format <FORMAT>'",
        ),
        (
            vec!["tree", &scene, "--pixel", "1,x"],
            "error: --pixel: bad Y in '1,x'",
        ),
        (
            vec!["render", &scene, "-o", png, "--threads", "0"],
            "error: --threads: must be from 1 to 256",
        ),
        (vec!["validate"], "<SCENE.json>"),
        (
            vec!["validate", &scene, "--stats"],
            "error: unexpected argument '--stats' found",
        ),
        (vec!["export-pov", &scene], "--output <SCENE.pov>"),
        (
            vec!["generate", "cube", "-o", png],
            "error: invalid value 'cube' for '<KIND>'",
        ),
        (
            vec!["generate", "torus", "-o", png, "--size", "x"],
            "error: --size: 'x' is not a whole number",
        ),
        (vec!["bench"], "bench needs at least one SCENE.json"),
        (
            vec!["bench", &scene, "--runs", "0"],
            "error: --runs: '0' must be a whole number from 1 to 100",
        ),
        (
            vec!["bench", &scene, "--frobnicate"],
            "error: unexpected argument '--frobnicate' found",
        ),
        (vec!["bench", &scene, "--size"], "--size needs a value"),
    ];
    for (args, want) in cases {
        let out = run(&args);
        let err = stderr_of(&out);
        assert_eq!(out.status.code(), Some(2), "raytree {args:?}:\n{err}");
        assert!(err.contains(want), "raytree {args:?}: `{want}` in\n{err}");
        assert!(err.contains("try '--help'"), "raytree {args:?}:\n{err}");
    }
}

#[test]
fn a_bad_scene_and_other_runtime_failures_exit_1() {
    let bad = tmp("bad-exit.json");
    std::fs::write(
        &bad,
        r#"{"camera": {"eye": [0, 0, 5], "target": [0, 0, 0], "up": [0, 1, 0], "fov_y_deg": 40, "width": 4, "height": 4},
  "materials": {"m": {}},
  "objects": [{"type": "sphere", "center": [0, 0, 0], "radius": -1, "material": "m"}]}"#,
    )
    .unwrap();
    let bad = bad.to_str().unwrap();
    let png = tmp("bad-exit.png");
    let png = png.to_str().unwrap();
    let scene = classroom();
    let missing = tmp("no-such-scene.json");
    let missing = missing.to_str().unwrap();
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (vec!["render", bad, "-o", png], "invalid scene"),
        (
            vec!["tree", bad, "--pixel", "0,0", "--format", "text"],
            "invalid scene",
        ),
        (vec!["validate", bad], "objects[0].radius: must be > 0"),
        (vec!["export-pov", bad, "-o", png], "invalid scene"),
        (vec!["validate", missing], "no-such-scene.json"),
        (vec!["bench", missing], "no-such-scene.json"),
        (
            vec!["validate", &scene, "--max-depth", "65"],
            "max_depth: must be an integer from 0 to 64, found 65",
        ),
        (
            vec!["tree", &scene, "--pixel", "0,512"],
            "--pixel: 0,512 is outside the 512x512 image",
        ),
        (
            vec!["generate", "icosphere", "--size", "9", "-o", png],
            "icosphere: subdivisions must be at most 8",
        ),
    ];
    for (args, want) in cases {
        let out = run(&args);
        let err = stderr_of(&out);
        assert_eq!(out.status.code(), Some(1), "raytree {args:?}:\n{err}");
        assert!(err.starts_with("raytree: "), "raytree {args:?}:\n{err}");
        assert!(err.contains(want), "raytree {args:?}: `{want}` in\n{err}");
        assert!(out.stdout.is_empty(), "raytree {args:?}");
    }
}

/// A lesson's scene path and its chosen pixel (`lesson.json`).
fn lesson(id: &str) -> (String, String, Value) {
    let l: Value = serde_json::from_str(
        &std::fs::read_to_string(scene_path(&format!("../lessons/{id}/lesson.json"))).unwrap(),
    )
    .unwrap();
    let px = format!("{},{}", l["pixel"][0], l["pixel"][1]);
    (scene_path(&format!("../lessons/{id}/scene.json")), px, l)
}

/// The tree's nodes in depth-first order with their level in the tree (root 0).
fn levels(n: &Value, level: usize, out: &mut Vec<(usize, Value)>) {
    out.push((level, n.clone()));
    for c in n["children"].as_array().unwrap() {
        levels(c, level + 1, out);
    }
}

/// The `--format text` listing and the JSON tree of the same pixel.
fn text_and_json(id: &str) -> (String, Vec<(usize, Value)>) {
    let (scene, px, _) = lesson(id);
    let text = stdout_of(&ok(&["tree", &scene, "--pixel", &px, "--format", "text"]));
    let json: Value =
        serde_json::from_slice(&ok(&["tree", &scene, "--pixel", &px]).stdout).unwrap();
    let mut nodes = Vec::new();
    levels(&json, 0, &mut nodes);
    (text, nodes)
}

#[test]
fn tree_format_text_lists_one_line_per_node_indented_by_the_tree() {
    let (scene, px, l) = lesson("classroom");
    let (text, nodes) = text_and_json("classroom");
    let lines: Vec<&str> = text.lines().collect();
    assert!(text.ends_with('\n'));
    assert_eq!(lines.len(), nodes.len(), "one line per node:\n{text}");
    assert!(nodes.len() > 10, "the classroom pixel has a deep tree");
    // The root: primary, the lesson's object, the pixel, its rgb8 and the settings.
    let root = &nodes[0].1;
    let hit_object = l["expect"]["hit_object"].as_u64().unwrap();
    assert!(
        lines[0].starts_with(&format!(
            "primary depth 0: hit #{hit_object} sphere \"glass\", t "
        )),
        "{}",
        lines[0]
    );
    let rgb8: Vec<String> = root["rgb8"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c.to_string())
        .collect();
    for want in [
        "entering".to_string(),
        "n 1 → 1.5".to_string(),
        format!("pixel {px} → rgb8 ({})", rgb8.join(", ")),
        "max_depth 5, min_contribution 0.004, epsilon 0.0001, offset robust".to_string(),
        "weight (1, 1, 1)".to_string(),
    ] {
        assert!(lines[0].contains(&want), "`{want}` in {}", lines[0]);
    }
    // Every line: the guides of its level, then its kind and depth, in the JSON's order.
    for (line, (level, n)) in lines.iter().zip(&nodes) {
        let head = format!("{} depth {}: ", n["kind"].as_str().unwrap(), n["depth"]);
        let guide: String = line.chars().take_while(|c| "│├└─ ".contains(*c)).collect();
        assert_eq!(guide.chars().count(), 3 * level, "{line}");
        assert!(line[guide.len()..].starts_with(&head), "`{head}` at {line}");
        if *level > 0 {
            assert!(guide.ends_with("├─ ") || guide.ends_with("└─ "), "{line}");
        }
        if n["kind"] != "shadow" && n["pruned"].is_null() {
            assert!(line.contains("colour ("), "{line}");
        }
        if let Some(reason) = n["pruned"].as_str() {
            assert!(
                line.contains(&format!("pruned: {}", reason.replace('_', " "))),
                "{line}"
            );
        }
        let hit = &n["hit"];
        if n["kind"] == "shadow" {
            let light = format!("light {}, ", n["light"]);
            assert!(line.contains(&light), "{line}");
            if n["blocked"] == true {
                assert!(
                    line.contains(&format!("blocked by #{} ", hit["object"])),
                    "{line}"
                );
            } else if n["pruned"].is_null() {
                assert!(line.contains("visible"), "{line}");
            }
        } else if hit.is_object() {
            let entering = if hit["entering"] == true {
                "entering"
            } else {
                "leaving"
            };
            assert!(
                line.contains(&format!(
                    "hit #{} {}",
                    hit["object"],
                    hit["object_type"].as_str().unwrap()
                )),
                "{line}"
            );
            assert!(line.contains(&format!("{}, t ", hit["material"])), "{line}");
            assert!(line.contains(entering), "{line}");
        } else if n["pruned"].is_null() {
            assert!(line.contains("miss (background)"), "{line}");
        }
    }
    // The last child of every node is drawn with └─, and the listing ends on one.
    assert!(lines
        .last()
        .unwrap()
        .trim_start_matches(['│', ' '])
        .starts_with("└─ "));
    // Both ways through the glass, with Snell's angles swapped.
    assert!(text.contains("leaving, n 1.5 → 1, θ "), "{text}");
    // The default format is still the JSON, byte for byte.
    let default = ok(&["tree", &scene, "--pixel", &px]).stdout;
    let json = ok(&["tree", &scene, "--pixel", &px, "--format", "json"]).stdout;
    assert_eq!(default, json);
}

#[test]
fn tree_format_text_shows_tir_self_hits_and_pruning() {
    let (text, nodes) = text_and_json("total-internal-reflection");
    assert_eq!(text.lines().count(), nodes.len());
    assert!(text.contains("pruned: total internal reflection"), "{text}");
    assert!(text.contains("→ TIR"), "{text}");
    let (text, nodes) = text_and_json("epsilon");
    assert_eq!(text.lines().count(), nodes.len());
    assert!(text.contains("offset fixed"), "{text}");
    assert!(text.contains("self-intersection"), "{text}");
    let (text, _) = text_and_json("stopping");
    assert!(text.contains("pruned: min contribution"), "{text}");
    // Numbers are printed to 4 significant digits.
    let (text, _) = text_and_json("classroom");
    for token in text.split([' ', '(', ')', ',']) {
        if let Ok(x) = token.parse::<f64>() {
            let digits = token
                .split('e')
                .next()
                .unwrap()
                .chars()
                .filter(char::is_ascii_digit)
                .collect::<String>();
            let significant = digits.trim_start_matches('0');
            assert!(significant.len() <= 4 || x.fract() == 0.0, "{token}");
        }
    }
}

// ------------------------------------------------------- line numbers with the size flags

/// A scene whose errors sit on known lines: the radius on line 5, a material name on line 6.
fn lined_scene(name: &str) -> String {
    let path = tmp(name);
    std::fs::write(
        &path,
        r#"{
  "camera": {"eye": [0, 0, 5], "target": [0, 0, 0], "up": [0, 1, 0], "fov_y_deg": 40, "width": 4, "height": 4},
  "materials": {"glass": {}},
  "objects": [
    {"type": "sphere", "center": [0, 0, 0], "radius": -1,
     "material": "glas"}
  ]
}"#,
    )
    .unwrap();
    path.to_string_lossy().into_owned()
}

/// With `--width`/`--height` the CLI re-serialised the scene to one line, so every error said
/// "line 1": the flags now go into the parsed scene, and every command keeps the file's lines.
#[test]
fn size_flags_keep_the_files_line_numbers() {
    let bad = lined_scene("lined.json");
    let png = tmp("lined.png");
    let png = png.to_str().unwrap();
    let want = [
        "objects[0].radius: must be > 0 (line 5)",
        "objects[0].material: no material named \"glas\"; did you mean \"glass\"? (defined: glass) (line 6)",
    ];
    for flags in [
        vec![],
        vec!["--width", "8"],
        vec!["--height", "3"],
        vec!["--width", "8", "--height", "3"],
    ] {
        for cmd in [
            vec!["validate", bad.as_str()],
            vec!["render", bad.as_str(), "-o", png],
            vec!["tree", bad.as_str(), "--pixel", "0,0"],
            vec!["export-pov", bad.as_str(), "-o", png],
        ] {
            let args: Vec<&str> = cmd.iter().chain(&flags).copied().collect();
            let err = fails(&args);
            for w in want {
                assert!(err.contains(w), "raytree {args:?}: `{w}` in\n{err}");
            }
        }
    }
}

/// Syntax errors came in serde's own format with the size flags (`invalid JSON: … at line 2
/// column 13`) and in the scene's without them: one format now, the same with or without.
#[test]
fn syntax_errors_have_one_format_with_or_without_size_flags() {
    let bad = tmp("syntax.json");
    std::fs::write(&bad, "{\n  \"camera\": ,\n  \"objects\": []\n}").unwrap();
    let bad = bad.to_str().unwrap();
    let plain = fails(&["validate", bad]);
    assert!(
        plain.contains("invalid scene:\n  scene: invalid JSON: expected value (line 2)"),
        "{plain}"
    );
    for flags in [["--width", "8"], ["--height", "8"]] {
        let err = fails(&["validate", bad, flags[0], flags[1]]);
        assert_eq!(err, plain, "with {flags:?}");
    }
}

/// A size flag out of range is reported as the flag's, without the line of the file's value.
#[test]
fn a_bad_size_flag_is_named_as_the_flag() {
    let scene = classroom();
    let err = fails(&["validate", &scene, "--width", "5000"]);
    assert!(
        err.contains(
            "camera.width: must be an integer from 1 to 4096, found 5000 (given by --width)\n"
        ),
        "{err}"
    );
    let err = fails(&["validate", &scene, "--height", "0"]);
    assert!(
        err.contains(
            "camera.height: must be an integer from 1 to 4096, found 0 (given by --height)\n"
        ),
        "{err}"
    );
}

/// `export-rays` writes every pixel's primary ray and the tracer's own closest hit for it (the
/// same hit the pixel's tree shows), then one mirror bounce per hit; a non-triangle scene is
/// refused with the object named.
#[test]
fn export_rays_writes_the_rays_and_the_trees_own_hits() {
    let scene = tmp("export-rays-box.json");
    std::fs::write(
        &scene,
        r#"{"camera": {"eye": [0.3, 0.4, 4], "target": [0, 0, 0], "up": [0, 1, 0], "fov_y_deg": 50, "width": 12, "height": 9},
            "lights": [{"position": [2, 3, 4], "color": 1}],
            "materials": {"m": {"diffuse": 0.5, "specular": 0.5}},
            "objects": [{"type": "box", "min": [-1, -1, -1], "max": [1, 1, 1], "material": "m"}]}"#,
    )
    .unwrap();
    let scene = scene.to_string_lossy().into_owned();
    let out = tmp("export-rays-box.bin");
    let o = ok(&[
        "export-rays",
        &scene,
        "-o",
        out.to_str().unwrap(),
        "--bounce",
        "--rounds",
        "1",
    ]);
    let report: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(report["triangles"], 12, "{report}");
    let b = std::fs::read(&out).unwrap();
    assert_eq!(&b[..8], b"RTRAYS1\0");
    let u = |at: usize| u32::from_le_bytes(b[at..at + 4].try_into().unwrap());
    let f = |at: usize| f32::from_le_bytes(b[at..at + 4].try_into().unwrap());
    let (ntri, w, h, sets) = (u(8), u(12), u(16), u(20));
    assert_eq!((ntri, w, h, sets), (12, 12, 9, 2));
    let rays_at = 24 + 36 * ntri as usize;
    let n = u(rays_at) as usize;
    assert_eq!(n, 12 * 9);
    let hits_at = rays_at + 4 + 28 * n;
    let mut hit_count = 0;
    for (x, y) in [(6, 4), (0, 0), (3, 7), (11, 8)] {
        let i = y * 12 + x;
        let tri = u(hits_at + 8 * i);
        let t = f(hits_at + 8 * i + 4);
        let tree: Value =
            serde_json::from_slice(&ok(&["tree", &scene, "--pixel", &format!("{x},{y}")]).stdout)
                .unwrap();
        match tree["hit"].as_object() {
            Some(hit) => {
                assert_eq!(hit["triangle"].as_u64(), Some(tri as u64), "pixel {x},{y}");
                let tt = hit["t"].as_f64().unwrap() as f32;
                assert!((tt - t).abs() <= 1e-5 * tt, "pixel {x},{y}: {tt} vs {t}");
                hit_count += 1;
            }
            None => assert_eq!(tri, u32::MAX, "pixel {x},{y} misses"),
        }
    }
    assert!(hit_count >= 1);
    // The bounce set: one ray per primary hit.
    let primary_hits = (0..n).filter(|&i| u(hits_at + 8 * i) != u32::MAX).count();
    assert_eq!(u(hits_at + 8 * n) as usize, primary_hits);
    assert_eq!(
        report["primary"]["hits"].as_u64(),
        Some(primary_hits as u64)
    );

    let err = fails(&["export-rays", &classroom(), "-o", out.to_str().unwrap()]);
    assert!(
        err.contains("triangles only") && err.contains("objects["),
        "{err}"
    );
}
