//! Helpers shared by the hard-case tests (issue 4): a tiny seeded PRNG, f64 reference geometry,
//! an icosphere mesh and a JSON transform for scene files. No external crates.

#![allow(dead_code)]

use glam::DVec3;
use raytree::geometry::{Ray, Shape};
use raytree::real::{Real, V3};

/// PCG32 (O'Neill, `pcg32_random_r`): small, seeded, reproducible on every platform.
pub struct Pcg {
    state: u64,
    inc: u64,
}

impl Pcg {
    pub fn new(seed: u64) -> Pcg {
        let mut r = Pcg {
            state: 0,
            inc: (seed << 1) | 1,
        };
        r.next_u32();
        r.state = r.state.wrapping_add(0x853c_49e6_748f_ea9b ^ seed);
        r.next_u32();
        r
    }

    pub fn next_u32(&mut self) -> u32 {
        let old = self.state;
        self.state = old
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(self.inc);
        let xorshifted = (((old >> 18) ^ old) >> 27) as u32;
        let rot = (old >> 59) as u32;
        xorshifted.rotate_right(rot)
    }

    /// Uniform in [0, 1) with 53 random bits.
    pub fn f64(&mut self) -> f64 {
        let hi = (self.next_u32() as u64) << 21;
        let lo = (self.next_u32() >> 11) as u64;
        (hi | lo) as f64 / (1u64 << 53) as f64
    }

    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.f64()
    }

    pub fn below(&mut self, n: usize) -> usize {
        (self.f64() * n as f64) as usize % n
    }

    /// Log-uniform in [lo, hi] (both > 0).
    pub fn log_range(&mut self, lo: f64, hi: f64) -> f64 {
        (lo.ln() + (hi.ln() - lo.ln()) * self.f64()).exp()
    }

    /// A uniformly distributed unit vector.
    pub fn unit(&mut self) -> DVec3 {
        let z = self.range(-1.0, 1.0);
        let phi = self.range(0.0, std::f64::consts::TAU);
        let s = (1.0 - z * z).max(0.0).sqrt();
        DVec3::new(s * phi.cos(), s * phi.sin(), z)
    }

    /// A unit vector in the hemisphere around unit `n`, at most `max_angle` radians from it,
    /// uniform in solid angle.
    pub fn in_cone(&mut self, n: DVec3, max_angle: f64) -> DVec3 {
        let cos_max = max_angle.cos();
        let z = self.range(cos_max, 1.0);
        let phi = self.range(0.0, std::f64::consts::TAU);
        let s = (1.0 - z * z).max(0.0).sqrt();
        let (t, b) = frame(n);
        (t * (s * phi.cos()) + b * (s * phi.sin()) + n * z).normalize()
    }
}

/// Two unit vectors completing unit `n` to an orthonormal frame.
pub fn frame(n: DVec3) -> (DVec3, DVec3) {
    let a = if n.x.abs() < 0.9 { DVec3::X } else { DVec3::Y };
    let t = n.cross(a).normalize();
    let b = n.cross(t);
    (t, b)
}

/// f64 world vector to the tracer's precision (rounded per component).
pub fn v(p: DVec3) -> V3 {
    V3::new(p.x as Real, p.y as Real, p.z as Real)
}

/// Tracer vector to f64 (exact).
pub fn d(p: V3) -> DVec3 {
    DVec3::new(p.x as f64, p.y as f64, p.z as f64)
}

pub fn finite(p: V3) -> bool {
    p.x.is_finite() && p.y.is_finite() && p.z.is_finite()
}

/// A ray from `origin` toward `target`, both rounded to the tracer's precision first.
pub fn ray_to(origin: DVec3, target: DVec3) -> Ray {
    let o = v(origin);
    let t = v(target);
    Ray {
        origin: o,
        dir: raytree::real::unit(t - o),
    }
}

/// Distance, in f64, from point `c` to the line of the (exactly represented) ray.
pub fn line_distance(ray: &Ray, c: DVec3) -> f64 {
    let o = d(ray.origin);
    let dir = d(ray.dir).normalize();
    let f = c - o;
    (f - dir * f.dot(dir)).length()
}

/// Ray parameter (for the ray's own, not necessarily unit, direction) of the point closest to `c`.
pub fn closest_t(ray: &Ray, c: DVec3) -> f64 {
    let o = d(ray.origin);
    let dir = d(ray.dir);
    (c - o).dot(dir) / dir.dot(dir)
}

/// A triangle shape from three f64 points: the vertices are rounded to `Real` first and the
/// normal is that of the rounded triangle (computed in f64). `None` if the rounded triangle is
/// degenerate.
pub fn triangle(p: [DVec3; 3]) -> Option<(Shape, [DVec3; 3])> {
    let pv = p.map(v);
    let pd = pv.map(d);
    let n = (pd[1] - pd[0]).cross(pd[2] - pd[0]);
    if !(n.length() > 0.0) {
        return None;
    }
    Some((
        Shape::Triangle {
            p: pv,
            normal: v(n.normalize()),
        },
        pd,
    ))
}

/// f64 reference ray–triangle test (Möller–Trumbore on the exactly represented inputs).
/// Returns `(t, u, v)` of the line's crossing of the triangle's plane, or `None` if parallel.
pub fn tri_ref(ray: &Ray, p: &[DVec3; 3]) -> Option<(f64, f64, f64)> {
    let o = d(ray.origin);
    let dir = d(ray.dir);
    let e1 = p[1] - p[0];
    let e2 = p[2] - p[0];
    let pv = dir.cross(e2);
    let det = e1.dot(pv);
    if det == 0.0 || !det.is_finite() {
        return None;
    }
    let inv = 1.0 / det;
    let s = o - p[0];
    let u = s.dot(pv) * inv;
    let q = s.cross(e1);
    let w = dir.dot(q) * inv;
    let t = e2.dot(q) * inv;
    Some((t, u, w))
}

/// Distance (f64) from point `q` to the closed triangle `p`: the distance to its plane when `q`
/// projects inside it, else to the nearest edge. (Written with edge tests rather than
/// Ericson's Voronoi-region form, whose cancellations lose the answer on needle triangles.)
pub fn point_triangle_distance(q: DVec3, p: &[DVec3; 3]) -> f64 {
    let n = (p[1] - p[0]).cross(p[2] - p[0]);
    let edges = (0..3)
        .map(|k| segment_point_distance(p[k], p[(k + 1) % 3], q))
        .fold(f64::INFINITY, f64::min);
    if !(n.length() > 0.0) {
        return edges;
    }
    let inside = (0..3).all(|k| {
        let (a, b) = (p[k], p[(k + 1) % 3]);
        (b - a).cross(q - a).dot(n) >= 0.0
    });
    if inside {
        ((q - p[0]).dot(n) / n.length()).abs().min(edges)
    } else {
        edges
    }
}

/// Distance (f64) from the segment [a, b] to point `c`.
pub fn segment_point_distance(a: DVec3, b: DVec3, c: DVec3) -> f64 {
    let ab = b - a;
    let t = ((c - a).dot(ab) / ab.dot(ab)).clamp(0.0, 1.0);
    (a + ab * t - c).length()
}

/// An icosphere: the icosahedron subdivided `levels` times, vertices on the unit sphere, faces
/// counter-clockwise seen from outside. Shared vertices are shared by index.
pub fn icosphere(levels: u32) -> (Vec<DVec3>, Vec<[usize; 3]>) {
    let (pos, tris) = raytree::meshgen::icosphere(levels, [0.0; 3], 1.0);
    (pos.into_iter().map(DVec3::from).collect(), tris)
}

/// Applies `p ↦ s·p + t` to every point-valued field of a scene JSON value (camera eye and
/// target, light positions, sphere centres, plane points, triangle vertices, mesh positions, box
/// min/max), scales radii and the `fixed` epsilon by `s`; directions (`up`, `normal`) are kept.
pub fn transform_scene(scene: &mut serde_json::Value, s: f64, t: [f64; 3]) {
    use serde_json::Value;
    fn point(v: &mut Value, s: f64, t: [f64; 3]) {
        if let Some(a) = v.as_array_mut() {
            for (i, c) in a.iter_mut().enumerate() {
                let x = c.as_f64().expect("coordinate");
                *c = serde_json::json!(x * s + t[i]);
            }
        }
    }
    fn scalar(v: &mut Value, s: f64) {
        let x = v.as_f64().expect("number");
        *v = serde_json::json!(x * s);
    }
    if let Some(cam) = scene.get_mut("camera") {
        point(cam.get_mut("eye").expect("eye"), s, t);
        point(cam.get_mut("target").expect("target"), s, t);
    }
    if let Some(Value::Array(lights)) = scene.get_mut("lights") {
        for l in lights {
            point(l.get_mut("position").expect("position"), s, t);
        }
    }
    if let Some(Value::Array(objects)) = scene.get_mut("objects") {
        for o in objects {
            for key in ["center", "point", "min", "max"] {
                if let Some(p) = o.get_mut(key) {
                    point(p, s, t);
                }
            }
            if let Some(r) = o.get_mut("radius") {
                scalar(r, s);
            }
            for key in ["vertices", "positions"] {
                if let Some(Value::Array(ps)) = o.get_mut(key) {
                    for p in ps {
                        point(p, s, t);
                    }
                }
            }
        }
    }
    if let Some(r) = scene.get_mut("render") {
        if let Some(e) = r.get_mut("epsilon") {
            scalar(e, s);
        }
    }
}

/// Loads a scene from a JSON value; panics with the diagnostics if it is invalid.
pub fn load_scene(v: &serde_json::Value) -> raytree::scene::Scene {
    match raytree::scene::load(&v.to_string()) {
        Ok(l) => l.scene,
        Err(r) => panic!("scene does not load: {:?}", r.errors),
    }
}

/// Distance (f64) between the line through `o` along `dir` and the segment [a, b].
pub fn line_segment_distance(o: DVec3, dir: DVec3, a: DVec3, b: DVec3) -> f64 {
    let u = dir.normalize();
    let e = b - a;
    // Project onto the plane perpendicular to the line: the distance is that of the origin
    // (the line's trace) to the projected segment.
    let pa = (a - o) - u * (a - o).dot(u);
    let pe = e - u * e.dot(u);
    let ee = pe.dot(pe);
    let s = if ee > 0.0 {
        (-pa.dot(pe) / ee).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (pa + pe * s).length()
}

/// Distance (f64) between the line of `ray` and the closed triangle `p` (0 if it crosses it).
pub fn line_triangle_distance(ray: &Ray, p: &[DVec3; 3]) -> f64 {
    if let Some((_, u, w)) = tri_ref(ray, p) {
        if u >= 0.0 && w >= 0.0 && u + w <= 1.0 {
            return 0.0;
        }
    }
    let (o, dir) = (d(ray.origin), d(ray.dir));
    (0..3)
        .map(|k| line_segment_distance(o, dir, p[k], p[(k + 1) % 3]))
        .fold(f64::INFINITY, f64::min)
}
