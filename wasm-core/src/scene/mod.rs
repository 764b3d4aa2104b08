//! The scene: what the JSON file describes, validated and compiled into the tracer's local frame.
//!
//! Loading is separate from tracing (as resvg separates parsing from rendering): `load` turns
//! text into a `Scene` or a list of errors with JSON paths, and the tracer only ever sees a valid
//! scene. Geometry is re-centred on the camera's eye in f64 before it is rounded to the tracer's
//! precision, so a scene far from the origin loses no precision where the camera looks.

pub mod box_mesh;
pub mod mesh_check;
mod parse;
pub mod reader;

use crate::camera::{Camera, CameraSpec};
use crate::geometry::{GeomHit, Prim, Ray};
use crate::options::RenderOptions;
use crate::real::{Real, WorldV3, V3};
use serde::Serialize;

pub use parse::{load, Loaded, MAX_IMAGE_SIDE};

/// Parses a camera object on its own (an inspection camera), with errors under `camera`.
pub fn parse_camera(json: &str) -> Result<CameraSpec, Vec<crate::diagnostics::Diagnostic>> {
    let v: serde_json::Value = serde_json::from_str(json).map_err(|e| {
        vec![crate::diagnostics::Diagnostic::new(
            "camera",
            format!("invalid JSON: {e}"),
        )]
    })?;
    let mut reader = reader::Reader::default();
    let spec = parse::read_camera(&mut reader, &v, "camera");
    match spec {
        Some(s) if reader.errors.is_empty() => Ok(s),
        _ => Err(reader.errors),
    }
}

/// A material's coefficients, per channel. An absent field is zero: the effect is absent.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Material {
    pub emission: V3,
    pub ambient: V3,
    pub diffuse: V3,
    pub specular: V3,
    pub transmission: V3,
    pub shininess: Real,
    pub ior: Real,
}

#[derive(Debug, Clone, Copy)]
pub struct Light {
    /// In the local (camera-centred) frame.
    pub position: V3,
    pub color: V3,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum ObjectType {
    Sphere,
    Plane,
    Triangle,
    Mesh,
    Box,
}

impl ObjectType {
    pub fn name(self) -> &'static str {
        match self {
            ObjectType::Sphere => "sphere",
            ObjectType::Plane => "plane",
            ObjectType::Triangle => "triangle",
            ObjectType::Mesh => "mesh",
            ObjectType::Box => "box",
        }
    }
}

/// A scene object as the file describes it, with what a view needs to draw it (world coordinates).
#[derive(Debug, Clone, Serialize)]
pub struct ObjectInfo {
    #[serde(rename = "type")]
    pub kind: ObjectType,
    pub material: String,
    /// A thick object (sphere, closed consistently oriented mesh, box) has an inside: its rays enter
    /// and leave. Thin ones (planes, lone triangles, open meshes) are surfaces only.
    pub thick: bool,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub center: Option<[f64; 3]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub radius: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub point: Option<[f64; 3]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub normal: Option<[f64; 3]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub vertices: Option<Vec<[f64; 3]>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub triangles: Option<usize>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub closed: Option<bool>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub bounds_min: Option<[f64; 3]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub bounds_max: Option<[f64; 3]>,
}

#[derive(Debug, Clone, Copy)]
pub struct Object {
    pub kind: ObjectType,
    pub material: u32,
    pub thick: bool,
}

#[derive(Debug, Clone)]
pub struct Scene {
    pub camera: Camera,
    /// The world point the local frame is centred on (the scene camera's eye).
    pub origin: WorldV3,
    pub background: V3,
    pub ambient: V3,
    pub lights: Vec<Light>,
    /// Light positions as written (world coordinates), for reports.
    pub light_positions: Vec<[f64; 3]>,
    pub light_colors: Vec<[f64; 3]>,
    pub materials: Vec<Material>,
    pub material_names: Vec<String>,
    pub objects: Vec<Object>,
    pub object_info: Vec<ObjectInfo>,
    pub prims: Vec<Prim>,
    pub render: RenderOptions,
    /// World-space bounds of the bounded geometry, eye and lights (planes are unbounded).
    pub bounds_min: [f64; 3],
    pub bounds_max: [f64; 3],
}

impl Scene {
    /// A camera for this scene (the scene's own, or an inspection camera), in its local frame.
    pub fn make_camera(&self, spec: CameraSpec) -> Camera {
        Camera::new(spec, self.origin)
    }

    /// The closest hit with `0 < t < t_max`, and the index of the primitive hit.
    #[inline]
    pub fn closest_hit(&self, ray: &Ray, t_max: Real) -> Option<(GeomHit, u32)> {
        self.closest_hit_with(ray, t_max, true)
    }

    /// Whether anything lies on the ray with `0 < t < t_max` (shadow rays; stops at the first).
    #[inline]
    pub fn any_hit(&self, ray: &Ray, t_max: Real) -> bool {
        self.any_hit_with(ray, t_max, true)
    }

    /// `closest_hit` with the choice of a conservative or a plain `t > 0` test.
    #[inline]
    pub fn closest_hit_with(
        &self,
        ray: &Ray,
        t_max: Real,
        conservative: bool,
    ) -> Option<(GeomHit, u32)> {
        let mut best: Option<(GeomHit, u32)> = None;
        let mut t_best = t_max;
        for (i, prim) in self.prims.iter().enumerate() {
            if let Some(h) = prim.shape.intersect_with(ray, t_best, conservative) {
                t_best = h.t;
                best = Some((h, i as u32));
            }
        }
        best
    }

    /// `any_hit` with the choice of a conservative or a plain `t > 0` test.
    #[inline]
    pub fn any_hit_with(&self, ray: &Ray, t_max: Real, conservative: bool) -> bool {
        self.prims.iter().any(|prim| {
            prim.shape
                .intersect_with(ray, t_max, conservative)
                .is_some()
        })
    }

    /// Converts a local-frame point to world coordinates (f64).
    #[inline]
    pub fn to_world_point(&self, p: V3) -> [f64; 3] {
        (self.origin + crate::real::to_world(p)).to_array()
    }
}
