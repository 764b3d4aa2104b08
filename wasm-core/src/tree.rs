//! The inspector's recorder: builds a pixel's ray tree, in world coordinates, as the tracer
//! evaluates it. The JSON it serialises to is documented in `docs/ray-tree.md`.

use crate::geometry::GeomHit;
use crate::options::RenderOptions;
use crate::real::{to_world, Real, V3};
use crate::recorder::{HitEvent, PrunedEvent, RayEvent, Recorder, ShadowEvent, Spawn, Terms};
use crate::scene::Scene;
use crate::self_hit::is_self_hit;
use serde::Serialize;

/// A tree larger than this stops recording (the render is unaffected); the root says so.
pub const MAX_TREE_NODES: usize = 200_000;

type P3 = [f64; 3];

/// A tracer number for the report: in the f32 build, the shortest decimal that reads back as
/// the same f32 (0.004, not 0.004000000189989805), so the tree shows what the scene said.
fn num(x: Real) -> f64 {
    if cfg!(feature = "f64") {
        x as f64
    } else {
        format!("{x}").parse().unwrap_or(x as f64)
    }
}

fn c3(v: V3) -> P3 {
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
    /// Root only: the tree stopped recording at `MAX_TREE_NODES` nodes (the pixel is unaffected).
    #[serde(skip_serializing_if = "Option::is_none")]
    #[cfg_attr(test, ts(optional))]
    pub truncated: Option<bool>,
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
        }
    }
}

pub struct TreeRecorder<'a> {
    scene: &'a Scene,
    stack: Vec<Node>,
    /// Where each ray on `stack` started (None for the primary).
    spawns: Vec<Option<Spawn>>,
    /// The weight of each ray on `stack`.
    weights: Vec<V3>,
    root: Option<Node>,
    nodes: usize,
    /// Depth of nested rays not recorded because the tree reached `MAX_TREE_NODES`.
    skipping: usize,
    truncated: bool,
}

impl<'a> TreeRecorder<'a> {
    pub fn new(scene: &'a Scene) -> Self {
        TreeRecorder {
            scene,
            stack: Vec::new(),
            spawns: Vec::new(),
            weights: Vec::new(),
            root: None,
            nodes: 0,
            skipping: 0,
            truncated: false,
        }
    }

    /// The finished tree. Panics if no ray was traced (a programming error).
    pub fn into_root(self) -> Node {
        let mut root = self.root.expect("a ray was traced");
        if self.truncated {
            root.truncated = Some(true);
        }
        root
    }

    fn world(&self, p: V3) -> P3 {
        self.scene.to_world_point(p)
    }

    fn node(
        &self,
        kind: &'static str,
        depth: u32,
        origin: V3,
        dir: Option<V3>,
        spawn: Option<Spawn>,
        weight: V3,
    ) -> Node {
        let (surface_point, offset, method, length) = match spawn {
            Some(s) => {
                let off = to_world(origin) - to_world(s.surface_point);
                (
                    Some(self.world(s.surface_point)),
                    Some(off.to_array()),
                    Some(s.method.name()),
                    Some(off.length()),
                )
            }
            None => (None, None, None, None),
        };
        Node {
            kind,
            depth,
            origin: self.world(origin),
            direction: dir.map(c3),
            surface_point,
            offset,
            offset_method: method,
            offset_length: length,
            weight: c3(weight),
            hit: None,
            color: [0.0; 3],
            terms: None,
            pruned: None,
            children: Vec::new(),
            light: None,
            blocked: None,
            light_position: None,
            light_distance: None,
            pixel: None,
            rgb8: None,
            settings: None,
            truncated: None,
        }
    }

    fn hit_node(
        &self,
        hit: &GeomHit,
        normal: V3,
        prim: u32,
        entering: bool,
        n_in: Real,
        n_out: Real,
    ) -> HitNode {
        let prim = &self.scene.prims[prim as usize];
        let object = prim.object as usize;
        let obj = &self.scene.objects[object];
        HitNode {
            t: num(hit.t),
            point: self.world(hit.point),
            normal: c3(normal),
            object,
            object_type: obj.kind.name(),
            triangle: (prim.triangle != u32::MAX).then_some(prim.triangle),
            material: self.scene.material_names[obj.material as usize].clone(),
            entering,
            n_in: num(n_in),
            n_out: num(n_out),
            refraction: None,
            self_hit: false,
        }
    }

    /// Adds a finished leaf or subtree under the current ray.
    fn attach(&mut self, node: Node) {
        match self.stack.last_mut() {
            Some(parent) => parent.children.push(node),
            None => self.root = Some(node),
        }
    }

    fn full(&mut self) -> bool {
        if self.nodes >= MAX_TREE_NODES {
            self.truncated = true;
            return true;
        }
        self.nodes += 1;
        false
    }
}

impl Recorder for TreeRecorder<'_> {
    const ENABLED: bool = true;

    fn begin(&mut self, e: &RayEvent) {
        if self.skipping > 0 || (self.full() && !self.stack.is_empty()) {
            self.skipping += 1;
            return;
        }
        let node = self.node(
            e.kind.name(),
            e.depth,
            e.origin,
            Some(e.dir),
            e.spawn,
            e.weight,
        );
        self.stack.push(node);
    }

    fn hit(&mut self, e: &HitEvent) {
        if self.skipping > 0 {
            return;
        }
        let mut h = self.hit_node(&e.hit, e.normal, e.prim, e.entering, e.n_in, e.n_out);
        if let Some(Some(s)) = self.spawns.last() {
            h.self_hit = is_self_hit(self.scene, s, e.prim, e.hit.t);
        }
        h.refraction = e.refraction.map(|r| {
            let sin_in = (1.0 - (r.cos_in as f64).powi(2)).max(0.0).sqrt();
            RefractionNode {
                beta: num(r.beta),
                cos_in: num(r.cos_in),
                sin2_out: num(r.sin2_out),
                theta_in_deg: sin_in.atan2(r.cos_in as f64).to_degrees(),
                theta_out_deg: r.dir.map(|_| {
                    (r.sin2_out as f64)
                        .clamp(0.0, 1.0)
                        .sqrt()
                        .asin()
                        .to_degrees()
                }),
                tir: r.dir.is_none(),
            }
        });
        if let Some(top) = self.stack.last_mut() {
            top.hit = Some(h);
        }
    }

    fn shadow(&mut self, e: &ShadowEvent) {
        if self.skipping > 0 || self.full() {
            return;
        }
        let mut node = self.node(
            "shadow",
            e.depth,
            e.origin,
            Some(e.dir),
            Some(e.spawn),
            V3::ONE,
        );
        node.light = Some(e.light);
        node.blocked = Some(e.blocker.is_some());
        node.light_position = Some(self.scene.light_positions[e.light]);
        node.light_distance = Some(num(e.light_distance));
        node.color = c3(e.arriving);
        node.pruned = e.pruned.map(|r| r.name());
        if e.pruned.is_some() {
            node.blocked = Some(false);
        }
        if let Some((bh, prim)) = &e.blocker {
            // A blocker's `entering` and normal are as seen from the shadow ray.
            let (entering, n) = bh.facing(e.dir);
            let m = &self.scene.materials[self.scene.objects
                [self.scene.prims[*prim as usize].object as usize]
                .material as usize];
            let (n_in, n_out) = if entering { (1.0, m.ior) } else { (m.ior, 1.0) };
            let mut h = self.hit_node(bh, n, *prim, entering, n_in, n_out);
            h.self_hit = is_self_hit(self.scene, &e.spawn, *prim, bh.t);
            node.hit = Some(h);
        }
        self.attach(node);
    }

    fn pruned(&mut self, e: &PrunedEvent) {
        if self.skipping > 0 || self.full() {
            return;
        }
        let mut node = self.node(
            e.kind.name(),
            e.depth,
            e.origin,
            e.dir,
            Some(e.spawn),
            e.weight,
        );
        node.pruned = Some(e.reason.name());
        self.attach(node);
    }

    fn end(&mut self, color: V3, terms: Option<&Terms>) {
        if self.skipping > 0 {
            self.skipping -= 1;
            return;
        }
        let Some(mut node) = self.stack.pop() else {
            return;
        };
        self.spawns.pop();
        self.weights.pop();
        node.color = c3(color);
        node.terms = terms.map(|t| TermsNode {
            emission: c3(t.emission),
            ambient: c3(t.ambient),
            diffuse: c3(t.diffuse),
            specular: c3(t.specular),
            reflected: c3(t.reflected),
            transmitted: c3(t.transmitted),
        });
        self.attach(node);
    }
}
