//! The lone-triangle reader: `vertices`, three [x, y, z] points, counter-clockwise seen from the
//! front. A lone triangle is thin, and a degenerate one (no area) is an error, not a warning: it
//! would be the whole object.

use super::{Builder, Head, Surface};
use crate::scene::reader::{index, Reader};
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
    if let Some(vs) = verts {
        let degenerate = b.triangles(h.object, &vs, &[[0, 1, 2]]);
        if !degenerate.is_empty() {
            reader.error(
                &vp,
                "the triangle is degenerate (its vertices are collinear or repeated)",
            );
        }
        info.vertices = Some(vs);
    }
    Surface {
        thick: false,
        thin_name: h.kind.name(),
    }
}
