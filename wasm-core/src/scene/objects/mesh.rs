//! The mesh reader: `positions` ([x, y, z] points) and `triangles` ([i, j, k] indices into them,
//! counter-clockwise seen from the front), and the compile step a box shares. A mesh is thick
//! when it is closed and consistently wound (`mesh_check`), otherwise a thin surface; degenerate
//! triangles, and those below the smallest size (`scene::limits`), are skipped with a warning,
//! and a mesh with nothing left is an error.

use super::{Builder, Head, Surface};
use crate::json_reader::{index, join, Reader};
use crate::real::WorldV3;
use crate::scene::limits::{self, MIN_SIZE};
use crate::scene::mesh_check;
use crate::scene::ObjectInfo;
use serde_json::{Map, Value};

pub const FIELDS: &[&str] = &["type", "material", "positions", "triangles"];

/// The most positions, and the most triangles, a mesh may have (bounds the work and memory an
/// input can ask for).
pub const MAX_MESH_ELEMENTS: usize = 4_000_000;

/// The error for a mesh's `positions` or `triangles` (`field`) of `n` items, outside its bounds.
pub fn size_message(field: &str, n: usize) -> String {
    if field == "positions" {
        format!("must have from 3 to {MAX_MESH_ELEMENTS} positions, found {n}")
    } else {
        format!("must have from 1 to {MAX_MESH_ELEMENTS} triangles, found {n}")
    }
}

pub fn read(reader: &mut Reader, b: &mut Builder, h: &Head, info: &mut ObjectInfo) -> Surface {
    let (positions, tris) = read_mesh(reader, h.map, &h.path);
    // Within reach of the eye, and placeable by the file's precision (`scene::limits`).
    let positions = positions.filter(|ps| {
        let pp = h.at("positions");
        b.limits.all_near_eye(reader, &pp, ps)
            && limits::placeable(reader, &pp, limits::reach(ps), limits::extent(ps))
    });
    let shape = match (positions, tris) {
        (Some(positions), Some(tris)) => compile(reader, b, h, info, &positions, &tris),
        // Unreadable: no primitives, and (for the finish step) an open, consistent mesh.
        _ => MeshShape {
            closed: false,
            consistent: true,
        },
    };
    Surface {
        thick: shape.closed,
        thin_name: if shape.consistent {
            "open mesh"
        } else {
            "mesh with inconsistent winding"
        },
    }
}

/// What `compile` found out about a mesh's shape.
pub struct MeshShape {
    /// Closed and consistently wound: thick.
    pub closed: bool,
    /// Every edge is run once each way by its two triangles.
    pub consistent: bool,
}

/// Adds the triangles of a mesh (or a box) to the scene, skipping the degenerate ones, and
/// decides whether the rest is thick; warns about skipped triangles, flipped or open see-through
/// meshes and inside-out ones, and records the mesh's size, bounds and closedness in `info`.
pub fn compile(
    reader: &mut Reader,
    b: &mut Builder,
    h: &Head,
    info: &mut ObjectInfo,
    positions: &[[f64; 3]],
    tris: &[[usize; 3]],
) -> MeshShape {
    let skipped = b.triangles(h.object, positions, tris);
    let listed = |ts: &[usize]| {
        let shown: Vec<String> = ts.iter().take(5).map(|t| t.to_string()).collect();
        format!(
            "{}{}",
            shown.join(", "),
            if ts.len() > 5 { ", …" } else { "" }
        )
    };
    if !skipped.degenerate.is_empty() {
        reader.warn(
            h.at("triangles"),
            format!(
                "{} degenerate triangle(s) (zero area) skipped: {}",
                skipped.degenerate.len(),
                listed(&skipped.degenerate)
            ),
        );
    }
    if !skipped.tiny.is_empty() {
        reader.warn(
            h.at("triangles"),
            format!(
                "{} triangle(s) smaller than {MIN_SIZE:e} (the smallest size the tracer's single precision can represent) skipped: {}",
                skipped.tiny.len(),
                listed(&skipped.tiny)
            ),
        );
    }
    if b.prims.len() == h.prims_before && reader.error_count() == h.errors_before {
        let why = match (skipped.degenerate.is_empty(), skipped.tiny.is_empty()) {
            (_, true) => "every triangle is degenerate".to_string(),
            (true, false) => format!("every triangle is smaller than {MIN_SIZE:e}, the smallest size the tracer's single precision can represent (see Scale in docs/scene-format.md)"),
            (false, false) => format!("every triangle is degenerate or smaller than {MIN_SIZE:e}, the smallest size the tracer's single precision can represent (see Scale in docs/scene-format.md)"),
        };
        reader.error(h.at("triangles"), why);
    }
    let mut skip = vec![false; tris.len()];
    for &d in skipped.degenerate.iter().chain(&skipped.tiny) {
        skip[d] = true;
    }
    let kept: Vec<[usize; 3]> = tris
        .iter()
        .zip(&skip)
        .filter(|(_, &s)| !s)
        .map(|(t, _)| *t)
        .collect();
    let check = mesh_check::check(positions, &kept);
    let closed = check.closed && check.consistent;
    if !check.consistent {
        reader.warn(
            &h.path,
            format!(
                "inconsistent winding: triangle(s) {:?} run an edge the same way as a neighbour (flipped?); the mesh is treated as thin",
                check.flipped_examples
            ),
        );
    } else if !check.closed && h.see_through {
        // An opaque open mesh is a fine thin surface; a see-through one has no inside to refract
        // into, which is worth knowing.
        reader.warn(
            &h.path,
            format!(
                "open mesh ({} boundary edge(s)): it has no inside, so it is treated as a thin surface",
                check.boundary_edges
            ),
        );
    } else if check.signed_volume < 0.0 {
        reader.warn(
            &h.path,
            "the triangles are clockwise seen from outside (the mesh is inside out): rays will be reported as leaving where they enter",
        );
    }
    let mut lo = WorldV3::splat(f64::INFINITY);
    let mut hi = WorldV3::splat(f64::NEG_INFINITY);
    for p in positions {
        lo = lo.min(WorldV3::from(*p));
        hi = hi.max(WorldV3::from(*p));
    }
    info.triangles = Some(tris.len());
    info.closed = Some(closed);
    info.bounds_min = Some(lo.to_array());
    info.bounds_max = Some(hi.to_array());
    MeshShape {
        closed,
        consistent: check.consistent,
    }
}

/// A mesh's positions and triangles, each `None` after an error.
pub type MeshData = (Option<Vec<[f64; 3]>>, Option<Vec<[usize; 3]>>);

/// Reads `positions` and `triangles` of the mesh at `path`. Each list stops at its first bad
/// element; triangle indices are checked against the positions read (unchecked if those failed).
pub fn read_mesh(reader: &mut Reader, map: &Map<String, Value>, path: &str) -> MeshData {
    let pp = join(path, "positions");
    let tp = join(path, "triangles");
    let positions = reader.required(map, path, "positions").and_then(|x| {
        let Some(items) = x.as_array() else {
            reader.error(&pp, "must be an array of [x, y, z] positions");
            return None;
        };
        if items.len() < 3 || items.len() > MAX_MESH_ELEMENTS {
            reader.error(&pp, size_message("positions", items.len()));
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
            reader.error(&tp, size_message("triangles", items.len()));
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
