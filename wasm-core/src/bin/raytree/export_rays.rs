//! `raytree export-rays`: a mesh scene's triangles and rays, with this tracer's own closest hits
//! and its single-ray closest-hit speed, for the Embree comparison of `npm run bench:perf`
//! (`bench/embree-bench.c` reads the file, traces the same rays with Embree and checks that the
//! hits agree ray by ray).
//!
//! The speed is timed twice: one ray at a time (`Scene::closest_hit`), and in packets of four
//! (`Scene::closest_hit4`: 2×2 pixel blocks of the primary rays, 4 consecutive bounce rays), after
//! checking that the packet path gives every ray the single path's hit bit for bit (else the
//! command fails). The JSON printed has both: `<set>.mrays_per_s` and `<set>.packet.mrays_per_s`.
//!
//! The rays are the tracer's own: the primary ray of every pixel (row-major, in the scene's local
//! frame, re-centred on the eye, exactly as `get_color` receives them), then, with `--bounce`,
//! one mirror bounce of every primary ray that hits: the reflected direction about the normal
//! turned toward the ray, from the robust-offset origin (what `cast_child` casts). Only triangles
//! are exported (a mesh or box scene); another primitive kind is refused, since Embree would not
//! see it and the hits could not agree.
//!
//! File layout (little-endian; every real number an f32, the tracer's own precision):
//! - magic `RTRAYS1\0` (8 bytes); `u32` triangle count; `u32` width; `u32` height; `u32` ray
//!   set count (1, or 2 with `--bounce`);
//! - per triangle: its three vertices (9 × f32), in the order of the scene's primitives (so a
//!   primitive index is a triangle index);
//! - per ray set: `u32` ray count; per ray `origin` (3 × f32), `dir` (3 × f32, unit), `t_max`
//!   (f32, +∞); then per ray this tracer's hit: `u32` triangle (`u32::MAX` for a miss) and `t`
//!   (f32, +∞ for a miss).

// `Real` is f32 by default and f64 with `--features f64`; the file holds f32 in both builds.
#![allow(clippy::unnecessary_cast)]

use raytree::geometry::{Ray, Shape};
use raytree::offset::offset_origin;
use raytree::optics::reflect;
use raytree::options::OffsetMethod;
use raytree::real::Real;
use raytree::scene::Scene;
use std::io::Write;
use std::time::Instant;

/// One set of rays and this tracer's hits for them.
struct RaySet {
    name: &'static str,
    rays: Vec<Ray>,
    hits: Vec<(u32, f32)>,
}

fn closest(scene: &Scene, ray: &Ray) -> (u32, f32) {
    match scene.closest_hit(ray, Real::INFINITY) {
        Some((h, i)) => (i, h.t as f32),
        None => (u32::MAX, f32::INFINITY),
    }
}

/// Best-of-`rounds` seconds of one closest-hit query per ray, each round at least ~0.2 s (the
/// set repeated), so a short set is not timed below the clock's resolution.
fn time_closest(scene: &Scene, rays: &[Ray], rounds: u32) -> (f64, u64) {
    let mut best = f64::INFINITY;
    let mut reps = 1u64;
    let mut sink = 0u64;
    for _ in 0..rounds {
        loop {
            let t0 = Instant::now();
            for _ in 0..reps {
                for r in rays {
                    sink = sink.wrapping_add(closest(scene, r).0 as u64);
                }
            }
            let s = t0.elapsed().as_secs_f64();
            if s < 0.2 && reps < 1 << 20 {
                reps *= 2;
                continue;
            }
            best = best.min(s / reps as f64);
            break;
        }
    }
    std::hint::black_box(sink);
    (best, reps)
}

/// A set's rays in packets of four, as indices into the set (`usize::MAX` for an unused lane):
/// 2×2 pixel blocks for primary rays (`w`×`h` row-major; lanes (x, y), (x+1, y), (x, y+1),
/// (x+1, y+1), the last column or row of an odd size half empty), 4 consecutive rays otherwise
/// (as the Embree program groups them for `rtcIntersect4`).
fn packets(n: usize, block: Option<(u32, u32)>) -> Vec<[usize; 4]> {
    match block {
        Some((w, h)) => {
            let mut out = Vec::with_capacity(n.div_ceil(4));
            for y in (0..h).step_by(2) {
                for x in (0..w).step_by(2) {
                    out.push(std::array::from_fn(|l| {
                        let (px, py) = (x + (l % 2) as u32, y + (l / 2) as u32);
                        if px < w && py < h {
                            (py * w + px) as usize
                        } else {
                            usize::MAX
                        }
                    }));
                }
            }
            out
        }
        None => (0..n)
            .step_by(4)
            .map(|i| std::array::from_fn(|l| if i + l < n { i + l } else { usize::MAX }))
            .collect(),
    }
}

/// The packets' rays and active masks.
fn packet_rays(rays: &[Ray], packets: &[[usize; 4]]) -> Vec<([Ray; 4], u32)> {
    packets
        .iter()
        .map(|p| {
            let mut mask = 0;
            let r = std::array::from_fn(|l| match rays.get(p[l]) {
                Some(r) => {
                    mask |= 1 << l;
                    *r
                }
                None => rays[p[0]],
            });
            (r, mask)
        })
        .collect()
}

/// Whether every lane of every packet got `Scene::closest_hit`'s hit, all its fields bit for bit.
fn packets_agree(scene: &Scene, rays: &[Ray], packets: &[[usize; 4]]) -> Result<(), String> {
    let bits = |h: Option<(raytree::geometry::GeomHit, u32)>| {
        h.map(|(g, i)| {
            let v = |v: raytree::real::V3| v.to_array().map(|x| x.to_bits());
            (
                i,
                g.t.to_bits(),
                v(g.point),
                v(g.p_error),
                v(g.front_normal),
            )
        })
    };
    for (p, (r, mask)) in packets.iter().zip(packet_rays(rays, packets)) {
        let got = scene.closest_hit4(&r, [Real::INFINITY; 4], mask);
        for l in 0..4 {
            if mask & (1 << l) != 0
                && bits(got[l]) != bits(scene.closest_hit(&r[l], Real::INFINITY))
            {
                return Err(format!(
                    "export-rays: the packet path's hit for ray {} differs from the single path's",
                    p[l]
                ));
            }
        }
    }
    Ok(())
}

/// `time_closest` for the packet path: one `closest_hit4` per packet.
fn time_packets(scene: &Scene, packets: &[([Ray; 4], u32)], rounds: u32) -> (f64, u64) {
    let mut best = f64::INFINITY;
    let mut reps = 1u64;
    let mut sink = 0u64;
    for _ in 0..rounds {
        loop {
            let t0 = Instant::now();
            for _ in 0..reps {
                for (r, mask) in packets {
                    for h in scene.closest_hit4(r, [Real::INFINITY; 4], *mask) {
                        sink = sink.wrapping_add(h.map_or(u32::MAX, |h| h.1) as u64);
                    }
                }
            }
            let s = t0.elapsed().as_secs_f64();
            if s < 0.2 && reps < 1 << 20 {
                reps *= 2;
                continue;
            }
            best = best.min(s / reps as f64);
            break;
        }
    }
    std::hint::black_box(sink);
    (best, reps)
}

pub fn export(scene: &Scene, bounce: bool, out: &str, rounds: u32) -> Result<String, String> {
    let mut tris = Vec::with_capacity(scene.prims.len());
    for (i, p) in scene.prims.iter().enumerate() {
        match &p.shape {
            Shape::Triangle { p, .. } => tris.push(*p),
            other => {
                let kind = match other {
                    Shape::Sphere { .. } => "sphere",
                    Shape::Plane { .. } => "plane",
                    Shape::Triangle { .. } => unreachable!(),
                };
                return Err(format!(
                    "export-rays traces triangles only (meshes and boxes); objects[{}] is a {kind}",
                    scene.prims[i].object
                ));
            }
        }
    }
    let (w, h) = (scene.camera.spec.width, scene.camera.spec.height);
    let mut primary = RaySet {
        name: "primary",
        rays: Vec::with_capacity((w * h) as usize),
        hits: Vec::new(),
    };
    for y in 0..h {
        for x in 0..w {
            primary.rays.push(scene.camera.primary_ray(x, y));
        }
    }
    primary.hits = primary.rays.iter().map(|r| closest(scene, r)).collect();
    let mut sets = vec![primary];
    if bounce {
        let mut b = RaySet {
            name: "bounce",
            rays: Vec::new(),
            hits: Vec::new(),
        };
        for r in &sets[0].rays {
            if let Some((hit, _)) = scene.closest_hit(r, Real::INFINITY) {
                let (_, n) = hit.facing(r.dir);
                let origin = offset_origin(hit.point, hit.p_error, n, OffsetMethod::Robust, 0.0);
                b.rays.push(Ray {
                    origin,
                    dir: reflect(r.dir, n),
                });
            }
        }
        b.hits = b.rays.iter().map(|r| closest(scene, r)).collect();
        sets.push(b);
    }

    let mut f =
        std::io::BufWriter::new(std::fs::File::create(out).map_err(|e| format!("{out}: {e}"))?);
    let mut bytes: Vec<u8> = Vec::new();
    bytes.extend_from_slice(b"RTRAYS1\0");
    for v in [tris.len() as u32, w, h, sets.len() as u32] {
        bytes.extend_from_slice(&v.to_le_bytes());
    }
    let put = |bytes: &mut Vec<u8>, x: Real| bytes.extend_from_slice(&(x as f32).to_le_bytes());
    for t in &tris {
        for p in t {
            for i in 0..3 {
                put(&mut bytes, p[i]);
            }
        }
    }
    for s in &sets {
        bytes.extend_from_slice(&(s.rays.len() as u32).to_le_bytes());
        for r in &s.rays {
            for i in 0..3 {
                put(&mut bytes, r.origin[i]);
            }
            for i in 0..3 {
                put(&mut bytes, r.dir[i]);
            }
            put(&mut bytes, Real::INFINITY);
        }
        for &(i, t) in &s.hits {
            bytes.extend_from_slice(&i.to_le_bytes());
            bytes.extend_from_slice(&t.to_le_bytes());
        }
    }
    f.write_all(&bytes)
        .and_then(|_| f.flush())
        .map_err(|e| format!("{out}: {e}"))?;

    // This tracer's closest-hit speed over the same rays, one thread: one ray at a time, and in
    // packets of four (`Scene::closest_hit4`), checked first to give every ray its own hit.
    let mut report = serde_json::json!({
        "triangles": tris.len(),
        "width": w,
        "height": h,
        "acceleration": scene.accel_info().0,
    });
    for s in &sets {
        let (secs, reps) = time_closest(scene, &s.rays, rounds);
        let hits = s.hits.iter().filter(|h| h.0 != u32::MAX).count();
        report[s.name] = serde_json::json!({
            "rays": s.rays.len(),
            "hits": hits,
            "seconds": secs,
            "mrays_per_s": s.rays.len() as f64 / secs / 1e6,
            "repeats": reps,
        });
        let block = (s.name == "primary").then_some((w, h));
        let groups = packets(s.rays.len(), block);
        packets_agree(scene, &s.rays, &groups)?;
        let (secs, reps) = time_packets(scene, &packet_rays(&s.rays, &groups), rounds);
        report[s.name]["packet"] = serde_json::json!({
            "grouping": if block.is_some() { "2x2 pixel blocks" } else { "4 consecutive rays" },
            "packets": groups.len(),
            "seconds": secs,
            "mrays_per_s": s.rays.len() as f64 / secs / 1e6,
            "repeats": reps,
        });
    }
    Ok(report.to_string())
}
