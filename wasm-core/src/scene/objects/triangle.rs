//! The lone-triangle reader: `vertices`, three [x, y, z] points, counter-clockwise seen from the
//! front. A lone triangle is thin, and a degenerate one (no area), or one below the smallest size
//! (`scene::limits`), is an error, not a warning: it would be the whole object.

use super::{Builder, Head, Surface};
use crate::json_reader::{index, Reader};
use crate::real::WorldV3;
use crate::scene::limits;
use crate::scene::ObjectInfo;

pub const FIELDS: &[&str] = &["type", "material", "vertices"];

pub fn read(reader: &mut Reader, b: &mut Builder, h: &Head, info: &mut ObjectInfo) -> Surface {
    let vp = h.at("vertices");
    let verts = h
        .field(reader, "vertices")
        .and_then(|x| match x.as_array() {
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
    let verts = verts.filter(|vs| {
        let size = limits::longest_edge([0, 1, 2].map(|k| WorldV3::from(vs[k])));
        b.limits.all_near_eye(reader, &vp, vs)
            && limits::placeable(reader, &vp, limits::reach(vs), size)
    });
    if let Some(vs) = verts {
        let skipped = b.triangles(h.object, &vs, &[[0, 1, 2]]);
        if !skipped.degenerate.is_empty() {
            reader.error(
                &vp,
                "the triangle is degenerate (its vertices are collinear or repeated)",
            );
        } else if !skipped.tiny.is_empty() {
            let size = limits::longest_edge([0, 1, 2].map(|k| WorldV3::from(vs[k])));
            reader.error(&vp, limits::too_small("the triangle's longest edge", size));
        }
        info.vertices = Some(vs);
    }
    Surface {
        thick: false,
        thin_name: h.kind.name(),
    }
}
