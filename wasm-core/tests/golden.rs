//! Golden images, resvg style: every `lessons/<id>/scene.json` is rendered (at its own size, or
//! reduced to fit 400×300) and compared with `tests/golden/<id>.png`, allowing one level per
//! channel. A failure writes `target/golden-failures/<id>.png` (expected | diff | actual) and
//! reports the number of differing pixels. `RAYTREE_BLESS=1 cargo test --release --test golden`
//! regenerates the references.
//!
//! The references are renders of the default (f32) build; the `f64` feature build skips them.

mod common;

use common::*;
use std::path::{Path, PathBuf};

const TOLERANCE: u8 = 1;
const MAX_W: u32 = 400;
const MAX_H: u32 = 300;

fn golden_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/golden")
}

fn failures_dir() -> PathBuf {
    // CARGO_TARGET_TMPDIR is <target>/tmp.
    PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .parent()
        .unwrap()
        .join("golden-failures")
}

/// The size a lesson is rendered at: its own, or scaled down (keeping the aspect) to fit.
fn golden_size(w: u32, h: u32) -> (u32, u32) {
    if w <= MAX_W && h <= MAX_H {
        return (w, h);
    }
    let s = (MAX_W as f64 / w as f64).min(MAX_H as f64 / h as f64);
    (
        ((w as f64 * s).round() as u32).max(1),
        ((h as f64 * s).round() as u32).max(1),
    )
}

/// RGB8 of the lesson's image at its golden size.
fn render_lesson(src: &str) -> (u32, u32, Vec<u8>) {
    let v: serde_json::Value = serde_json::from_str(src).unwrap();
    let (w, h) = golden_size(
        v["camera"]["width"].as_u64().unwrap() as u32,
        v["camera"]["height"].as_u64().unwrap() as u32,
    );
    let s = session_str(&resized(src, w, h));
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get().min(4));
    let (rgba, _) = raytree::render::render_image(&s.scene, &s.options, &s.camera, threads);
    let rgb = rgba.chunks(4).flat_map(|p| [p[0], p[1], p[2]]).collect();
    (w, h, rgb)
}

fn write_rgb(path: &Path, w: u32, h: u32, rgb: &[u8]) {
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    let file = std::fs::File::create(path).unwrap();
    let mut enc = png::Encoder::new(std::io::BufWriter::new(file), w, h);
    enc.set_color(png::ColorType::Rgb);
    enc.set_depth(png::BitDepth::Eight);
    enc.set_compression(png::Compression::Best);
    enc.set_adaptive_filter(png::AdaptiveFilterType::Adaptive);
    let mut writer = enc.write_header().unwrap();
    writer.write_image_data(rgb).unwrap();
}

fn read_rgb(path: &Path) -> Option<(u32, u32, Vec<u8>)> {
    let file = std::fs::File::open(path).ok()?;
    let mut reader = png::Decoder::new(std::io::BufReader::new(file))
        .read_info()
        .unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!(info.bit_depth, png::BitDepth::Eight);
    let buf = &buf[..info.buffer_size()];
    let rgb = match info.color_type {
        png::ColorType::Rgb => buf.to_vec(),
        png::ColorType::Rgba => buf.chunks(4).flat_map(|p| [p[0], p[1], p[2]]).collect(),
        other => panic!("{}: unexpected colour type {other:?}", path.display()),
    };
    Some((info.width, info.height, rgb))
}

/// Expected | diff | actual, side by side. The diff shows differing pixels in red (brighter for a
/// larger difference) over a dimmed copy of the expected image.
fn write_failure(name: &str, w: u32, h: u32, expected: &[u8], actual: &[u8]) -> PathBuf {
    let mut out = vec![0u8; (3 * w * h * 3) as usize];
    for y in 0..h {
        for x in 0..w {
            let k = ((y * w + x) * 3) as usize;
            let e = &expected[k..k + 3];
            let a = &actual[k..k + 3];
            let d = (0..3).map(|c| e[c].abs_diff(a[c])).max().unwrap();
            let diff = if d > TOLERANCE {
                [128u8.saturating_add(d), 0, 0]
            } else {
                [e[0] / 4, e[1] / 4, e[2] / 4]
            };
            for (panel, px) in [(0, e), (1, &diff[..]), (2, a)] {
                let o = ((y * 3 * w + panel * w + x) * 3) as usize;
                out[o..o + 3].copy_from_slice(px);
            }
        }
    }
    let path = failures_dir().join(format!("{name}.png"));
    write_rgb(&path, 3 * w, h, &out);
    path
}

#[test]
fn lessons_match_their_golden_images() {
    if cfg!(feature = "f64") {
        eprintln!("golden images are f32 renders: skipped in the f64 build");
        return;
    }
    let bless = std::env::var("RAYTREE_BLESS").is_ok_and(|v| v == "1");
    let mut problems = Vec::new();
    let lessons = lessons();
    for (id, src) in &lessons {
        let (w, h, actual) = render_lesson(src);
        let path = golden_dir().join(format!("{id}.png"));
        if bless {
            write_rgb(&path, w, h, &actual);
            continue;
        }
        let Some((ew, eh, expected)) = read_rgb(&path) else {
            problems.push(format!(
                "{id}: no reference {} (run with RAYTREE_BLESS=1)",
                path.display()
            ));
            continue;
        };
        if (ew, eh) != (w, h) {
            problems.push(format!("{id}: reference is {ew}x{eh}, render is {w}x{h}"));
            continue;
        }
        let differing = expected
            .chunks(3)
            .zip(actual.chunks(3))
            .filter(|(e, a)| (0..3).any(|c| e[c].abs_diff(a[c]) > TOLERANCE))
            .count();
        // A stale failure image from an earlier run would mislead.
        let _ = std::fs::remove_file(failures_dir().join(format!("{id}.png")));
        if differing > 0 {
            let out = write_failure(id, w, h, &expected, &actual);
            problems.push(format!(
                "{id}: {differing} of {} pixels differ by more than {TOLERANCE} (see {})",
                w * h,
                out.display()
            ));
        }
    }
    if bless {
        eprintln!(
            "blessed {} golden images in {}",
            lessons.len(),
            golden_dir().display()
        );
        return;
    }
    // Every reference belongs to a lesson (a renamed lesson must not leave a stale image behind).
    for e in std::fs::read_dir(golden_dir()).unwrap() {
        let p = e.unwrap().path();
        let stem = p.file_stem().unwrap().to_string_lossy().into_owned();
        if p.extension().is_some_and(|x| x == "png") && !lessons.iter().any(|(id, _)| *id == stem) {
            problems.push(format!("{}: no lesson of that name", p.display()));
        }
    }
    assert!(
        problems.is_empty(),
        "golden images:\n{}",
        problems.join("\n")
    );
}

#[test]
fn golden_sizes_fit_the_limit() {
    assert_eq!(golden_size(400, 300), (400, 300));
    assert_eq!(golden_size(512, 512), (300, 300));
    assert_eq!(golden_size(800, 300), (400, 150));
    assert_eq!(golden_size(64, 48), (64, 48));
}

#[test]
fn a_changed_image_is_caught_and_shown() {
    // The comparison itself: one pixel off by 2 levels is a failure, off by 1 is not.
    let e = vec![100u8; 4 * 3 * 3];
    let mut a = e.clone();
    a[0] = 101;
    let count = |a: &[u8]| {
        e.chunks(3)
            .zip(a.chunks(3))
            .filter(|(e, a)| (0..3).any(|c| e[c].abs_diff(a[c]) > TOLERANCE))
            .count()
    };
    assert_eq!(count(&a), 0);
    a[5] = 102;
    assert_eq!(count(&a), 1);
    let path = write_failure("self-test", 4, 3, &e, &a);
    let (w, h, img) = read_rgb(&path).unwrap();
    assert_eq!((w, h), (12, 3));
    assert_eq!(
        &img[5 * 3..5 * 3 + 3],
        &[130, 0, 0],
        "the diff panel marks the pixel"
    );
    assert_eq!(
        &img[4 * 3..4 * 3 + 3],
        &[25, 25, 25],
        "an equal pixel is dimmed"
    );
    std::fs::remove_file(path).unwrap();
}
