//! The ray budget (issue 11, item 1): a scene whose rays double at every bounce — a closed mirror
//! room around an object that both reflects and transmits with weight 1 — never prunes by
//! `min_contribution`, so at `max_depth` 64 one pixel would need ~2^64 rays. Each pixel now stops
//! at its budget and keeps the colour it has; its tree says so (`ray_budget`) and stays small
//! enough to draw and to print; `--stats` counts such pixels; `validate` warns about the scene.
//! And the budget changes nothing else: the image, the tree and the counts still agree, pixel for
//! pixel, whatever the tiles or threads.

mod common;

use common::*;
use raytree::render::{render_image, render_tile};
use raytree::tree::Node;
use raytree::Session;
use serde_json::{json, Value};
use std::process::{Command, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

const BIN: &str = env!("CARGO_BIN_EXE_raytree");

/// Six inward mirrors around a sphere with specular 1, transmission 1 and ior 1, at depth 64.
fn mirror_room(w: u32, h: u32, render: Value) -> Value {
    let mirror = |p: [i32; 3], n: [i32; 3]| json!({"type": "plane", "point": p, "normal": n, "material": "mirror"});
    let mut r = json!({"max_depth": 64, "min_contribution": 0.004});
    for (k, v) in render.as_object().unwrap() {
        r[k] = v.clone();
    }
    json!({
        "camera": {"eye": [0, 0, 3], "target": [0, 0, 0], "up": [0, 1, 0], "fov_y_deg": 50,
                   "width": w, "height": h},
        "ambient": 0.1,
        "lights": [{"position": [1, 3, 2], "color": 0.8}],
        "materials": {
            "mirror": {"ambient": 0.05, "diffuse": 0.1, "specular": 1},
            "both": {"specular": 1, "transmission": 1, "ior": 1}
        },
        "objects": [
            mirror([0, -5, 0], [0, 1, 0]), mirror([0, 5, 0], [0, -1, 0]),
            mirror([-5, 0, 0], [1, 0, 0]), mirror([5, 0, 0], [-1, 0, 0]),
            mirror([0, 0, -5], [0, 0, 1]), mirror([0, 0, 5], [0, 0, -1]),
            {"type": "sphere", "center": [0, 0, 0], "radius": 1, "material": "both"}
        ],
        "render": r,
    })
}

/// Runs `f` on another thread and fails if it takes longer than `limit` (the old tracer spent
/// hours on one of these pixels; the thread is left behind when it overruns).
fn within<T: Send + 'static>(
    limit: Duration,
    what: &str,
    f: impl FnOnce() -> T + Send + 'static,
) -> T {
    let (tx, rx) = mpsc::channel();
    std::thread::spawn(move || {
        let _ = tx.send(f());
    });
    rx.recv_timeout(limit)
        .unwrap_or_else(|_| panic!("{what} did not finish within {limit:?}"))
}

fn all_nodes(n: &Value) -> Vec<&Value> {
    let mut out = vec![n];
    for c in n["children"].as_array().unwrap() {
        out.extend(all_nodes(c));
    }
    out
}

/// The one pixel of a 1×1 view looks straight at the sphere: its tree doubles at every bounce.
#[test]
fn a_runaway_pixel_at_depth_64_stops_at_its_budget_in_well_under_a_second() {
    let scene = mirror_room(1, 1, json!({}));
    let (rays, seconds) = within(Duration::from_secs(30), "one pixel", move || {
        let mut s = session(&scene);
        let t0 = Instant::now();
        let _ = render(&mut s);
        (s.last_counts.total(), t0.elapsed().as_secs_f64())
    });
    assert_eq!(rays, 5_000, "the default budget: 5,000 rays of every kind");
    assert!(seconds < 1.0, "{seconds} s for one pixel");
}

#[test]
fn the_budget_is_set_in_render_and_counted() {
    let mut s = session(&mirror_room(4, 3, json!({"max_rays_per_pixel": 500})));
    let _ = render(&mut s);
    let c = s.last_counts;
    assert!(c.total() <= 500 * 12, "{c:?}");
    // Every pixel of this view sees the room or the sphere, and each one spends its budget.
    assert_eq!(c.budget_pixels, 12, "{c:?}");
    assert_eq!(c.total(), 500 * 12);
    // An override changes it, like any render setting.
    s.set_options(r#"{"max_rays_per_pixel": 50}"#).unwrap();
    let _ = render(&mut s);
    assert_eq!(s.last_counts.total(), 50 * 12);
    // Out of range: named by its path.
    let err = s.set_options(r#"{"max_rays_per_pixel": 0}"#).unwrap_err();
    assert_eq!(err[0].path, "max_rays_per_pixel", "{err:?}");
    let bad = mirror_room(4, 3, json!({"max_rays_per_frame": -1}));
    let report = raytree::validate(&bad.to_string());
    assert!(!report.ok);
    assert_eq!(report.errors[0].path, "render.max_rays_per_frame");
}

/// The frame's budget is shared out evenly: no pixel depends on which tile or thread ran first.
#[test]
fn the_frame_budget_is_each_pixels_even_share() {
    let scene = mirror_room(8, 6, json!({"max_rays_per_frame": 48 * 37}));
    let mut s = session(&scene);
    let img = render(&mut s);
    assert_eq!(
        s.last_counts.total(),
        48 * 37,
        "37 rays for each of 48 pixels"
    );
    assert_eq!(s.last_counts.budget_pixels, 48);
    for x in [0, 5, 7] {
        let t = tree(&s, x, 2);
        assert_eq!(t.ray_budget, Some(37));
        assert_eq!(t.rays_cast, Some(37));
        assert_eq!(t.budget_spent, Some(true));
        assert_eq!(Some(pixel(&img, 8, x, 2)), t.rgb8);
    }
    // At least one ray a pixel, whatever the frame's total.
    s.set_options(r#"{"max_rays_per_frame": 1}"#).unwrap();
    let _ = render(&mut s);
    assert_eq!(s.last_counts.total(), 48);
    assert_eq!(s.last_counts.primary, 48);
}

/// The image, the trees and the counts agree for pixels that spend their budget, as for any
/// other: the tree's colour is the pixel, its cast rays are the render's, its `ray_budget` stubs
/// appear exactly where the budget ran out; and tiles, threads or a second look change nothing.
#[test]
fn budget_limited_pixels_keep_every_invariant() {
    let scene = mirror_room(8, 6, json!({"max_rays_per_pixel": 300}));
    let mut s = session(&scene);
    let (w, h) = (s.width(), s.height());
    let img = render(&mut s);
    let counts = s.last_counts;
    let (mut cast, mut spent) = (0u64, 0u64);
    for y in 0..h {
        for x in 0..w {
            let t = tree(&s, x, y);
            assert_eq!(t.rgb8, Some(pixel(&img, w, x, y)), "pixel {x},{y}");
            assert_eq!(t.truncated, None, "300 rays fit in a tree");
            let nodes = t.walk();
            let n_cast = nodes.iter().filter(|n| n.pruned.is_none()).count() as u64;
            assert_eq!(Some(n_cast), t.rays_cast, "pixel {x},{y}");
            let stubs: Vec<&&Node> = nodes
                .iter()
                .filter(|n| n.pruned == Some("ray_budget"))
                .collect();
            assert_eq!(t.budget_spent, Some(!stubs.is_empty()), "pixel {x},{y}");
            if !stubs.is_empty() {
                assert_eq!(t.rays_cast, Some(300), "pixel {x},{y}");
                // A stub is like any pruned node: no hit, no terms, no colour, no children.
                for n in stubs {
                    assert!(n.hit.is_none() && n.terms.is_none() && n.children.is_empty());
                    assert_eq!(n.color, [0.0; 3]);
                    if n.kind == "shadow" {
                        assert_eq!(n.blocked, Some(false));
                    }
                }
                // Once the budget is spent nothing more is cast: in evaluation order (the tree's
                // depth-first order), every node after the first stub is one that was not cast.
                let first = nodes.iter().position(|n| n.pruned == Some("ray_budget"));
                assert!(nodes[first.unwrap()..].iter().all(|n| n.pruned.is_some()));
                spent += 1;
            }
            cast += n_cast;
            // The same tree again.
            let again = tree(&s, x, y);
            assert_eq!(
                serde_json::to_string(&again).unwrap(),
                serde_json::to_string(&t).unwrap()
            );
        }
    }
    assert_eq!(counts.total(), cast);
    assert_eq!(counts.budget_pixels, spent);
    assert!(spent > 0, "{spent} of {} pixels", w * h);
    // Other cuttings of the frame: tiles of 3×2 and 1×1, threads 1 and 3.
    for (tw, th) in [(3, 2), (1, 1)] {
        let mut tiled = vec![0u8; (w * h * 4) as usize];
        let mut total = 0;
        for y0 in (0..h).step_by(th as usize) {
            for x0 in (0..w).step_by(tw as usize) {
                let (cw, ch) = (tw.min(w - x0), th.min(h - y0));
                let mut out = vec![0u8; (cw * ch * 4) as usize];
                let c = render_tile(&s.scene, &s.options, &s.camera, (x0, y0, cw, ch), &mut out);
                total += c.budget_pixels;
                for j in 0..ch {
                    let row = ((y0 + j) * w + x0) as usize * 4;
                    tiled[row..row + (cw * 4) as usize]
                        .copy_from_slice(&out[(j * cw * 4) as usize..((j + 1) * cw * 4) as usize]);
                }
            }
        }
        assert_eq!(tiled, img, "tiles {tw}x{th}");
        assert_eq!(total, spent);
    }
    for threads in [1, 3] {
        let (rgba, c) = render_image(&s.scene, &s.options, &s.camera, threads);
        assert_eq!(rgba, img, "{threads} threads");
        assert_eq!(c, counts);
    }
}

/// The page's tree of the runaway pixel: bounded, and it says what happened.
#[test]
fn the_runaway_pixels_tree_is_bounded_and_says_why() {
    let scene = mirror_room(1, 1, json!({}));
    let (json_len, t) = within(Duration::from_secs(30), "the tree", move || {
        let s = session(&scene);
        let t = s.trace_pixel(0, 0).unwrap();
        (
            serde_json::to_string(&t).unwrap().len(),
            serde_json::to_value(&t).unwrap(),
        )
    });
    let nodes = all_nodes(&t);
    assert!(nodes.len() <= 20_000, "{} nodes", nodes.len());
    assert!(json_len <= 8_000_000, "{json_len} bytes");
    assert_eq!(t["rays_cast"], 5_000);
    assert_eq!(t["ray_budget"], 5_000);
    assert_eq!(t["budget_spent"], true);
    // The whole budget fits: the stubs where it ran out are there to see.
    assert!(
        t.get("truncated").is_none(),
        "5,000 rays fit in the page's tree"
    );
    let stubs = nodes.iter().filter(|n| n["pruned"] == "ray_budget").count();
    assert!(stubs > 0);
    // With a budget beyond what the page can draw, the tree stops at 20,000 nodes or 8 MB of
    // JSON, says it is truncated (on the root, with how many nodes it left out, and on each node
    // that lost children), and its colour is still the pixel's.
    let scene = mirror_room(1, 1, json!({"max_rays_per_pixel": 60_000}));
    let (json, t) = within(Duration::from_secs(30), "the big tree", move || {
        let mut s = session(&scene);
        let img = render(&mut s);
        let (node, json) = s.trace_pixel_json(0, 0).unwrap();
        assert_eq!(json, serde_json::to_string(&node).unwrap());
        let t = serde_json::to_value(node).unwrap();
        assert_eq!(t["rgb8"], json!(pixel(&img, 1, 0, 0)));
        (json, t)
    });
    assert!(
        json.len() <= 8_000_000 && json.len() > 6_000_000,
        "{}",
        json.len()
    );
    let nodes = all_nodes(&t);
    assert!(nodes.len() <= 20_000);
    assert_eq!(t["truncated"], true);
    assert_eq!(t["rays_cast"], 60_000);
    let omitted = t["omitted"].as_u64().unwrap();
    assert!(omitted as usize + nodes.len() > 60_000, "{omitted}");
    assert!(nodes.iter().skip(1).any(|n| n["truncated"] == true));
}

/// The nesting left open at the end of `json` (`None` if it closes more than it opens).
fn balance(json: &str) -> Option<i64> {
    let (mut depth, mut in_str, mut esc) = (0i64, false, false);
    for ch in json.chars() {
        if in_str {
            match (esc, ch) {
                (true, _) => esc = false,
                (false, '\\') => esc = true,
                (false, '"') => in_str = false,
                _ => {}
            }
            continue;
        }
        match ch {
            '"' => in_str = true,
            '{' | '[' => depth += 1,
            '}' | ']' => depth -= 1,
            _ => {}
        }
        if depth < 0 {
            return None;
        }
    }
    Some(depth)
}

/// `raytree tree` prints the runaway pixel's tree quickly and at a bounded size (the old one
/// recorded 200,000 nodes and then tried to print 4 GB); `render --stats` counts the pixels that
/// spent their budget.
#[test]
fn the_cli_prints_a_bounded_tree_and_counts_budget_pixels() {
    let dir = std::env::temp_dir().join(format!("raytree-budget-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let scene = dir.join("room.json");
    std::fs::write(&scene, mirror_room(16, 12, json!({})).to_string()).unwrap();
    let scene = scene.to_str().unwrap().to_string();
    let run = |args: Vec<String>| {
        let child = Command::new(BIN)
            .args(&args)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let pid = child.id();
        let (tx, rx) = mpsc::channel();
        std::thread::spawn(move || {
            let _ = tx.send(child.wait_with_output());
        });
        match rx.recv_timeout(Duration::from_secs(60)) {
            Ok(out) => out.unwrap(),
            Err(_) => {
                let _ = Command::new("kill").arg(pid.to_string()).status();
                panic!("raytree {args:?} did not finish within 60 s");
            }
        }
    };
    let t0 = Instant::now();
    let out = run(vec![
        "tree".into(),
        scene.clone(),
        "--pixel".into(),
        "8,6".into(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(t0.elapsed() < Duration::from_secs(10), "{:?}", t0.elapsed());
    assert!(out.stdout.len() < 40_000_000, "{} bytes", out.stdout.len());
    // Nested 130 deep, past serde_json's recursion limit: checked as text.
    let json = String::from_utf8(out.stdout).unwrap();
    let nodes = json.matches("\"kind\": \"").count();
    assert!(nodes > 1000 && nodes <= 20_000, "{nodes} nodes");
    assert_eq!(balance(&json), Some(0), "complete JSON");
    assert!(json.ends_with("}\n"));
    let text = run(vec![
        "tree".into(),
        scene.clone(),
        "--pixel".into(),
        "8,6".into(),
        "--format".into(),
        "text".into(),
    ]);
    assert!(text.status.success());
    assert_eq!(
        String::from_utf8(text.stdout).unwrap().lines().count(),
        nodes
    );
    let png = dir.join("room.png");
    let out = run(vec![
        "render".into(),
        scene.clone(),
        "-o".into(),
        png.to_str().unwrap().into(),
        "--stats".into(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let line = String::from_utf8(out.stdout).unwrap();
    let stats: Value = serde_json::from_str(line.trim().lines().last().unwrap()).unwrap();
    let b = &stats["ray_budget"];
    assert_eq!(b["per_pixel"], 5_000, "{stats}");
    assert_eq!(b["max_rays_per_pixel"], 5_000);
    assert_eq!(b["max_rays_per_frame"], 4_000_000_000u64);
    // As many as the library counts, and each one's tree says it spent its budget.
    let mut s = session_str(&std::fs::read_to_string(&scene).unwrap());
    let _ = render(&mut s);
    let reached = b["pixels_reached"].as_u64().unwrap();
    assert_eq!(reached, s.last_counts.budget_pixels);
    assert!(reached > 0, "{reached}");
    assert!(stats["rays"]["total"].as_u64().unwrap() <= 192 * 5_000);
    let spent = (0..12)
        .flat_map(|y| (0..16).map(move |x| (x, y)))
        .filter(|&(x, y)| tree(&s, x, y).budget_spent == Some(true))
        .count() as u64;
    assert_eq!(spent, reached);
    let _ = std::fs::remove_dir_all(&dir);
}

/// `validate` warns about the material whose rays double, and about nothing in the lessons.
#[test]
fn validate_warns_when_rays_can_double_at_every_bounce() {
    let report = raytree::validate(&mirror_room(4, 3, json!({})).to_string());
    assert!(report.ok);
    let w: Vec<_> = report
        .warnings
        .iter()
        .filter(|d| d.message.contains("double at every bounce"))
        .collect();
    assert_eq!(w.len(), 1, "{:?}", report.warnings);
    assert_eq!(w[0].path, "materials.both");
    assert!(w[0].message.contains("5000"), "{}", w[0].message);
    assert!(w[0].line.is_some());
    // Weights that decay, a depth the budget covers, or no transmission: no warning.
    let mut decaying = mirror_room(4, 3, json!({}));
    decaying["materials"]["both"] = json!({"specular": 0.5, "transmission": 0.5, "ior": 1});
    for scene in [
        decaying,
        mirror_room(4, 3, json!({"max_depth": 10})),
        mirror_room(4, 3, json!({"terms": {"transmission": false}})),
    ] {
        let render = &scene["render"];
        let r = raytree::validate(&scene.to_string());
        assert!(
            !r.warnings.iter().any(|d| d.message.contains("double")),
            "{render}: {:?}",
            r.warnings
        );
    }
    for (name, src) in lessons() {
        let r = raytree::validate(&src);
        assert!(
            !r.warnings.iter().any(|d| d.message.contains("double")),
            "{name}: {:?}",
            r.warnings
        );
    }
}

/// No lesson pixel comes near the budget: every lesson renders as with an unlimited one.
#[test]
fn no_lesson_reaches_the_budget() {
    for (name, src) in lessons() {
        let mut s: Session = session_str(&src);
        let img = render(&mut s);
        assert_eq!(s.last_counts.budget_pixels, 0, "{name}");
        s.set_options(r#"{"max_rays_per_pixel": 1000000000, "max_rays_per_frame": 1e15}"#)
            .unwrap();
        assert_eq!(render(&mut s), img, "{name}");
    }
}
