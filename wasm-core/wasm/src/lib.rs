//! The wasm-bindgen surface of Ray Tree Lab (contract: docs/wasm-api.md). It only converts types:
//! every behaviour lives in the `raytree` core's `Session`.

use raytree::diagnostics::Diagnostic;
use wasm_bindgen::prelude::*;

fn diagnostics_json(d: &[Diagnostic]) -> String {
    serde_json_string(d)
}

fn serde_json_string<T: serde::Serialize + ?Sized>(v: &T) -> String {
    serde_json::to_string(v).unwrap_or_else(|e| format!("{{\"error\":\"{e}\"}}"))
}

/// `{"ok", "errors", "warnings"}` for a scene's JSON text.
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
    /// Throws the validation report (JSON string) when the scene is invalid.
    #[wasm_bindgen(constructor)]
    pub fn new(scene_json: &str) -> Result<Tracer, JsValue> {
        raytree::Session::new(scene_json)
            .map(|session| Tracer { session })
            .map_err(|report| JsValue::from_str(&serde_json_string(&report)))
    }

    pub fn warnings(&self) -> String {
        diagnostics_json(&self.session.warnings)
    }

    pub fn width(&self) -> u32 {
        self.session.width()
    }

    pub fn height(&self) -> u32 {
        self.session.height()
    }

    pub fn set_options(&mut self, options_json: &str) -> Result<(), JsValue> {
        self.session
            .set_options(options_json)
            .map_err(|d| JsValue::from_str(&diagnostics_json(&d)))
    }

    pub fn set_camera(&mut self, camera_json: &str) -> Result<(), JsValue> {
        self.session
            .set_camera(camera_json)
            .map_err(|d| JsValue::from_str(&diagnostics_json(&d)))
    }

    pub fn reset_camera(&mut self) {
        self.session.reset_camera();
    }

    pub fn render_tile(&mut self, x: u32, y: u32, w: u32, h: u32) -> Vec<u8> {
        self.session.render_tile(x, y, w, h)
    }

    /// One byte per pixel of the tile: 1 where the pixel's ray tree has a self-intersection.
    pub fn self_hit_mask(&self, x: u32, y: u32, w: u32, h: u32) -> Vec<u8> {
        self.session.self_hit_mask(x, y, w, h)
    }

    /// `[primary, reflected, transmitted, shadow]` rays cast by the last `render_tile`.
    pub fn last_counts(&self) -> Vec<u32> {
        let c = self.session.last_counts;
        [c.primary, c.reflected, c.transmitted, c.shadow]
            .map(|v| v.min(u32::MAX as u64) as u32)
            .to_vec()
    }

    /// The pixel's ray tree as JSON (docs/ray-tree.md); throws a diagnostic for a pixel outside the image.
    pub fn trace_pixel(&self, x: u32, y: u32) -> Result<String, JsValue> {
        self.session
            .trace_pixel(x, y)
            .map(|node| serde_json_string(&node))
            .map_err(|d| JsValue::from_str(&diagnostics_json(&[d])))
    }

    pub fn scene_info(&self) -> String {
        serde_json_string(&self.session.scene_info())
    }
}
