//! Validation and compilation of the scene JSON. Every error names its JSON path; the tracer is
//! handed only scenes that passed.

use super::box_mesh::box_triangles;
use super::mesh_check;
use super::reader::{index, join, Reader};
use super::{Light, Material, Object, ObjectInfo, ObjectType, Scene};
use crate::camera::{Camera, CameraSpec};
use crate::diagnostics::{Diagnostic, Report};
use crate::geometry::{Prim, Shape};
use crate::json_locate::locate_paths;
use crate::options::RenderOptions;
use crate::real::{to_v3, Real, WorldV3, V3};
use serde_json::{Map, Value};
use std::collections::HashMap;

/// Image sizes above this are refused: 4096² RGBA is already 64 MiB.
pub const MAX_IMAGE_SIDE: u64 = 4096;
pub const MAX_MESH_ELEMENTS: usize = 4_000_000;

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
    let value: Value = match serde_json::from_str(src) {
        Ok(v) => v,
        Err(e) => {
            let mut d = Diagnostic::new("", format!("invalid JSON: {}", strip_position(&e)));
            d.line = Some(e.line());
            d.column = Some(e.column());
            return Err(Report {
                ok: false,
                errors: vec![d],
                warnings: vec![],
            });
        }
    };
    let mut reader = Reader::default();
    let scene = build(&mut reader, &value);
    // Positions are only needed to place diagnostics; a clean scene skips the scan.
    let positions = if reader.errors.is_empty() && reader.warnings.is_empty() {
        Default::default()
    } else {
        locate_paths(src)
    };
    let place = |mut d: Diagnostic| {
        // Point at the deepest located prefix of the path (a missing field has no position of its own).
        let mut p = d.path.as_str();
        loop {
            if let Some(&(line, col)) = positions.get(p) {
                d.line = Some(line);
                d.column = Some(col);
                break;
            }
            match p.rfind(['.', '[']) {
                Some(i) => p = &p[..i],
                None => break,
            }
        }
        d
    };
    let errors: Vec<Diagnostic> = reader.errors.into_iter().map(place).collect();
    let warnings: Vec<Diagnostic> = reader.warnings.into_iter().map(place).collect();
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

fn object_fields(kind: ObjectType) -> &'static [&'static str] {
    match kind {
        ObjectType::Sphere => &["type", "material", "center", "radius"],
        ObjectType::Plane => &["type", "material", "point", "normal"],
        ObjectType::Triangle => &["type", "material", "vertices"],
        ObjectType::Mesh => &["type", "material", "positions", "triangles"],
        ObjectType::Box => &["type", "material", "min", "max"],
    }
}

/// The scene being assembled, in f64 world coordinates until `finish`.
struct Builder {
    origin: WorldV3,
    prims: Vec<Prim>,
    objects: Vec<Object>,
    info: Vec<ObjectInfo>,
    lo: WorldV3,
    hi: WorldV3,
}

impl Builder {
    fn local(&self, p: [f64; 3]) -> V3 {
        to_v3(WorldV3::from(p) - self.origin)
    }

    fn grow(&mut self, p: [f64; 3]) {
        self.lo = self.lo.min(WorldV3::from(p));
        self.hi = self.hi.max(WorldV3::from(p));
    }

    /// Adds triangles; returns the indices of the degenerate ones (skipped: never hit).
    fn triangles(
        &mut self,
        object: u32,
        positions: &[[f64; 3]],
        tris: &[[usize; 3]],
    ) -> Vec<usize> {
        let mut degenerate = Vec::new();
        for (ti, t) in tris.iter().enumerate() {
            let w = t.map(|i| WorldV3::from(positions[i]));
            let n = (w[1] - w[0]).cross(w[2] - w[0]);
            let p = t.map(|i| self.local(positions[i]));
            let n_local = (p[1] - p[0]).cross(p[2] - p[0]);
            if !(n.length() > 0.0) || !(n_local.length() > 0.0) {
                degenerate.push(ti);
                continue;
            }
            for &i in t {
                self.grow(positions[i]);
            }
            self.prims.push(Prim {
                shape: Shape::Triangle {
                    p,
                    normal: to_v3(n.normalize()),
                },
                object,
                triangle: ti as u32,
            });
        }
        degenerate
    }
}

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
    let mut material_names = Vec::new();
    let mut materials = Vec::new();
    let mut material_index: HashMap<String, usize> = HashMap::new();
    if let Some(m) = top.get("materials") {
        if let Some(map) = m.as_object() {
            for (name, mv) in map {
                let p = join("materials", name);
                if let Some(mat) = read_material(reader, mv, &p) {
                    material_index.insert(name.clone(), materials.len());
                    materials.push(mat);
                    material_names.push(name.clone());
                }
            }
        } else {
            reader.error("materials", "must be an object mapping names to materials");
        }
    }

    // A bad camera must not hide the other errors: read on, re-centred on the origin instead.
    let origin = camera_spec.map_or(WorldV3::ZERO, |c| WorldV3::from(c.eye));

    let mut lights = Vec::new();
    let mut light_positions = Vec::new();
    let mut light_colors = Vec::new();
    if let Some(lv) = top.get("lights") {
        match lv.as_array() {
            Some(items) => {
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
                        lights.push(Light {
                            position: to_v3(WorldV3::from(pos) - origin),
                            color: to_v3(WorldV3::from(col)),
                        });
                        light_positions.push(pos);
                        light_colors.push(col);
                    }
                }
            }
            None => reader.error("lights", "must be an array of lights"),
        }
    }

    let mut b = Builder {
        origin,
        prims: Vec::new(),
        objects: Vec::new(),
        info: Vec::new(),
        lo: origin,
        hi: origin,
    };
    for p in &light_positions {
        b.grow(*p);
    }
    let mut used = vec![false; materials.len()];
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
                read_object(
                    reader,
                    &mut b,
                    item,
                    i,
                    &material_index,
                    &materials,
                    &mut used,
                );
            }
        }
        Some(_) => reader.error("objects", "must be an array of objects"),
    }
    for (i, u) in used.iter().enumerate() {
        if !u {
            reader.warn(
                join("materials", &material_names[i]),
                "not used by any object",
            );
        }
    }

    let camera_spec = camera_spec?;
    if !reader.errors.is_empty() {
        return None;
    }
    Some(Scene {
        camera: Camera::new(camera_spec, origin),
        origin,
        background: to_v3(WorldV3::from(background)),
        ambient: to_v3(WorldV3::from(ambient)),
        lights,
        light_positions,
        light_colors,
        materials,
        material_names,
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

fn read_object(
    reader: &mut Reader,
    b: &mut Builder,
    v: &Value,
    i: usize,
    material_index: &HashMap<String, usize>,
    materials: &[Material],
    used: &mut [bool],
) {
    let path = index("objects", i);
    let Some(map) = v.as_object() else {
        reader.error(&path, "must be an object with a \"type\"");
        return;
    };
    let kind = match map.get("type").map(|t| t.as_str()) {
        Some(Some("sphere")) => ObjectType::Sphere,
        Some(Some("plane")) => ObjectType::Plane,
        Some(Some("triangle")) => ObjectType::Triangle,
        Some(Some("mesh")) => ObjectType::Mesh,
        Some(Some("box")) => ObjectType::Box,
        Some(_) => {
            reader.error(
                join(&path, "type"),
                "must be one of \"sphere\", \"plane\", \"triangle\", \"mesh\", \"box\"",
            );
            return;
        }
        None => {
            reader.error(join(&path, "type"), "required field is missing");
            return;
        }
    };
    reader.object(v, &path, object_fields(kind));
    let material = match reader.required(map, &path, "material") {
        Some(m) => match reader.string(m, &join(&path, "material")) {
            Some(name) => match material_index.get(name) {
                Some(&mi) => Some(mi),
                None => {
                    let mut known: Vec<&str> = material_index.keys().map(|s| s.as_str()).collect();
                    known.sort_unstable();
                    reader.error(
                        join(&path, "material"),
                        format!(
                            "no material named \"{name}\" (defined: {})",
                            if known.is_empty() {
                                "none".to_string()
                            } else {
                                known.join(", ")
                            }
                        ),
                    );
                    None
                }
            },
            None => None,
        },
        None => None,
    };
    let object = b.objects.len() as u32;
    let mut info = ObjectInfo {
        kind,
        material: String::new(),
        thick: false,
        center: None,
        radius: None,
        point: None,
        normal: None,
        vertices: None,
        triangles: None,
        closed: None,
        bounds_min: None,
        bounds_max: None,
    };
    let field =
        |reader: &mut Reader, key: &str| -> Option<&Value> { reader.required(map, &path, key) };
    let thick;
    let mut mesh_consistent = true;
    let errors_before = reader.errors.len();
    let prims_before = b.prims.len();
    match kind {
        ObjectType::Sphere => {
            let center =
                field(reader, "center").and_then(|x| reader.vec3(x, &join(&path, "center")));
            let radius =
                field(reader, "radius").and_then(|x| reader.number(x, &join(&path, "radius")));
            let radius = match radius {
                Some(r) if r > 0.0 && (r as Real) > 0.0 => Some(r),
                Some(_) => {
                    reader.error(join(&path, "radius"), "must be > 0");
                    None
                }
                None => None,
            };
            thick = true;
            if let (Some(c), Some(r)) = (center, radius) {
                b.prims.push(Prim {
                    shape: Shape::Sphere {
                        center: b.local(c),
                        radius: r as Real,
                    },
                    object,
                    triangle: u32::MAX,
                });
                b.grow([c[0] - r, c[1] - r, c[2] - r]);
                b.grow([c[0] + r, c[1] + r, c[2] + r]);
                info.center = Some(c);
                info.radius = Some(r);
            }
        }
        ObjectType::Plane => {
            let point = field(reader, "point").and_then(|x| reader.vec3(x, &join(&path, "point")));
            let normal =
                field(reader, "normal").and_then(|x| reader.vec3(x, &join(&path, "normal")));
            let normal = match normal {
                Some(n) if WorldV3::from(n).length() > 0.0 => Some(n),
                Some(_) => {
                    reader.error(join(&path, "normal"), "must not be the zero vector");
                    None
                }
                None => None,
            };
            thick = false;
            if let (Some(p), Some(n)) = (point, normal) {
                let n = WorldV3::from(n).normalize();
                b.prims.push(Prim {
                    shape: Shape::Plane {
                        point: b.local(p),
                        normal: to_v3(n),
                    },
                    object,
                    triangle: u32::MAX,
                });
                info.point = Some(p);
                info.normal = Some(n.to_array());
            }
        }
        ObjectType::Triangle => {
            thick = false;
            let vp = join(&path, "vertices");
            let verts = field(reader, "vertices").and_then(|x| match x.as_array() {
                Some(items) if items.len() == 3 => {
                    let vs: Vec<Option<[f64; 3]>> = items
                        .iter()
                        .enumerate()
                        .map(|(k, it)| reader.vec3(it, &index(&vp, k)))
                        .collect();
                    vs.into_iter().collect::<Option<Vec<_>>>()
                }
                Some(items) => {
                    reader.error(&vp, format!("must have 3 vertices, found {}", items.len()));
                    None
                }
                None => {
                    reader.error(&vp, "must be an array of 3 [x, y, z] vertices");
                    None
                }
            });
            if let Some(vs) = verts {
                let degenerate = b.triangles(object, &vs, &[[0, 1, 2]]);
                if !degenerate.is_empty() {
                    reader.error(
                        &vp,
                        "the triangle is degenerate (its vertices are collinear or repeated)",
                    );
                }
                info.vertices = Some(vs);
            }
        }
        ObjectType::Mesh | ObjectType::Box => {
            let (positions, tris) = if kind == ObjectType::Box {
                let lo = field(reader, "min").and_then(|x| reader.vec3(x, &join(&path, "min")));
                let hi = field(reader, "max").and_then(|x| reader.vec3(x, &join(&path, "max")));
                match (lo, hi) {
                    (Some(lo), Some(hi)) => {
                        if (0..3).any(|k| !(lo[k] < hi[k])) {
                            reader.error(
                                join(&path, "max"),
                                "must be greater than min in every coordinate",
                            );
                            (None, None)
                        } else {
                            let (p, t) = box_triangles(lo, hi);
                            (Some(p), Some(t))
                        }
                    }
                    _ => (None, None),
                }
            } else {
                read_mesh(reader, map, &path)
            };
            let mut closed = false;
            let see_through = material.is_some_and(|mi| {
                let m = &materials[mi];
                m.transmission.max_element() > 0.0 || m.ior != 1.0
            });
            if let (Some(positions), Some(tris)) = (positions, tris) {
                let degenerate = b.triangles(object, &positions, &tris);
                if !degenerate.is_empty() {
                    let shown: Vec<String> =
                        degenerate.iter().take(5).map(|t| t.to_string()).collect();
                    reader.warn(
                        join(&path, "triangles"),
                        format!(
                            "{} degenerate triangle(s) (zero area) skipped: {}{}",
                            degenerate.len(),
                            shown.join(", "),
                            if degenerate.len() > 5 { ", …" } else { "" }
                        ),
                    );
                }
                if b.prims.len() == prims_before && reader.errors.len() == errors_before {
                    reader.error(join(&path, "triangles"), "every triangle is degenerate");
                }
                let mut skip = vec![false; tris.len()];
                for &d in &degenerate {
                    skip[d] = true;
                }
                let kept: Vec<[usize; 3]> = tris
                    .iter()
                    .zip(&skip)
                    .filter(|(_, &s)| !s)
                    .map(|(t, _)| *t)
                    .collect();
                let check = mesh_check::check(&positions, &kept);
                closed = check.closed && check.consistent;
                mesh_consistent = check.consistent;
                if !check.consistent {
                    reader.warn(
                        &path,
                        format!(
                            "inconsistent winding: triangle(s) {:?} run an edge the same way as a neighbour (flipped?); the mesh is treated as thin",
                            check.flipped_examples
                        ),
                    );
                } else if !check.closed && see_through {
                    // An opaque open mesh is a fine thin surface; a see-through one has no inside
                    // to refract into, which is worth knowing.
                    reader.warn(
                        &path,
                        format!(
                            "open mesh ({} boundary edge(s)): it has no inside, so it is treated as a thin surface",
                            check.boundary_edges
                        ),
                    );
                } else if check.signed_volume < 0.0 {
                    reader.warn(
                        &path,
                        "the triangles are clockwise seen from outside (the mesh is inside out): rays will be reported as leaving where they enter",
                    );
                }
                let mut lo = WorldV3::splat(f64::INFINITY);
                let mut hi = WorldV3::splat(f64::NEG_INFINITY);
                for p in &positions {
                    lo = lo.min(WorldV3::from(*p));
                    hi = hi.max(WorldV3::from(*p));
                }
                info.triangles = Some(tris.len());
                info.closed = Some(closed);
                info.bounds_min = Some(lo.to_array());
                info.bounds_max = Some(hi.to_array());
                if kind == ObjectType::Box {
                    info.vertices = Some(positions);
                }
            }
            thick = closed;
        }
    }
    let Some(mi) = material else {
        return;
    };
    used[mi] = true;
    let ior = materials[mi].ior;
    if !thick && ior != 1.0 {
        reader.warn(
            &path,
            format!(
                "a thin surface ({}) with ior {ior}: thin surfaces must have ior 1 (the lecture: no thin transparent surfaces), so refraction here is wrong",
                match kind {
                    ObjectType::Mesh if mesh_consistent => "open mesh",
                    ObjectType::Mesh => "mesh with inconsistent winding",
                    _ => kind.name(),
                }
            ),
        );
    }
    info.material = match material_index.iter().find(|(_, &v)| v == mi) {
        Some((name, _)) => name.clone(),
        None => String::new(),
    };
    info.thick = thick;
    b.objects.push(Object {
        kind,
        material: mi as u32,
        thick,
    });
    b.info.push(info);
    // An object with an error adds no primitives the tracer could reach: the scene is rejected.
    if reader.errors.len() > errors_before {
        b.prims.truncate(prims_before);
    }
}

type MeshData = (Option<Vec<[f64; 3]>>, Option<Vec<[usize; 3]>>);

fn read_mesh(reader: &mut Reader, map: &Map<String, Value>, path: &str) -> MeshData {
    let pp = join(path, "positions");
    let tp = join(path, "triangles");
    let positions = reader.required(map, path, "positions").and_then(|x| {
        let Some(items) = x.as_array() else {
            reader.error(&pp, "must be an array of [x, y, z] positions");
            return None;
        };
        if items.len() < 3 || items.len() > MAX_MESH_ELEMENTS {
            reader.error(
                &pp,
                format!(
                    "must have from 3 to {MAX_MESH_ELEMENTS} positions, found {}",
                    items.len()
                ),
            );
            return None;
        }
        let mut out = Vec::with_capacity(items.len());
        for (k, it) in items.iter().enumerate() {
            // Stop at the first bad position: a broken mesh could otherwise print a million errors.
            out.push(reader.vec3(it, &index(&pp, k))?);
        }
        Some(out)
    });
    let tris = reader.required(map, path, "triangles").and_then(|x| {
        let Some(items) = x.as_array() else {
            reader.error(&tp, "must be an array of [i, j, k] index triples");
            return None;
        };
        if items.is_empty() || items.len() > MAX_MESH_ELEMENTS {
            reader.error(
                &tp,
                format!(
                    "must have from 1 to {MAX_MESH_ELEMENTS} triangles, found {}",
                    items.len()
                ),
            );
            return None;
        }
        let n = positions.as_ref().map_or(usize::MAX, |p| p.len());
        let mut out = Vec::with_capacity(items.len());
        for (k, it) in items.iter().enumerate() {
            let ip = index(&tp, k);
            let Some(idx) = it.as_array().filter(|a| a.len() == 3) else {
                reader.error(&ip, "must be [i, j, k]: three indices into positions");
                return None;
            };
            let mut t = [0usize; 3];
            for (slot, iv) in idx.iter().enumerate() {
                match iv.as_u64() {
                    Some(x) if (x as usize) < n => t[slot] = x as usize,
                    Some(x) => {
                        reader.error(
                            index(&ip, slot),
                            format!("index {x} is out of range (positions has {n})"),
                        );
                        return None;
                    }
                    None => {
                        reader.error(index(&ip, slot), "must be a non-negative integer index");
                        return None;
                    }
                }
            }
            out.push(t);
        }
        Some(out)
    });
    (positions, tris)
}
