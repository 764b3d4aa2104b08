//! `raytree`: the native command-line face of the core (stills, trees, tests, benchmarks).
//! Argument handling (`args.rs`, clap) and file I/O only; all tracing is in the library.

mod args;
mod bench;
mod export_rays;
mod generate;
mod povray;
mod tree_json;
mod tree_text;

use args::{Cmd, Overrides, TreeFormat};
use raytree::diagnostics::Diagnostic;
use raytree::options::{apply_overrides, RenderOptions};
use raytree::pixel_stats::{map_rgba, stats_image, AovMap, AovReport};
use raytree::render::{page_tree, render_image};
use raytree::scene::{load_edited, Scene};
use std::io::{BufWriter, Write};
use std::process::ExitCode;
use std::time::Instant;

/// A loaded scene with the flags applied: the size flags to its camera (validated like the file's
/// own), the setting flags to its render options. Warnings are printed to stderr.
struct Loaded {
    scene: Scene,
    opts: RenderOptions,
    /// The acceleration build time in milliseconds.
    accel_ms: f64,
}

fn load_scene(path: &str, a: &Overrides) -> Result<Loaded, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{path}: {e}"))?;
    // The size flags go into the parsed scene, not into its text: every diagnostic keeps the
    // line it has in the file, and syntax errors are reported like every other error.
    let sized = |v: &mut serde_json::Value| {
        if let Some(cam) = v.get_mut("camera").and_then(|c| c.as_object_mut()) {
            if let Some(w) = a.width {
                cam.insert("width".into(), w.into());
            }
            if let Some(h) = a.height {
                cam.insert("height".into(), h.into());
            }
        }
    };
    let mut loaded = load_edited(&text, sized).map_err(|report| {
        let lines: Vec<String> = report
            .errors
            .into_iter()
            .map(|d| format!("  {}", from_flag(d, a)))
            .collect();
        format!("{path}: invalid scene:\n{}", lines.join("\n"))
    })?;
    let start = Instant::now();
    loaded.scene.build_accel();
    let accel_ms = start.elapsed().as_secs_f64() * 1e3;
    for w in &loaded.warnings {
        eprintln!("warning: {w}");
    }
    let scene = loaded.scene;
    let opts = apply_overrides(scene.render, &a.overrides().to_string()).map_err(|errs| {
        let lines: Vec<String> = errs.iter().map(|d| d.to_string()).collect();
        lines.join("\n")
    })?;
    Ok(Loaded {
        scene,
        opts,
        accel_ms,
    })
}

/// A diagnostic about a value a size flag set: it is the flag's, not the file's line's.
fn from_flag(mut d: Diagnostic, a: &Overrides) -> Diagnostic {
    let flag = match d.path.as_str() {
        "camera.width" if a.width.is_some() => "--width",
        "camera.height" if a.height.is_some() => "--height",
        _ => return d,
    };
    d.line = None;
    d.column = None;
    d.message = format!("{} (given by {flag})", d.message);
    d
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

fn run(command: Cmd) -> Result<(), String> {
    match command {
        Cmd::ExportPov(a) => {
            let Loaded { scene, opts, .. } = load_scene(&a.scene, &a.overrides)?;
            let path = &a.scene;
            let text = std::fs::read_to_string(path).map_err(|e| format!("{path}: {e}"))?;
            let mut v: serde_json::Value =
                serde_json::from_str(&text).map_err(|e| e.to_string())?;
            // The effective render settings (flags included), which POV-Ray's limits mirror.
            v["render"] = serde_json::json!({"max_depth": opts.max_depth, "min_contribution": opts.min_contribution});
            v["camera"]["width"] = scene.camera.spec.width.into();
            v["camera"]["height"] = scene.camera.spec.height.into();
            let out = &a.output;
            std::fs::write(out, povray::to_pov(&v)).map_err(|e| format!("{out}: {e}"))?;
        }
        Cmd::ExportRays(a) => {
            let Loaded { scene, .. } = load_scene(&a.scene, &a.overrides)?;
            println!(
                "{}",
                export_rays::export(&scene, a.bounce, &a.output, a.rounds)?
            );
        }
        Cmd::Validate(a) => {
            let Loaded { scene, .. } = load_scene(&a.scene, &a.overrides)?;
            println!(
                "ok: {} objects, {} lights",
                scene.objects.len(),
                scene.lights.len()
            );
        }
        Cmd::Render(a) => {
            let Loaded {
                scene,
                opts,
                accel_ms,
            } = load_scene(&a.scene, &a.overrides)?;
            let threads = a
                .threads
                .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
            let start = Instant::now();
            let (w, h) = (scene.camera.spec.width, scene.camera.spec.height);
            // The statistics render when a map or the JSON is asked for: the same pixels and
            // rays as the plain render, with every pixel's statistics recorded on the way.
            let mut seconds = 0.0;
            let (rgba, counts) = if a.aov.is_some() || a.aov_json.is_some() {
                let (rgba, stats, counts) = stats_image(&scene, &opts, &scene.camera, threads);
                seconds = start.elapsed().as_secs_f64();
                if let Some(path) = &a.aov_json {
                    let report = AovReport::new(w, h, &stats, &counts);
                    let text = serde_json::to_string(&report).map_err(|e| e.to_string())?;
                    std::fs::write(path, text).map_err(|e| format!("{path}: {e}"))?;
                }
                match a.aov.as_deref().and_then(AovMap::from_name) {
                    Some(map) => (map_rgba(map, &stats), counts),
                    None => (rgba, counts),
                }
            } else {
                render_image(&scene, &opts, &scene.camera, threads)
            };
            if seconds == 0.0 {
                seconds = start.elapsed().as_secs_f64();
            }
            write_png(&a.output, w, h, &rgba)?;
            if a.stats {
                let stats = serde_json::json!({
                    "width": w, "height": h,
                    "rays": {"primary": counts.primary, "reflected": counts.reflected,
                             "transmitted": counts.transmitted, "shadow": counts.shadow,
                             "total": counts.total()},
                    // Pixels that spent their ray budget and were finished with what they had.
                    "ray_budget": {"per_pixel": opts.pixel_budget(w as u64 * h as u64),
                                   "max_rays_per_pixel": opts.max_rays_per_pixel,
                                   "max_rays_per_frame": opts.max_rays_per_frame,
                                   "pixels_reached": counts.budget_pixels},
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
        Cmd::Tree(a) => {
            let Loaded { scene, opts, .. } = load_scene(&a.scene, &a.overrides)?;
            let (x, y) = a.pixel;
            let (w, h) = (scene.camera.spec.width, scene.camera.spec.height);
            if x >= w || y >= h {
                return Err(format!("--pixel: {x},{y} is outside the {w}x{h} image"));
            }
            // The page's tree (at most 20,000 nodes, 8 MB of JSON), written as it is serialised.
            let (tree, _) = page_tree(&scene, &opts, &scene.camera, (x, y));
            let mut out = BufWriter::new(std::io::stdout().lock());
            match a.format {
                TreeFormat::Json => {
                    tree_json::write(&mut out, &tree).map_err(|e| e.to_string())?;
                    out.write_all(b"\n").map_err(|e| e.to_string())?;
                }
                TreeFormat::Text => {
                    let v = serde_json::to_value(&tree).map_err(|e| e.to_string())?;
                    tree_text::write(&mut out, &v).map_err(|e| e.to_string())?;
                }
            }
            out.flush().map_err(|e| e.to_string())?;
        }
        Cmd::Generate(a) => {
            let scene = generate::generate(&a.kind, a.size)?;
            let output = &a.output;
            std::fs::write(output, scene.to_string()).map_err(|e| format!("{output}: {e}"))?;
        }
        Cmd::Bench(a) => bench::run(a.into_bench())?,
    }
    Ok(())
}

fn main() -> ExitCode {
    let argv: Vec<String> = std::env::args().skip(1).collect();
    // Usage errors exit 2 (on stderr); --help and --version exit 0 (on stdout).
    let cli = args::parse(&argv).unwrap_or_else(|e| e.exit());
    match run(cli.command) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("raytree: {e}");
            ExitCode::FAILURE
        }
    }
}
