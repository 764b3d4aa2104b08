//! The box reader: the axis-aligned box from `min` to `max` (each coordinate strictly greater),
//! compiled as the closed 12-triangle mesh of `box_mesh`, so it is thick like any closed mesh.

use super::{mesh, Builder, Head, Surface};
use crate::scene::box_mesh::box_triangles;
use crate::scene::reader::Reader;
use crate::scene::ObjectInfo;

pub const FIELDS: &[&str] = &["type", "material", "min", "max"];

pub fn read(reader: &mut Reader, b: &mut Builder, h: &Head, info: &mut ObjectInfo) -> Surface {
    let lo = h
        .field(reader, "min")
        .and_then(|x| reader.vec3(x, &h.at("min")));
    let hi = h
        .field(reader, "max")
        .and_then(|x| reader.vec3(x, &h.at("max")));
    let (Some(lo), Some(hi)) = (lo, hi) else {
        return Surface {
            thick: false,
            thin_name: h.kind.name(),
        };
    };
    if (0..3).any(|k| !(lo[k] < hi[k])) {
        reader.error(h.at("max"), "must be greater than min in every coordinate");
        return Surface {
            thick: false,
            thin_name: h.kind.name(),
        };
    }
    let (positions, tris) = box_triangles(lo, hi);
    let shape = mesh::compile(reader, b, h, info, &positions, &tris);
    info.vertices = Some(positions);
    Surface {
        thick: shape.closed,
        thin_name: h.kind.name(),
    }
}
