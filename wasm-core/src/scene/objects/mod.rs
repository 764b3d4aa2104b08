//! Reading one entry of the scene's `objects`: a shared head, the reader of its kind (sphere,
//! plane, triangle, mesh, box; one file each), and a shared finish.
//!
//! - head: the object and its `"type"`, the fields that kind allows, the material by name;
//! - kind: its own fields, compiled into primitives (`Builder`), its view record (`ObjectInfo`),
//!   and whether it is thick (has an inside) or a thin surface;
//! - finish: the lecture's "no thin transparent surfaces" warning, the object's record, and, if
//!   the object raised an error, the removal of its primitives.
//!
//! Diagnostics come out in that order, field by field, so a scene's report is the same each time.

mod r#box;
mod builder;
mod mesh;
mod plane;
mod sphere;
mod triangle;

pub use builder::Builder;
pub use mesh::{size_message as mesh_size_message, MAX_MESH_ELEMENTS};

use super::{Material, Object, ObjectInfo, ObjectType};
use crate::json_reader::{index, join, Reader};
use serde_json::{Map, Value};
use std::collections::HashMap;

/// The materials objects name, as read from the scene's `materials`.
pub struct MaterialTable<'a> {
    /// Name → index into `list`.
    pub index: &'a HashMap<String, usize>,
    pub list: &'a [Material],
    /// The names of `list`, in its order.
    pub names: &'a [String],
}

/// Up to this many defined materials, an unknown name's error lists them all; past it, the
/// first few by name and how many there are (the message stays short whatever the scene).
const LISTED_MATERIALS: usize = 8;

impl MaterialTable<'_> {
    /// The index of the material `object.material` names; an error (the nearest defined name,
    /// and the defined names, sorted, or the first few of them) when it names none.
    fn lookup(&self, reader: &mut Reader, map: &Map<String, Value>, path: &str) -> Option<usize> {
        let m = reader.required(map, path, "material")?;
        let name = reader.string(m, &join(path, "material"))?;
        match self.index.get(name) {
            Some(&mi) => Some(mi),
            None => {
                reader.error_with(join(path, "material"), || self.unknown(name));
                None
            }
        }
    }

    /// The message for an unknown material name: `no material named "glas"; did you mean
    /// "glass"? (defined: floor, glass, red)`.
    fn unknown(&self, name: &str) -> String {
        let guess = nearest(name, self.names)
            .map(|g| format!("; did you mean \"{}\"?", shown(g)))
            .unwrap_or_default();
        let mut first: Vec<&str> = self.names.iter().map(|s| s.as_str()).collect();
        let n = first.len();
        if n > LISTED_MATERIALS {
            first.select_nth_unstable(LISTED_MATERIALS - 1);
            first.truncate(LISTED_MATERIALS);
        }
        first.sort_unstable();
        let list: Vec<String> = first.iter().map(|s| shown(s)).collect();
        let defined = if n == 0 {
            "defined: none".to_string()
        } else if n <= LISTED_MATERIALS {
            format!("defined: {}", list.join(", "))
        } else {
            format!("{n} defined: {}, …", list.join(", "))
        };
        format!("no material named \"{}\"{guess} ({defined})", shown(name))
    }

    fn name_of(&self, mi: usize) -> String {
        self.names.get(mi).cloned().unwrap_or_default()
    }
}

/// Names longer than this are cut in messages (and not matched for a suggestion).
const SHOWN_NAME: usize = 64;

/// `name`, cut to `SHOWN_NAME` characters (and an ellipsis).
fn shown(name: &str) -> String {
    match name.char_indices().nth(SHOWN_NAME) {
        Some((i, _)) => format!("{}…", &name[..i]),
        None => name.to_string(),
    }
}

/// The defined name nearest to `name` by edit distance (Levenshtein, on characters), if it is
/// near enough to be a typo: at most a third of the name's length apart (and at least 1). Ties
/// go to the name first in sorted order, so the suggestion does not depend on the file's order.
fn nearest<'n>(name: &str, names: &'n [String]) -> Option<&'n str> {
    let a: Vec<char> = name.chars().collect();
    if a.len() > SHOWN_NAME {
        return None;
    }
    let limit = (a.len() / 3).max(1);
    let mut best: Option<(usize, &str)> = None;
    let mut prev = Vec::new();
    let mut cur = Vec::new();
    for cand in names {
        let bound = best.map_or(limit, |(d, _)| d);
        let b: Vec<char> = cand.chars().collect();
        if a.len().abs_diff(b.len()) > bound {
            continue;
        }
        // One row of the distance table at a time; stop as soon as a row exceeds the bound.
        prev.clear();
        prev.extend(0..=b.len());
        let mut over = false;
        for (i, &ca) in a.iter().enumerate() {
            cur.clear();
            cur.push(i + 1);
            for (j, &cb) in b.iter().enumerate() {
                let sub = prev[j] + usize::from(ca != cb);
                cur.push(sub.min(prev[j + 1] + 1).min(cur[j] + 1));
            }
            std::mem::swap(&mut prev, &mut cur);
            if prev.iter().min().is_some_and(|&m| m > bound) {
                over = true;
                break;
            }
        }
        let d = prev[b.len()];
        if over || d > bound {
            continue;
        }
        let better = match best {
            None => true,
            Some((bd, bn)) => d < bd || (d == bd && cand.as_str() < bn),
        };
        if better {
            best = Some((d, cand));
        }
    }
    best.map(|(_, n)| n)
}

/// What the head read, handed to the kind's reader and to the finish.
pub struct Head<'v> {
    pub kind: ObjectType,
    /// The object's JSON path, `objects[i]`.
    pub path: String,
    pub map: &'v Map<String, Value>,
    /// The object's index in `Scene::objects` once it is added.
    pub object: u32,
    /// `None` after an error: the object is then not added.
    pub material: Option<usize>,
    /// The material transmits or refracts (an open mesh of it has no inside to refract into).
    pub see_through: bool,
    /// Errors and primitives before the kind's reader ran: an object that raised an error keeps
    /// none of its primitives, and a mesh that added none without an error is all degenerate.
    pub errors_before: usize,
    pub prims_before: usize,
}

impl<'v> Head<'v> {
    /// The required field `key` of the object (an error when missing).
    pub fn field(&self, reader: &mut Reader, key: &str) -> Option<&'v Value> {
        reader.required(self.map, &self.path, key)
    }

    /// The JSON path of the object's field `key`.
    pub fn at(&self, key: &str) -> String {
        join(&self.path, key)
    }
}

/// What a kind's reader tells the finish.
pub struct Surface {
    /// Has an inside that rays enter and leave (the lecture's thick object).
    pub thick: bool,
    /// How the thin-surface warning names the object.
    pub thin_name: &'static str,
}

/// Reads `objects[i]` into `b`, marking its material in `used`.
pub fn read_object(
    reader: &mut Reader,
    b: &mut Builder,
    v: &Value,
    i: usize,
    materials: &MaterialTable,
    used: &mut [bool],
) {
    let Some(h) = read_head(reader, b, v, i, materials) else {
        return;
    };
    let mut info = ObjectInfo {
        kind: h.kind,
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
    let surface = match h.kind {
        ObjectType::Sphere => sphere::read(reader, b, &h, &mut info),
        ObjectType::Plane => plane::read(reader, b, &h, &mut info),
        ObjectType::Triangle => triangle::read(reader, b, &h, &mut info),
        ObjectType::Mesh => mesh::read(reader, b, &h, &mut info),
        ObjectType::Box => r#box::read(reader, b, &h, &mut info),
    };
    finish(reader, b, &h, info, surface, materials, used);
}

fn fields(kind: ObjectType) -> &'static [&'static str] {
    match kind {
        ObjectType::Sphere => sphere::FIELDS,
        ObjectType::Plane => plane::FIELDS,
        ObjectType::Triangle => triangle::FIELDS,
        ObjectType::Mesh => mesh::FIELDS,
        ObjectType::Box => r#box::FIELDS,
    }
}

/// The head: `None` when the entry is not an object or its `"type"` is missing or unknown (then
/// nothing else of it is read).
fn read_head<'v>(
    reader: &mut Reader,
    b: &Builder,
    v: &'v Value,
    i: usize,
    materials: &MaterialTable,
) -> Option<Head<'v>> {
    let path = index("objects", i);
    let Some(map) = v.as_object() else {
        reader.error(&path, "must be an object with a \"type\"");
        return None;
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
            return None;
        }
        None => {
            reader.error(join(&path, "type"), "required field is missing");
            return None;
        }
    };
    reader.object(v, &path, fields(kind));
    let material = materials.lookup(reader, map, &path);
    let see_through = material.is_some_and(|mi| {
        let m = &materials.list[mi];
        crate::real::max_elem(m.transmission) > 0.0 || m.ior != 1.0
    });
    Some(Head {
        kind,
        object: b.objects.len() as u32,
        material,
        see_through,
        errors_before: reader.error_count(),
        prims_before: b.prims.len(),
        path,
        map,
    })
}

/// The finish: an object whose material failed is dropped here (its error is already reported).
fn finish(
    reader: &mut Reader,
    b: &mut Builder,
    h: &Head,
    mut info: ObjectInfo,
    surface: Surface,
    materials: &MaterialTable,
    used: &mut [bool],
) {
    let Some(mi) = h.material else {
        return;
    };
    used[mi] = true;
    let ior = materials.list[mi].ior;
    if !surface.thick && ior != 1.0 {
        reader.warn(
            &h.path,
            format!(
                "a thin surface ({}) with ior {ior}: thin surfaces must have ior 1 (the lecture: no thin transparent surfaces), so refraction here is wrong",
                surface.thin_name
            ),
        );
    }
    info.material = materials.name_of(mi);
    info.thick = surface.thick;
    b.objects.push(Object {
        kind: h.kind,
        material: mi as u32,
        thick: surface.thick,
    });
    b.info.push(info);
    // An object with an error adds no primitives the tracer could reach: the scene is rejected.
    if reader.error_count() > h.errors_before {
        b.prims.truncate(h.prims_before);
    }
}
