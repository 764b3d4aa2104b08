//! The range of coordinates and sizes a scene may use: what the tracer's single precision (f32,
//! after re-centring on the camera's eye) and the file's double precision (f64, before it) can
//! represent. Geometry outside it is refused with an error naming the field, never drawn wrong.
//! The figures and the measurements behind them: docs/scene-format.md (Scale) and
//! docs/reliability.md.
//!
//! - **Relative to the camera**: every point of the geometry lies within `MAX_DISTANCE` of
//!   `camera.eye` (in each coordinate). The watertight triangle test multiplies three coordinate
//!   differences (`t·det`), which overflows f32 (3.4·10^38) from ~10^13: the lessons lose
//!   objects from there. 10^10 keeps that product under 10^33.
//! - **Absolute size**: every object, and every triangle of a mesh, is at least `MIN_SIZE`
//!   across (a sphere's radius, a box's or a triangle's longest side). Below ~10^-14 the same
//!   products fall under f32's smallest normal number (1.2·10^-38) and lose their precision.
//! - **Absolute position**: no object lies farther from the world origin than `MAX_POSITION_RATIO`
//!   (2^40) times its own size, so that the f64 coordinates of the file still place it to 1/8000
//!   of its size before re-centring (a lesson moved 10^14 away from the origin loses pixels).

use crate::json_reader::Reader;
use crate::real::WorldV3;

/// Geometry must lie within this distance (per coordinate) of the camera's eye.
pub const MAX_DISTANCE: f64 = 1e10;
/// The smallest object, or mesh triangle, the tracer draws.
pub const MIN_SIZE: f64 = 1e-10;
/// An object may lie at most this many times its size from the world origin (2^40 ≈ 1.1·10^12).
pub const MAX_POSITION_RATIO: f64 = (1u64 << 40) as f64;

/// Where the readers find the limits' reference point.
#[derive(Debug, Clone, Copy)]
pub struct Limits {
    /// The camera's eye, or `None` when the camera did not read (then distances are not checked:
    /// the eye they are measured from is unknown).
    pub eye: Option<WorldV3>,
}

/// The largest coordinate difference between `p` and `q` (the max-norm of `p − q`).
fn distance(p: WorldV3, q: WorldV3) -> f64 {
    (p - q).abs().max_element()
}

/// The largest absolute coordinate of `p`.
fn magnitude(p: WorldV3) -> f64 {
    p.abs().max_element()
}

impl Limits {
    /// Checks that `p`, widened by `reach` (a sphere's radius), lies within `MAX_DISTANCE` of the
    /// eye; an error at `path` otherwise. `what` says it (`the point lies`, `the sphere reaches`).
    pub fn near_eye(
        &self,
        reader: &mut Reader,
        path: &str,
        p: [f64; 3],
        reach: f64,
        what: &str,
    ) -> bool {
        let Some(eye) = self.eye else {
            return true;
        };
        let d = distance(WorldV3::from(p), eye) + reach;
        if d <= MAX_DISTANCE {
            return true;
        }
        reader.error(
            path,
            format!(
                "{what} {d:e} from camera.eye: geometry must lie within {MAX_DISTANCE:e} of the eye, the range the tracer's single precision can represent (see Scale in docs/scene-format.md)"
            ),
        );
        false
    }

    /// `near_eye` for each of `points` (the first one out of range is reported, at
    /// `path[k]`); whether all are in range.
    pub fn all_near_eye(&self, reader: &mut Reader, path: &str, points: &[[f64; 3]]) -> bool {
        let Some(eye) = self.eye else {
            return true;
        };
        match points
            .iter()
            .position(|&p| !(distance(WorldV3::from(p), eye) <= MAX_DISTANCE))
        {
            Some(k) => self.near_eye(
                reader,
                &format!("{path}[{k}]"),
                points[k],
                0.0,
                "the point lies",
            ),
            None => true,
        }
    }
}

/// Checks that an object `size` across is not below `MIN_SIZE`; an error at `path` otherwise.
/// `what` names the size (`the radius`, `the box's longest side`).
pub fn big_enough(reader: &mut Reader, path: &str, size: f64, what: &str) -> bool {
    if size >= MIN_SIZE {
        return true;
    }
    reader.error(path, too_small(what, size));
    false
}

/// The message for a size below `MIN_SIZE`.
pub fn too_small(what: &str, size: f64) -> String {
    format!(
        "{what} ({size:e}) is below {MIN_SIZE:e}, the smallest size the tracer's single precision can represent (see Scale in docs/scene-format.md)"
    )
}

/// Checks that an object `size` across whose farthest coordinate from the world origin is
/// `reach` lies within `MAX_POSITION_RATIO` times its size of the origin; an error at `path`.
pub fn placeable(reader: &mut Reader, path: &str, reach: f64, size: f64) -> bool {
    if reach <= size * MAX_POSITION_RATIO {
        return true;
    }
    reader.error(
        path,
        format!(
            "lies {reach:e} from the world origin, more than 2^40 times its size ({size:e}): the file's double precision cannot place it to within 1/8000 of its size there; move the scene nearer the origin (see Scale in docs/scene-format.md)"
        ),
    );
    false
}

/// The largest absolute coordinate among `points`.
pub fn reach(points: &[[f64; 3]]) -> f64 {
    points
        .iter()
        .map(|&p| magnitude(WorldV3::from(p)))
        .fold(0.0, f64::max)
}

/// The longest side of the box around `points` (0 for none).
pub fn extent(points: &[[f64; 3]]) -> f64 {
    let mut lo = WorldV3::splat(f64::INFINITY);
    let mut hi = WorldV3::splat(f64::NEG_INFINITY);
    for &p in points {
        lo = lo.min(WorldV3::from(p));
        hi = hi.max(WorldV3::from(p));
    }
    (hi - lo).max_element().max(0.0)
}

/// The longest edge of the triangle `t`.
pub fn longest_edge(t: [WorldV3; 3]) -> f64 {
    distance_l2(t[0], t[1])
        .max(distance_l2(t[1], t[2]))
        .max(distance_l2(t[2], t[0]))
}

fn distance_l2(p: WorldV3, q: WorldV3) -> f64 {
    (p - q).length()
}
