//! A loaded scene with its current options and camera: what the wasm layer and the CLI drive.
//! Kept here, in the platform-free core, so it is tested natively; the bindings only forward.

use crate::camera::{Camera, CameraSpec};
use crate::diagnostics::{Diagnostic, Report};
use crate::options::{apply_overrides, RenderOptions, TermSwitches};
use crate::pixel_stats::{stats_tile, PixelStats, STATS_WORDS};
use crate::render::{page_tree, render_tile, self_hit_mask};
use crate::scene::parse_camera;
use crate::scene::{load, ObjectInfo, ObjectType, Scene};
use crate::stats::RayCounts;
use crate::tree::{Node, Settings};
use serde::Serialize;

type P3 = [f64; 3];

pub struct Session {
    pub scene: Scene,
    pub warnings: Vec<Diagnostic>,
    pub options: RenderOptions,
    pub camera: Camera,
    pub last_counts: RayCounts,
}

/// Validates scene JSON without keeping it.
pub fn validate(src: &str) -> Report {
    match load(src) {
        Ok(l) => Report {
            ok: true,
            errors: vec![],
            warnings: l.warnings,
        },
        Err(r) => r,
    }
}

impl Session {
    pub fn new(src: &str) -> Result<Session, Report> {
        let loaded = load(src)?;
        let scene = loaded.scene;
        Ok(Session {
            options: scene.render,
            camera: scene.camera,
            scene,
            warnings: loaded.warnings,
            last_counts: RayCounts::default(),
        })
    }

    /// Applies option overrides on top of the scene's own `render` settings (not on top of earlier
    /// overrides), so a set of options always means the same image.
    pub fn set_options(&mut self, json: &str) -> Result<(), Vec<Diagnostic>> {
        self.options = apply_overrides(self.scene.render, json)?;
        Ok(())
    }

    pub fn set_camera(&mut self, json: &str) -> Result<(), Vec<Diagnostic>> {
        let spec = parse_camera(json)?;
        self.camera = self.scene.make_camera(spec);
        Ok(())
    }

    pub fn reset_camera(&mut self) {
        self.camera = self.scene.camera;
    }

    pub fn width(&self) -> u32 {
        self.camera.spec.width
    }

    pub fn height(&self) -> u32 {
        self.camera.spec.height
    }

    /// RGBA8 of a tile, clipped to the image (a tile past the edge renders only its inside part,
    /// and the returned buffer is for the clipped size).
    pub fn render_tile(&mut self, x: u32, y: u32, w: u32, h: u32) -> Vec<u8> {
        let (x, y, w, h) = self.clip(x, y, w, h);
        let mut out = vec![0u8; (w as usize) * (h as usize) * 4];
        self.last_counts = render_tile(
            &self.scene,
            &self.options,
            &self.camera,
            (x, y, w, h),
            &mut out,
        );
        out
    }

    /// 1 per pixel of the (clipped) tile whose tree has a self-intersection, else 0.
    pub fn self_hit_mask(&self, x: u32, y: u32, w: u32, h: u32) -> Vec<u8> {
        let (x, y, w, h) = self.clip(x, y, w, h);
        let mut out = vec![0u8; (w as usize) * (h as usize)];
        self_hit_mask(
            &self.scene,
            &self.options,
            &self.camera,
            (x, y, w, h),
            &mut out,
        );
        out
    }

    /// The statistics render of a (clipped) tile: `STATS_WORDS` words per pixel, row-major
    /// (`PixelStats::to_words`), then the pixel's RGBA8 packed little-endian (the bytes of
    /// `render_tile`, so a view gets the image with its statistics); `last_counts` gets its
    /// rays, which equal `render_tile`'s.
    pub fn stats_tile(&mut self, x: u32, y: u32, w: u32, h: u32) -> Vec<u32> {
        let (x, y, w, h) = self.clip(x, y, w, h);
        let n = (w as usize) * (h as usize);
        let mut stats = vec![PixelStats::default(); n];
        let mut rgba = vec![0u8; n * 4];
        self.last_counts = stats_tile(
            &self.scene,
            &self.options,
            &self.camera,
            (x, y, w, h),
            &mut stats,
            Some(&mut rgba),
        );
        let mut out = Vec::with_capacity(n * (STATS_WORDS + 1));
        for (s, px) in stats.iter().zip(rgba.chunks_exact(4)) {
            out.extend_from_slice(&s.to_words());
            out.push(u32::from_le_bytes([px[0], px[1], px[2], px[3]]));
        }
        out
    }

    fn clip(&self, x: u32, y: u32, w: u32, h: u32) -> (u32, u32, u32, u32) {
        let x = x.min(self.width());
        let y = y.min(self.height());
        (x, y, w.min(self.width() - x), h.min(self.height() - y))
    }

    /// The ray tree of a pixel as the page is given it (`render::page_tree`: at most 20,000
    /// nodes and 8 MB of JSON), or an error naming the coordinate that is out of range.
    pub fn trace_pixel(&self, x: u32, y: u32) -> Result<Node, Diagnostic> {
        self.trace_pixel_json(x, y).map(|(node, _)| node)
    }

    /// `trace_pixel` with the tree's JSON.
    pub fn trace_pixel_json(&self, x: u32, y: u32) -> Result<(Node, String), Diagnostic> {
        if x >= self.width() {
            return Err(Diagnostic::new(
                "pixel.x",
                format!("must be below the image width {}", self.width()),
            ));
        }
        if y >= self.height() {
            return Err(Diagnostic::new(
                "pixel.y",
                format!("must be below the image height {}", self.height()),
            ));
        }
        Ok(page_tree(&self.scene, &self.options, &self.camera, (x, y)))
    }

    /// What a view needs to draw the scene and project points as the tracer does.
    pub fn scene_info(&self) -> SceneInfo {
        let c = &self.camera;
        SceneInfo {
            camera: CameraInfo {
                spec: c.spec,
                forward: c.forward.to_array(),
                right: c.right.to_array(),
                up_ortho: c.up_ortho.to_array(),
                tan_half_fov_y: c.tan_half_fov_y,
            },
            scene_camera: self.scene.camera.spec,
            lights: self
                .scene
                .light_positions
                .iter()
                .zip(&self.scene.light_colors)
                .map(|(&position, &color)| LightInfo { position, color })
                .collect(),
            objects: self
                .scene
                .object_info
                .iter()
                .map(SceneObject::from)
                .collect(),
            render: Settings::from(&self.options),
            terms: self.options.terms,
            background: crate::real::to_world(self.scene.background).to_array(),
            bounds_min: self.scene.bounds_min,
            bounds_max: self.scene.bounds_max,
            primitives: self.scene.prims.len(),
        }
    }
}

/// `scene_info()` (docs/wasm-api.md): the scene as a view draws it, and the camera it projects with.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(test, derive(ts_rs::TS))]
pub struct SceneInfo {
    /// The camera in use (an inspection camera after `set_camera`).
    pub camera: CameraInfo,
    /// The scene file's own camera.
    pub scene_camera: CameraSpec,
    pub lights: Vec<LightInfo>,
    pub objects: Vec<SceneObject>,
    /// The options in effect.
    pub render: Settings,
    pub terms: TermSwitches,
    #[cfg_attr(test, ts(as = "crate::core_types::Vec3"))]
    pub background: P3,
    /// World bounds of the bounded geometry, the eye and the lights (planes are unbounded).
    #[cfg_attr(test, ts(as = "crate::core_types::Vec3"))]
    pub bounds_min: P3,
    #[cfg_attr(test, ts(as = "crate::core_types::Vec3"))]
    pub bounds_max: P3,
    /// Spheres, planes and triangles after meshes and boxes are expanded.
    pub primitives: usize,
}

/// A camera spec with the frame the tracer derives from it (the projection a view inverts).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(test, derive(ts_rs::TS))]
pub struct CameraInfo {
    #[serde(flatten)]
    pub spec: CameraSpec,
    #[cfg_attr(test, ts(as = "crate::core_types::Vec3"))]
    pub forward: P3,
    #[cfg_attr(test, ts(as = "crate::core_types::Vec3"))]
    pub right: P3,
    #[cfg_attr(test, ts(as = "crate::core_types::Vec3"))]
    pub up_ortho: P3,
    pub tan_half_fov_y: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(test, derive(ts_rs::TS))]
pub struct LightInfo {
    #[cfg_attr(test, ts(as = "crate::core_types::Vec3"))]
    pub position: P3,
    #[cfg_attr(test, ts(as = "crate::core_types::Vec3"))]
    pub color: P3,
}

/// A scene object as `scene_info()` reports it (world coordinates): the fields of its kind only.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(test, derive(ts_rs::TS), ts(rename = "ObjectInfo"))]
#[serde(tag = "type", rename_all = "lowercase")]
pub enum SceneObject {
    Sphere {
        material: String,
        thick: bool,
        #[cfg_attr(test, ts(as = "crate::core_types::Vec3"))]
        center: P3,
        radius: f64,
    },
    Plane {
        material: String,
        thick: bool,
        #[cfg_attr(test, ts(as = "crate::core_types::Vec3"))]
        point: P3,
        #[cfg_attr(test, ts(as = "crate::core_types::Vec3"))]
        normal: P3,
    },
    Triangle {
        material: String,
        thick: bool,
        #[cfg_attr(test, ts(as = "Vec<crate::core_types::Vec3>"))]
        vertices: Vec<P3>,
    },
    Mesh {
        material: String,
        thick: bool,
        triangles: usize,
        closed: bool,
        #[cfg_attr(test, ts(as = "crate::core_types::Vec3"))]
        bounds_min: P3,
        #[cfg_attr(test, ts(as = "crate::core_types::Vec3"))]
        bounds_max: P3,
    },
    // A box is a closed mesh of 12 triangles; `vertices` are its 8 corners.
    Box {
        material: String,
        thick: bool,
        triangles: usize,
        closed: bool,
        #[cfg_attr(test, ts(as = "crate::core_types::Vec3"))]
        bounds_min: P3,
        #[cfg_attr(test, ts(as = "crate::core_types::Vec3"))]
        bounds_max: P3,
        #[cfg_attr(test, ts(as = "Vec<crate::core_types::Vec3>"))]
        vertices: Vec<P3>,
    },
}

impl From<&ObjectInfo> for SceneObject {
    /// The loader fills every field of the object's kind (a loaded scene passed validation), so
    /// the defaults are never used.
    fn from(o: &ObjectInfo) -> Self {
        let (material, thick) = (o.material.clone(), o.thick);
        let p = |v: Option<P3>| v.unwrap_or_default();
        match o.kind {
            ObjectType::Sphere => SceneObject::Sphere {
                material,
                thick,
                center: p(o.center),
                radius: o.radius.unwrap_or_default(),
            },
            ObjectType::Plane => SceneObject::Plane {
                material,
                thick,
                point: p(o.point),
                normal: p(o.normal),
            },
            ObjectType::Triangle => SceneObject::Triangle {
                material,
                thick,
                vertices: o.vertices.clone().unwrap_or_default(),
            },
            ObjectType::Mesh => SceneObject::Mesh {
                material,
                thick,
                triangles: o.triangles.unwrap_or_default(),
                closed: o.closed.unwrap_or_default(),
                bounds_min: p(o.bounds_min),
                bounds_max: p(o.bounds_max),
            },
            ObjectType::Box => SceneObject::Box {
                material,
                thick,
                triangles: o.triangles.unwrap_or_default(),
                closed: o.closed.unwrap_or_default(),
                bounds_min: p(o.bounds_min),
                bounds_max: p(o.bounds_max),
                vertices: o.vertices.clone().unwrap_or_default(),
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    /// `scene_info()` as it was built before it had types (a `json!` of the same fields).
    fn scene_info_as_before(s: &Session) -> serde_json::Value {
        let c = &s.camera;
        let lights: Vec<_> = s
            .scene
            .light_positions
            .iter()
            .zip(&s.scene.light_colors)
            .map(|(p, col)| json!({"position": p, "color": col}))
            .collect();
        json!({
            "camera": {
                "eye": c.spec.eye, "target": c.spec.target, "up": c.spec.up,
                "fov_y_deg": c.spec.fov_y_deg, "width": c.spec.width, "height": c.spec.height,
                "forward": c.forward.to_array(), "right": c.right.to_array(),
                "up_ortho": c.up_ortho.to_array(), "tan_half_fov_y": c.tan_half_fov_y,
            },
            "scene_camera": s.scene.camera.spec,
            "lights": lights,
            "objects": s.scene.object_info,
            "render": Settings::from(&s.options),
            "terms": s.options.terms,
            "background": crate::real::to_world(s.scene.background).to_array(),
            "bounds_min": s.scene.bounds_min,
            "bounds_max": s.scene.bounds_max,
            "primitives": s.scene.prims.len(),
        })
    }

    fn scene_files() -> Vec<std::path::PathBuf> {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
        let mut files = vec![];
        for dir in [root.join("../lessons"), root.join("tests/scenes")] {
            for e in std::fs::read_dir(&dir).unwrap() {
                let p = e.unwrap().path();
                if p.is_dir() {
                    files.push(p.join("scene.json"));
                } else if p.extension().is_some_and(|x| x == "json") && !p.ends_with("index.json") {
                    files.push(p);
                }
            }
        }
        files.sort();
        files
    }

    /// The typed scene info is the same JSON, value for value, as the untyped one was, for every
    /// lesson and test scene, with the scene's camera and with an inspection camera and options.
    #[test]
    fn scene_info_json_is_unchanged() {
        let mut kinds = std::collections::BTreeSet::new();
        let files = scene_files();
        assert!(files.len() >= 10, "{files:?}");
        for f in files {
            let src = std::fs::read_to_string(&f).unwrap();
            let mut s = Session::new(&src).unwrap_or_else(|r| panic!("{f:?}: {r:?}"));
            for o in &s.scene.object_info {
                kinds.insert(o.kind.name());
            }
            let check = |s: &Session| {
                let got = serde_json::to_value(s.scene_info()).unwrap();
                assert_eq!(got, scene_info_as_before(s), "{f:?}");
            };
            check(&s);
            s.set_camera(
                r#"{"eye": [3, 4, 5], "target": [0, 0.5, 0], "up": [0, 1, 0], "fov_y_deg": 35,
                    "width": 64, "height": 48}"#,
            )
            .unwrap();
            s.set_options(r#"{"offset": "fixed", "epsilon": 0.01, "terms": {"shadows": false}}"#)
                .unwrap();
            check(&s);
        }
        // Every kind of object was compared.
        assert_eq!(kinds.len(), 5, "{kinds:?}");
    }
}
