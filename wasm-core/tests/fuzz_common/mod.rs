//! The fuzzer's harness: a counting allocator (peak memory per input), a watchdog (an input that
//! hangs is printed before the run is stopped), panic capture, and the checks every input must
//! pass. The generator is in `gen.rs`, the JSON it writes in `json.rs`.
#![allow(dead_code)]

pub mod gen;
pub mod json;

pub use crate::heap_common::{cost, measure, Cost, Counting};

use raytree::diagnostics::{Diagnostic, Report};
use raytree::{validate, Session};
use serde_json::Value;
use std::cell::RefCell;
use std::collections::BTreeMap;
use std::io::Write;
use std::sync::atomic::{AtomicU64, Ordering::Relaxed};
use std::sync::{Mutex, Once};
use std::time::{Duration, Instant};

// ---------------------------------------------------------------------------------------------
// Bounds per input

/// Time one input may take: load, validate and render its pixels (release build; a debug build
/// gets `DEBUG_SLOWDOWN` times as long). Measured as the fuzzing thread's CPU time where Linux
/// reports it (/proc/thread-self/schedstat), since wall time on a shared two-core machine says
/// more about the neighbours' builds than about the input; the wall time must stay within
/// `WALL_LIMIT` all the same (and within `TIME_LIMIT` where CPU time is not available).
pub const TIME_LIMIT: Duration = Duration::from_secs(2);
pub const WALL_LIMIT: Duration = Duration::from_secs(10);
const DEBUG_SLOWDOWN: u32 = 6;
/// Peak heap growth one input may cause, measured by the counting allocator below.
pub const MEMORY_LIMIT: usize = 256 << 20;
/// Past this much live heap the process is stopped at once (the input is printed first): a
/// runaway allocation must not take the machine down before the check above can run.
const HARD_MEMORY_CAP: usize = 4 << 30;
/// An input still running after this long is printed and the run is stopped.
const HANG_LIMIT: Duration = Duration::from_secs(120);

/// The most intersection tests (estimated as rays × (unbounded primitives + log2 of the bounded
/// ones)) one rendered pixel may ask for. Every scene renders at its own `max_depth`: the core's
/// ray budget (`render.max_rays_per_pixel`, 5,000 by default) bounds a pixel whose weights never
/// decay. Only a scene whose budget times its cost per ray passes this cap (thousands of loose
/// planes at the default budget) is rendered with a lower `max_rays_per_pixel`, counted in the
/// report: the budget, not the fuzzer, is what keeps such a pixel finite.
pub const RENDER_WORK_CAP: f64 = (1u64 << 26) as f64;

// ---------------------------------------------------------------------------------------------
// Findings the default run can tolerate while src/ is being fixed, each counted in the report.
// All five below were found by this fuzzer and are fixed (false): their reproducers run as the
// `known_*` tests in tests/fuzz.rs. A new finding gets a switch set to true until it is fixed.

/// A syntax error right after a newline (a raw newline inside a string, text cut after a line
/// break) has column 0: serde_json's convention, passed through, where `Diagnostic` promises
/// 1-based positions. Minimal input: `"\n` (a quote, a newline).
pub const KNOWN_SYNTAX_COLUMN_ZERO: bool = false;
pub static KNOWN_SYNTAX_COLUMN_ZERO_SEEN: AtomicU64 = AtomicU64::new(0);

/// A diagnostic under a key written with an escape other than `\"` and `\\` (`"tab\there"`,
/// `"\u0001"`) is placed on its parent's line: json_locate keeps the escape's letter (`t`, `u`)
/// instead of decoding it, so the key it records is not the key the path names.
pub const KNOWN_ESCAPED_KEY_LINES: bool = false;
pub static KNOWN_ESCAPED_KEY_LINES_SEEN: AtomicU64 = AtomicU64::new(0);

/// A key written twice in one object is accepted without a word; the parser keeps the last
/// value, but diagnostics about it are placed on the first occurrence's line (json_locate keeps
/// the first position of a path). Minimal input: `{"camera": 1,\n"camera": 2}`, whose error
/// `camera: must be an object, found a number` is placed on line 1, the `1` it is not about.
pub const KNOWN_DUPLICATE_KEY_LINES: bool = false;
pub static KNOWN_DUPLICATE_KEY_LINES_SEEN: AtomicU64 = AtomicU64::new(0);

/// A top-level key that is the empty string gets the empty path, the root's: an unknown `""`
/// field is reported as `scene: unknown field …` on line 1, not at its key. Minimal input:
/// `{"camera": …, "objects": [],\n"": 0}`.
pub const KNOWN_EMPTY_TOP_KEY: bool = false;
pub static KNOWN_EMPTY_TOP_KEY_SEEN: AtomicU64 = AtomicU64::new(0);

/// `set_options` with JSON that is not an object (`5`, `[]`), or with a `""` key, reports an
/// error with the empty path and no position, which `Display` shows as `scene: must be an
/// object, found a number`: neither a path nor the right place (the scene is fine).
pub const KNOWN_OPTIONS_ROOT_PATHLESS: bool = false;
pub static KNOWN_OPTIONS_ROOT_PATHLESS_SEEN: AtomicU64 = AtomicU64::new(0);

/// Whether `path` is `prefix` or lies under it.
fn under(path: &str, prefix: &str) -> bool {
    path.strip_prefix(prefix)
        .is_some_and(|rest| rest.is_empty() || rest.starts_with(['.', '[']))
}

/// Whether serde_json writes `c` in a string with an escape json_locate does not decode.
fn needs_letter_escape(c: char) -> bool {
    (c as u32) < 0x20
}

fn known(seen: &AtomicU64) {
    seen.fetch_add(1, Relaxed);
}

// ---------------------------------------------------------------------------------------------
// The input in flight: printed by the watchdog or the hard memory cap before the process stops

static CURRENT: Mutex<String> = Mutex::new(String::new());
static CASE_STARTED_MS: AtomicU64 = AtomicU64::new(0);
static CLOCK: std::sync::OnceLock<Instant> = std::sync::OnceLock::new();
pub static SEED: AtomicU64 = AtomicU64::new(0);

fn now_ms() -> u64 {
    CLOCK.get_or_init(Instant::now).elapsed().as_millis() as u64 + 1
}

/// Writes the input in flight to stderr and stops the process (no unwinding: this runs inside
/// the allocator or on the watchdog thread).
fn report_and_stop(why: &str) -> ! {
    let mut e = std::io::stderr().lock();
    let _ = e.write_all(b"\nFUZZ: ");
    let _ = e.write_all(why.as_bytes());
    let _ = e.write_all(b"; FUZZ_SEED and the input in flight:\n");
    let _ = writeln!(e, "FUZZ_SEED={}", SEED.load(Relaxed));
    if let Ok(text) = CURRENT.try_lock() {
        let _ = e.write_all(text.as_bytes());
    }
    let _ = e.write_all(b"\n");
    let _ = e.flush();
    std::process::abort();
}

fn start_watchdog() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        now_ms();
        std::thread::spawn(|| loop {
            std::thread::sleep(Duration::from_millis(250));
            let started = CASE_STARTED_MS.load(Relaxed);
            if started != 0 && now_ms() - started > HANG_LIMIT.as_millis() as u64 {
                report_and_stop("an input ran past the hang limit (120 s)");
            }
        });
    });
}

// ---------------------------------------------------------------------------------------------
// Panics inside a case are captured as messages, not printed

thread_local! {
    static IN_CASE: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
    static PANIC: RefCell<Option<String>> = const { RefCell::new(None) };
}

fn install_panic_hook() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        let default = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            if IN_CASE.with(|c| c.get()) {
                PANIC.with(|p| *p.borrow_mut() = Some(info.to_string()));
            } else {
                default(info);
            }
        }));
    });
}

/// Every test of the fuzz binary holds this: the allocator's counters are global.
pub static SERIAL: Mutex<()> = Mutex::new(());

pub fn setup() {
    install_panic_hook();
    start_watchdog();
    crate::heap_common::set_hard_cap(HARD_MEMORY_CAP, |_| {
        report_and_stop("the live heap passed the hard cap of 4 GiB")
    });
}

// ---------------------------------------------------------------------------------------------
// One input

/// What the core did with an input (computed inside the measured window).
enum CoreRun {
    Refused {
        report: Report,
        again: Report,
    },
    Accepted {
        warnings: Vec<Diagnostic>,
        option_errors: Vec<Diagnostic>,
        camera_errors: Vec<Diagnostic>,
        kinds: Vec<&'static str>,
        scene_budget: u32,
        budget: u32,
        pixel: [u8; 3],
        tree_rgb8: Option<[u8; 3]>,
        tree_nan: Option<String>,
        rays: u64,
    },
}

#[derive(Default)]
pub struct Stats {
    pub cases: u64,
    pub syntax: u64,
    pub refused: u64,
    pub accepted: u64,
    pub budget_lowered: u64,
    pub kinds: BTreeMap<&'static str, u64>,
    pub first_errors: BTreeMap<String, u64>,
    pub slowest: (Duration, String),
    /// The slowest input in full (written to `target/tmp/fuzz-slowest.json` after the run).
    pub slowest_text: String,
    pub biggest: (usize, String),
    pub most_rays: u64,
    pub options_tried: u64,
    pub cameras_tried: u64,
    pub bytes: u64,
    pub longest_input: usize,
}

pub static STATS: Mutex<Option<Stats>> = Mutex::new(None);

/// Runs one input through the core and checks it: no panic, within `TIME_LIMIT` and
/// `MEMORY_LIMIT`, every error naming a path (or, for text that is not JSON, a line and column)
/// that exists in the input, at the line the path is written on; for a scene that loads, its
/// pixels render, the ray tree's pixel equals the rendered one and no colour is NaN.
pub fn run_case(input: &gen::Input) -> Result<(), String> {
    let text = input.text.as_str();
    {
        let mut cur = CURRENT.lock().unwrap();
        cur.clear();
        cur.push_str(text);
    }
    IN_CASE.with(|c| c.set(true));
    PANIC.with(|p| p.borrow_mut().take());
    CASE_STARTED_MS.store(now_ms(), Relaxed);
    let (run, Cost { peak, cpu, wall }) = cost(|| std::panic::catch_unwind(|| core_run(input)));
    CASE_STARTED_MS.store(0, Relaxed);
    IN_CASE.with(|c| c.set(false));

    let run = match run {
        Ok(r) => r?,
        Err(_) => {
            let msg = PANIC.with(|p| p.borrow_mut().take()).unwrap_or_default();
            return Err(format!("the core panicked: {msg}"));
        }
    };
    let limit = if cfg!(debug_assertions) {
        TIME_LIMIT * DEBUG_SLOWDOWN
    } else {
        TIME_LIMIT
    };
    let elapsed = cpu.unwrap_or(wall);
    if elapsed > limit || wall > WALL_LIMIT.max(limit) {
        return Err(format!(
            "took {elapsed:?} of CPU time and {wall:?} of wall time (limits {limit:?}, {:?})",
            WALL_LIMIT.max(limit)
        ));
    }
    if peak > MEMORY_LIMIT {
        return Err(format!(
            "peak heap growth {} MiB (limit {} MiB) for {} bytes of input",
            peak >> 20,
            MEMORY_LIMIT >> 20,
            text.len()
        ));
    }

    let mut st = STATS.lock().unwrap();
    let st = st.get_or_insert_with(Stats::default);
    st.cases += 1;
    st.bytes += text.len() as u64;
    st.longest_input = st.longest_input.max(text.len());
    let label = || {
        let mut t: String = text.chars().take(100).collect();
        t = t.replace('\n', " ");
        format!("{} bytes: {t}…", text.len())
    };
    if elapsed > st.slowest.0 {
        st.slowest = (elapsed, label());
        st.slowest_text = text.to_string();
    }
    if peak > st.biggest.0 {
        st.biggest = (peak, label());
    }
    match run {
        CoreRun::Refused { report, again } => {
            check_refused(input, &report, &again)?;
            if report.errors[0].path.is_empty()
                && report.errors[0].message.starts_with("invalid JSON")
            {
                st.syntax += 1;
            } else {
                st.refused += 1;
            }
            let first = &report.errors[0];
            let what = first
                .message
                .split([':', '(', '"'])
                .next()
                .unwrap_or("")
                .trim();
            *st.first_errors.entry(what.to_string()).or_default() += 1;
            check_paths(input, &report.warnings, "warning")?;
        }
        CoreRun::Accepted {
            warnings,
            option_errors,
            camera_errors,
            kinds,
            scene_budget,
            budget,
            pixel,
            tree_rgb8,
            tree_nan,
            rays,
        } => {
            st.accepted += 1;
            for k in kinds {
                *st.kinds.entry(k).or_default() += 1;
            }
            if budget < scene_budget {
                st.budget_lowered += 1;
            }
            // The budget holds: a pixel casts at most its budget (the frame's share may be lower).
            if rays > budget as u64 {
                return Err(format!(
                    "a pixel cast {rays} rays, over its budget of {budget}"
                ));
            }
            st.most_rays = st.most_rays.max(rays);
            check_paths(input, &warnings, "warning")?;
            if let Some(o) = &input.options {
                st.options_tried += 1;
                check_api_errors(o, "", "options", &option_errors, "set_options")?;
            }
            if let Some(c) = &input.camera {
                st.cameras_tried += 1;
                check_api_errors(c, "camera", "camera", &camera_errors, "set_camera")?;
            }
            if tree_rgb8 != Some(pixel) {
                return Err(format!(
                    "the ray tree's pixel {tree_rgb8:?} differs from the rendered pixel {pixel:?}"
                ));
            }
            if let Some(n) = tree_nan {
                return Err(format!("a NaN reached the ray tree: {n}"));
            }
        }
    }
    Ok(())
}

/// The per-pixel ray budget the fuzzer renders a loaded scene with: the scene's own, lowered
/// only as far as `RENDER_WORK_CAP` requires.
pub fn render_budget(budget: u32, loose: usize, prims: usize) -> u32 {
    let per_ray = loose as f64 + 4.0 + (prims as f64 + 1.0).log2();
    let most = (RENDER_WORK_CAP / per_ray).max(1.0);
    if budget as f64 > most {
        most as u32
    } else {
        budget
    }
}

fn core_run(input: &gen::Input) -> Result<CoreRun, String> {
    let text = input.text.as_str();
    let mut s = match Session::new(text) {
        Ok(s) => s,
        Err(report) => {
            let again = validate(text);
            return Ok(CoreRun::Refused { report, again });
        }
    };
    let mut option_errors = Vec::new();
    let mut options = None;
    if let Some(o) = &input.options {
        match s.set_options(o) {
            Ok(()) => options = serde_json::from_str::<Value>(o).ok(),
            Err(e) => option_errors = e,
        }
    }
    let mut camera_errors = Vec::new();
    if let Some(c) = &input.camera {
        if let Err(e) = s.set_camera(c) {
            camera_errors = e;
        }
    }
    let scene_budget = s.options.max_rays_per_pixel;
    let budget = render_budget(scene_budget, s.scene.loose.len(), s.scene.prims.len());
    if budget < scene_budget {
        // Overrides replace each other, so the lower budget goes on top of the ones in effect.
        let mut o = options.unwrap_or_else(|| Value::Object(Default::default()));
        o["max_rays_per_pixel"] = budget.into();
        s.set_options(&o.to_string())
            .map_err(|e| format!("set_options refused a max_rays_per_pixel of {budget}: {e:?}"))?;
    }
    let (w, h) = (s.width(), s.height());
    let (cx, cy) = (w / 2, h / 2);
    let px = s.render_tile(cx, cy, 1, 1);
    let rays = s.last_counts.total();
    s.render_tile(0, 0, 1, 1);
    let tree = s
        .trace_pixel(cx, cy)
        .map_err(|e| format!("trace_pixel({cx}, {cy}) of a {w}×{h} image: {e}"))?;
    s.self_hit_mask(w - 1, h - 1, 1, 1);
    let tree_nan = tree.walk().into_iter().find_map(|n| {
        let bad = n.color.iter().chain(&n.weight).any(|x| x.is_nan());
        bad.then(|| {
            format!(
                "a {} ray at depth {}: colour {:?}, weight {:?}",
                n.kind, n.depth, n.color, n.weight
            )
        })
    });
    Ok(CoreRun::Accepted {
        warnings: s.warnings.clone(),
        option_errors,
        camera_errors,
        kinds: s.scene.object_info.iter().map(|o| o.kind.name()).collect(),
        scene_budget,
        budget,
        pixel: [px[0], px[1], px[2]],
        tree_rgb8: tree.rgb8,
        tree_nan,
        rays,
    })
}

// ---------------------------------------------------------------------------------------------
// Checks of the errors of `set_options` and `set_camera`

/// Each error of an API call names a path: `syntax_path` for text that is not JSON, else one
/// inside the argument (whose own root is `root`: `""` for options, `camera` for a camera).
fn check_api_errors(
    arg: &str,
    root: &str,
    syntax_path: &str,
    errors: &[Diagnostic],
    call: &str,
) -> Result<(), String> {
    let Ok(v) = serde_json::from_str::<Value>(arg) else {
        let ok = errors.len() == 1
            && errors[0].path == syntax_path
            && errors[0].message.starts_with("invalid JSON");
        return if ok {
            Ok(())
        } else {
            Err(format!(
                "{call}({arg:?}) of text that is not JSON: {errors:?}"
            ))
        };
    };
    let wrapped = if root.is_empty() {
        v
    } else {
        Value::Object([(root.to_string(), v)].into_iter().collect())
    };
    for d in errors {
        if d.path.is_empty() && KNOWN_OPTIONS_ROOT_PATHLESS && call == "set_options" {
            known(&KNOWN_OPTIONS_ROOT_PATHLESS_SEEN);
            continue;
        }
        if d.path.is_empty() {
            return Err(format!("{call}({arg:?}): an error without a path: {d:?}"));
        }
        // The argument's own name (`options`) is the path of an error about the whole of it.
        if d.path != syntax_path && !resolves(&wrapped, &d.path, true) {
            return Err(format!(
                "{call}({arg:?}): error path `{}` names nothing in the argument: {d}",
                d.path
            ));
        }
    }
    Ok(())
}

// ---------------------------------------------------------------------------------------------
// Checks of a refused input

fn check_refused(input: &gen::Input, report: &Report, again: &Report) -> Result<(), String> {
    if report.ok || report.errors.is_empty() {
        return Err(format!(
            "refused with ok = {} and {} errors",
            report.ok,
            report.errors.len()
        ));
    }
    if !again.errors.eq(&report.errors) || again.ok {
        return Err(format!(
            "validate() disagrees with Session::new: {:?} vs {:?}",
            again.errors, report.errors
        ));
    }
    match serde_json::from_str::<Value>(&input.text) {
        Err(_) => {
            let d = &report.errors[0];
            let ok = report.errors.len() == 1
                && d.path.is_empty()
                && d.message.starts_with("invalid JSON")
                && d.line.is_some()
                && d.column.is_some();
            if !ok {
                return Err(format!("text that is not JSON: expected one syntax error with a line and column, got {:?}", report.errors));
            }
            check_line_range(&input.text, d)
        }
        Ok(_) => check_paths(input, &report.errors, "error"),
    }
}

fn check_line_range(text: &str, d: &Diagnostic) -> Result<(), String> {
    let lines = text.lines().count().max(1) + 1;
    match d.line {
        Some(l) if l == 0 || l > lines => Err(format!("{d}: line {l} of a {lines}-line text")),
        _ if d.line.is_some() && d.column.is_none() => Err(format!("{d}: a line without a column")),
        _ if d.column == Some(0) => {
            let syntax = d.path.is_empty() && d.message.starts_with("invalid JSON");
            if KNOWN_SYNTAX_COLUMN_ZERO && syntax {
                known(&KNOWN_SYNTAX_COLUMN_ZERO_SEEN);
                Ok(())
            } else {
                Err(format!("{d}: column 0 (positions are 1-based)"))
            }
        }
        _ => Ok(()),
    }
}

/// Every field name of the format: a `required field is missing` path ends in one of these.
const FIELDS: &[&str] = &[
    "camera",
    "background",
    "ambient",
    "lights",
    "materials",
    "objects",
    "render",
    "eye",
    "target",
    "up",
    "fov_y_deg",
    "width",
    "height",
    "position",
    "color",
    "type",
    "material",
    "center",
    "radius",
    "point",
    "normal",
    "vertices",
    "positions",
    "triangles",
    "min",
    "max",
];

/// Whether `rest` (a JSON path, or the rest of one) names a value inside `v`, or a missing field
/// of an object inside it. Keys may themselves contain `.` and `[`, so every split is tried.
fn resolves(v: &Value, rest: &str, root: bool) -> bool {
    if rest.is_empty() {
        return true;
    }
    match v {
        Value::Array(a) => {
            let Some(r) = rest.strip_prefix('[') else {
                return false;
            };
            let Some(end) = r.find(']') else {
                return false;
            };
            match r[..end].parse::<usize>() {
                Ok(i) => i < a.len() && resolves(&a[i], &r[end + 1..], false),
                Err(_) => false,
            }
        }
        Value::Object(m) => {
            let r = if root {
                rest
            } else {
                match rest.strip_prefix('.') {
                    Some(r) => r,
                    None => return false,
                }
            };
            m.iter().any(|(k, x)| {
                // A path writes an empty key as `""` (reader::join).
                let k = if k.is_empty() { "\"\"" } else { k.as_str() };
                r.strip_prefix(k).is_some_and(|after| {
                    (after.is_empty() || after.starts_with(['.', '['])) && resolves(x, after, false)
                })
            }) || FIELDS.contains(&r)
        }
        _ => false,
    }
}

/// Each diagnostic names a path in the input (the root only with a line and column), placed on
/// the line where that path (or its deepest written prefix) is written.
fn check_paths(input: &gen::Input, ds: &[Diagnostic], what: &str) -> Result<(), String> {
    let Ok(v) = serde_json::from_str::<Value>(&input.text) else {
        return Ok(());
    };
    for d in ds {
        if d.path.is_empty() && (d.line.is_none() || d.column.is_none()) {
            return Err(format!("{what} without a path or a position: {d:?}"));
        }
        if !resolves(&v, &d.path, true) {
            return Err(format!(
                "{what} path `{}` names nothing in the input: {d}",
                d.path
            ));
        }
        check_line_range(&input.text, d)?;
        let opaque = input.opaque.iter().any(|o| under(&d.path, o));
        if let Some(lines) = input.lines.as_ref().filter(|_| !opaque) {
            let mut p = d.path.as_str();
            let want = loop {
                if let Some(&l) = lines.get(p) {
                    break Some(l);
                }
                match p.rfind(['.', '[']) {
                    Some(i) => p = &p[..i],
                    // Only the root is left: the core places such a diagnostic (a missing
                    // top-level field) on no line, or on the root's.
                    None => break None,
                }
            };
            let root_ok = want.is_none() && matches!(d.line, None | Some(1));
            if !root_ok
                && d.line != want
                && KNOWN_ESCAPED_KEY_LINES
                && d.path.contains(needs_letter_escape)
            {
                known(&KNOWN_ESCAPED_KEY_LINES_SEEN);
                continue;
            }
            if d.path.is_empty() && d.line != want && KNOWN_EMPTY_TOP_KEY {
                known(&KNOWN_EMPTY_TOP_KEY_SEEN);
                continue;
            }
            let duplicated = input.duplicated.iter().any(|p| under(&d.path, p));
            if !root_ok && d.line != want && KNOWN_DUPLICATE_KEY_LINES && duplicated {
                known(&KNOWN_DUPLICATE_KEY_LINES_SEEN);
                continue;
            }
            if !root_ok && d.line != want {
                return Err(format!(
                    "{what} `{d}` is placed on line {:?}, but `{p}` is written on line {want:?}",
                    d.line
                ));
            }
        }
    }
    Ok(())
}
