//! Render settings: the lecture's stopping conditions (`max_depth`, `min_contribution`), the ray
//! budget (`max_rays_per_pixel`, `max_rays_per_frame`), the ray origin offset (`epsilon` and the
//! method), and switches that turn each shading term off.

use crate::json_reader::{join, Reader};
use crate::real::Real;
use serde::Serialize;
use serde_json::Value;

/// The deepest recursion a scene may ask for. Each level can double the rays of a pixel, so an
/// unbounded depth (say 10^9) would hang; 64 is far past any visible change in 8-bit colour.
pub const MAX_DEPTH_LIMIT: u64 = 64;

/// The default ray budget of a pixel: rays of every kind, the primary one included. The heaviest
/// pixel of any lesson or benchmark scene casts 59, so no lesson comes near it; a scene whose rays
/// double at every bounce (weights that do not decay) would need up to ~2^65 at `max_depth` 64.
/// A pixel that spends it (a few ms of one core) still has a tree the page can draw: its 5,000
/// rays and the ones it did not cast fit in the page's bounds (`render::page_tree`: 20,000 nodes,
/// 8 MB of JSON), so its tree shows where the budget ran out.
pub const DEFAULT_MAX_RAYS_PER_PIXEL: u32 = 5_000;
/// The largest per-pixel budget a scene may ask for (minutes of one core for one pixel).
pub const MAX_RAYS_PER_PIXEL_LIMIT: u64 = 1_000_000_000;
/// The default ray budget of a frame, shared out evenly: a pixel of a W×H image may cast at most
/// `max_rays_per_frame / (W·H)` rays (and at most `max_rays_per_pixel`). At the largest image
/// (4096², 16.8 M pixels) that is still 238 rays, four times what the heaviest benchmark pixel
/// needs; below 894×894 pixels the per-pixel budget is the smaller one.
pub const DEFAULT_MAX_RAYS_PER_FRAME: u64 = 4_000_000_000;
/// The largest frame budget a scene may ask for.
pub const MAX_RAYS_PER_FRAME_LIMIT: u64 = 1_000_000_000_000_000;

/// How a secondary ray's origin is moved off the surface it leaves.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[cfg_attr(test, derive(ts_rs::TS))]
#[serde(rename_all = "lowercase")]
pub enum OffsetMethod {
    /// By a bound on the hit point's floating-point error, rounded away from the surface
    /// (pbrt-v4's `OffsetRayOrigin`): correct at every scene scale.
    Robust,
    /// The lecture's method: `epsilon` scene units along the normal.
    Fixed,
    /// No offset at all, to show what goes wrong (self-intersection, shadow acne).
    None,
}

impl OffsetMethod {
    pub fn name(self) -> &'static str {
        match self {
            OffsetMethod::Robust => "robust",
            OffsetMethod::Fixed => "fixed",
            OffsetMethod::None => "none",
        }
    }
}

/// Each term of the shading model can be switched off for teaching; a switched-off term casts
/// no rays (shadows off means every light counts as visible).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[cfg_attr(test, derive(ts_rs::TS))]
pub struct TermSwitches {
    pub emission: bool,
    pub ambient: bool,
    pub diffuse: bool,
    pub specular: bool,
    pub shadows: bool,
    pub reflection: bool,
    pub transmission: bool,
}

impl Default for TermSwitches {
    fn default() -> Self {
        TermSwitches {
            emission: true,
            ambient: true,
            diffuse: true,
            specular: true,
            shadows: true,
            reflection: true,
            transmission: true,
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RenderOptions {
    /// Depth of the deepest ray cast: the primary ray is depth 0.
    pub max_depth: u32,
    /// A child ray whose largest weight channel is below this is not cast.
    pub min_contribution: Real,
    /// The `fixed` offset's length in scene units.
    pub epsilon: Real,
    pub offset: OffsetMethod,
    pub terms: TermSwitches,
    /// Rays a pixel may cast, every kind counted, the primary ray included (see `pixel_budget`).
    pub max_rays_per_pixel: u32,
    /// Rays a frame may cast, shared out evenly over its pixels (see `pixel_budget`).
    pub max_rays_per_frame: u64,
}

impl Default for RenderOptions {
    fn default() -> Self {
        RenderOptions {
            max_depth: 5,
            min_contribution: 0.004,
            epsilon: 1e-4,
            offset: OffsetMethod::Robust,
            terms: TermSwitches::default(),
            max_rays_per_pixel: DEFAULT_MAX_RAYS_PER_PIXEL,
            max_rays_per_frame: DEFAULT_MAX_RAYS_PER_FRAME,
        }
    }
}

const RENDER_FIELDS: &[&str] = &[
    "max_depth",
    "min_contribution",
    "epsilon",
    "offset",
    "terms",
    "max_rays_per_pixel",
    "max_rays_per_frame",
];
const TERM_FIELDS: &[&str] = &[
    "emission",
    "ambient",
    "diffuse",
    "specular",
    "shadows",
    "reflection",
    "transmission",
];

impl RenderOptions {
    /// Applies the fields present in `v` (the scene's `render` object or an override set) on top
    /// of `self`; an absent field keeps its value. Problems go to `reader` with `path`.
    pub fn apply(&mut self, reader: &mut Reader, v: &Value, path: &str) {
        let Some(map) = reader.object(v, path, RENDER_FIELDS) else {
            return;
        };
        if let Some(x) = map.get("max_depth") {
            if let Some(d) = reader.integer_in(x, &join(path, "max_depth"), 0, MAX_DEPTH_LIMIT) {
                self.max_depth = d as u32;
            }
        }
        if let Some(x) = map.get("min_contribution") {
            let p = join(path, "min_contribution");
            if let Some(c) = reader.number_in(x, &p, 0.0, 1.0, "from 0 to 1") {
                self.min_contribution = c as Real;
            }
        }
        if let Some(x) = map.get("epsilon") {
            let p = join(path, "epsilon");
            if let Some(e) = reader.number_in(x, &p, 0.0, 1e6, "from 0 to 1e6") {
                self.epsilon = e as Real;
            }
        }
        if let Some(x) = map.get("offset") {
            let p = join(path, "offset");
            match reader.string(x, &p) {
                Some("robust") => self.offset = OffsetMethod::Robust,
                Some("fixed") => self.offset = OffsetMethod::Fixed,
                Some("none") => self.offset = OffsetMethod::None,
                Some(other) => reader.error(
                    p,
                    format!("must be \"robust\", \"fixed\" or \"none\", found \"{other}\""),
                ),
                None => {}
            }
        }
        if let Some(x) = map.get("max_rays_per_pixel") {
            let p = join(path, "max_rays_per_pixel");
            if let Some(n) = reader.integer_in(x, &p, 1, MAX_RAYS_PER_PIXEL_LIMIT) {
                self.max_rays_per_pixel = n as u32;
            }
        }
        if let Some(x) = map.get("max_rays_per_frame") {
            let p = join(path, "max_rays_per_frame");
            if let Some(n) = reader.integer_in(x, &p, 1, MAX_RAYS_PER_FRAME_LIMIT) {
                self.max_rays_per_frame = n;
            }
        }
        if let Some(t) = map.get("terms") {
            let p = join(path, "terms");
            if let Some(tm) = reader.object(t, &p, TERM_FIELDS) {
                let slots: [(&str, &mut bool); 7] = [
                    ("emission", &mut self.terms.emission),
                    ("ambient", &mut self.terms.ambient),
                    ("diffuse", &mut self.terms.diffuse),
                    ("specular", &mut self.terms.specular),
                    ("shadows", &mut self.terms.shadows),
                    ("reflection", &mut self.terms.reflection),
                    ("transmission", &mut self.terms.transmission),
                ];
                for (key, slot) in slots {
                    if let Some(b) = tm.get(key) {
                        if let Some(b) = reader.boolean(b, &join(&p, key)) {
                            *slot = b;
                        }
                    }
                }
            }
        }
    }

    /// The ray budget of each pixel of an image of `pixels` pixels: `max_rays_per_pixel`, or the
    /// pixel's even share of `max_rays_per_frame` when that is smaller, and never below 1 (the
    /// primary ray is always cast). The same for every pixel of the image, whatever the tiles or
    /// threads, so a pixel's colour and tree do not depend on how the frame was cut up; and a
    /// frame never casts more than `max_rays_per_frame` rays (or one per pixel, if that is more).
    pub fn pixel_budget(&self, pixels: u64) -> u32 {
        let share = self.max_rays_per_frame / pixels.max(1);
        share.clamp(1, self.max_rays_per_pixel as u64) as u32
    }
}

/// The most rays one pixel could need with these settings if every ray hit a material with
/// specular `ks` and transmission `kt` (largest channels) under `lights` lights: each child kept
/// while its weight's largest channel stays at or above `min_contribution` and its depth at most
/// `max_depth`, every hit casting one shadow ray per light. At most 2^65·(1 + lights).
pub fn worst_pixel_rays(opts: &RenderOptions, ks: Real, kt: Real, lights: usize) -> f64 {
    let shadows = if opts.terms.shadows {
        lights as f64
    } else {
        0.0
    };
    let ks = if opts.terms.reflection {
        ks as f64
    } else {
        0.0
    };
    let kt = if opts.terms.transmission {
        kt as f64
    } else {
        0.0
    };
    let c = opts.min_contribution as f64;
    // Rays at depth k with i reflections and k − i transmissions: C(k, i) of them, each of weight
    // ks^i · kt^(k−i), cast when that weight is at least min_contribution.
    let mut rays = 0.0;
    let mut binom = vec![1.0f64];
    for k in 0..=opts.max_depth as usize {
        for (i, b) in binom.iter().enumerate() {
            let w = ks.powi(i as i32) * kt.powi((k - i) as i32);
            if k == 0 || (w > 0.0 && w >= c) {
                rays += b;
            }
        }
        let mut next = vec![1.0f64; binom.len() + 1];
        for i in 1..binom.len() {
            next[i] = binom[i - 1] + binom[i];
        }
        binom = next;
    }
    rays * (1.0 + shadows)
}

/// `set_options`' argument: every field optional; an absent one keeps the scene's value.
// What `RenderOptions::apply` reads, declared for the generated TypeScript only; a test holds it
// to `RENDER_FIELDS`/`TERM_FIELDS`.
#[cfg(test)]
#[derive(ts_rs::TS, Serialize)]
#[ts(optional_fields)]
pub(crate) struct TracerOptions {
    pub max_depth: Option<u32>,
    pub min_contribution: Option<f64>,
    pub epsilon: Option<f64>,
    pub offset: Option<OffsetMethod>,
    #[ts(optional, type = "Partial<TermSwitches>")]
    pub terms: Option<TermSwitches>,
    pub max_rays_per_pixel: Option<u32>,
    #[ts(as = "Option<f64>")]
    pub max_rays_per_frame: Option<u64>,
}

/// Parses an override set (`{"max_depth": 2, "terms": {"shadows": false}}`) on top of `base`.
pub fn apply_overrides(
    base: RenderOptions,
    json: &str,
) -> Result<RenderOptions, Vec<crate::diagnostics::Diagnostic>> {
    let v: Value = serde_json::from_str(json).map_err(|e| {
        vec![crate::diagnostics::Diagnostic::new(
            "options",
            format!("invalid JSON: {e}"),
        )]
    })?;
    if !v.is_object() {
        // The argument itself is at fault: name it, as a syntax error does.
        return Err(vec![crate::diagnostics::Diagnostic::new(
            "options",
            format!(
                "must be an object, found {}",
                crate::json_reader::type_name(&v)
            ),
        )]);
    }
    let mut reader = Reader::default();
    let mut opts = base;
    opts.apply(&mut reader, &v, "");
    if reader.errors.is_empty() {
        Ok(opts)
    } else {
        Err(reader.errors)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn keys(v: serde_json::Value) -> Vec<String> {
        let mut k: Vec<String> = v.as_object().unwrap().keys().cloned().collect();
        k.sort();
        k
    }

    fn sorted(fields: &[&str]) -> Vec<String> {
        let mut k: Vec<String> = fields.iter().map(|s| s.to_string()).collect();
        k.sort();
        k
    }

    /// The declared option types name exactly the fields the reader accepts.
    #[test]
    fn tracer_options_type_matches_the_fields_read() {
        let all = TracerOptions {
            max_depth: Some(1),
            min_contribution: Some(0.5),
            epsilon: Some(1e-3),
            offset: Some(OffsetMethod::Fixed),
            terms: Some(TermSwitches::default()),
            max_rays_per_pixel: Some(10),
            max_rays_per_frame: Some(1000),
        };
        assert_eq!(
            keys(serde_json::to_value(all).unwrap()),
            sorted(RENDER_FIELDS)
        );
        let terms = serde_json::to_value(TermSwitches::default()).unwrap();
        assert_eq!(keys(terms), sorted(TERM_FIELDS));
        // Every offset method's JSON name is the one the reader accepts.
        for m in [
            OffsetMethod::Robust,
            OffsetMethod::Fixed,
            OffsetMethod::None,
        ] {
            assert_eq!(serde_json::to_value(m).unwrap(), m.name());
            let json = format!("{{\"offset\": \"{}\"}}", m.name());
            assert_eq!(
                apply_overrides(RenderOptions::default(), &json)
                    .unwrap()
                    .offset,
                m
            );
        }
    }
}
