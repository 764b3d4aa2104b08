//! The scene: what the JSON file describes, validated and compiled into the tracer's local frame.
//!
//! Loading is separate from tracing (as resvg separates parsing from rendering): `load` turns
//! text into a `Scene` or a list of errors with JSON paths, and the tracer only ever sees a valid
//! scene. Geometry is re-centred on the camera's eye in f64 before it is rounded to the tracer's
//! precision, so a scene far from the origin loses no precision where the camera looks.

pub mod box_mesh;
mod growth;
pub mod limits;
pub mod mesh_check;
mod objects;
pub mod packet;
mod parse;

use crate::accel::{is_bounded, Bvh4};
use crate::camera::{Camera, CameraSpec};
use crate::geometry::{plane, Candidate, GeomHit, Prim, Ray, Shape};
use crate::options::RenderOptions;
use crate::real::{Real, WorldV3, V3};
use serde::Serialize;

pub use objects::MAX_MESH_ELEMENTS;
pub use parse::{load, load_edited, load_without_accel, Loaded, MAX_IMAGE_SIDE};

/// Scenes with fewer bounded primitives than this are traced brute force: a BVH would cost more
/// to traverse than it saves.
pub const BVH_MIN_PRIMS: usize = 8;

/// Parses a camera object on its own (an inspection camera), with errors under `camera`.
pub fn parse_camera(json: &str) -> Result<CameraSpec, Vec<crate::diagnostics::Diagnostic>> {
    let v: serde_json::Value = serde_json::from_str(json).map_err(|e| {
        vec![crate::diagnostics::Diagnostic::new(
            "camera",
            format!("invalid JSON: {e}"),
        )]
    })?;
    let mut reader = crate::json_reader::Reader::default();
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
#[cfg_attr(test, derive(ts_rs::TS))]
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
    /// The hierarchy over the bounded primitives, when there are enough of them to pay for it.
    pub bvh: Option<Bvh4>,
    /// Primitives outside the BVH, tested one by one: all of them without one; with one, the
    /// unbounded ones, which are planes (`loose_plane` relies on it).
    pub loose: Vec<u32>,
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

    /// Builds (or drops) the BVH according to the primitive count.
    pub fn build_accel(&mut self) {
        let bounded = self.prims.iter().filter(|p| is_bounded(&p.shape)).count();
        if bounded >= BVH_MIN_PRIMS {
            self.bvh = Some(Bvh4::build(&self.prims));
            self.loose = (0..self.prims.len() as u32)
                .filter(|&i| !is_bounded(&self.prims[i as usize].shape))
                .collect();
        } else {
            self.bvh = None;
            self.loose = (0..self.prims.len() as u32).collect();
        }
    }

    /// "bvh" or "none", and the BVH's node count (its 4-wide nodes).
    pub fn accel_info(&self) -> (&'static str, usize) {
        match &self.bvh {
            Some(b) => ("bvh", b.node_count()),
            None => ("none", 0),
        }
    }

    /// `closest_hit` with the choice of a conservative or a plain `t > 0` test. Candidates are
    /// compared by `t` alone; only the nearest is made into a hit.
    #[inline]
    pub fn closest_hit_with(
        &self,
        ray: &Ray,
        t_max: Real,
        conservative: bool,
    ) -> Option<(GeomHit, u32)> {
        let mut best: Option<(Candidate, u32)> = None;
        let mut t_best = t_max;
        for &i in &self.loose {
            let c = if self.bvh.is_some() {
                self.loose_plane(i, ray, t_best, conservative)
            } else {
                self.prims[i as usize]
                    .shape
                    .candidate(ray, t_best, conservative)
            };
            if let Some(c) = c {
                t_best = c.t;
                best = Some((c, i));
            }
        }
        if let Some(bvh) = &self.bvh {
            if let Some(hit) = bvh.closest(ray, t_best, conservative) {
                best = Some(hit);
            }
        }
        let (c, i) = best?;
        self.prims[i as usize].shape.finish(ray, &c).map(|h| (h, i))
    }

    /// `any_hit` with the choice of a conservative or a plain `t > 0` test.
    #[inline]
    pub fn any_hit_with(&self, ray: &Ray, t_max: Real, conservative: bool) -> bool {
        match &self.bvh {
            Some(bvh) => {
                self.loose
                    .iter()
                    .any(|&i| self.loose_plane(i, ray, t_max, conservative).is_some())
                    || bvh.any_hit(ray, t_max, conservative)
            }
            None => self.loose.iter().any(|&i| {
                self.prims[i as usize]
                    .shape
                    .candidate(ray, t_max, conservative)
                    .is_some()
            }),
        }
    }

    /// The candidate of loose primitive `i` of a scene with a BVH, which holds every bounded
    /// primitive: a plane, tested without the dispatch over shapes. Through the dispatch, LLVM
    /// prepared the sphere's and the triangle's per-ray values in the prologue of every
    /// closest-hit and any-hit call, for rays that met only planes here (128² classroom: −5.8 %
    /// instructions natively; docs/performance-notes.md, eighth pass).
    #[inline(always)]
    fn loose_plane(&self, i: u32, ray: &Ray, t_max: Real, conservative: bool) -> Option<Candidate> {
        match self.prims[i as usize].shape {
            Shape::Plane { point, normal } => {
                plane::candidate(ray, point, normal, t_max, conservative)
            }
            _ => unreachable!("with a BVH, only planes are loose (`build_accel`)"),
        }
    }

    /// Converts a local-frame point to world coordinates (f64).
    #[inline]
    pub fn to_world_point(&self, p: V3) -> [f64; 3] {
        (self.origin + crate::real::to_world(p)).to_array()
    }
}
