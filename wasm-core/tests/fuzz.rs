//! A seeded, structure-aware fuzzer of the scene format (proptest): scenes of every kind of
//! object, mostly valid, broken on purpose in their structure and their text, plus costly valid
//! scenes (rooms of mirrors at a high `max_depth`). Every input must load or be refused without
//! a panic, within a time and a memory bound, and every error must name a path that exists in
//! the input (text that is not JSON: a line and column), on the line where it is written.
//!
//! `cargo test --release` runs a short fixed budget (`DEFAULT_CASES`); a longer run:
//!
//! ```text
//! FUZZ_CASES=20000 FUZZ_SEED=7 cargo test --release --test fuzz -- --nocapture
//! ```
//!
//! (`npm run fuzz`). The run is reproducible from its seed; a failure is shrunk to a minimal
//! input, which is printed and written to `target/tmp/fuzz-failure.json`.

mod fuzz_common;
mod heap_common;

use fuzz_common::gen::{self, Case};
use fuzz_common::{run_case, Counting, SEED, SERIAL, STATS};
use proptest::test_runner::{Config, RngSeed, TestCaseError, TestError, TestRunner};
use raytree::validate;
use std::sync::atomic::Ordering::Relaxed;
use std::time::Instant;

#[global_allocator]
static ALLOC: Counting = Counting;

/// Inputs tried by a plain `cargo test --release` (a few seconds on two cores).
const DEFAULT_CASES: u32 = 1000;
const DEFAULT_SEED: u64 = 0x5CE4E;

fn env_number<T: std::str::FromStr>(name: &str) -> Option<T> {
    let v = std::env::var(name).ok()?;
    Some(
        v.trim()
            .parse()
            .unwrap_or_else(|_| panic!("{name}={v:?} is not a number")),
    )
}

fn runner(cases: u32, seed: u64) -> TestRunner {
    TestRunner::new(Config {
        cases,
        rng_seed: RngSeed::Fixed(seed),
        // The seed reproduces a run; the minimal failing input is printed and saved below.
        failure_persistence: None,
        max_shrink_iters: 2000,
        max_shrink_time: 120_000,
        ..Config::default()
    })
}

#[test]
fn fuzz_scene_format() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    fuzz_common::setup();
    let cases = env_number("FUZZ_CASES").unwrap_or(DEFAULT_CASES);
    let seed = env_number("FUZZ_SEED").unwrap_or(DEFAULT_SEED);
    SEED.store(seed, Relaxed);
    *STATS.lock().unwrap() = None;
    let t0 = Instant::now();
    let result = runner(cases, seed).run(&gen::case(), |case: Case| {
        run_case(&case.input()).map_err(TestCaseError::fail)
    });
    let elapsed = t0.elapsed();
    let stats = STATS.lock().unwrap().take().unwrap_or_default();
    println!(
        "fuzz: seed {seed}, {} inputs in {elapsed:.1?} ({} MiB of text, longest {} KiB): {} not JSON, {} refused, {} loaded and rendered",
        stats.cases,
        stats.bytes >> 20,
        stats.longest_input >> 10,
        stats.syntax,
        stats.refused,
        stats.accepted
    );
    println!(
        "fuzz: every scene rendered at its own max_depth; ray budget lowered by RENDER_WORK_CAP for {} scenes; most rays for one pixel {}",
        stats.budget_lowered, stats.most_rays
    );
    println!(
        "fuzz: objects in loaded scenes: {:?}; set_options tried on {}, set_camera on {}",
        stats.kinds, stats.options_tried, stats.cameras_tried
    );
    println!(
        "fuzz: slowest input {:.1?} ({}); biggest peak heap {:.1} MiB ({})",
        stats.slowest.0,
        stats.slowest.1,
        stats.biggest.0 as f64 / (1 << 20) as f64,
        stats.biggest.1
    );
    println!(
        "fuzz: known findings tolerated: syntax error at column 0: {}; escaped key placed on its parent's line: {}; duplicated key placed on its first line: {}; top-level \"\" key given the root's path: {}; pathless set_options error: {}",
        fuzz_common::KNOWN_SYNTAX_COLUMN_ZERO_SEEN.load(Relaxed),
        fuzz_common::KNOWN_ESCAPED_KEY_LINES_SEEN.load(Relaxed),
        fuzz_common::KNOWN_DUPLICATE_KEY_LINES_SEEN.load(Relaxed),
        fuzz_common::KNOWN_EMPTY_TOP_KEY_SEEN.load(Relaxed),
        fuzz_common::KNOWN_OPTIONS_ROOT_PATHLESS_SEEN.load(Relaxed)
    );
    let slowest = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("fuzz-slowest.json");
    let _ = std::fs::write(&slowest, &stats.slowest_text);
    let mut first: Vec<_> = stats.first_errors.iter().collect();
    first.sort_by(|a, b| b.1.cmp(a.1));
    println!(
        "fuzz: first errors of refused inputs (top 15): {:?}",
        &first[..first.len().min(15)]
    );
    match result {
        Ok(()) => {}
        Err(TestError::Fail(why, case)) => {
            let input = case.input();
            let path = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("fuzz-failure.json");
            let _ = std::fs::write(&path, &input.text);
            let shown: String = input.text.chars().take(6000).collect();
            panic!(
                "fuzz failure (FUZZ_SEED={seed} FUZZ_CASES={cases}): {why}\nminimal input ({} bytes, saved to {}):\n{shown}",
                input.text.len(),
                path.display()
            );
        }
        Err(e) => panic!("fuzz run aborted (FUZZ_SEED={seed}): {e}"),
    }
    // The generator must keep reaching every outcome, or the fuzzer silently tests less.
    if stats.cases >= 1000 {
        let n = stats.cases as f64;
        assert!(
            stats.accepted as f64 > 0.1 * n,
            "too few inputs load: {}",
            stats.accepted
        );
        assert!(
            stats.refused as f64 > 0.2 * n,
            "too few inputs are refused: {}",
            stats.refused
        );
        assert!(
            stats.syntax as f64 > 0.02 * n,
            "too few inputs are not JSON: {}",
            stats.syntax
        );
        for kind in ["sphere", "plane", "triangle", "mesh", "box"] {
            assert!(
                stats.kinds.get(kind).is_some_and(|&k| k > 10),
                "too few {kind}s load: {:?}",
                stats.kinds
            );
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Findings: minimal reproducers of what the fuzzer found, each asserting the behaviour the format
// promises. Each failed when it was found (they ran as ignored tests, tolerated by the run through
// `KNOWN_*` switches); all are fixed now and run in every `cargo test`. A new finding goes here
// as an ignored `known_*` test with its switch, until src/ handles it.

fn scene_with(materials: &str, objects: &str) -> String {
    format!(
        r#"{{
  "camera": {{"eye": [0, 0, 5], "target": [0, 0, 0], "up": [0, 1, 0], "fov_y_deg": 45, "width": 4, "height": 3}},
  "lights": [{{"position": [2, 3, 4], "color": 1}}],
  "materials": {materials},
  "objects": {objects}
}}"#
    )
}

#[test]
fn known_syntax_error_columns_are_1_based() {
    let r = validate("{\"camera\": \"\n\"}");
    let d = &r.errors[0];
    assert!(d.message.starts_with("invalid JSON"), "{d:?}");
    assert_eq!(d.line, Some(2), "{d:?}");
    assert!(
        d.column.is_some_and(|c| c >= 1),
        "column must be 1-based: {d:?}"
    );
}

#[test]
fn known_escaped_keys_are_located() {
    let src = scene_with(
        "{\n    \"m\": {\"diffuse\": 1},\n    \"tab\\there\": {\"diffuse\": 1}\n  }",
        r#"[{"type": "sphere", "center": [0, 0, 0], "radius": 1, "material": "m"}]"#,
    );
    let r = validate(&src);
    assert!(r.ok, "{:?}", r.errors);
    let w = r
        .warnings
        .iter()
        .find(|w| w.path == "materials.tab\there")
        .expect("the unused-material warning");
    let line = src.lines().position(|l| l.contains("tab\\there")).unwrap() + 1;
    assert_eq!(w.line, Some(line), "{w:?}\n{src}");
}

#[test]
fn known_duplicate_keys_are_reported_where_they_are() {
    let src = "{\n\"camera\": 1,\n\"camera\": 2,\n\"objects\": []\n}";
    let r = validate(src);
    let d = r
        .errors
        .iter()
        .find(|d| d.path == "camera")
        .expect("a camera error");
    // The parser keeps the last value (2): its error belongs on line 3, or the duplicate itself
    // deserves an error.
    let flagged = r.errors.iter().any(|d| d.message.contains("duplicate"));
    assert!(flagged || d.line == Some(3), "{:?}", r.errors);
}

#[test]
fn known_option_errors_have_a_path() {
    let mut s = raytree::Session::new(&scene_with(
        r#"{"m": {"diffuse": 1}}"#,
        r#"[{"type": "sphere", "center": [0, 0, 0], "radius": 1, "material": "m"}]"#,
    ))
    .unwrap();
    for arg in ["5", "[]", "{\"\": 1}"] {
        let e = s.set_options(arg).unwrap_err();
        assert!(
            !e[0].path.is_empty(),
            "set_options({arg}): {:?} (shown as `{}`)",
            e[0],
            e[0]
        );
    }
}

#[test]
fn known_an_empty_top_level_key_has_a_path() {
    let src = "{\"camera\": {\"eye\": [0, 0, 5], \"target\": [0, 0, 0], \"up\": [0, 1, 0], \"fov_y_deg\": 45, \"width\": 4, \"height\": 3},\n\"objects\": [],\n\"\": 0}";
    let r = validate(src);
    let d = r
        .errors
        .iter()
        .find(|d| d.message.starts_with("unknown field"))
        .expect("an unknown-field error");
    assert!(
        !d.path.is_empty() && d.line == Some(3),
        "{d:?} (shown as `{d}`)"
    );
}

/// A mesh of `n` positions (all on one plane) with one bad index in its last triangle.
fn big_mesh(n: usize, bad_index: bool) -> String {
    let mut positions = String::with_capacity(n * 12);
    for i in 0..n {
        let (x, y) = (i % 1000, i / 1000);
        positions.push_str(&format!("[{x},{y},0],"));
    }
    positions.pop();
    let last = if bad_index { n } else { 2 };
    scene_with(
        r#"{"m": {"diffuse": 1}}"#,
        &format!(
            r#"[{{"type": "mesh", "positions": [{positions}], "triangles": [[0, 1, 1001], [0, 1001, {last}]], "material": "m"}}]"#
        ),
    )
}

#[test]
fn known_large_files_stay_within_the_memory_bound() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    // One million positions (the format allows four): 12 MB of text, one bad index.
    let src = big_mesh(1_000_000, true);
    let (r, peak, time) = fuzz_common::measure(|| validate(&src));
    assert!(!r.ok);
    println!(
        "{} MB of text: peak heap {} MiB, {time:?}",
        src.len() >> 20,
        peak >> 20
    );
    assert!(
        peak <= fuzz_common::MEMORY_LIMIT,
        "peak heap {} MiB for {} MiB of text",
        peak >> 20,
        src.len() >> 20
    );
    assert!(time <= fuzz_common::TIME_LIMIT, "{time:?}");
}

#[test]
fn known_one_pixel_casts_a_bounded_number_of_rays() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    // A glass sphere in a room of six mirrors; no weight ever decays, so each hit on the sphere
    // splits a ray in two that both stay in the room.
    let mut planes = vec![
        r#"{"type": "sphere", "center": [0, 0, 0], "radius": 4, "material": "glass"}"#.to_string(),
    ];
    for (p, n) in [
        ("[6,0,0]", "[-1,0,0]"),
        ("[-6,0,0]", "[1,0,0]"),
        ("[0,6,0]", "[0,-1,0]"),
        ("[0,-6,0]", "[0,1,0]"),
        ("[0,0,6]", "[0,0,-1]"),
        ("[0,0,-6]", "[0,0,1]"),
    ] {
        planes.push(format!(
            r#"{{"type": "plane", "point": {p}, "normal": {n}, "material": "mirror"}}"#
        ));
    }
    let src = scene_with(
        r#"{"mirror": {"specular": 1}, "glass": {"specular": 1, "transmission": 1, "ior": 1.5}}"#,
        &format!("[{}]", planes.join(", ")),
    )
    .replace(
        "\"objects\"",
        "\"render\": {\"max_depth\": 32, \"min_contribution\": 0},\n  \"objects\"",
    );
    let mut s = raytree::Session::new(&src).unwrap_or_else(|r| panic!("{:?}", r.errors));
    // About ×1.5 a level: max_depth 64 (valid) would be ~10^12 rays, days for one pixel.
    for d in [12, 16, 20, 24, 28] {
        s.set_options(&format!(r#"{{"max_depth": {d}}}"#)).unwrap();
        let t0 = Instant::now();
        s.render_tile(2, 1, 1, 1);
        println!(
            "max_depth {d}: {} rays in {:?}",
            s.last_counts.total(),
            t0.elapsed()
        );
    }
    s.set_options("{}").unwrap();
    let t0 = Instant::now();
    s.render_tile(2, 1, 1, 1);
    let (rays, time) = (s.last_counts.total(), t0.elapsed());
    println!("max_depth 32: {rays} rays for one pixel in {time:?}");
    // Set this to the core's per-pixel ray budget once it exists.
    assert!(rays <= 1 << 18, "{rays} rays for one pixel in {time:?}");
}
