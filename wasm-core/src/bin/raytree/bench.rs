//! `raytree bench`: time every lesson scene over a grid of settings and measure each render's
//! error against a reference (the f64 build at max_depth 32, min_contribution 0). Timing and
//! process plumbing only; the metrics are `raytree::bench`.

use raytree::bench::{image_error, median, pareto_front, ImageError};
use raytree::options::{OffsetMethod, RenderOptions};
use raytree::render::render_image;
use raytree::scene::load;
use raytree::stats::RayCounts;
use serde::{Deserialize, Serialize};
use std::process::Command;
use std::time::Instant;

pub const MIN_CONTRIBUTIONS: [f64; 5] = [0.0, 1.0 / 1024.0, 1.0 / 256.0, 1.0 / 64.0, 1.0 / 16.0];
pub const OFFSETS: [OffsetMethod; 3] = [
    OffsetMethod::Robust,
    OffsetMethod::Fixed,
    OffsetMethod::None,
];

pub struct BenchArgs {
    pub scenes: Vec<String>,
    pub max_side: u32,
    pub runs: usize,
    pub threads: usize,
    pub max_depth: u32,
    pub with_f64: Option<String>,
    pub reference_png: Option<String>,
    pub json: bool,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Row {
    pub scene: String,
    pub width: u32,
    pub height: u32,
    pub precision: String,
    pub offset: String,
    pub max_depth: u32,
    pub min_contribution: f64,
    pub ms: f64,
    pub rays: Rays,
    pub mrays_per_s: f64,
    pub max_diff: u8,
    pub rmse: f64,
    pub share_over_one: f64,
    pub pareto: bool,
    pub reference: String,
}

#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
pub struct Rays {
    pub primary: u64,
    pub reflected: u64,
    pub transmitted: u64,
    pub shadow: u64,
    pub total: u64,
}

impl From<RayCounts> for Rays {
    fn from(c: RayCounts) -> Self {
        Rays {
            primary: c.primary,
            reflected: c.reflected,
            transmitted: c.transmitted,
            shadow: c.shadow,
            total: c.total(),
        }
    }
}

fn precision() -> &'static str {
    if cfg!(feature = "f64") {
        "f64"
    } else {
        "f32"
    }
}

/// The scene text resized so its longer side is at most `max_side` (aspect kept).
fn sized_scene(path: &str, max_side: u32) -> Result<(String, u32, u32), String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{path}: {e}"))?;
    let mut v: serde_json::Value =
        serde_json::from_str(&text).map_err(|e| format!("{path}: invalid JSON: {e}"))?;
    let cam = v
        .get_mut("camera")
        .and_then(|c| c.as_object_mut())
        .ok_or(format!("{path}: camera: required field is missing"))?;
    let w = cam.get("width").and_then(|x| x.as_u64()).unwrap_or(1) as f64;
    let h = cam.get("height").and_then(|x| x.as_u64()).unwrap_or(1) as f64;
    let scale = (max_side as f64 / w.max(h)).min(1.0);
    let (w, h) = (
        ((w * scale).round() as u32).max(1),
        ((h * scale).round() as u32).max(1),
    );
    cam.insert("width".into(), w.into());
    cam.insert("height".into(), h.into());
    Ok((v.to_string(), w, h))
}

fn read_png(path: &str) -> Result<(u32, u32, Vec<u8>), String> {
    let file = std::fs::File::open(path).map_err(|e| format!("{path}: {e}"))?;
    let mut dec = png::Decoder::new(std::io::BufReader::new(file));
    dec.set_transformations(png::Transformations::EXPAND | png::Transformations::ALPHA);
    let mut reader = dec.read_info().map_err(|e| format!("{path}: {e}"))?;
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader
        .next_frame(&mut buf)
        .map_err(|e| format!("{path}: {e}"))?;
    buf.truncate(info.buffer_size());
    if info.color_type != png::ColorType::Rgba {
        return Err(format!("{path}: expected an RGBA PNG"));
    }
    Ok((info.width, info.height, buf))
}

fn run_tool(bin: &str, args: &[String]) -> Result<String, String> {
    let out = Command::new(bin)
        .args(args)
        .output()
        .map_err(|e| format!("{bin}: {e}"))?;
    if !out.status.success() {
        return Err(format!(
            "{bin} {}: {}",
            args.join(" "),
            String::from_utf8_lossy(&out.stderr)
        ));
    }
    Ok(String::from_utf8_lossy(&out.stdout).into_owned())
}

/// Benchmarks one scene in this build's precision against `reference`.
fn bench_scene(
    a: &BenchArgs,
    path: &str,
    text: &str,
    reference: &[u8],
    reference_name: &str,
) -> Result<Vec<Row>, String> {
    let scene = load(text)
        .map_err(|r| {
            let lines: Vec<String> = r.errors.iter().map(|d| d.to_string()).collect();
            format!("{path}: invalid scene: {}", lines.join("; "))
        })?
        .scene;
    let name = std::path::Path::new(path)
        .parent()
        .and_then(|p| p.file_name())
        .map_or(path.to_string(), |n| n.to_string_lossy().into_owned());
    // The grid, plus the reference's own settings (robust, depth 32, no cutoff): in the f32 build
    // that row is the pure f32-against-f64 error.
    let mut settings = Vec::new();
    for offset in OFFSETS {
        for max_depth in 0..=a.max_depth {
            for min_contribution in MIN_CONTRIBUTIONS {
                settings.push((offset, max_depth, min_contribution));
            }
        }
    }
    settings.push((OffsetMethod::Robust, 32, 0.0));
    let mut rows = Vec::new();
    for (offset, max_depth, min_contribution) in settings {
        let opts = RenderOptions {
            max_depth,
            min_contribution: min_contribution as raytree::real::Real,
            offset,
            ..scene.render
        };
        let mut times = Vec::with_capacity(a.runs);
        let mut last = None;
        for _ in 0..a.runs {
            let start = Instant::now();
            let r = render_image(&scene, &opts, &scene.camera, a.threads);
            times.push(start.elapsed().as_secs_f64());
            last = Some(r);
        }
        let (rgba, counts) = last.expect("runs ≥ 1");
        let seconds = median(&mut times);
        let err: ImageError = image_error(&rgba, reference);
        rows.push(Row {
            scene: name.clone(),
            width: scene.camera.spec.width,
            height: scene.camera.spec.height,
            precision: precision().into(),
            offset: offset.name().into(),
            max_depth,
            min_contribution,
            ms: seconds * 1e3,
            rays: counts.into(),
            mrays_per_s: counts.total() as f64 / seconds.max(1e-9) / 1e6,
            max_diff: err.max_diff,
            rmse: err.rmse,
            share_over_one: err.share_over_one,
            pareto: false,
            reference: reference_name.into(),
        });
    }
    Ok(rows)
}

pub fn run(a: BenchArgs) -> Result<(), String> {
    if a.scenes.is_empty() {
        return Err("bench needs at least one SCENE.json".into());
    }
    let tmp = std::env::temp_dir().join(format!("raytree-bench-{}", std::process::id()));
    std::fs::create_dir_all(&tmp).map_err(|e| e.to_string())?;
    for path in &a.scenes {
        let (text, w, h) = sized_scene(path, a.max_side)?;
        let sized_path = tmp.join("scene.json");
        std::fs::write(&sized_path, &text).map_err(|e| e.to_string())?;
        let sized = sized_path.to_string_lossy().into_owned();
        let ref_png = tmp.join("reference.png").to_string_lossy().into_owned();
        let (reference, reference_name) = if let Some(r) = &a.reference_png {
            (read_png(r)?.2, "given".to_string())
        } else if let Some(bin) = &a.with_f64 {
            let args: Vec<String> = [
                "render",
                &sized,
                "-o",
                &ref_png,
                "--max-depth",
                "32",
                "--min-contribution",
                "0",
                "--offset",
                "robust",
            ]
            .iter()
            .map(|s| s.to_string())
            .collect();
            run_tool(bin, &args)?;
            (
                read_png(&ref_png)?.2,
                "f64, max_depth 32, min_contribution 0".to_string(),
            )
        } else {
            let scene = load(&text)
                .map_err(|_| format!("{path}: invalid scene"))?
                .scene;
            let opts = RenderOptions {
                max_depth: 32,
                min_contribution: 0.0,
                offset: OffsetMethod::Robust,
                ..scene.render
            };
            let (rgba, _) = render_image(&scene, &opts, &scene.camera, 2);
            (
                rgba,
                format!(
                    "{} (no f64 build given), max_depth 32, min_contribution 0",
                    precision()
                ),
            )
        };
        if reference.len() != (w * h * 4) as usize {
            return Err(format!("{path}: the reference image is not {w}x{h}"));
        }
        let mut rows = bench_scene(&a, path, &text, &reference, &reference_name)?;
        if let Some(bin) = &a.with_f64 {
            let args: Vec<String> = vec![
                "bench".into(),
                sized.clone(),
                "--size".into(),
                a.max_side.to_string(),
                "--runs".into(),
                a.runs.to_string(),
                "--threads".into(),
                a.threads.to_string(),
                "--max-depth".into(),
                a.max_depth.to_string(),
                "--reference-png".into(),
                ref_png.clone(),
                "--json".into(),
            ];
            for line in run_tool(bin, &args)?
                .lines()
                .filter(|l| !l.trim().is_empty())
            {
                let mut row: Row =
                    serde_json::from_str(line).map_err(|e| format!("f64 bench output: {e}"))?;
                row.scene = rows[0].scene.clone();
                row.reference = reference_name.clone();
                rows.push(row);
            }
        }
        let points: Vec<(f64, f64)> = rows.iter().map(|r| (r.ms, r.rmse)).collect();
        for (row, on) in rows.iter_mut().zip(pareto_front(&points)) {
            row.pareto = on;
        }
        if a.json {
            for row in &rows {
                println!("{}", serde_json::to_string(row).map_err(|e| e.to_string())?);
            }
        } else {
            print_table(&rows);
        }
    }
    let _ = std::fs::remove_dir_all(&tmp);
    Ok(())
}

fn print_table(rows: &[Row]) {
    let Some(first) = rows.first() else {
        return;
    };
    println!(
        "\n{} ({}x{}); reference: {}; * = Pareto front (no setting is both faster and closer)",
        first.scene, first.width, first.height, first.reference
    );
    println!(
        "{:>4} {:>6} {:>5} {:>9} {:>9} {:>10} {:>9} {:>9} {:>9} {:>9} {:>5} {:>7} {:>7}",
        "prec",
        "offset",
        "depth",
        "min_contr",
        "ms",
        "rays",
        "primary",
        "reflect",
        "transmit",
        "shadow",
        "max",
        "rmse",
        ">1 lvl"
    );
    for r in rows {
        println!(
            "{:>4} {:>6} {:>5} {:>9.5} {:>9.2} {:>10} {:>9} {:>9} {:>9} {:>9} {:>5} {:>7.3} {:>6.2}%{}",
            r.precision,
            r.offset,
            r.max_depth,
            r.min_contribution,
            r.ms,
            r.rays.total,
            r.rays.primary,
            r.rays.reflected,
            r.rays.transmitted,
            r.rays.shadow,
            r.max_diff,
            r.rmse,
            r.share_over_one * 100.0,
            if r.pareto { " *" } else { "" }
        );
    }
}
