//! The plane reader: a `point` on it and its `normal` (any length but zero; stored unit length).
//! A plane is thin: a surface with no inside. It is unbounded, so it does not widen the bounds;
//! its point must lie within `MAX_DISTANCE` of the eye (`scene::limits`), like all geometry.

use super::{Builder, Head, Surface};
use crate::geometry::{Prim, Shape};
use crate::json_reader::Reader;
use crate::real::{to_v3, WorldV3};
use crate::scene::ObjectInfo;

pub const FIELDS: &[&str] = &["type", "material", "point", "normal"];

pub fn read(reader: &mut Reader, b: &mut Builder, h: &Head, info: &mut ObjectInfo) -> Surface {
    let point = h
        .field(reader, "point")
        .and_then(|x| reader.vec3(x, &h.at("point")));
    let normal = h
        .field(reader, "normal")
        .and_then(|x| reader.vec3(x, &h.at("normal")));
    let normal = match normal {
        Some(n) if WorldV3::from(n).length() > 0.0 => Some(n),
        Some(_) => {
            reader.error(h.at("normal"), "must not be the zero vector");
            None
        }
        None => None,
    };
    let point = point.filter(|&p| {
        b.limits
            .near_eye(reader, &h.at("point"), p, 0.0, "the point lies")
    });
    if let (Some(p), Some(n)) = (point, normal) {
        let n = WorldV3::from(n).normalize();
        b.prims.push(Prim {
            shape: Shape::Plane {
                point: b.local(p),
                normal: to_v3(n),
            },
            object: h.object,
            triangle: u32::MAX,
        });
        info.point = Some(p);
        info.normal = Some(n.to_array());
    }
    Surface {
        thick: false,
        thin_name: h.kind.name(),
    }
}
