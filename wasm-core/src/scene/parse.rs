//! Validation and compilation of the scene JSON: the camera, materials, lights and the loop over
//! the objects (each read by its kind's reader in `objects/`). Every error names its JSON path;
//! the tracer is handed only scenes that passed.

use super::objects::{mesh_size_message, read_object, Builder, MaterialTable, MAX_MESH_ELEMENTS};
use super::{Light, Material, Scene};
use crate::camera::{Camera, CameraSpec};
use crate::diagnostics::{Diagnostic, Report};
use crate::json_locate::{locate, oversized_mesh_arrays};
use crate::json_reader::{index, join, Reader};
use crate::options::RenderOptions;
use crate::real::{to_v3, Real, WorldV3, V3};
use serde_json::{Map, Value};
use std::collections::HashMap;

/// Image sizes above this are refused: 4096² RGBA is already 64 MiB.
pub const MAX_IMAGE_SIDE: u64 = 4096;

/// A scene that passed validation, with the warnings it raised.
#[derive(Debug, Clone)]
pub struct Loaded {
    pub scene: Scene,
    pub warnings: Vec<Diagnostic>,
}

/// Parses and validates scene JSON and builds its acceleration structure. On failure the report
/// lists every error found.
pub fn load(src: &str) -> Result<Loaded, Report> {
    let mut loaded = load_without_accel(src)?;
    loaded.scene.build_accel();
    Ok(loaded)
}

/// `load` without the BVH build (the scene then traces brute force until `build_accel`), so
/// that a caller can time the build on its own.
pub fn load_without_accel(src: &str) -> Result<Loaded, Report> {
    load_edited(src, |_| {})
}

/// `load_without_accel` with `edit` applied to the parsed JSON before it is read (the CLI's
/// `--width`/`--height`); every diagnostic is still placed on its line of `src`.
pub fn load_edited(src: &str, edit: impl FnOnce(&mut Value)) -> Result<Loaded, Report> {
    // A mesh over the element limit is refused on its text, before its parse costs ~100 bytes
    // of memory per byte. Text that short cannot hold one (an item takes at least two bytes).
    if src.len() > 2 * MAX_MESH_ELEMENTS {
        let over = oversized_mesh_arrays(src, MAX_MESH_ELEMENTS);
        if !over.is_empty() {
            let errors = over
                .into_iter()
                .map(|o| Diagnostic {
                    line: Some(o.line),
                    column: Some(o.column),
                    ..Diagnostic::new(o.path, mesh_size_message(o.field, o.count))
                })
                .collect();
            return Err(Report {
                ok: false,
                errors,
                warnings: vec![],
            });
        }
    }
    let mut value: Value = match serde_json::from_str(src) {
        Ok(v) => v,
        Err(e) => {
            let mut d = Diagnostic::new("", format!("invalid JSON: {}", strip_position(&e)));
            d.line = Some(e.line());
            // serde_json gives column 0 for an error at a line break; positions are 1-based.
            d.column = Some(e.column().max(1));
            return Err(Report {
                ok: false,
                errors: vec![d],
                warnings: vec![],
            });
        }
    };
    edit(&mut value);
    let mut reader = Reader::default();
    let scene = build(&mut reader, &value);
    drop(value);
    let (mut errors, mut warnings) = reader.into_lists();
    // Positions are only needed to place diagnostics, and only theirs are looked for.
    if !errors.is_empty() || !warnings.is_empty() {
        let paths: Vec<&str> = errors
            .iter()
            .chain(&warnings)
            .map(|d| d.path.as_str())
            .collect();
        let found = locate(src, &paths);
        for (d, at) in errors.iter_mut().chain(warnings.iter_mut()).zip(found) {
            if let Some((line, column)) = at {
                d.line = Some(line);
                d.column = Some(column);
            }
        }
    }
    match scene {
        Some(scene) if errors.is_empty() => Ok(Loaded { scene, warnings }),
        _ => Err(Report {
            ok: false,
            errors,
            warnings,
        }),
    }
}

fn strip_position(e: &serde_json::Error) -> String {
    let s = e.to_string();
    match s.find(" at line ") {
        Some(i) => s[..i].to_string(),
        None => s,
    }
}

const TOP_FIELDS: &[&str] = &[
    "camera",
    "background",
    "ambient",
    "lights",
    "materials",
    "objects",
    "render",
];
const CAMERA_FIELDS: &[&str] = &["eye", "target", "up", "fov_y_deg", "width", "height"];
const LIGHT_FIELDS: &[&str] = &["position", "color"];
const MATERIAL_FIELDS: &[&str] = &[
    "emission",
    "ambient",
    "diffuse",
    "specular",
    "transmission",
    "shininess",
    "ior",
];

/// Reads and checks a camera object (used for the scene's camera and for inspection cameras).
pub fn read_camera(reader: &mut Reader, v: &Value, path: &str) -> Option<CameraSpec> {
    let map = reader.object(v, path, CAMERA_FIELDS)?;
    let vec = |key: &str, reader: &mut Reader| {
        reader
            .required(map, path, key)
            .and_then(|x| reader.vec3(x, &join(path, key)))
    };
    let eye = vec("eye", reader);
    let target = vec("target", reader);
    let up = vec("up", reader);
    let fov = reader.required(map, path, "fov_y_deg").and_then(|x| {
        reader.number_in(
            x,
            &join(path, "fov_y_deg"),
            0.01,
            179.0,
            "from 0.01 to 179 degrees",
        )
    });
    let width = reader
        .required(map, path, "width")
        .and_then(|x| reader.integer_in(x, &join(path, "width"), 1, MAX_IMAGE_SIDE));
    let height = reader
        .required(map, path, "height")
        .and_then(|x| reader.integer_in(x, &join(path, "height"), 1, MAX_IMAGE_SIDE));
    let (eye, target, up) = (eye?, target?, up?);
    let forward = WorldV3::from(target) - WorldV3::from(eye);
    if !(forward.length() > 0.0) {
        reader.error(join(path, "target"), "must differ from camera.eye");
        return None;
    }
    let upv = WorldV3::from(up);
    if !(upv.length() > 0.0) {
        reader.error(join(path, "up"), "must not be the zero vector");
        return None;
    }
    if !(forward.normalize().cross(upv.normalize()).length() > 1e-6) {
        reader.error(
            join(path, "up"),
            "must not be parallel to the view direction (target − eye)",
        );
        return None;
    }
    Some(CameraSpec {
        eye,
        target,
        up,
        fov_y_deg: fov?,
        width: width? as u32,
        height: height? as u32,
    })
}

fn read_material(reader: &mut Reader, v: &Value, path: &str) -> Option<Material> {
    let map = reader.object(v, path, MATERIAL_FIELDS)?;
    let color = |key: &str, reader: &mut Reader| -> V3 {
        map.get(key)
            .and_then(|x| reader.color(x, &join(path, key)))
            .map(|c| to_v3(WorldV3::from(c)))
            .unwrap_or(V3::ZERO)
    };
    let emission = color("emission", reader);
    let ambient = color("ambient", reader);
    let diffuse = color("diffuse", reader);
    let specular = color("specular", reader);
    let transmission = color("transmission", reader);
    let shininess = map
        .get("shininess")
        .and_then(|x| reader.number_in(x, &join(path, "shininess"), 0.0, 1e5, "from 0 to 100000"))
        .unwrap_or(32.0) as Real;
    let ior = map
        .get("ior")
        .and_then(|x| reader.number_in(x, &join(path, "ior"), 0.01, 100.0, "from 0.01 to 100"))
        .unwrap_or(1.0) as Real;
    Some(Material {
        emission,
        ambient,
        diffuse,
        specular,
        transmission,
        shininess,
        ior,
    })
}

/// The whole scene, in the file's reading order: camera, background and ambient, render
/// settings, materials, lights, objects, then the unused-material warnings. Every part is read
/// even after an error elsewhere, so one report lists them all.
fn build(reader: &mut Reader, v: &Value) -> Option<Scene> {
    let top = reader.object(v, "", TOP_FIELDS)?;
    let camera_spec = reader
        .required(top, "", "camera")
        .and_then(|c| read_camera(reader, c, "camera"));
    let background = top
        .get("background")
        .and_then(|x| reader.color(x, "background"))
        .unwrap_or([0.0; 3]);
    let ambient = top
        .get("ambient")
        .and_then(|x| reader.color(x, "ambient"))
        .unwrap_or([0.0; 3]);

    let mut render = RenderOptions::default();
    if let Some(r) = top.get("render") {
        render.apply(reader, r, "render");
    }

    // Materials first: objects refer to them by name.
    let materials = read_materials(reader, top);

    // A bad camera must not hide the other errors: read on, re-centred on the origin instead.
    let origin = camera_spec.map_or(WorldV3::ZERO, |c| WorldV3::from(c.eye));

    let lights = read_lights(reader, top, origin);

    let mut b = Builder::new(origin, camera_spec.is_some());
    for p in &lights.positions {
        b.grow(*p);
    }
    let used = read_objects(reader, top, &mut b, &materials);
    for (i, u) in used.iter().enumerate() {
        if !u {
            reader.warn(
                join("materials", &materials.names[i]),
                "not used by any object",
            );
        }
    }

    // Exponential growth against the ray budget (options.rs).
    let pixels = camera_spec.map(|c| c.width as u64 * c.height as u64);
    super::growth::warn_growth(
        reader,
        &render,
        &materials.list,
        &materials.names,
        &used,
        lights.local.len(),
        pixels,
    );
    let camera_spec = camera_spec?;
    if !reader.errors.is_empty() {
        return None;
    }
    Some(Scene {
        camera: Camera::new(camera_spec, origin),
        origin,
        background: to_v3(WorldV3::from(background)),
        ambient: to_v3(WorldV3::from(ambient)),
        lights: lights.local,
        light_positions: lights.positions,
        light_colors: lights.colors,
        materials: materials.list,
        material_names: materials.names,
        objects: b.objects,
        object_info: b.info,
        loose: (0..b.prims.len() as u32).collect(),
        prims: b.prims,
        bvh: None,
        render,
        bounds_min: b.lo.to_array(),
        bounds_max: b.hi.to_array(),
    })
}

/// The materials that read without error, in file order.
struct Materials {
    list: Vec<Material>,
    names: Vec<String>,
    /// Name → index into `list`.
    index: HashMap<String, usize>,
}

fn read_materials(reader: &mut Reader, top: &Map<String, Value>) -> Materials {
    let mut m = Materials {
        list: Vec::new(),
        names: Vec::new(),
        index: HashMap::new(),
    };
    if let Some(mv) = top.get("materials") {
        if let Some(map) = mv.as_object() {
            for (name, v) in map {
                let p = join("materials", name);
                if let Some(mat) = read_material(reader, v, &p) {
                    m.index.insert(name.clone(), m.list.len());
                    m.list.push(mat);
                    m.names.push(name.clone());
                }
            }
        } else {
            reader.error("materials", "must be an object mapping names to materials");
        }
    }
    m
}

/// The lights that read without error: in the local frame for the tracer, and their world
/// positions and colours for the views.
struct Lights {
    local: Vec<Light>,
    positions: Vec<[f64; 3]>,
    colors: Vec<[f64; 3]>,
}

fn read_lights(reader: &mut Reader, top: &Map<String, Value>, origin: WorldV3) -> Lights {
    let mut l = Lights {
        local: Vec::new(),
        positions: Vec::new(),
        colors: Vec::new(),
    };
    let Some(lv) = top.get("lights") else {
        return l;
    };
    let Some(items) = lv.as_array() else {
        reader.error("lights", "must be an array of lights");
        return l;
    };
    for (i, item) in items.iter().enumerate() {
        let p = index("lights", i);
        let Some(map) = reader.object(item, &p, LIGHT_FIELDS) else {
            continue;
        };
        let pos = reader
            .required(map, &p, "position")
            .and_then(|x| reader.vec3(x, &join(&p, "position")));
        let col = reader
            .required(map, &p, "color")
            .and_then(|x| reader.color(x, &join(&p, "color")));
        if let (Some(pos), Some(col)) = (pos, col) {
            l.local.push(Light {
                position: to_v3(WorldV3::from(pos) - origin),
                color: to_v3(WorldV3::from(col)),
            });
            l.positions.push(pos);
            l.colors.push(col);
        }
    }
    l
}

/// Reads every object into `b` (`objects::read_object`, one reader per kind); returns which
/// materials they use.
fn read_objects(
    reader: &mut Reader,
    top: &Map<String, Value>,
    b: &mut Builder,
    materials: &Materials,
) -> Vec<bool> {
    let table = MaterialTable {
        index: &materials.index,
        list: &materials.list,
        names: &materials.names,
    };
    let mut used = vec![false; materials.list.len()];
    match top.get("objects") {
        None => reader.error("objects", "required field is missing"),
        Some(Value::Array(items)) => {
            if items.is_empty() {
                reader.warn(
                    "objects",
                    "the scene has no objects: every pixel is the background",
                );
            }
            for (i, item) in items.iter().enumerate() {
                read_object(reader, b, item, i, &table, &mut used);
            }
        }
        Some(_) => reader.error("objects", "must be an array of objects"),
    }
    used
}
