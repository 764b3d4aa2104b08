//! Helpers shared by the integration tests: loading scenes, rendering whole images, walking ray
//! trees, an f64 reference for the camera and the optics (written from the spec, not from the
//! tracer), and a tiny seeded generator for the property tests.
#![allow(dead_code)]

use glam::DVec3;
use raytree::tree::Node;
use raytree::Session;
use serde_json::Value;
use std::path::PathBuf;

/// The 8-bit value of a colour channel as the spec defines it: clamp to [0, 1], ×255, round.
pub fn to8(c: f64) -> u8 {
    (c.clamp(0.0, 1.0) * 255.0).round() as u8
}

pub fn rgb8(c: [f64; 3]) -> [u8; 3] {
    [to8(c[0]), to8(c[1]), to8(c[2])]
}

/// The pixel value expected for the colour `c` computed by hand. Panics if a channel sits within
/// 0.01 of a rounding boundary (the f32 tracer could then legitimately round either way): the
/// test's scene must be changed, not its tolerance.
pub fn expect8(c: [f64; 3]) -> [u8; 3] {
    for v in c {
        if v > 0.0 && v < 1.0 {
            let s = v * 255.0;
            assert!(
                (s - s.floor() - 0.5).abs() > 0.01,
                "test scene error: channel {v} ({s}) is too close to a rounding boundary"
            );
        }
    }
    rgb8(c)
}

/// Whether two pixels are equal, allowing one level where the hand-computed colour `c` lies
/// within 0.01 of a rounding boundary (the f32 tracer may then round the other way).
pub fn pixel_matches(actual: [u8; 3], c: [f64; 3]) -> bool {
    (0..3).all(|k| {
        let s = c[k].clamp(0.0, 1.0) * 255.0;
        let near = (s - s.floor() - 0.5).abs() <= 0.01;
        let e = to8(c[k]);
        actual[k] == e || (near && actual[k].abs_diff(e) <= 1)
    })
}

pub fn session(scene: &Value) -> Session {
    session_str(&scene.to_string())
}

pub fn session_str(src: &str) -> Session {
    match Session::new(src) {
        Ok(s) => s,
        Err(r) => panic!("scene rejected: {:?}", r.errors),
    }
}

/// Renders the whole image through `Session::render_tile`; returns RGBA8 and the counts.
pub fn render(s: &mut Session) -> Vec<u8> {
    let (w, h) = (s.width(), s.height());
    s.render_tile(0, 0, w, h)
}

pub fn pixel(rgba: &[u8], w: u32, x: u32, y: u32) -> [u8; 3] {
    let k = ((y * w + x) * 4) as usize;
    [rgba[k], rgba[k + 1], rgba[k + 2]]
}

pub fn tree(s: &Session, x: u32, y: u32) -> Node {
    s.trace_pixel(x, y).expect("pixel inside the image")
}

/// Every node of the tree, depth first, with its parent (None for the root).
pub fn nodes_with_parent(root: &Node) -> Vec<(&Node, Option<&Node>)> {
    let mut out = vec![(root, None)];
    let mut i = 0;
    while i < out.len() {
        let (n, _) = out[i];
        for c in &n.children {
            out.push((c, Some(n)));
        }
        i += 1;
    }
    out
}

pub fn of_kind<'a>(root: &'a Node, kind: &str) -> Vec<&'a Node> {
    root.walk().into_iter().filter(|n| n.kind == kind).collect()
}

pub fn child<'a>(n: &'a Node, kind: &str) -> &'a Node {
    n.children
        .iter()
        .find(|c| c.kind == kind)
        .unwrap_or_else(|| panic!("no {kind} child in {:?}", n.children))
}

pub fn v(a: [f64; 3]) -> DVec3 {
    DVec3::from(a)
}

pub fn assert_close(a: f64, b: f64, tol: f64, what: &str) {
    assert!(
        (a - b).abs() <= tol,
        "{what}: {a} vs expected {b} (tol {tol})"
    );
}

pub fn assert_vclose(a: [f64; 3], b: DVec3, tol: f64, what: &str) {
    assert!(
        (v(a) - b).abs().max_element() <= tol,
        "{what}: {a:?} vs expected {b:?} (tol {tol})"
    );
}

/// The primary ray direction of pixel (x, y), from the spec: pixel (0,0) is top-left, the ray
/// goes through the pixel's centre, `fov_y_deg` is the full vertical field of view.
pub fn primary_dir(cam: &Value, x: u32, y: u32) -> DVec3 {
    let g = |k: &str| -> DVec3 {
        let a = cam[k].as_array().unwrap();
        DVec3::new(
            a[0].as_f64().unwrap(),
            a[1].as_f64().unwrap(),
            a[2].as_f64().unwrap(),
        )
    };
    let (eye, target, up) = (g("eye"), g("target"), g("up"));
    let w = cam["width"].as_f64().unwrap();
    let h = cam["height"].as_f64().unwrap();
    let tan = (cam["fov_y_deg"].as_f64().unwrap().to_radians() / 2.0).tan();
    let f = (target - eye).normalize();
    let r = f.cross(up).normalize();
    let u = r.cross(f);
    let sx = (2.0 * (x as f64 + 0.5) / w - 1.0) * tan * w / h;
    let sy = (1.0 - 2.0 * (y as f64 + 0.5) / h) * tan;
    (f + sx * r + sy * u).normalize()
}

/// Nearest t > 0 where the ray o + t d meets the sphere (c, r), in f64.
pub fn sphere_t(o: DVec3, d: DVec3, c: DVec3, r: f64) -> Option<f64> {
    let f = o - c;
    let b = f.dot(d);
    let disc = b * b - (f.dot(f) - r * r);
    if disc < 0.0 {
        return None;
    }
    let s = disc.sqrt();
    [-b - s, -b + s].into_iter().find(|&t| t > 1e-9)
}

/// The lecture's Snell's law for unit `d` and unit `n` facing the ray's start: `None` under TIR.
pub fn snell(d: DVec3, n: DVec3, n_in: f64, n_out: f64) -> Option<DVec3> {
    let beta = n_in / n_out;
    let cos_in = -d.dot(n);
    let sin2_out = beta * beta * (1.0 - cos_in * cos_in);
    if sin2_out > 1.0 {
        return None;
    }
    let cos_out = (1.0 - sin2_out).sqrt();
    Some(beta * d + (beta * cos_in - cos_out) * n)
}

pub fn reflect(d: DVec3, n: DVec3) -> DVec3 {
    d - 2.0 * d.dot(n) * n
}

/// The lesson scenes (`lessons/<id>/scene.json`), sorted by id.
pub fn lessons() -> Vec<(String, String)> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../lessons");
    let mut out = Vec::new();
    for e in std::fs::read_dir(&dir).expect("lessons/ exists") {
        let p = e.unwrap().path();
        let scene = p.join("scene.json");
        if scene.is_file() {
            let id = p.file_name().unwrap().to_string_lossy().into_owned();
            out.push((id, std::fs::read_to_string(scene).unwrap()));
        }
    }
    out.sort();
    assert!(!out.is_empty(), "no lessons found in {}", dir.display());
    out
}

/// The scene text with its camera resized.
pub fn resized(src: &str, w: u32, h: u32) -> String {
    let mut v: Value = serde_json::from_str(src).unwrap();
    v["camera"]["width"] = w.into();
    v["camera"]["height"] = h.into();
    v.to_string()
}

/// xorshift64* (Vigna): small, seeded, reproducible.
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Rng {
        Rng(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1)
    }

    pub fn next_u64(&mut self) -> u64 {
        let mut x = self.0;
        x ^= x >> 12;
        x ^= x << 25;
        x ^= x >> 27;
        self.0 = x;
        x.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }

    /// Uniform in [0, 1).
    pub fn f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.f64()
    }

    /// Log-uniform in [lo, hi].
    pub fn log_range(&mut self, lo: f64, hi: f64) -> f64 {
        (lo.ln() + (hi.ln() - lo.ln()) * self.f64()).exp()
    }

    pub fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n as u64) as usize
    }

    /// A uniformly distributed unit vector.
    pub fn unit(&mut self) -> DVec3 {
        loop {
            let p = DVec3::new(
                self.range(-1.0, 1.0),
                self.range(-1.0, 1.0),
                self.range(-1.0, 1.0),
            );
            let l = p.length();
            if l > 1e-3 && l <= 1.0 {
                return p / l;
            }
        }
    }
}
