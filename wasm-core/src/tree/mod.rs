//! The inspector's recorder: builds a pixel's ray tree, in world coordinates, as the tracer
//! evaluates it. The JSON it serialises to is documented in `docs/ray-tree.md`.
//!
//! Besides the computation itself it records, for each ray it records, the other surfaces the
//! ray crosses (`candidates`): a brute-force pass over the scene's primitives in f64, made here
//! and only here, so the render (`NoRecorder`) is untouched by it.

use crate::geometry::GeomHit;
use crate::real::{to_world, Real, WorldV3, V3};
use crate::recorder::{HitEvent, PrunedEvent, RayEvent, Recorder, ShadowEvent, Spawn, Terms};
use crate::scene::Scene;
use crate::self_hit::is_self_hit;
use crate::tracer::SHADOW_STOP_SHORT;

/// The most nodes a tree records: past it the tree stops recording (the pixel's colour is
/// unaffected), the nodes that lost children say `truncated`, and the root says how many nodes
/// were left out. The page draws every node of a tree it is given, and this many it can draw;
/// the CLI prints the same tree.
pub const MAX_TREE_NODES: usize = 20_000;

/// The most candidate hits recorded on one ray (the nearest in front of its origin first).
pub const MAX_CANDIDATES: usize = 16;

/// The most candidates one tree records, over all its rays: every ray of a lesson's trees (a few
/// hundred at most) has them; in a tree of thousands of rays, the first ones recorded. It keeps
/// a tree of `MAX_TREE_NODES` nodes within about 16 MB of JSON.
pub const MAX_TREE_CANDIDATES: usize = 4096;

/// The most ray–primitive tests one tree spends finding candidates (each recorded ray tests
/// every primitive of the scene once): all of a lesson's rays, the first few in a mesh of a
/// million triangles. A ray recorded after the tests or `MAX_TREE_CANDIDATES` are spent has no
/// `candidates` field.
pub const CANDIDATE_TESTS: usize = 1 << 22;

mod crossings;
mod node;

use crossings::crossings;
use node::{c3, num, P3};
pub use node::{CandidateNode, HitNode, Node, RefractionNode, Rejected, Settings, TermsNode};

/// A ray being recorded: its node and what its candidates are computed from.
struct Open {
    node: Node,
    /// Local frame.
    origin: V3,
    dir: V3,
    /// Where the ray started (None for the primary).
    spawn: Option<Spawn>,
    /// Its closest hit: the primitive and `t`.
    hit: Option<(u32, Real)>,
}

pub struct TreeRecorder<'a> {
    scene: &'a Scene,
    stack: Vec<Open>,
    root: Option<Node>,
    max_nodes: usize,
    nodes: usize,
    /// Depth of nested rays not recorded because the tree reached `max_nodes`.
    skipping: usize,
    truncated: bool,
    /// Nodes traced but not recorded.
    omitted: u64,
    /// Ray–primitive tests left for candidates.
    candidate_tests: usize,
    /// Candidates the tree may still record.
    candidates_left: usize,
}

impl<'a> TreeRecorder<'a> {
    /// A recorder of at most `MAX_TREE_NODES` nodes.
    pub fn new(scene: &'a Scene) -> Self {
        Self::with_max_nodes(scene, MAX_TREE_NODES)
    }

    /// A recorder of at most `max_nodes` nodes (at least the root).
    pub fn with_max_nodes(scene: &'a Scene, max_nodes: usize) -> Self {
        TreeRecorder {
            scene,
            stack: Vec::new(),
            root: None,
            max_nodes: max_nodes.max(1),
            nodes: 0,
            skipping: 0,
            truncated: false,
            omitted: 0,
            candidate_tests: CANDIDATE_TESTS,
            candidates_left: MAX_TREE_CANDIDATES,
        }
    }

    /// The finished tree. Panics if no ray was traced (a programming error).
    pub fn into_root(self) -> Node {
        let mut root = self.root.expect("a ray was traced");
        if self.truncated {
            root.truncated = Some(true);
            root.omitted = Some(self.omitted);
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
            candidates: None,
            candidates_left_off: None,
            light: None,
            blocked: None,
            light_position: None,
            light_distance: None,
            pixel: None,
            rgb8: None,
            settings: None,
            truncated: None,
            omitted: None,
            rays_cast: None,
            ray_budget: None,
            budget_spent: None,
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
            Some(parent) => parent.node.children.push(node),
            None => self.root = Some(node),
        }
    }

    /// Counts a node about to be recorded; false (and the node is counted as omitted, its parent
    /// marked `truncated`) when the tree is full.
    fn room(&mut self) -> bool {
        if self.nodes < self.max_nodes {
            self.nodes += 1;
            return true;
        }
        self.truncated = true;
        self.omitted += 1;
        if let Some(parent) = self.stack.last_mut() {
            parent.node.truncated = Some(true);
        }
        false
    }

    /// The candidates of a ray from `origin` along `dir` (local frame) whose closest hit is `hit`
    /// (primitive, t), searched up to `t_limit`; `None` when the tree's tests are spent.
    fn candidates(
        &mut self,
        origin: V3,
        dir: V3,
        hit: Option<(u32, Real)>,
        t_limit: Option<Real>,
    ) -> Option<(Vec<CandidateNode>, usize)> {
        let prims = &self.scene.prims;
        if prims.len() > self.candidate_tests || self.candidates_left == 0 {
            self.candidate_tests = 0;
            return None;
        }
        self.candidate_tests -= prims.len();
        let (o, d) = (to_world(origin), to_world(dir));
        // Every crossing of the ray's line with a primitive: (t, primitive, entering).
        let mut all: Vec<(f64, u32, bool)> = Vec::new();
        for (i, p) in prims.iter().enumerate() {
            crossings(&p.shape, o, d, |t, entering| {
                all.push((t, i as u32, entering))
            });
        }
        // The closest hit itself is not a candidate: of its primitive's crossings, the one
        // nearest the hit's t.
        if let Some((prim, t_hit)) = hit {
            let t_hit = t_hit as f64;
            let own = all
                .iter()
                .enumerate()
                .filter(|(_, c)| c.1 == prim)
                .min_by(|a, b| (a.1 .0 - t_hit).abs().total_cmp(&(b.1 .0 - t_hit).abs()))
                .map(|(k, _)| k);
            if let Some(k) = own {
                all.swap_remove(k);
            }
        }
        // Keep the nearest in front of the origin, then the nearest behind it.
        all.sort_by(|a, b| {
            let key = |t: f64| if t > 0.0 { (0, t) } else { (1, -t) };
            let (ka, kb) = (key(a.0), key(b.0));
            ka.0.cmp(&kb.0).then(ka.1.total_cmp(&kb.1))
        });
        let keep = MAX_CANDIDATES.min(self.candidates_left);
        let left_off = all.len().saturating_sub(keep);
        all.truncate(keep);
        self.candidates_left -= all.len();
        all.sort_by(|a, b| a.0.total_cmp(&b.0));
        let t_hit = hit.map(|h| h.1 as f64);
        let list = all
            .into_iter()
            .map(|(t, prim, entering)| {
                let rejected = if !(t > 0.0) {
                    Rejected::BehindOrigin
                } else if t_limit.is_some_and(|l| t >= l as f64) {
                    Rejected::BeyondLight
                } else if t_hit.is_some_and(|h| t >= h) {
                    Rejected::Farther
                } else {
                    Rejected::TooClose
                };
                let p = &self.scene.prims[prim as usize];
                let obj = &self.scene.objects[p.object as usize];
                CandidateNode {
                    t: num(t as Real),
                    point: (self.scene.origin + o + d * t).to_array(),
                    object: p.object as usize,
                    object_type: obj.kind.name(),
                    triangle: (p.triangle != u32::MAX).then_some(p.triangle),
                    material: self.scene.material_names[obj.material as usize].clone(),
                    entering,
                    rejected: rejected.name(),
                }
            })
            .collect();
        Some((list, left_off))
    }

    /// Finds the candidates of the current ray (hit `hit`) and puts them on its node.
    fn add_candidates(&mut self, origin: V3, dir: V3, hit: Option<(u32, Real)>) {
        let found = self.candidates(origin, dir, hit, None);
        if let (Some((list, left_off)), Some(top)) = (found, self.stack.last_mut()) {
            top.node.candidates = Some(list);
            top.node.candidates_left_off = (left_off > 0).then_some(left_off);
        }
    }
}

impl Recorder for TreeRecorder<'_> {
    const ENABLED: bool = true;

    fn begin(&mut self, e: &RayEvent) {
        if self.skipping > 0 {
            self.skipping += 1;
            self.omitted += 1;
            return;
        }
        if !self.stack.is_empty() && !self.room() {
            self.skipping = 1;
            return;
        }
        if self.stack.is_empty() {
            // The root is always recorded.
            self.nodes += 1;
        }
        let node = self.node(
            e.kind.name(),
            e.depth,
            e.origin,
            Some(e.dir),
            e.spawn,
            e.weight,
        );
        self.stack.push(Open {
            node,
            origin: e.origin,
            dir: e.dir,
            spawn: e.spawn,
            hit: None,
        });
    }

    fn hit(&mut self, e: &HitEvent) {
        if self.skipping > 0 {
            return;
        }
        let mut h = self.hit_node(&e.hit, e.normal, e.prim, e.entering, e.n_in, e.n_out);
        if let Some(Some(s)) = self.stack.last().map(|o| o.spawn) {
            h.self_hit = is_self_hit(self.scene, &s, e.prim, e.hit.t);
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
        let Some(top) = self.stack.last_mut() else {
            return;
        };
        top.node.hit = Some(h);
        top.hit = Some((e.prim, e.hit.t));
        // Here rather than at `end`, so a ray's candidates are found before its descendants'.
        let (origin, dir) = (top.origin, top.dir);
        self.add_candidates(origin, dir, Some((e.prim, e.hit.t)));
    }

    fn shadow(&mut self, e: &ShadowEvent) {
        if self.skipping > 0 {
            self.omitted += 1;
            return;
        }
        if !self.room() {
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
        node.light_distance = Some(if e.light_distance.is_finite() {
            num(e.light_distance)
        } else {
            // Past f32's range: the distance in f64, from the ray's origin in world coordinates.
            let l = WorldV3::from(self.scene.light_positions[e.light]);
            (l - WorldV3::from(self.world(e.origin))).length()
        });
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
        if e.pruned.is_none() {
            // The tracer's own limit: the shadow ray stops just short of the light.
            let t_max = e.light_distance * (1.0 - SHADOW_STOP_SHORT);
            let blocker = e.blocker.map(|(h, p)| (p, h.t));
            if let Some((list, left_off)) = self.candidates(e.origin, e.dir, blocker, Some(t_max)) {
                node.candidates = Some(list);
                node.candidates_left_off = (left_off > 0).then_some(left_off);
            }
        }
        self.attach(node);
    }

    fn pruned(&mut self, e: &PrunedEvent) {
        if self.skipping > 0 {
            self.omitted += 1;
            return;
        }
        if !self.room() {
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
        let Some(open) = self.stack.pop() else {
            return;
        };
        let mut node = open.node;
        node.color = c3(color);
        node.terms = terms.map(|t| TermsNode {
            emission: c3(t.emission),
            ambient: c3(t.ambient),
            diffuse: c3(t.diffuse),
            specular: c3(t.specular),
            reflected: c3(t.reflected),
            transmitted: c3(t.transmitted),
        });
        if open.hit.is_none() {
            // A miss: no `hit` came, so its candidates are found now.
            if let Some((list, left_off)) = self.candidates(open.origin, open.dir, None, None) {
                node.candidates = Some(list);
                node.candidates_left_off = (left_off > 0).then_some(left_off);
            }
        }
        self.attach(node);
    }
}
