//! The ray tree's nodes as they are serialised: the JSON `raytree tree` prints and the page is
//! given (documented field by field in `docs/ray-tree.md`; their TypeScript types are generated
//! from these, `core_types`). Built by the recorder in `tree/mod.rs`.

use crate::options::RenderOptions;
use crate::real::{Real, V3};
use serde::Serialize;

pub(crate) type P3 = [f64; 3];

/// A tracer number for the report: in the f32 build, the shortest decimal that reads back as
/// the same f32 (0.004, not 0.004000000189989805), so the tree shows what the scene said.
pub(crate) fn num(x: Real) -> f64 {
    if cfg!(feature = "f64") {
        x as f64
    } else {
        format!("{x}").parse().unwrap_or(x as f64)
    }
}

pub(crate) fn c3(v: V3) -> P3 {
    [num(v.x), num(v.y), num(v.z)]
}

#[derive(Debug, Clone, Serialize, PartialEq)]
#[cfg_attr(test, derive(ts_rs::TS), ts(rename = "Refraction"))]
pub struct RefractionNode {
    pub beta: f64,
    pub cos_in: f64,
    pub sin2_out: f64,
    pub theta_in_deg: f64,
    /// `null` under total internal reflection.
    pub theta_out_deg: Option<f64>,
    pub tir: bool,
}

/// The closest intersection of a ray (for a shadow ray, its blocker).
#[derive(Debug, Clone, Serialize, PartialEq)]
#[cfg_attr(test, derive(ts_rs::TS), ts(rename = "Hit"))]
pub struct HitNode {
    pub t: f64,
    #[cfg_attr(test, ts(as = "crate::core_types::Vec3"))]
    pub point: P3,
    /// Unit normal facing the ray's start.
    #[cfg_attr(test, ts(as = "crate::core_types::Vec3"))]
    pub normal: P3,
    pub object: usize,
    #[cfg_attr(test, ts(as = "crate::scene::ObjectType"))]
    pub object_type: &'static str,
    pub triangle: Option<u32>,
    pub material: String,
    pub entering: bool,
    pub n_in: f64,
    pub n_out: f64,
    pub refraction: Option<RefractionNode>,
    /// The ray found the surface it just left (see `self_hit.rs`): what a too-small offset causes.
    pub self_hit: bool,
}

/// Why the closest-hit search did not take a candidate.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(test, derive(ts_rs::TS), ts(rename_all = "snake_case"))]
pub enum Rejected {
    /// At `t ≤ 0`: behind the ray's origin (or on it), as the surface a secondary ray leaves is.
    BehindOrigin,
    /// Farther along the ray than its closest hit (for a shadow ray, than its blocker).
    Farther,
    /// A shadow ray's: past the point where it stops, just short of its light.
    BeyondLight,
    /// In front of the origin and nearer than the closest hit, yet not found by the search in the
    /// tracer's precision: within the rounding error of the ray's start (what the conservative
    /// `t > 0` test of the robust offset rejects), or a grazing crossing that rounds to a miss.
    TooClose,
}

impl Rejected {
    pub fn name(self) -> &'static str {
        match self {
            Rejected::BehindOrigin => "behind_origin",
            Rejected::Farther => "farther",
            Rejected::BeyondLight => "beyond_light",
            Rejected::TooClose => "too_close",
        }
    }
}

/// Another surface a ray crosses, besides its closest hit: where, which object, and why the
/// closest-hit search did not return it.
#[derive(Debug, Clone, Serialize, PartialEq)]
#[cfg_attr(test, derive(ts_rs::TS), ts(rename = "Candidate"))]
pub struct CandidateNode {
    /// The ray parameter (distance along the unit direction; negative behind the origin).
    pub t: f64,
    #[cfg_attr(test, ts(as = "crate::core_types::Vec3"))]
    pub point: P3,
    pub object: usize,
    #[cfg_attr(test, ts(as = "crate::scene::ObjectType"))]
    pub object_type: &'static str,
    pub triangle: Option<u32>,
    pub material: String,
    /// The ray crosses the surface from its front (outward) side there.
    pub entering: bool,
    #[cfg_attr(test, ts(as = "Rejected"))]
    pub rejected: &'static str,
}

/// The amounts that add up to a node's `color`.
#[derive(Debug, Clone, Serialize, PartialEq)]
#[cfg_attr(test, derive(ts_rs::TS), ts(rename = "Terms"))]
pub struct TermsNode {
    #[cfg_attr(test, ts(as = "crate::core_types::Vec3"))]
    pub emission: P3,
    #[cfg_attr(test, ts(as = "crate::core_types::Vec3"))]
    pub ambient: P3,
    #[cfg_attr(test, ts(as = "crate::core_types::Vec3"))]
    pub diffuse: P3,
    #[cfg_attr(test, ts(as = "crate::core_types::Vec3"))]
    pub specular: P3,
    #[cfg_attr(test, ts(as = "crate::core_types::Vec3"))]
    pub reflected: P3,
    #[cfg_attr(test, ts(as = "crate::core_types::Vec3"))]
    pub transmitted: P3,
}

/// The render settings a tree was traced with (and `scene_info().render`).
#[derive(Debug, Clone, Serialize, PartialEq)]
#[cfg_attr(test, derive(ts_rs::TS), ts(rename = "RenderSettings"))]
pub struct Settings {
    pub max_depth: u32,
    pub min_contribution: f64,
    pub epsilon: f64,
    #[cfg_attr(test, ts(as = "crate::options::OffsetMethod"))]
    pub offset: &'static str,
    /// Rays a pixel may cast (docs/scene-format.md, `render`).
    #[cfg_attr(test, ts(optional, as = "Option<u32>"))]
    pub max_rays_per_pixel: u32,
    /// Rays a frame may cast, shared out evenly over its pixels.
    #[cfg_attr(test, ts(optional, as = "Option<f64>"))]
    pub max_rays_per_frame: u64,
}

/// One ray of a pixel's tree (docs/ray-tree.md).
#[derive(Debug, Clone, Serialize, PartialEq)]
#[cfg_attr(test, derive(ts_rs::TS), ts(rename = "RayNode"))]
pub struct Node {
    #[cfg_attr(test, ts(as = "crate::recorder::RayKind"))]
    pub kind: &'static str,
    pub depth: u32,
    #[cfg_attr(test, ts(as = "crate::core_types::Vec3"))]
    pub origin: P3,
    #[cfg_attr(test, ts(as = "Option<crate::core_types::Vec3>"))]
    pub direction: Option<P3>,
    #[cfg_attr(test, ts(as = "Option<crate::core_types::Vec3>"))]
    pub surface_point: Option<P3>,
    #[cfg_attr(test, ts(as = "Option<crate::core_types::Vec3>"))]
    pub offset: Option<P3>,
    #[cfg_attr(test, ts(as = "Option<crate::options::OffsetMethod>"))]
    pub offset_method: Option<&'static str>,
    pub offset_length: Option<f64>,
    #[cfg_attr(test, ts(as = "crate::core_types::Vec3"))]
    pub weight: P3,
    pub hit: Option<HitNode>,
    #[cfg_attr(test, ts(as = "crate::core_types::Vec3"))]
    pub color: P3,
    pub terms: Option<TermsNode>,
    #[cfg_attr(test, ts(as = "Option<crate::recorder::PruneReason>"))]
    pub pruned: Option<&'static str>,
    pub children: Vec<Node>,
    /// Cast rays only: the other surfaces the ray crosses (in front of its origin and behind it),
    /// sorted by `t`, at most 16; absent when not computed (a tree records at most 4,096).
    #[serde(skip_serializing_if = "Option::is_none")]
    #[cfg_attr(test, ts(optional))]
    pub candidates: Option<Vec<CandidateNode>>,
    /// How many crossings `candidates` left out (the ones farthest from the origin).
    #[serde(skip_serializing_if = "Option::is_none")]
    #[cfg_attr(test, ts(optional))]
    pub candidates_left_off: Option<usize>,
    /// Shadow rays only: the light's index in the scene's `lights`.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[cfg_attr(test, ts(optional))]
    pub light: Option<usize>,
    /// Shadow rays only: an object lies between the point and the light.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[cfg_attr(test, ts(optional))]
    pub blocked: Option<bool>,
    /// Shadow rays only.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[cfg_attr(test, ts(optional, as = "Option<crate::core_types::Vec3>"))]
    pub light_position: Option<P3>,
    /// Shadow rays only: from the shadow ray's origin to the light.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[cfg_attr(test, ts(optional))]
    pub light_distance: Option<f64>,
    /// Root only: the pixel, its rendered 8-bit value and the settings that produced the tree.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[cfg_attr(test, ts(optional))]
    pub pixel: Option<[u32; 2]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    #[cfg_attr(test, ts(optional))]
    pub rgb8: Option<[u8; 3]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    #[cfg_attr(test, ts(optional))]
    pub settings: Option<Settings>,
    /// The tree stopped recording at 20,000 nodes (the pixel is unaffected): on the root, the
    /// tree is incomplete; on another node, some of its children were not recorded.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[cfg_attr(test, ts(optional))]
    pub truncated: Option<bool>,
    /// Root only, on a truncated tree: the nodes traced but not recorded.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[cfg_attr(test, ts(optional, as = "Option<f64>"))]
    pub omitted: Option<u64>,
    /// Root only: the rays the pixel cast, every kind (pruned nodes are rays not cast).
    #[serde(skip_serializing_if = "Option::is_none")]
    #[cfg_attr(test, ts(optional, as = "Option<f64>"))]
    pub rays_cast: Option<u64>,
    /// Root only: the pixel's ray budget; once it is spent the rays still to come are pruned
    /// `ray_budget`.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[cfg_attr(test, ts(optional))]
    pub ray_budget: Option<u32>,
    /// Root only: the pixel spent its budget (some ray was pruned `ray_budget`, whether or not
    /// the tree had room to record it).
    #[serde(skip_serializing_if = "Option::is_none")]
    #[cfg_attr(test, ts(optional))]
    pub budget_spent: Option<bool>,
}

impl Node {
    /// Every node in depth-first order (a node, then its children in order).
    pub fn walk(&self) -> Vec<&Node> {
        let mut out = vec![self];
        for c in &self.children {
            out.extend(c.walk());
        }
        out
    }
}

impl Settings {
    pub fn from(opts: &RenderOptions) -> Settings {
        Settings {
            max_depth: opts.max_depth,
            min_contribution: num(opts.min_contribution),
            epsilon: num(opts.epsilon),
            offset: opts.offset.name(),
            max_rays_per_pixel: opts.max_rays_per_pixel,
            max_rays_per_frame: opts.max_rays_per_frame,
        }
    }
}
