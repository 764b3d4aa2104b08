//! The secondary rays: reflection (direction and weight), Snell's law against the lecture's
//! formula, total internal reflection, entering and leaving thick objects (sphere, box, a mesh
//! written out as positions/triangles), both offsets, both stopping conditions, the absence of
//! rays whose coefficient is zero, and the ray counts.

mod common;

use common::*;
use glam::DVec3;
use raytree::stats::RayCounts;
use raytree::tree::Node;
use serde_json::{json, Value};

fn cam(eye: [f64; 3], target: [f64; 3]) -> Value {
    json!({"eye": eye, "target": target, "up": [0, 1, 0], "fov_y_deg": 40, "width": 9, "height": 9})
}

fn glass() -> Value {
    json!({"specular": 0.1, "transmission": 0.9, "ior": 1.5})
}

fn one_object(camera: Value, object: Value, material: Value) -> Value {
    json!({
        "camera": camera, "background": [0.1, 0.2, 0.3], "ambient": [0.2, 0.2, 0.2],
        "lights": [], "materials": {"m": material}, "objects": [object],
        "render": {"max_depth": 6, "min_contribution": 0.0001}
    })
}

fn hit(n: &Node) -> &raytree::tree::HitNode {
    n.hit
        .as_ref()
        .unwrap_or_else(|| panic!("{} ray should hit", n.kind))
}

// ---------------------------------------------------------------------------------------------
// Reflection

/// A mirror sphere at the origin and a mirror plane at z = 10 facing it: the centre ray bounces
/// along the z axis between them until a stopping condition prunes it.
fn mirror_chain(s1: [f64; 3], s2: f64, max_depth: u32, min_contribution: f64) -> Value {
    json!({
        "camera": cam([0.0, 0.0, 5.0], [0.0, 0.0, 0.0]),
        "background": [0, 0, 0], "ambient": [0.5, 0.6, 0.7], "lights": [],
        "materials": {"s": {"ambient": 0.1, "specular": s1}, "p": {"ambient": 0.2, "specular": s2}},
        "objects": [{"type": "sphere", "center": [0, 0, 0], "radius": 1, "material": "s"},
                    {"type": "plane", "point": [0, 0, 10], "normal": [0, 0, -1], "material": "p"}],
        "render": {"max_depth": max_depth, "min_contribution": min_contribution}
    })
}

/// The reflected chain from the root: the root, its reflected child, that one's, ….
fn chain(root: &Node) -> Vec<&Node> {
    let mut out = vec![root];
    while let Some(r) = out
        .last()
        .unwrap()
        .children
        .iter()
        .find(|c| c.kind == "reflected")
    {
        out.push(r);
    }
    out
}

const S1: [f64; 3] = [0.1, 0.5, 0.2];
const S2: f64 = 0.8;

#[test]
fn reflected_weight_is_parent_weight_times_specular_per_channel() {
    let s = session(&mirror_chain(S1, S2, 8, 0.0));
    let t = tree(&s, 4, 4);
    let c = chain(&t);
    assert_eq!(c.len(), 10, "depths 0..=8 cast, depth 9 pruned");
    let mut w = DVec3::ONE;
    for (k, n) in c.iter().enumerate() {
        assert_eq!(n.depth as usize, k);
        assert_vclose(n.weight, w, 1e-6, &format!("weight at depth {k}"));
        // The object at depth k: the sphere at even depths, the plane at odd ones.
        let ks = if k.is_multiple_of(2) {
            v(S1)
        } else {
            DVec3::splat(S2)
        };
        w *= ks;
    }
    assert_vclose(t.weight, DVec3::ONE, 0.0, "the primary ray's weight is 1");
}

#[test]
fn reflected_direction_is_d_minus_2_d_dot_n_n() {
    // A mirror sphere seen off-centre: check every hitting pixel against the f64 formula.
    let scene = one_object(
        cam([0.0, 0.0, 5.0], [0.0, 0.0, 0.0]),
        json!({"type": "sphere", "center": [0, 0, 0], "radius": 1, "material": "m"}),
        json!({"specular": 0.7}),
    );
    let s = session(&scene);
    let eye = DVec3::new(0.0, 0.0, 5.0);
    let mut checked = 0;
    for y in 0..9 {
        for x in 0..9 {
            let d = primary_dir(&scene["camera"], x, y);
            let Some(th) = sphere_t(eye, d, DVec3::ZERO, 1.0) else {
                continue;
            };
            let p = eye + th * d;
            let n = p.normalize();
            if -d.dot(n) < 0.05 {
                continue;
            }
            let t = tree(&s, x, y);
            let r = child(&t, "reflected");
            let want = reflect(d, n);
            assert_vclose(r.direction.unwrap(), want, 2e-5, "reflected direction");
            assert_vclose(r.surface_point.unwrap(), p, 1e-5, "leaves from P");
            assert_vclose(r.weight, DVec3::splat(0.7), 1e-7, "weight ks");
            assert_eq!(r.depth, 1);
            checked += 1;
        }
    }
    assert!(checked >= 9);
}

// ---------------------------------------------------------------------------------------------
// Snell's law, entering and leaving a glass sphere

#[test]
fn snell_through_a_glass_sphere_enters_then_leaves() {
    // Eye (0.5, 0.2, 5) looking straight down −z: the centre ray hits the unit sphere at
    // P = (0.5, 0.2, √0.71), N = P.
    let scene = one_object(
        cam([0.5, 0.2, 5.0], [0.5, 0.2, 0.0]),
        json!({"type": "sphere", "center": [0, 0, 0], "radius": 1, "material": "m"}),
        glass(),
    );
    let s = session(&scene);
    let root = tree(&s, 4, 4);
    let d = DVec3::new(0.0, 0.0, -1.0);
    let p = DVec3::new(0.5, 0.2, 0.71f64.sqrt());
    let n = p;
    let h = hit(&root);
    assert_vclose(h.point, p, 1e-5, "entry point");
    assert_vclose(h.normal, n, 1e-5, "entry normal (outward, facing the eye)");
    assert!(h.entering, "the primary ray enters");
    assert_eq!((h.n_in, h.n_out), (1.0, 1.5));
    assert!(v(h.normal).dot(v(root.direction.unwrap())) <= 0.0);
    // The refraction record, by hand.
    let cos_in = -d.dot(n);
    let sin2_out = (1.0f64 / 1.5).powi(2) * (1.0 - cos_in * cos_in);
    let r = h.refraction.as_ref().expect("glass records Snell's law");
    assert_close(r.beta, 1.0 / 1.5, 1e-6, "beta");
    assert_close(r.cos_in, cos_in, 1e-5, "cos_in");
    assert_close(r.sin2_out, sin2_out, 1e-5, "sin2_out");
    assert_close(
        r.theta_in_deg,
        cos_in.acos().to_degrees(),
        1e-3,
        "theta_in_deg",
    );
    assert_close(
        r.theta_out_deg.unwrap(),
        sin2_out.sqrt().asin().to_degrees(),
        1e-3,
        "theta_out_deg",
    );
    assert!(!r.tir);

    // The transmitted direction: βd + (β cosθin − cosθout)N.
    let tr = child(&root, "transmitted");
    let t_dir = snell(d, n, 1.0, 1.5).unwrap();
    let got = v(tr.direction.unwrap());
    assert_vclose(tr.direction.unwrap(), t_dir, 1e-5, "transmitted direction");
    assert_close(got.length(), 1.0, 1e-5, "unit direction");
    // Snell's law itself: n_in sinθin = n_out sinθout.
    assert_close(
        d.cross(n).length(),
        1.5 * got.cross(n).length(),
        1e-5,
        "Snell",
    );
    assert_vclose(tr.weight, DVec3::splat(0.9), 1e-7, "weight kt");

    // Inside: the child meets the far side at Q = P − 2(P·T)T and leaves.
    let q = p - 2.0 * p.dot(t_dir) * t_dir;
    let h2 = hit(tr);
    assert_vclose(h2.point, q, 1e-5, "exit point");
    assert!(!h2.entering, "the transmitted ray leaves");
    assert_eq!((h2.n_in, h2.n_out), (1.5, 1.0));
    assert_vclose(
        h2.normal,
        -q,
        1e-5,
        "the normal faces the ray's start (inward)",
    );
    assert!(v(h2.normal).dot(got) <= 0.0);
    assert_close(h2.refraction.as_ref().unwrap().beta, 1.5, 1e-6, "beta out");
    let out = child(tr, "transmitted");
    let t2 = snell(t_dir, -q, 1.5, 1.0).expect("a sphere gives back the entry angle: no TIR");
    assert_vclose(out.direction.unwrap(), t2, 2e-5, "outgoing direction");
    // By symmetry the exit angle equals the entry angle.
    assert_close(t2.dot(q), -d.dot(n), 1e-9, "exit angle");
    assert_vclose(out.weight, DVec3::splat(0.81), 1e-6, "weight kt²");
    // Its reflected sibling (internal reflection) stays inside: it leaves on the normal's side.
    let inner = child(tr, "reflected");
    assert_vclose(
        inner.direction.unwrap(),
        reflect(t_dir, -q),
        2e-5,
        "inner mirror",
    );
    assert!(
        !hit(inner).entering,
        "an internal reflection meets the sphere from inside"
    );
}

#[test]
fn total_internal_reflection_inside_a_sphere_prunes_the_transmitted_child() {
    // The eye inside the glass sphere at (0.9, 0, 0), looking down −z: the ray meets the surface
    // at (0.9, 0, −√0.19) with cos θin = √0.19, so sin²θout = 1.5²·0.81 = 1.8225 > 1.
    let scene = one_object(
        cam([0.9, 0.0, 0.0], [0.9, 0.0, -1.0]),
        json!({"type": "sphere", "center": [0, 0, 0], "radius": 1, "material": "m"}),
        glass(),
    );
    let mut s = session(&scene);
    let root = tree(&s, 4, 4);
    let h = hit(&root);
    assert!(!h.entering, "a ray from inside leaves");
    assert_eq!((h.n_in, h.n_out), (1.5, 1.0));
    assert_vclose(
        h.normal,
        DVec3::new(-0.9, 0.0, 0.19f64.sqrt()),
        1e-5,
        "normal",
    );
    let r = h.refraction.as_ref().unwrap();
    assert!(r.tir);
    assert_close(r.sin2_out, 1.8225, 1e-4, "sin2_out");
    assert!(r.theta_out_deg.is_none());
    let tr = child(&root, "transmitted");
    assert_eq!(tr.pruned, Some("total_internal_reflection"));
    assert!(tr.direction.is_none(), "no transmitted direction under TIR");
    assert!(tr.hit.is_none() && tr.children.is_empty());
    assert_vclose(
        tr.weight,
        DVec3::splat(0.9),
        1e-7,
        "the weight it would have had",
    );
    assert_vclose(
        root.terms.as_ref().unwrap().transmitted,
        DVec3::ZERO,
        0.0,
        "no term",
    );
    // Inside a sphere the angle is kept by every internal reflection: TIR all the way down, so the
    // pixel casts no transmitted ray at all.
    for n in of_kind(&root, "transmitted") {
        assert_eq!(n.pruned, Some("total_internal_reflection"));
    }
    let _ = s.render_tile(4, 4, 1, 1);
    assert_eq!(s.last_counts.transmitted, 0);
    assert_eq!(
        s.last_counts.reflected as usize,
        of_kind(&root, "reflected")
            .iter()
            .filter(|n| n.pruned.is_none())
            .count()
    );
}

/// The glass box [−1, 1]³ seen with the eye at its centre, looking along `target`.
fn inside_box(target: [f64; 3]) -> Value {
    one_object(
        cam([0.0, 0.0, 0.0], target),
        json!({"type": "box", "min": [-1, -1, -1], "max": [1, 1, 1], "material": "m"}),
        glass(),
    )
}

#[test]
fn total_internal_reflection_leaving_a_box() {
    // d ∝ (1, 0.8, −1.2) meets the face z = −1 first, at (5/6, 2/3, −1), with
    // cos θin = 1.2/√3.08 ≈ 0.684 (θin ≈ 46.9° > the critical 41.8°).
    let s = session(&inside_box([1.0, 0.8, -1.2]));
    let root = tree(&s, 4, 4);
    let d = DVec3::new(1.0, 0.8, -1.2).normalize();
    let h = hit(&root);
    assert_vclose(h.point, DVec3::new(5.0 / 6.0, 2.0 / 3.0, -1.0), 1e-5, "hit");
    assert_vclose(h.normal, DVec3::Z, 1e-6, "normal faces the ray's start");
    assert!(!h.entering);
    assert_eq!((h.n_in, h.n_out), (1.5, 1.0));
    assert_eq!(h.object_type, "box");
    assert!(h.triangle.is_some());
    let cos_in = -d.dot(DVec3::Z);
    let sin2 = 2.25 * (1.0 - cos_in * cos_in);
    assert!(sin2 > 1.0 && snell(d, DVec3::Z, 1.5, 1.0).is_none());
    let r = h.refraction.as_ref().unwrap();
    assert!(r.tir);
    assert_close(r.sin2_out, sin2, 1e-5, "sin2_out");
    let tr = child(&root, "transmitted");
    assert_eq!(tr.pruned, Some("total_internal_reflection"));
    assert!(tr.direction.is_none());
    // The internally reflected ray is cast and stays inside.
    let rf = child(&root, "reflected");
    assert!(rf.pruned.is_none());
    assert_vclose(
        rf.direction.unwrap(),
        reflect(d, DVec3::Z),
        1e-5,
        "TIR mirror",
    );
    assert!(!hit(rf).entering);
}

#[test]
fn below_the_critical_angle_the_ray_leaves_the_box() {
    // d ∝ (1, 0.8, −1.6): cos θin = 1.6/√4.2 ≈ 0.781 (θin ≈ 38.7° < 41.8°).
    let s = session(&inside_box([1.0, 0.8, -1.6]));
    let root = tree(&s, 4, 4);
    let d = DVec3::new(1.0, 0.8, -1.6).normalize();
    let tr = child(&root, "transmitted");
    assert!(tr.pruned.is_none(), "{:?}", tr.pruned);
    let want = snell(d, DVec3::Z, 1.5, 1.0).unwrap();
    assert_vclose(tr.direction.unwrap(), want, 1e-5, "leaving direction");
    assert!(!hit(&root).refraction.as_ref().unwrap().tir);
}

#[test]
fn through_a_glass_box_enters_then_leaves() {
    // Eye (0.3, 0.4, 5) toward the origin: the centre ray enters the top face z = 1 at
    // (0.06, 0.08, 1) and leaves through z = −1 parallel to where it came from (a slab).
    let scene = one_object(
        cam([0.3, 0.4, 5.0], [0.0, 0.0, 0.0]),
        json!({"type": "box", "min": [-1, -1, -1], "max": [1, 1, 1], "material": "m"}),
        glass(),
    );
    let s = session(&scene);
    let root = tree(&s, 4, 4);
    let d = DVec3::new(-0.3, -0.4, -5.0).normalize();
    let p = DVec3::new(0.06, 0.08, 1.0);
    let h = hit(&root);
    assert_vclose(h.point, p, 1e-5, "entry");
    assert!(h.entering);
    assert_eq!((h.n_in, h.n_out), (1.0, 1.5));
    assert_vclose(h.normal, DVec3::Z, 1e-6, "outward normal faces the eye");
    let tr = child(&root, "transmitted");
    let t_dir = snell(d, DVec3::Z, 1.0, 1.5).unwrap();
    assert_vclose(tr.direction.unwrap(), t_dir, 1e-5, "refracted in");
    let q = p + t_dir * (2.0 / -t_dir.z);
    let h2 = hit(tr);
    assert_vclose(h2.point, q, 1e-5, "exit");
    assert!(!h2.entering);
    assert_eq!((h2.n_in, h2.n_out), (1.5, 1.0));
    assert_vclose(
        h2.normal,
        DVec3::Z,
        1e-6,
        "normal facing the start (inward at z = −1)",
    );
    assert!(v(h2.normal).dot(t_dir) <= 0.0);
    let out = child(tr, "transmitted");
    assert_vclose(
        out.direction.unwrap(),
        d,
        2e-5,
        "a slab gives back the direction",
    );
    assert!(out.hit.is_none());
}

/// The regular octahedron |x| + |y| + |z| = 1 as an explicit mesh, counter-clockwise from outside.
fn octahedron() -> Value {
    let positions = [
        [1, 0, 0],
        [-1, 0, 0],
        [0, 1, 0],
        [0, -1, 0],
        [0, 0, 1],
        [0, 0, -1],
    ];
    let mut tris = Vec::new();
    for sx in [1, -1] {
        for sy in [1, -1] {
            for sz in [1, -1] {
                let a = if sx > 0 { 0 } else { 1 };
                let b = if sy > 0 { 2 } else { 3 };
                let c = if sz > 0 { 4 } else { 5 };
                tris.push(if sx * sy * sz > 0 {
                    [a, b, c]
                } else {
                    [a, c, b]
                });
            }
        }
    }
    json!({"type": "mesh", "positions": positions, "triangles": tris, "material": "m"})
}

#[test]
fn through_a_closed_mesh_enters_then_leaves() {
    let scene = one_object(cam([0.2, 0.3, 5.0], [0.2, 0.3, 0.0]), octahedron(), glass());
    let s = session(&scene);
    assert!(s.warnings.is_empty(), "closed, outward: {:?}", s.warnings);
    let root = tree(&s, 4, 4);
    let d = DVec3::new(0.0, 0.0, -1.0);
    let p = DVec3::new(0.2, 0.3, 0.5);
    let n1 = DVec3::ONE.normalize();
    let h = hit(&root);
    assert_eq!(h.object_type, "mesh");
    assert_vclose(h.point, p, 1e-5, "entry on x + y + z = 1");
    assert_vclose(h.normal, n1, 1e-5, "outward face normal");
    assert!(h.entering);
    assert_eq!((h.n_in, h.n_out), (1.0, 1.5));
    let tr = child(&root, "transmitted");
    let t_dir = snell(d, n1, 1.0, 1.5).unwrap();
    assert_vclose(tr.direction.unwrap(), t_dir, 1e-5, "refracted in");
    // The exit: the nearest face plane s·x = 1 the ray approaches.
    let mut best: Option<(f64, DVec3)> = None;
    for sx in [1.0, -1.0] {
        for sy in [1.0, -1.0] {
            for sz in [1.0, -1.0] {
                let sv = DVec3::new(sx, sy, sz);
                let den = sv.dot(t_dir);
                if den <= 1e-12 {
                    continue;
                }
                let t = (1.0 - sv.dot(p)) / den;
                if t > 1e-9 && best.is_none_or(|(bt, _)| t < bt) {
                    best = Some((t, sv));
                }
            }
        }
    }
    let (t_exit, sv) = best.unwrap();
    let q = p + t_exit * t_dir;
    let n_out_face = sv.normalize();
    let h2 = hit(tr);
    assert_vclose(h2.point, q, 1e-5, "exit point");
    assert!(!h2.entering);
    assert_eq!((h2.n_in, h2.n_out), (1.5, 1.0));
    assert_vclose(h2.normal, -n_out_face, 1e-5, "normal turned inward");
    assert!(v(h2.normal).dot(t_dir) <= 0.0);
    let out = child(tr, "transmitted");
    match snell(t_dir, -n_out_face, 1.5, 1.0) {
        Some(t2) => {
            assert!(out.pruned.is_none());
            assert_vclose(out.direction.unwrap(), t2, 2e-5, "leaving direction");
        }
        None => {
            assert_eq!(out.pruned, Some("total_internal_reflection"));
            assert!(out.direction.is_none());
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Offsets

/// A glass sphere on a diffuse, slightly glossy floor with two lights (one low, so some shadow
/// rays are pruned for facing away).
fn offset_scene() -> Value {
    json!({
        "camera": {"eye": [0, 1, 5], "target": [0, 0, 0], "up": [0, 1, 0], "fov_y_deg": 45, "width": 12, "height": 10},
        "background": [0.1, 0.1, 0.2], "ambient": [0.2, 0.2, 0.2],
        "lights": [{"position": [3, 5, 4], "color": [0.8, 0.8, 0.8]},
                   {"position": [-6, 0.5, 0], "color": [0.3, 0.3, 0.3]}],
        "materials": {"glass": {"specular": 0.1, "diffuse": 0.1, "shininess": 50, "transmission": 0.8, "ior": 1.5},
                      "floor": {"ambient": 0.3, "diffuse": 0.6, "specular": 0.2}},
        "objects": [{"type": "sphere", "center": [0, 0, 0], "radius": 1, "material": "glass"},
                    {"type": "plane", "point": [0, -1, 0], "normal": [0, 1, 0], "material": "floor"}],
        "render": {"max_depth": 4, "min_contribution": 0.001}
    })
}

/// Every secondary node of every pixel, with its offset and the normal of the hit it leaves.
fn offsets_of(s: &raytree::Session, method: &str) -> Vec<(&'static str, DVec3, DVec3, f64)> {
    let mut out = Vec::new();
    for y in 0..s.height() {
        for x in 0..s.width() {
            let t = tree(s, x, y);
            for (n, parent) in nodes_with_parent(&t) {
                let Some(parent) = parent else { continue };
                assert_eq!(
                    n.offset_method,
                    Some(match method {
                        "robust" => "robust",
                        "fixed" => "fixed",
                        _ => "none",
                    })
                );
                let off = v(n.origin) - v(n.surface_point.unwrap());
                let recorded = v(n.offset.unwrap());
                assert!((off - recorded).length() <= 1e-9 + 1e-6 * off.length());
                assert_close(
                    n.offset_length.unwrap(),
                    recorded.length(),
                    1e-12,
                    "offset_length",
                );
                let normal = v(hit(parent).normal);
                assert_vclose(
                    n.surface_point.unwrap(),
                    v(hit(parent).point),
                    0.0,
                    "a child leaves its parent's hit point",
                );
                out.push((n.kind, off, normal, n.offset_length.unwrap()));
            }
        }
    }
    let kinds = |k: &str| out.iter().filter(|o| o.0 == k).count();
    assert!(
        kinds("reflected") > 10 && kinds("transmitted") > 10 && kinds("shadow") > 10,
        "the scene exercises every kind"
    );
    out
}

#[test]
fn fixed_offset_is_epsilon_along_the_normal_side() {
    let mut s = session(&offset_scene());
    s.set_options(r#"{"offset": "fixed", "epsilon": 0.01}"#)
        .unwrap();
    for (kind, off, n, len) in offsets_of(&s, "fixed") {
        assert_close(len, 0.01, 2e-6, &format!("{kind} offset length"));
        let side = if kind == "transmitted" { -n } else { n };
        assert_vclose(off.to_array(), 0.01 * side, 2e-6, &format!("{kind} offset"));
        if kind == "transmitted" {
            assert!(off.dot(n) < 0.0, "transmitted rays start on the far side");
        } else {
            assert!(off.dot(n) > 0.0, "{kind} rays start on the side of N");
        }
    }
}

#[test]
fn robust_offset_is_small_and_on_the_right_side() {
    let s = session(&offset_scene()); // robust is the default
    for (kind, off, n, len) in offsets_of(&s, "robust") {
        assert!(len > 0.0 && len < 1e-4, "{kind}: robust offset {len}");
        if kind == "transmitted" {
            assert!(off.dot(n) < 0.0, "transmitted: {off:?} vs N {n:?}");
        } else {
            assert!(off.dot(n) > 0.0, "{kind}: {off:?} vs N {n:?}");
        }
    }
}

#[test]
fn no_offset_starts_at_the_surface_point() {
    let mut s = session(&offset_scene());
    s.set_options(r#"{"offset": "none"}"#).unwrap();
    for (kind, off, _, len) in offsets_of(&s, "none") {
        assert_eq!(len, 0.0, "{kind}");
        assert_eq!(off, DVec3::ZERO, "{kind}");
    }
}

#[test]
fn epsilon_in_the_scene_file_sets_the_fixed_offset() {
    let mut scene = offset_scene();
    scene["render"]["offset"] = "fixed".into();
    scene["render"]["epsilon"] = 0.05.into();
    let s = session(&scene);
    for (kind, _, _, len) in offsets_of(&s, "fixed") {
        assert_close(len, 0.05, 2e-6, kind);
    }
}

// ---------------------------------------------------------------------------------------------
// Stopping conditions

/// The centre pixel of `mirror_chain` by hand: ambient 0.1·Ia on the sphere, 0.2·Ia on the plane,
/// plus ks·(the next colour) for every cast reflection; `cast` is how many bounces are cast.
fn chain_colour(cast: usize) -> DVec3 {
    let ia = DVec3::new(0.5, 0.6, 0.7);
    let own = |k: usize| {
        if k.is_multiple_of(2) {
            0.1 * ia
        } else {
            0.2 * ia
        }
    };
    let ks = |k: usize| {
        if k.is_multiple_of(2) {
            v(S1)
        } else {
            DVec3::splat(S2)
        }
    };
    let mut c = own(cast);
    for k in (0..cast).rev() {
        c = own(k) + ks(k) * c;
    }
    c
}

#[test]
fn max_depth_prunes_the_children_of_the_deepest_ray() {
    for max_depth in [0u32, 1, 3] {
        let mut s = session(&mirror_chain(S1, S2, max_depth, 0.0));
        let t = tree(&s, 4, 4);
        let c = chain(&t);
        assert_eq!(c.len(), max_depth as usize + 2, "max_depth {max_depth}");
        for n in &c[..c.len() - 1] {
            assert!(n.pruned.is_none() && n.hit.is_some());
        }
        let last = c.last().unwrap();
        assert_eq!(last.depth, max_depth + 1);
        assert_eq!(last.pruned, Some("max_depth"));
        assert!(last.hit.is_none() && last.children.is_empty());
        assert!(t.walk().iter().all(|n| n.depth <= max_depth + 1));
        assert!(t
            .walk()
            .iter()
            .filter(|n| n.depth > max_depth)
            .all(|n| n.pruned == Some("max_depth")));
        // The pruned child contributes nothing: the pixel by hand.
        let want = chain_colour(max_depth as usize);
        assert_vclose(t.color, want, 1e-5, "colour");
        let img = render(&mut s);
        assert_eq!(pixel(&img, 9, 4, 4), expect8(want.to_array()));
        assert_eq!(s.last_counts.reflected, {
            // Every pixel is a sphere or plane hit... count the centre's share by tracing all.
            let mut sum = 0;
            for y in 0..9 {
                for x in 0..9 {
                    let tt = tree(&s, x, y);
                    sum += of_kind(&tt, "reflected")
                        .iter()
                        .filter(|n| n.pruned.is_none())
                        .count() as u64;
                }
            }
            sum
        });
    }
}

#[test]
fn max_depth_option_overrides_the_scene() {
    let mut s = session(&mirror_chain(S1, S2, 8, 0.0));
    s.set_options(r#"{"max_depth": 2}"#).unwrap();
    let t = tree(&s, 4, 4);
    let c = chain(&t);
    assert_eq!(c.len(), 4);
    assert_eq!(c[3].pruned, Some("max_depth"));
    assert_eq!(t.settings.as_ref().unwrap().max_depth, 2);
}

#[test]
fn min_contribution_prunes_by_the_largest_weight_channel() {
    // Weights along the chain (largest channel): 0.5, 0.4, 0.2, 0.16, 0.08, …
    // min 0.17: the depth-4 child (0.16) is pruned, depth 3 (0.2, though its red is 0.008) is cast.
    let s = session(&mirror_chain(S1, S2, 10, 0.17));
    let t = tree(&s, 4, 4);
    let c = chain(&t);
    assert_eq!(
        c.len(),
        5,
        "{:?}",
        c.iter().map(|n| n.pruned).collect::<Vec<_>>()
    );
    assert!(c[3].pruned.is_none());
    assert_vclose(c[3].weight, v(S1) * v(S1) * S2, 1e-6, "depth-3 weight");
    assert_eq!(c[4].pruned, Some("min_contribution"));
    assert_vclose(c[4].weight, v(S1) * v(S1) * S2 * S2, 1e-6, "depth-4 weight");
    assert_vclose(t.color, chain_colour(3), 1e-5, "pruned child adds nothing");
    // Just below 0.16 the same child is cast, and the next one (0.08) is pruned.
    let s = session(&mirror_chain(S1, S2, 10, 0.15));
    let t = tree(&s, 4, 4);
    let c = chain(&t);
    assert_eq!(c.len(), 6);
    assert!(c[4].pruned.is_none());
    assert_eq!(c[5].pruned, Some("min_contribution"));
    assert_vclose(t.color, chain_colour(4), 1e-5, "one more bounce");
}

#[test]
fn min_contribution_option_overrides_the_scene() {
    let mut s = session(&mirror_chain(S1, S2, 10, 0.0));
    s.set_options(r#"{"min_contribution": 0.45}"#).unwrap();
    let t = tree(&s, 4, 4);
    let c = chain(&t);
    // 0.5 ≥ 0.45 is cast; 0.4 < 0.45 is not.
    assert_eq!(c.len(), 3);
    assert_eq!(c[2].pruned, Some("min_contribution"));
}

// ---------------------------------------------------------------------------------------------
// Rays whose coefficient is zero are not cast, and not recorded

fn two_object_scene(sphere: Value, floor: Value, lights: Value) -> Value {
    json!({
        "camera": {"eye": [0, 1, 5], "target": [0, 0, 0], "up": [0, 1, 0], "fov_y_deg": 45, "width": 16, "height": 12},
        "background": [0.1, 0.1, 0.2], "ambient": [0.2, 0.2, 0.2], "lights": lights,
        "materials": {"a": sphere, "b": floor},
        "objects": [{"type": "sphere", "center": [0, 0, 0], "radius": 1, "material": "a"},
                    {"type": "plane", "point": [0, -1, 0], "normal": [0, 1, 0], "material": "b"}],
    })
}

fn lights() -> Value {
    json!([{"position": [3, 5, 4], "color": [0.8, 0.8, 0.8]},
           {"position": [-3, 4, 2], "color": [0.3, 0.3, 0.3]}])
}

/// Renders the scene, checks its counts against its trees, and returns (counts, node counts by
/// kind over every tree, pruned ones included).
fn census(scene: &Value) -> (RayCounts, [usize; 3]) {
    let mut s = session(scene);
    let _ = render(&mut s);
    let counts = s.last_counts;
    let mut all = [0usize; 3];
    let mut cast = RayCounts::default();
    for y in 0..s.height() {
        for x in 0..s.width() {
            let t = tree(&s, x, y);
            cast.primary += 1;
            for (k, kind) in ["reflected", "transmitted", "shadow"].iter().enumerate() {
                let ns = of_kind(&t, kind);
                all[k] += ns.len();
                let c = ns.iter().filter(|n| n.pruned.is_none()).count() as u64;
                match k {
                    0 => cast.reflected += c,
                    1 => cast.transmitted += c,
                    _ => cast.shadow += c,
                }
            }
        }
    }
    assert_eq!(
        counts, cast,
        "render_tile's counts equal the trees' cast rays"
    );
    (counts, all)
}

#[test]
fn specular_zero_casts_no_reflected_rays() {
    let (c, all) = census(&two_object_scene(
        json!({"diffuse": 0.5, "transmission": 0.5, "ior": 1.3}),
        json!({"diffuse": 0.5}),
        lights(),
    ));
    assert_eq!(all[0], 0, "no reflected node at all, not even pruned");
    assert_eq!(c.reflected, 0);
    assert!(c.transmitted > 0 && c.shadow > 0);
}

#[test]
fn transmission_zero_casts_no_transmitted_rays() {
    let (c, all) = census(&two_object_scene(
        json!({"diffuse": 0.5, "specular": 0.5}),
        json!({"diffuse": 0.5, "specular": 0.2}),
        lights(),
    ));
    assert_eq!(all[1], 0, "no transmitted node at all");
    assert_eq!(c.transmitted, 0);
    assert!(c.reflected > 0);
}

#[test]
fn no_lights_casts_no_shadow_rays() {
    let (c, all) = census(&two_object_scene(
        json!({"diffuse": 0.5, "specular": 0.5}),
        json!({"diffuse": 0.5}),
        json!([]),
    ));
    assert_eq!(all[2], 0);
    assert_eq!(c.shadow, 0);
}

#[test]
fn diffuse_and_specular_zero_cast_no_shadow_rays() {
    let (c, all) = census(&two_object_scene(
        json!({"ambient": 0.3, "emission": 0.1, "transmission": 0.8, "ior": 1.5}),
        json!({"ambient": 0.5}),
        lights(),
    ));
    assert_eq!(all[2], 0, "no shadow node although there are lights");
    assert_eq!(c.shadow, 0);
    assert_eq!(all[0], 0);
    assert!(c.transmitted > 0);
    // A diffuse floor brings them back.
    let (c, all) = census(&two_object_scene(
        json!({"ambient": 0.3, "transmission": 0.8, "ior": 1.5}),
        json!({"ambient": 0.5, "diffuse": 0.3}),
        lights(),
    ));
    assert!(c.shadow > 0 && all[2] > 0);
}

#[test]
fn ray_counts_equal_the_cast_nodes_of_the_trees_of_every_tile() {
    // A scene with every kind of ray, in four tiles through the library's render_tile.
    let scene = offset_scene();
    let s = session(&scene);
    let (w, h) = (s.width(), s.height());
    let tiles = [
        (0, 0, 7, 4),
        (7, 0, w - 7, 4),
        (0, 4, 5, h - 4),
        (5, 4, w - 5, h - 4),
    ];
    let mut total = RayCounts::default();
    for (x0, y0, tw, th) in tiles {
        let mut out = vec![0u8; (tw * th * 4) as usize];
        let counts = raytree::render::render_tile(
            &s.scene,
            &s.options,
            &s.camera,
            (x0, y0, tw, th),
            &mut out,
        );
        let mut want = RayCounts::default();
        for y in y0..y0 + th {
            for x in x0..x0 + tw {
                let t = tree(&s, x, y);
                let cast =
                    |k: &str| of_kind(&t, k).iter().filter(|n| n.pruned.is_none()).count() as u64;
                want.primary += 1;
                want.reflected += cast("reflected");
                want.transmitted += cast("transmitted");
                want.shadow += cast("shadow");
                // The tile's pixel is the tree's colour.
                let k = (((y - y0) * tw + (x - x0)) * 4) as usize;
                assert_eq!([out[k], out[k + 1], out[k + 2]], rgb8(t.color));
                assert_eq!(out[k + 3], 255);
            }
        }
        assert_eq!(counts, want, "tile {x0},{y0} {tw}x{th}");
        assert!(want.reflected > 0 && want.shadow > 0);
        total.add(&counts);
    }
    assert_eq!(total.primary, (w * h) as u64);
    assert!(total.transmitted > 0);
}

/// A glass rod 0.1 × 10 × 0.1 seen from below its end: every ray that enters it is inside a closed
/// box and must meet the box again (to leave, or to reflect internally).
fn glass_rod() -> Value {
    json!({
        "camera": {"eye": [0.3, -2, 0.4], "target": [0, 0, 0], "up": [0, 1, 0.01], "fov_y_deg": 6, "width": 64, "height": 64},
        "background": [0.1, 0.2, 0.3],
        "materials": {"glass": {"transmission": 0.9, "ior": 1.5}},
        "objects": [{"type": "box", "min": [-0.05, 0, -0.05], "max": [0.05, 10, 0.05], "material": "glass"}]
    })
}

/// (rays cast inside the rod, rays that met nothing) over the whole image.
fn rod_leaks(s: &raytree::Session) -> (usize, Vec<(u32, u32)>) {
    let (mut inside, mut leaks) = (0, Vec::new());
    for y in 0..s.height() {
        for x in 0..s.width() {
            let t = tree(s, x, y);
            for (n, p) in nodes_with_parent(&t) {
                let (Some(p), None) = (p, n.pruned) else {
                    continue;
                };
                let ph = hit(p);
                let inward = (n.kind == "transmitted" && ph.entering)
                    || (n.kind == "reflected" && !ph.entering);
                if inward {
                    inside += 1;
                    if n.hit.is_none() {
                        leaks.push((x, y));
                    }
                }
            }
        }
    }
    (inside, leaks)
}

#[test]
fn with_a_fixed_offset_rays_inside_a_glass_rod_find_their_way_out() {
    let mut s = session(&glass_rod());
    s.set_options(r#"{"offset": "fixed", "epsilon": 0.0001}"#)
        .unwrap();
    let (inside, leaks) = rod_leaks(&s);
    assert!(inside > 1000);
    assert!(
        leaks.is_empty(),
        "{} of {inside} leaked: {leaks:?}",
        leaks.len()
    );
}

#[test]
fn a_ray_inside_a_glass_rod_always_finds_its_way_out() {
    let s = session(&glass_rod()); // robust offset
    let (inside, leaks) = rod_leaks(&s);
    assert!(inside > 1000);
    assert!(
        leaks.is_empty(),
        "{} of {inside} leaked, e.g. pixels {:?}",
        leaks.len(),
        &leaks[..leaks.len().min(5)]
    );
}
