//! Per-pixel statistics (`pixel_stats.rs`, the CLI's `--aov` / `--aov-json`): every figure equals
//! the count over that pixel's ray tree, on every lesson scene and on settings that make each
//! figure non-zero; the statistics render's pixels and rays equal the plain render's; the JSON's
//! totals equal `--stats`.

mod common;

use common::*;
use raytree::pixel_stats::{stop_names, PixelStats, STATS_WORDS};
use raytree::tree::Node;
use raytree::Session;
use serde_json::Value;
use std::collections::BTreeSet;
use std::path::PathBuf;
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_raytree");

/// The statistics a pixel's tree shows, counted from the tree JSON's nodes.
fn from_tree(root: &Node) -> (PixelStats, BTreeSet<&'static str>) {
    let mut s = PixelStats::default();
    let mut reasons = BTreeSet::new();
    for n in root.walk() {
        s.nodes += 1;
        if let Some(r) = n.pruned {
            reasons.insert(r);
            continue;
        }
        s.depth = s.depth.max(n.depth);
        match n.kind {
            "primary" => s.primary += 1,
            "reflected" => s.reflected += 1,
            "transmitted" => s.transmitted += 1,
            _ => s.shadow += 1,
        }
        if n.kind == "shadow" && n.blocked == Some(true) {
            s.shadow_blocked += 1;
        }
        if n.hit.as_ref().is_some_and(|h| h.self_hit) {
            s.self_hits += 1;
        }
    }
    (s, reasons)
}

fn stats_of(session: &mut Session) -> Vec<PixelStats> {
    let (w, h) = (session.width(), session.height());
    let words = session.stats_tile(0, 0, w, h);
    assert_eq!(words.len(), (w * h) as usize * (STATS_WORDS + 1));
    words
        .chunks(STATS_WORDS + 1)
        .map(|c| PixelStats {
            primary: c[0],
            reflected: c[1],
            transmitted: c[2],
            shadow: c[3],
            depth: c[4],
            nodes: c[5],
            stop: c[6],
            shadow_blocked: c[7],
            self_hits: c[8],
        })
        .collect()
}

/// Every lesson scene, its extra scenes (`scene-<name>.json`) and the test scenes.
fn scenes() -> Vec<(String, String)> {
    let mut out = lessons();
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    for dir in [root.join("../lessons"), root.join("tests/scenes")] {
        for e in std::fs::read_dir(&dir).unwrap() {
            let p = e.unwrap().path();
            let files: Vec<PathBuf> = if p.is_dir() {
                std::fs::read_dir(&p)
                    .unwrap()
                    .map(|f| f.unwrap().path())
                    .filter(|f| {
                        let n = f.file_name().unwrap().to_string_lossy();
                        n.starts_with("scene-") && n.ends_with(".json")
                    })
                    .collect()
            } else if dir.ends_with("tests/scenes") {
                vec![p.clone()]
            } else {
                Vec::new()
            };
            for f in files {
                if f.extension().is_some_and(|x| x == "json") {
                    let text = std::fs::read_to_string(&f).unwrap();
                    out.push((f.display().to_string(), text));
                }
            }
        }
    }
    out
}

/// Checks `samples` pixels (a grid plus seeded random ones) of the scene at its size (capped at
/// 160×120 so the test stays quick) with `options` against their trees. Returns the sum of
/// the figures seen, so a caller can check that the case exercised them.
fn check_scene(id: &str, src: &str, options: &str, rng: &mut Rng) -> PixelStats {
    let v: Value = serde_json::from_str(src).unwrap();
    let w0 = v["camera"]["width"].as_u64().unwrap_or(400) as u32;
    let h0 = v["camera"]["height"].as_u64().unwrap_or(300) as u32;
    let (w, h) = (w0.min(160), h0.min(120));
    let mut s = session_str(&resized(src, w, h));
    s.set_options(options).expect("options valid");
    let stats = stats_of(&mut s);
    let stats_counts = s.last_counts;
    let packed: Vec<u8> = {
        let words = s.stats_tile(0, 0, w, h);
        words
            .chunks(STATS_WORDS + 1)
            .flat_map(|c| c[STATS_WORDS].to_le_bytes())
            .collect()
    };
    // The same pixels and rays as the plain render.
    let rgba = render(&mut s);
    assert_eq!(s.last_counts, stats_counts, "{id} {options}: rays differ");
    assert!(
        packed == rgba,
        "{id} {options}: the statistics render's pixels differ"
    );
    let mut pixels: Vec<(u32, u32)> = Vec::new();
    for j in 0..6 {
        for i in 0..8 {
            pixels.push(((i * w) / 8 + w / 16, (j * h) / 6 + h / 12));
        }
    }
    for _ in 0..24 {
        pixels.push((rng.below(w as usize) as u32, rng.below(h as usize) as u32));
    }
    let mut sum = PixelStats::default();
    for (x, y) in pixels {
        let tree = tree(&s, x, y);
        assert!(tree.truncated.is_none(), "{id}: pixel {x},{y} truncated");
        let (want, reasons) = from_tree(&tree);
        let got = stats[(y * w + x) as usize];
        let what = format!("{id} {options} pixel {x},{y}");
        assert_eq!(got.rays() as u64, tree.rays_cast.unwrap(), "{what}: rays");
        assert_eq!(
            (got.primary, got.reflected, got.transmitted, got.shadow),
            (want.primary, want.reflected, want.transmitted, want.shadow),
            "{what}: rays by kind"
        );
        assert_eq!(got.depth, want.depth, "{what}: depth");
        assert_eq!(got.nodes, want.nodes, "{what}: nodes");
        let got_reasons: BTreeSet<&str> = stop_names(got.stop).into_iter().collect();
        assert_eq!(got_reasons, reasons, "{what}: stop reasons");
        assert_eq!(got.shadow_blocked, want.shadow_blocked, "{what}: blocked");
        assert_eq!(got.self_hits, want.self_hits, "{what}: self-hits");
        assert_eq!(pixel(&rgba, w, x, y), tree.rgb8.unwrap(), "{what}: colour");
        sum.depth += got.depth;
        sum.shadow_blocked += got.shadow_blocked;
        sum.self_hits += got.self_hits;
        sum.stop |= got.stop;
        sum.transmitted += got.transmitted;
    }
    sum
}

#[test]
fn per_pixel_statistics_equal_the_pixels_trees_on_every_scene() {
    let mut rng = Rng::new(14);
    let mut seen = PixelStats::default();
    for (id, src) in scenes() {
        let s = check_scene(&id, &src, "{}", &mut rng);
        seen.depth += s.depth;
        seen.shadow_blocked += s.shadow_blocked;
        seen.stop |= s.stop;
        seen.transmitted += s.transmitted;
    }
    // The scenes exercise the figures (a test that cannot fail would prove nothing).
    assert!(seen.depth > 0 && seen.shadow_blocked > 0 && seen.transmitted > 0);
    assert_ne!(seen.stop, 0);
}

#[test]
fn statistics_follow_the_settings_that_change_them() {
    let mut rng = Rng::new(15);
    let lessons: Vec<(String, String)> = lessons();
    let get = |id: &str| lessons.iter().find(|(i, _)| i == id).unwrap().1.clone();
    // A fixed epsilon far too small: self-intersections.
    let s = check_scene(
        "epsilon",
        &get("epsilon"),
        r#"{"offset":"fixed","epsilon":1e-9}"#,
        &mut rng,
    );
    assert!(s.self_hits > 0, "the fixed epsilon case shows no self-hits");
    // A ray budget of 3 rays a pixel: ray_budget stubs.
    let s = check_scene(
        "reflection",
        &get("reflection"),
        r#"{"max_rays_per_pixel":3}"#,
        &mut rng,
    );
    assert!(stop_names(s.stop).contains(&"ray_budget"));
    // The depth cutoff at 1.
    let s = check_scene(
        "reflection",
        &get("reflection"),
        r#"{"max_depth":1}"#,
        &mut rng,
    );
    assert!(stop_names(s.stop).contains(&"max_depth"));
    // Transmission switched off: no transmitted rays, no TIR.
    let s = check_scene(
        "total-internal-reflection",
        &get("total-internal-reflection"),
        r#"{"terms":{"transmission":false}}"#,
        &mut rng,
    );
    assert_eq!(s.transmitted, 0);
    assert!(!stop_names(s.stop).contains(&"total_internal_reflection"));
}

fn lesson_path(id: &str) -> String {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join(format!("../lessons/{id}/scene.json"))
        .to_string_lossy()
        .into_owned()
}

fn tmp(name: &str) -> String {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("aov-tests");
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name).to_string_lossy().into_owned()
}

fn cli(args: &[&str]) -> String {
    let out = Command::new(BIN).args(args).output().expect("raytree runs");
    assert!(
        out.status.success(),
        "raytree {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

#[test]
fn cli_aov_json_totals_equal_stats_and_pixels_equal_raytree_tree() {
    for id in ["total-internal-reflection", "stopping", "shadows"] {
        let scene = lesson_path(id);
        let json = tmp(&format!("{id}.json"));
        let png = tmp(&format!("{id}.png"));
        let size = ["--width", "80", "--height", "60"];
        let plain: Value = serde_json::from_str(&cli(&[
            &["render", &scene, "-o", &png, "--stats"][..],
            &size,
        ]
        .concat()))
        .unwrap();
        let stats: Value = serde_json::from_str(&cli(&[
            &["render", &scene, "-o", &png, "--stats", "--aov-json", &json][..],
            &size,
        ]
        .concat()))
        .unwrap();
        let report: Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
        for k in ["primary", "reflected", "transmitted", "shadow", "total"] {
            assert_eq!(report["totals"][k], plain["rays"][k], "{id}: totals.{k}");
            assert_eq!(stats["rays"][k], plain["rays"][k], "{id}: --stats {k}");
        }
        assert_eq!(report["width"], 80);
        assert_eq!(report["height"], 60);
        let rays: u64 = report["rays"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_u64().unwrap())
            .sum();
        assert_eq!(
            Some(rays),
            plain["rays"]["total"].as_u64(),
            "{id}: rays sum"
        );
        for (x, y) in [(10u32, 10u32), (40, 30), (70, 50), (25, 45)] {
            let tree: Value = serde_json::from_str(&cli(&[
                &["tree", &scene, "--pixel", &format!("{x},{y}")][..],
                &size,
            ]
            .concat()))
            .unwrap();
            let k = (y * 80 + x) as usize;
            assert_eq!(report["rays"][k], tree["rays_cast"], "{id} {x},{y} rays");
            let mut nodes = 0;
            let mut depth = 0;
            let mut reasons = BTreeSet::new();
            let mut stack = vec![&tree];
            while let Some(n) = stack.pop() {
                nodes += 1;
                match n["pruned"].as_str() {
                    Some(r) => {
                        reasons.insert(r.to_string());
                    }
                    None => depth = depth.max(n["depth"].as_u64().unwrap()),
                }
                stack.extend(n["children"].as_array().unwrap());
            }
            assert_eq!(report["nodes"][k], nodes, "{id} {x},{y} nodes");
            assert_eq!(report["depth"][k], depth, "{id} {x},{y} depth");
            let got: BTreeSet<String> = report["stop"][k]
                .as_array()
                .unwrap()
                .iter()
                .map(|v| v.as_str().unwrap().to_string())
                .collect();
            assert_eq!(got, reasons, "{id} {x},{y} stop");
        }
        // Histograms cover every pixel.
        for (name, h) in report["histogram"].as_object().unwrap() {
            let n: u64 = h["bins"]
                .as_array()
                .unwrap()
                .iter()
                .map(|b| b["count"].as_u64().unwrap())
                .sum();
            assert_eq!(n, 80 * 60, "{id}: histogram {name}");
        }
    }
}

#[test]
fn cli_aov_writes_the_map_instead_of_the_image() {
    let scene = lesson_path("total-internal-reflection");
    let image = tmp("tir-image.png");
    cli(&[
        "render", &scene, "-o", &image, "--width", "40", "--height", "30",
    ]);
    let mut maps = Vec::new();
    for map in ["rays", "depth", "nodes", "stop", "shadow", "selfhit"] {
        let out = tmp(&format!("tir-{map}.png"));
        cli(&[
            "render", &scene, "-o", &out, "--aov", map, "--width", "40", "--height", "30",
        ]);
        let bytes = std::fs::read(&out).unwrap();
        let dec = png::Decoder::new(std::io::Cursor::new(&bytes));
        let reader = dec.read_info().unwrap();
        assert_eq!((reader.info().width, reader.info().height), (40, 30));
        maps.push(bytes);
    }
    let image = std::fs::read(&image).unwrap();
    for m in &maps {
        assert_ne!(m, &image, "a map equals the image");
    }
    let out = Command::new(BIN)
        .args(["render", &scene, "-o", &tmp("x.png"), "--aov", "bogus"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("rays"));
}
