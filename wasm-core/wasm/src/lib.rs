//! The wasm-bindgen surface of Ray Tree Lab (contract: docs/wasm-api.md). It only converts types:
//! every behaviour lives in the `raytree` core's `Session`. Every call that fails throws one shape,
//! the JSON of a `CoreError` (`{"errors": Diagnostic[], "warnings": Diagnostic[]}`). The TypeScript
//! of this surface is generated from it (`web/src/core/generated/core-types.ts`).

use raytree::diagnostics::{CoreError, Diagnostic};
use wasm_bindgen::prelude::*;

fn diagnostics_json(d: &[Diagnostic]) -> String {
    serde_json_string(d)
}

/// What a failing call throws.
fn thrown(e: impl Into<CoreError>) -> JsValue {
    JsValue::from_str(&e.into().to_json())
}

fn serde_json_string<T: serde::Serialize + ?Sized>(v: &T) -> String {
    serde_json::to_string(v).unwrap_or_else(|e| format!("{{\"error\":\"{e}\"}}"))
}

/// Checks a scene without loading it.
#[wasm_bindgen]
pub fn validate(scene_json: &str) -> String {
    serde_json_string(&raytree::validate(scene_json))
}

#[wasm_bindgen]
pub struct Tracer {
    session: raytree::Session,
}

#[wasm_bindgen]
impl Tracer {
    /// Loads a scene; an invalid one throws its errors and warnings.
    #[wasm_bindgen(constructor)]
    pub fn new(scene_json: &str) -> Result<Tracer, JsValue> {
        raytree::Session::new(scene_json)
            .map(|session| Tracer { session })
            .map_err(thrown)
    }

    /// The scene's warnings.
    pub fn warnings(&self) -> String {
        diagnostics_json(&self.session.warnings)
    }

    /// Of the current camera.
    pub fn width(&self) -> u32 {
        self.session.width()
    }

    /// Of the current camera.
    pub fn height(&self) -> u32 {
        self.session.height()
    }

    /// Options on top of the scene's own `render` settings; an absent field keeps the scene's value.
    pub fn set_options(&mut self, options_json: &str) -> Result<(), JsValue> {
        self.session.set_options(options_json).map_err(thrown)
    }

    /// An inspection camera (the scene's `camera` object).
    pub fn set_camera(&mut self, camera_json: &str) -> Result<(), JsValue> {
        self.session.set_camera(camera_json).map_err(thrown)
    }

    /// Back to the scene's camera.
    pub fn reset_camera(&mut self) {
        self.session.reset_camera();
    }

    /// RGBA8 of a tile (clipped to the image), w*h*4 bytes, row-major.
    pub fn render_tile(&mut self, x: u32, y: u32, w: u32, h: u32) -> Vec<u8> {
        self.session.render_tile(x, y, w, h)
    }

    /// One byte per pixel of the tile: 1 where the pixel's ray tree has a self-intersection.
    pub fn self_hit_mask(&self, x: u32, y: u32, w: u32, h: u32) -> Vec<u8> {
        self.session.self_hit_mask(x, y, w, h)
    }

    /// The statistics of every pixel of a tile (clipped to the image), 10 words a pixel,
    /// row-major: rays cast (primary, reflected, transmitted, shadow), deepest depth, tree nodes,
    /// pruned reasons (bits: max_depth, min_contribution, total_internal_reflection,
    /// light_behind_surface, ray_budget), blocked shadow rays, self-intersections, and the
    /// pixel's RGBA8 packed little-endian (docs/aov.md). `last_counts` then gives its rays.
    pub fn stats_tile(&mut self, x: u32, y: u32, w: u32, h: u32) -> Vec<u32> {
        self.session.stats_tile(x, y, w, h)
    }

    /// `[primary, reflected, transmitted, shadow]` rays cast by the last `render_tile`, then the
    /// number of its pixels that spent their ray budget.
    pub fn last_counts(&self) -> Vec<u32> {
        let c = self.session.last_counts;
        [
            c.primary,
            c.reflected,
            c.transmitted,
            c.shadow,
            c.budget_pixels,
        ]
        .map(|v| v.min(u32::MAX as u64) as u32)
        .to_vec()
    }

    /// The pixel's ray tree (docs/ray-tree.md), in world coordinates, at most 20,000 nodes and
    /// 8 MB; a pixel outside the image throws.
    pub fn trace_pixel(&self, x: u32, y: u32) -> Result<String, JsValue> {
        self.session
            .trace_pixel_json(x, y)
            .map(|(_, json)| json)
            .map_err(thrown)
    }

    /// What a view needs to draw the scene and project points as the tracer does.
    pub fn scene_info(&self) -> String {
        serde_json_string(&self.session.scene_info())
    }
}
