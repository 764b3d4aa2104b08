//! A loaded scene with its current options and camera: what the wasm layer and the CLI drive.
//! Kept here, in the platform-free core, so it is tested natively; the bindings only forward.

use crate::camera::Camera;
use crate::diagnostics::{Diagnostic, Report};
use crate::options::{apply_overrides, RenderOptions};
use crate::render::{render_tile, self_hit_mask, trace_tree};
use crate::scene::parse_camera;
use crate::scene::{load, Scene};
use crate::stats::RayCounts;
use crate::tree::Node;
use serde_json::json;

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

    fn clip(&self, x: u32, y: u32, w: u32, h: u32) -> (u32, u32, u32, u32) {
        let x = x.min(self.width());
        let y = y.min(self.height());
        (x, y, w.min(self.width() - x), h.min(self.height() - y))
    }

    /// The ray tree of a pixel, or an error naming the coordinate that is out of range.
    pub fn trace_pixel(&self, x: u32, y: u32) -> Result<Node, Diagnostic> {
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
        Ok(trace_tree(&self.scene, &self.options, &self.camera, x, y))
    }

    /// What a view needs to draw the scene and project points as the tracer does.
    pub fn scene_info(&self) -> serde_json::Value {
        let c = &self.camera;
        let lights: Vec<_> = self
            .scene
            .light_positions
            .iter()
            .zip(&self.scene.light_colors)
            .map(|(p, col)| json!({"position": p, "color": col}))
            .collect();
        json!({
            "camera": {
                "eye": c.spec.eye, "target": c.spec.target, "up": c.spec.up,
                "fov_y_deg": c.spec.fov_y_deg, "width": c.spec.width, "height": c.spec.height,
                "forward": c.forward.to_array(), "right": c.right.to_array(),
                "up_ortho": c.up_ortho.to_array(), "tan_half_fov_y": c.tan_half_fov_y,
            },
            "scene_camera": self.scene.camera.spec,
            "lights": lights,
            "objects": self.scene.object_info,
            "render": crate::tree::Settings::from(&self.options),
            "terms": self.options.terms,
            "background": crate::real::to_world(self.scene.background).to_array(),
            "bounds_min": self.scene.bounds_min,
            "bounds_max": self.scene.bounds_max,
            "primitives": self.scene.prims.len(),
        })
    }
}
