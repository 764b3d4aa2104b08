//! The sphere reader: `center` and `radius` (> 0, and from `MIN_SIZE` up; the whole sphere
//! within `MAX_DISTANCE` of the eye: `scene::limits`). A sphere is always thick: it has an inside.

use super::{Builder, Head, Surface};
use crate::geometry::{Prim, Shape};
use crate::json_reader::Reader;
use crate::real::Real;
use crate::scene::limits;
use crate::scene::ObjectInfo;

pub const FIELDS: &[&str] = &["type", "material", "center", "radius"];

pub fn read(reader: &mut Reader, b: &mut Builder, h: &Head, info: &mut ObjectInfo) -> Surface {
    let center = h
        .field(reader, "center")
        .and_then(|x| reader.vec3(x, &h.at("center")));
    let radius = h
        .field(reader, "radius")
        .and_then(|x| reader.number(x, &h.at("radius")));
    let radius = match radius {
        Some(r) if r > 0.0 && (r as Real) > 0.0 => {
            limits::big_enough(reader, &h.at("radius"), r, "the radius").then_some(r)
        }
        Some(_) => {
            reader.error(h.at("radius"), "must be > 0");
            None
        }
        None => None,
    };
    // Within reach of the eye, and placeable by the file's precision (`scene::limits`).
    let (center, radius) = match (center, radius) {
        (Some(c), Some(r))
            if b.limits
                .near_eye(reader, &h.at("center"), c, r, "the sphere reaches")
                && limits::placeable(reader, &h.at("center"), limits::reach(&[c]) + r, r) =>
        {
            (Some(c), Some(r))
        }
        (Some(_), Some(_)) => (None, None),
        other => other,
    };
    if let (Some(c), Some(r)) = (center, radius) {
        b.prims.push(Prim {
            shape: Shape::Sphere {
                center: b.local(c),
                radius: r as Real,
            },
            object: h.object,
            triangle: u32::MAX,
        });
        b.grow([c[0] - r, c[1] - r, c[2] - r]);
        b.grow([c[0] + r, c[1] + r, c[2] + r]);
        info.center = Some(c);
        info.radius = Some(r);
    }
    Surface {
        thick: true,
        thin_name: h.kind.name(),
    }
}
