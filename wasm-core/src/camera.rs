//! The pinhole camera: one primary ray through the centre of each pixel.

use crate::geometry::Ray;
use crate::real::{to_v3, Real, WorldV3, V3};
use serde::Serialize;

/// A camera as written in the scene file (world coordinates, f64).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[cfg_attr(test, derive(ts_rs::TS))]
pub struct CameraSpec {
    #[cfg_attr(test, ts(as = "crate::core_types::Vec3"))]
    pub eye: [f64; 3],
    #[cfg_attr(test, ts(as = "crate::core_types::Vec3"))]
    pub target: [f64; 3],
    #[cfg_attr(test, ts(as = "crate::core_types::Vec3"))]
    pub up: [f64; 3],
    pub fov_y_deg: f64,
    pub width: u32,
    pub height: u32,
}

/// The camera's orthonormal frame, in f64 world space and in the tracer's local frame.
#[derive(Debug, Clone, Copy)]
pub struct Camera {
    pub spec: CameraSpec,
    pub forward: WorldV3,
    pub right: WorldV3,
    pub up_ortho: WorldV3,
    pub tan_half_fov_y: f64,
    /// The eye in the local frame (the scene is re-centred on the scene camera's eye, so this is
    /// zero for it and the offset of the eye for an inspection camera).
    eye_local: V3,
    forward_l: V3,
    right_l: V3,
    up_l: V3,
}

impl Camera {
    /// Builds the frame. Preconditions (checked by validation): eye ≠ target, `up` not parallel to
    /// the view direction, 0 < fov < 180, width and height ≥ 1.
    pub fn new(spec: CameraSpec, world_origin: WorldV3) -> Camera {
        let eye = WorldV3::from(spec.eye);
        let forward = (WorldV3::from(spec.target) - eye).normalize();
        let right = forward.cross(WorldV3::from(spec.up)).normalize();
        let up_ortho = right.cross(forward);
        let tan_half_fov_y = (spec.fov_y_deg.to_radians() * 0.5).tan();
        Camera {
            spec,
            forward,
            right,
            up_ortho,
            tan_half_fov_y,
            eye_local: to_v3(eye - world_origin),
            forward_l: to_v3(forward),
            right_l: to_v3(right),
            up_l: to_v3(up_ortho),
        }
    }

    /// The primary ray through the centre of pixel (x, y); (0, 0) is the top-left pixel.
    #[inline]
    pub fn primary_ray(&self, x: u32, y: u32) -> Ray {
        let w = self.spec.width as f64;
        let h = self.spec.height as f64;
        let sx = ((2.0 * (x as f64 + 0.5) / w) - 1.0) * self.tan_half_fov_y * (w / h);
        let sy = (1.0 - 2.0 * (y as f64 + 0.5) / h) * self.tan_half_fov_y;
        let dir = self.forward_l + (sx as Real) * self.right_l + (sy as Real) * self.up_l;
        Ray {
            origin: self.eye_local,
            dir: crate::real::unit(dir),
        }
    }
}
