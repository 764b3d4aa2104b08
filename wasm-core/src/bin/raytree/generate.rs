//! `raytree generate`: benchmark and test scenes built from procedural meshes, written as scene
//! JSON so every consumer (CLI, browser, POV-Ray export) reads the same file.

use raytree::meshgen::{icosphere, torus};
use serde_json::{json, Value};

pub const KINDS: &str = "spheres, icosphere, torus";

fn base(objects: Vec<Value>, eye: [f64; 3], target: [f64; 3]) -> Value {
    let mut scene = json!({
        "camera": {"eye": eye, "target": target, "up": [0, 1, 0], "fov_y_deg": 45, "width": 512, "height": 512},
        "background": [0.08, 0.1, 0.18],
        "ambient": [0.15, 0.15, 0.15],
        "lights": [
            {"position": [-6, 9, 7], "color": [0.75, 0.72, 0.65]},
            {"position": [7, 5, 3], "color": [0.35, 0.38, 0.45]}
        ],
        "materials": {
            "mirror": {"ambient": 0.05, "diffuse": 0.1, "specular": 0.8, "shininess": 200},
            "glass": {"specular": 0.1, "shininess": 120, "transmission": 0.85, "ior": 1.5},
            "clay": {"ambient": [0.6, 0.25, 0.2], "diffuse": [0.7, 0.3, 0.25], "specular": 0.25, "shininess": 40},
            "floor": {"ambient": [0.5, 0.45, 0.4], "diffuse": [0.6, 0.55, 0.5], "specular": 0.15, "shininess": 20}
        },
        "objects": objects,
        "render": {"max_depth": 5, "min_contribution": 0.004, "epsilon": 0.0001}
    });
    // Keep only the materials the objects use: an unused one is a validation warning.
    let used: Vec<String> = scene["objects"]
        .as_array()
        .into_iter()
        .flatten()
        .filter_map(|o| o["material"].as_str().map(String::from))
        .collect();
    if let Some(m) = scene["materials"].as_object_mut() {
        m.retain(|name, _| used.contains(name));
    }
    scene
}

fn floor() -> Value {
    json!({"type": "plane", "point": [0, -1, 0], "normal": [0, 1, 0], "material": "floor"})
}

fn mesh(p: Vec<[f64; 3]>, t: Vec<[usize; 3]>, material: &str) -> Value {
    json!({"type": "mesh", "positions": p, "triangles": t, "material": material})
}

/// `size`: sphere count for `spheres`, subdivision level for `icosphere`, segments around the ring
/// for `torus`.
pub fn generate(kind: &str, size: Option<u32>) -> Result<Value, String> {
    match kind {
        "spheres" => {
            let n = size.unwrap_or(1000) as usize;
            let side = (n as f64).sqrt().ceil() as usize;
            let materials = ["mirror", "glass", "clay", "clay"];
            let mut objects = vec![floor()];
            for i in 0..n {
                let (gx, gz) = ((i % side) as f64, (i / side) as f64);
                let r = 0.18 + 0.12 * ((i * 7919) % 11) as f64 / 10.0;
                objects.push(json!({
                    "type": "sphere",
                    "center": [(gx - side as f64 / 2.0) * 0.8, -1.0 + r, -(gz * 0.8)],
                    "radius": r,
                    "material": materials[(i * 31) % materials.len()],
                }));
            }
            Ok(base(objects, [0.0, 3.0, 6.0], [0.0, -0.5, -6.0]))
        }
        "icosphere" => {
            let s = size.unwrap_or(6);
            if s > 8 {
                return Err("icosphere: subdivisions must be at most 8".into());
            }
            let (p, t) = icosphere(s, [-1.1, 0.2, 0.0], 1.2);
            let (p2, t2) = icosphere(s.min(4), [1.4, -0.2, 0.8], 0.8);
            let objects = vec![floor(), mesh(p, t, "clay"), mesh(p2, t2, "glass")];
            Ok(base(objects, [0.0, 1.6, 6.5], [0.0, 0.2, 0.0]))
        }
        "torus" => {
            let nu = size.unwrap_or(400) as usize;
            if !(3..=4000).contains(&nu) {
                return Err("torus: segments must be from 3 to 4000".into());
            }
            let (p, t) = torus([0.0, 0.0, 0.0], 1.5, 0.5, nu, (nu / 3).max(3));
            let objects = vec![
                floor(),
                mesh(p, t, "glass"),
                json!({"type": "sphere", "center": [0, 0, 0], "radius": 0.6, "material": "mirror"}),
            ];
            Ok(base(objects, [0.0, 3.0, 6.0], [0.0, 0.0, 0.0]))
        }
        other => Err(format!("unknown scene kind '{other}' (known: {KINDS})")),
    }
}
