//! `raytree`: the native command-line face of the core (stills, trees, tests, benchmarks).
//! Argument handling and file I/O only; all tracing is in the library.

mod bench;
mod generate;
mod povray;

use raytree::options::apply_overrides;
use raytree::render::{render_image, trace_tree};
use raytree::scene::{load_without_accel, Loaded};
use std::io::Write;
use std::process::ExitCode;
use std::time::Instant;

const USAGE: &str = "usage:
  raytree render SCENE.json -o OUT.png [--width W] [--height H] [--max-depth N]
                 [--min-contribution X] [--epsilon E] [--offset robust|fixed|none]
                 [--threads N] [--stats]
  raytree tree SCENE.json --pixel X,Y [--width W] [--height H] [--max-depth N]
                 [--min-contribution X] [--epsilon E] [--offset robust|fixed|none]
  raytree validate SCENE.json
  raytree export-pov SCENE.json -o SCENE.pov
  raytree generate spheres|icosphere|torus [--size N] -o SCENE.json
  raytree bench SCENE.json... [--size MAX_SIDE] [--runs N] [--threads N] [--max-depth N]
                 [--with-f64 PATH_TO_F64_RAYTREE] [--reference-png PNG] [--json]";

struct Args {
    command: String,
    scene: String,
    output: Option<String>,
    pixel: Option<(u32, u32)>,
    width: Option<u64>,
    height: Option<u64>,
    overrides: serde_json::Map<String, serde_json::Value>,
    threads: Option<usize>,
    stats: bool,
}

fn parse_args(argv: &[String]) -> Result<Args, String> {
    let mut it = argv.iter();
    let command = it.next().ok_or("missing command")?.clone();
    if !matches!(
        command.as_str(),
        "render" | "tree" | "validate" | "export-pov"
    ) {
        return Err(format!("unknown command '{command}'"));
    }
    let mut a = Args {
        command,
        scene: String::new(),
        output: None,
        pixel: None,
        width: None,
        height: None,
        overrides: serde_json::Map::new(),
        threads: None,
        stats: false,
    };
    while let Some(arg) = it.next() {
        let mut value = |flag: &str| -> Result<String, String> {
            it.next().cloned().ok_or(format!("{flag} needs a value"))
        };
        let number = |flag: &str, v: String| -> Result<f64, String> {
            v.parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or(format!("{flag}: '{v}' is not a finite number"))
        };
        let whole = |flag: &str, v: String| -> Result<u64, String> {
            v.parse::<u64>()
                .map_err(|_| format!("{flag}: '{v}' is not a whole number"))
        };
        match arg.as_str() {
            "-o" | "--output" => a.output = Some(value(arg)?),
            "--pixel" => {
                let v = value(arg)?;
                let (x, y) = v
                    .split_once(',')
                    .ok_or(format!("--pixel: '{v}' is not X,Y"))?;
                let x = x
                    .trim()
                    .parse()
                    .map_err(|_| format!("--pixel: bad X in '{v}'"))?;
                let y = y
                    .trim()
                    .parse()
                    .map_err(|_| format!("--pixel: bad Y in '{v}'"))?;
                a.pixel = Some((x, y));
            }
            "--width" => a.width = Some(whole(arg, value(arg)?)?),
            "--height" => a.height = Some(whole(arg, value(arg)?)?),
            "--max-depth" => {
                let d = whole(arg, value(arg)?)?;
                a.overrides.insert("max_depth".into(), d.into());
            }
            "--min-contribution" => {
                let x = number(arg, value(arg)?)?;
                a.overrides.insert("min_contribution".into(), x.into());
            }
            "--epsilon" => {
                let x = number(arg, value(arg)?)?;
                a.overrides.insert("epsilon".into(), x.into());
            }
            "--offset" => {
                let v = value(arg)?;
                a.overrides.insert("offset".into(), v.into());
            }
            "--threads" => {
                let n = whole(arg, value(arg)?)?;
                if n == 0 || n > 256 {
                    return Err("--threads: must be from 1 to 256".into());
                }
                a.threads = Some(n as usize);
            }
            "--stats" => a.stats = true,
            "-h" | "--help" => return Err(String::new()),
            s if s.starts_with('-') => return Err(format!("unknown flag '{s}'")),
            s if a.scene.is_empty() => a.scene = s.to_string(),
            s => return Err(format!("unexpected argument '{s}'")),
        }
    }
    if a.scene.is_empty() {
        return Err("missing SCENE.json".into());
    }
    if (a.command == "render" || a.command == "export-pov") && a.output.is_none() {
        return Err(format!("{} needs -o FILE", a.command));
    }
    if a.command == "tree" && a.pixel.is_none() {
        return Err("tree needs --pixel X,Y".into());
    }
    Ok(a)
}

/// Loads the scene with the size flags applied to its camera (validated like the file's own).
/// Also returns the acceleration build time in milliseconds.
fn load_scene(a: &Args) -> Result<(Loaded, f64), String> {
    let text = std::fs::read_to_string(&a.scene).map_err(|e| format!("{}: {e}", a.scene))?;
    let text = if a.width.is_some() || a.height.is_some() {
        let mut v: serde_json::Value =
            serde_json::from_str(&text).map_err(|e| format!("{}: invalid JSON: {e}", a.scene))?;
        if let Some(cam) = v.get_mut("camera").and_then(|c| c.as_object_mut()) {
            if let Some(w) = a.width {
                cam.insert("width".into(), w.into());
            }
            if let Some(h) = a.height {
                cam.insert("height".into(), h.into());
            }
        }
        v.to_string()
    } else {
        text
    };
    let mut loaded = load_without_accel(&text).map_err(|report| {
        let lines: Vec<String> = report.errors.iter().map(|d| format!("  {d}")).collect();
        format!("{}: invalid scene:\n{}", a.scene, lines.join("\n"))
    })?;
    let start = Instant::now();
    loaded.scene.build_accel();
    Ok((loaded, start.elapsed().as_secs_f64() * 1e3))
}

fn write_png(path: &str, w: u32, h: u32, rgba: &[u8]) -> Result<(), String> {
    let file = std::fs::File::create(path).map_err(|e| format!("{path}: {e}"))?;
    let mut enc = png::Encoder::new(std::io::BufWriter::new(file), w, h);
    enc.set_color(png::ColorType::Rgba);
    enc.set_depth(png::BitDepth::Eight);
    let mut writer = enc.write_header().map_err(|e| format!("{path}: {e}"))?;
    writer
        .write_image_data(rgba)
        .map_err(|e| format!("{path}: {e}"))
}

fn run(a: Args) -> Result<(), String> {
    let (loaded, accel_ms) = load_scene(&a)?;
    for w in &loaded.warnings {
        eprintln!("warning: {w}");
    }
    let scene = loaded.scene;
    let overrides = serde_json::Value::Object(a.overrides.clone()).to_string();
    let opts = apply_overrides(scene.render, &overrides).map_err(|errs| {
        let lines: Vec<String> = errs.iter().map(|d| d.to_string()).collect();
        lines.join("\n")
    })?;
    match a.command.as_str() {
        "export-pov" => {
            let text =
                std::fs::read_to_string(&a.scene).map_err(|e| format!("{}: {e}", a.scene))?;
            let mut v: serde_json::Value =
                serde_json::from_str(&text).map_err(|e| e.to_string())?;
            // The effective render settings (flags included), which POV-Ray's limits mirror.
            v["render"] = serde_json::json!({"max_depth": opts.max_depth, "min_contribution": opts.min_contribution});
            v["camera"]["width"] = scene.camera.spec.width.into();
            v["camera"]["height"] = scene.camera.spec.height.into();
            let out = a.output.as_deref().unwrap_or_default();
            std::fs::write(out, povray::to_pov(&v)).map_err(|e| format!("{out}: {e}"))?;
        }
        "validate" => {
            println!(
                "ok: {} objects, {} lights",
                scene.objects.len(),
                scene.lights.len()
            );
        }
        "render" => {
            let threads = a
                .threads
                .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
            let start = Instant::now();
            let (rgba, counts) = render_image(&scene, &opts, &scene.camera, threads);
            let seconds = start.elapsed().as_secs_f64();
            let (w, h) = (scene.camera.spec.width, scene.camera.spec.height);
            write_png(a.output.as_deref().unwrap_or_default(), w, h, &rgba)?;
            if a.stats {
                let stats = serde_json::json!({
                    "width": w, "height": h,
                    "rays": {"primary": counts.primary, "reflected": counts.reflected,
                             "transmitted": counts.transmitted, "shadow": counts.shadow,
                             "total": counts.total()},
                    "seconds": seconds,
                    "mrays_per_s": counts.total() as f64 / seconds.max(1e-9) / 1e6,
                    "threads": threads,
                    "precision": if cfg!(feature = "f64") { "f64" } else { "f32" },
                    "offset": opts.offset.name(),
                    "acceleration": {"kind": scene.accel_info().0, "nodes": scene.accel_info().1,
                                     "build_ms": accel_ms, "primitives": scene.prims.len()},
                });
                println!("{stats}");
            }
        }
        "tree" => {
            let (x, y) = a.pixel.unwrap_or_default();
            let (w, h) = (scene.camera.spec.width, scene.camera.spec.height);
            if x >= w || y >= h {
                return Err(format!("--pixel: {x},{y} is outside the {w}x{h} image"));
            }
            let tree = trace_tree(&scene, &opts, &scene.camera, x, y);
            let json = serde_json::to_string_pretty(&tree).map_err(|e| e.to_string())?;
            let mut out = std::io::stdout().lock();
            writeln!(out, "{json}").map_err(|e| e.to_string())?;
        }
        _ => unreachable!("parse_args accepts only known commands"),
    }
    Ok(())
}

fn run_generate(argv: &[String]) -> Result<(), String> {
    let mut kind = None;
    let mut size = None;
    let mut output = None;
    let mut it = argv.iter();
    while let Some(arg) = it.next() {
        match arg.as_str() {
            "--size" => {
                let v = it.next().ok_or("--size needs a value")?;
                size = Some(
                    v.parse::<u32>()
                        .map_err(|_| format!("--size: '{v}' is not a whole number"))?,
                );
            }
            "-o" | "--output" => output = Some(it.next().ok_or("-o needs a value")?.clone()),
            s if s.starts_with('-') => return Err(format!("unknown flag '{s}'")),
            s => kind = Some(s.to_string()),
        }
    }
    let kind = kind.ok_or(format!("generate needs a kind ({})", generate::KINDS))?;
    let output = output.ok_or("generate needs -o SCENE.json")?;
    let scene = generate::generate(&kind, size)?;
    std::fs::write(&output, scene.to_string()).map_err(|e| format!("{output}: {e}"))
}

/// `raytree bench` takes its own flags (several scenes, grid limits).
fn parse_bench(argv: &[String]) -> Result<bench::BenchArgs, String> {
    let mut a = bench::BenchArgs {
        scenes: Vec::new(),
        max_side: 192,
        runs: 3,
        threads: 1,
        max_depth: 8,
        with_f64: None,
        reference_png: None,
        json: false,
    };
    let mut it = argv.iter();
    while let Some(arg) = it.next() {
        let mut value = |flag: &str| it.next().cloned().ok_or(format!("{flag} needs a value"));
        let whole = |flag: &str, v: String, lo: u64, hi: u64| -> Result<u64, String> {
            v.parse::<u64>()
                .ok()
                .filter(|n| (lo..=hi).contains(n))
                .ok_or(format!(
                    "{flag}: '{v}' must be a whole number from {lo} to {hi}"
                ))
        };
        match arg.as_str() {
            "--size" => a.max_side = whole(arg, value(arg)?, 8, 4096)? as u32,
            "--runs" => a.runs = whole(arg, value(arg)?, 1, 100)? as usize,
            "--threads" => a.threads = whole(arg, value(arg)?, 1, 256)? as usize,
            "--max-depth" => a.max_depth = whole(arg, value(arg)?, 0, 64)? as u32,
            "--with-f64" => a.with_f64 = Some(value(arg)?),
            "--reference-png" => a.reference_png = Some(value(arg)?),
            "--json" => a.json = true,
            s if s.starts_with('-') => return Err(format!("unknown flag '{s}'")),
            s => a.scenes.push(s.to_string()),
        }
    }
    Ok(a)
}

fn main() -> ExitCode {
    let argv: Vec<String> = std::env::args().skip(1).collect();
    if argv.first().map(|s| s.as_str()) == Some("generate") {
        return match run_generate(&argv[1..]) {
            Ok(()) => ExitCode::SUCCESS,
            Err(e) => {
                eprintln!("raytree: {e}\n{USAGE}");
                ExitCode::FAILURE
            }
        };
    }
    if argv.first().map(|s| s.as_str()) == Some("bench") {
        let result = parse_bench(&argv[1..]).and_then(bench::run);
        return match result {
            Ok(()) => ExitCode::SUCCESS,
            Err(e) => {
                eprintln!("raytree: {e}\n{USAGE}");
                ExitCode::FAILURE
            }
        };
    }
    let args = match parse_args(&argv) {
        Ok(a) => a,
        Err(e) => {
            if e.is_empty() {
                println!("{USAGE}");
                return ExitCode::SUCCESS;
            }
            eprintln!("raytree: {e}\n{USAGE}");
            return ExitCode::from(2);
        }
    };
    match run(args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("raytree: {e}");
            ExitCode::FAILURE
        }
    }
}
