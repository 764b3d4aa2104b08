//! The box reader: the axis-aligned box from `min` to `max` (each coordinate strictly greater),
//! compiled as the closed 12-triangle mesh of `box_mesh`, so it is thick like any closed mesh.

use super::{mesh, Builder, Head, Surface};
use crate::json_reader::Reader;
use crate::scene::box_mesh::box_triangles;
use crate::scene::limits;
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
    // Big enough, within reach of the eye, and placeable by the file's precision (`limits`).
    let size = limits::extent(&[lo, hi]);
    if !(limits::big_enough(reader, &h.at("max"), size, "the box's longest side")
        && b.limits
            .near_eye(reader, &h.at("min"), lo, 0.0, "the point lies")
        && b.limits
            .near_eye(reader, &h.at("max"), hi, 0.0, "the point lies")
        && limits::placeable(reader, &h.at("min"), limits::reach(&[lo, hi]), size))
    {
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
