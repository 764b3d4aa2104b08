//! `raytree export-pov`: the same scene in POV-Ray 3.7's scene language, for the speed comparison
//! of `npm run bench:perf`. The shading maps onto POV-Ray's finish as closely as its model allows
//! (ambient, diffuse, phong highlight, mirror reflection, refraction with `ior`); the images are
//! alike, not identical, which is all a timing comparison needs. Recursion limits map onto
//! `max_trace_level` (max_depth + 1: POV counts the primary ray as level 1) and `adc_bailout`.

use serde_json::Value;
use std::fmt::Write;

fn v3(v: &Value) -> String {
    let a: Vec<f64> = v
        .as_array()
        .map(|a| a.iter().filter_map(|x| x.as_f64()).collect())
        .unwrap_or_default();
    format!("<{}, {}, {}>", a[0], a[1], a[2])
}

/// A colour field: a number (grey) or [r, g, b]; absent is 0.
fn rgb(v: Option<&Value>) -> [f64; 3] {
    match v {
        Some(Value::Number(n)) => [n.as_f64().unwrap_or(0.0); 3],
        Some(Value::Array(a)) if a.len() == 3 => [0, 1, 2].map(|i| a[i].as_f64().unwrap_or(0.0)),
        _ => [0.0; 3],
    }
}

fn material(m: &Value) -> String {
    let e = rgb(m.get("emission"));
    let ka = rgb(m.get("ambient"));
    let kd = rgb(m.get("diffuse"));
    let ks = rgb(m.get("specular"));
    let kt = rgb(m.get("transmission"));
    let shininess = m.get("shininess").and_then(|x| x.as_f64()).unwrap_or(32.0);
    let ior = m.get("ior").and_then(|x| x.as_f64()).unwrap_or(1.0);
    let kd_max = kd.iter().cloned().fold(0.0, f64::max);
    let pig = if kd_max > 0.0 {
        kd.map(|c| c / kd_max)
    } else {
        [1.0; 3]
    };
    let kt_mean = (kt[0] + kt[1] + kt[2]) / 3.0;
    let ks_mean = (ks[0] + ks[1] + ks[2]) / 3.0;
    let mut s = String::new();
    let _ = write!(
        s,
        "texture {{ pigment {{ rgbt <{}, {}, {}, {}> }} finish {{ ambient rgb <{}, {}, {}> emission rgb <{}, {}, {}> diffuse {} ",
        pig[0], pig[1], pig[2], kt_mean, ka[0], ka[1], ka[2], e[0], e[1], e[2], kd_max
    );
    if ks_mean > 0.0 {
        let _ = write!(
            s,
            "phong {ks_mean} phong_size {shininess} reflection {{ rgb <{}, {}, {}> }} ",
            ks[0], ks[1], ks[2]
        );
    }
    s.push_str("} }");
    if kt_mean > 0.0 {
        let _ = write!(s, " interior {{ ior {ior} }}");
    }
    s
}

/// The POV-Ray scene for a scene JSON that already passed validation.
pub fn to_pov(scene: &Value) -> String {
    let cam = &scene["camera"];
    let w = cam["width"].as_f64().unwrap_or(1.0);
    let h = cam["height"].as_f64().unwrap_or(1.0);
    let fov_y = cam["fov_y_deg"].as_f64().unwrap_or(45.0).to_radians();
    let fov_x = 2.0 * ((fov_y / 2.0).tan() * w / h).atan();
    let r = &scene["render"];
    let max_depth = r.get("max_depth").and_then(|x| x.as_u64()).unwrap_or(5);
    let min_c = r
        .get("min_contribution")
        .and_then(|x| x.as_f64())
        .unwrap_or(0.004);
    let ia = rgb(scene.get("ambient"));
    let bg = rgb(scene.get("background"));
    let mut out = String::new();
    let _ = writeln!(
        out,
        "// Exported by raytree export-pov. Right-handed scene: the camera's right vector is -x.\n\
         #version 3.7;\n\
         global_settings {{ assumed_gamma 1.0 max_trace_level {} adc_bailout {} ambient_light rgb <{}, {}, {}> }}\n\
         background {{ color rgb <{}, {}, {}> }}\n\
         camera {{ perspective location {} look_at {} sky {} up y right -x*{} angle {} }}",
        max_depth + 1,
        min_c,
        ia[0],
        ia[1],
        ia[2],
        bg[0],
        bg[1],
        bg[2],
        v3(&cam["eye"]),
        v3(&cam["target"]),
        v3(&cam["up"]),
        w / h,
        fov_x.to_degrees()
    );
    for l in scene["lights"].as_array().into_iter().flatten() {
        let c = rgb(l.get("color"));
        let _ = writeln!(
            out,
            "light_source {{ {} color rgb <{}, {}, {}> }}",
            v3(&l["position"]),
            c[0],
            c[1],
            c[2]
        );
    }
    let materials = &scene["materials"];
    for o in scene["objects"].as_array().into_iter().flatten() {
        let m = o["material"]
            .as_str()
            .and_then(|n| materials.get(n))
            .map(material)
            .unwrap_or_default();
        match o["type"].as_str().unwrap_or_default() {
            "sphere" => {
                let _ = writeln!(
                    out,
                    "sphere {{ {}, {} {m} }}",
                    v3(&o["center"]),
                    o["radius"].as_f64().unwrap_or(1.0)
                );
            }
            "plane" => {
                let n: Vec<f64> = o["normal"]
                    .as_array()
                    .map(|a| a.iter().filter_map(|x| x.as_f64()).collect())
                    .unwrap_or_default();
                let p: Vec<f64> = o["point"]
                    .as_array()
                    .map(|a| a.iter().filter_map(|x| x.as_f64()).collect())
                    .unwrap_or_default();
                let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
                let d = (n[0] * p[0] + n[1] * p[1] + n[2] * p[2]) / len;
                let _ = writeln!(
                    out,
                    "plane {{ <{}, {}, {}>, {d} {m} }}",
                    n[0] / len,
                    n[1] / len,
                    n[2] / len
                );
            }
            "box" => {
                let _ = writeln!(out, "box {{ {}, {} {m} }}", v3(&o["min"]), v3(&o["max"]));
            }
            "triangle" => {
                let v = &o["vertices"];
                let _ = writeln!(
                    out,
                    "triangle {{ {}, {}, {} {m} }}",
                    v3(&v[0]),
                    v3(&v[1]),
                    v3(&v[2])
                );
            }
            "mesh" => {
                let pos = o["positions"].as_array().cloned().unwrap_or_default();
                let tris = o["triangles"].as_array().cloned().unwrap_or_default();
                let _ = write!(out, "mesh2 {{ vertex_vectors {{ {}", pos.len());
                for p in &pos {
                    let _ = write!(out, ", {}", v3(p));
                }
                let _ = write!(out, " }} face_indices {{ {}", tris.len());
                for t in &tris {
                    let _ = write!(out, ", {}", v3(t));
                }
                let _ = writeln!(out, " }} {m} }}");
            }
            _ => {}
        }
    }
    out
}
