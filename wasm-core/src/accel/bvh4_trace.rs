//! Closest-hit and any-hit traversal of the 4-wide BVH. At each node the four children's boxes
//! are tested at once (`slab4::entries`, with `t_max` the nearest hit so far); the children
//! entered are stacked farthest first, so the nearest is visited next (among equal entry
//! distances, the lower lane first), and a stacked child is skipped when popped if a hit nearer
//! than its entry distance has been found since. A shape is accepted only if strictly nearer
//! than the best so far, so among equally near shapes the first visited is reported — the same
//! one on every platform, since every platform visits in the same order (invariant 9). The loops
//! are compiled twice, with and without the test of sphere packs (`SPHERES`), and the tree picks
//! one: a mesh's loop carries no sphere code. The packet
//! traversal (`bvh4_packet.rs`) replays this order per ray: it tests leaves with this file's
//! `leaf_closest`, and repeats its closest-hit loop (`finish_alone`, over a lane's rebuilt stack):
//! a change to the loop here must be made there too (`packet_tests.rs` fails otherwise).

use std::mem::MaybeUninit;

use super::bvh4::{Bvh4, Child, LeafPacks, Node4, NO_PACKS};
use super::slab4::{self, Entries, SlabRay};
use crate::geometry::{sphere4, triangle::Shear, triangle4, Candidate, Ray, Shape};
use crate::real::{Real, V3};

/// Stack entries at most: a node stacks at most 3 siblings of the child it descends into, and
/// the tree is under 64 levels deep (the binary tree's bound, `bvh.rs`; collapsing only removes
/// levels), so 3·64 + 4 entries always suffice.
pub(super) const STACK: usize = 196;

/// The ray as the traversal reads it.
struct Traced<'r> {
    ray: &'r Ray,
    slab: SlabRay,
    inv_dir: V3,
    conservative: bool,
    /// The triangle test's per-ray shear, made at the first triangle met.
    shear: Option<Shear>,
}

impl Traced<'_> {
    /// The node's entered children: the 4-lane test for a finite `inv_dir` (`FINITE`), else the
    /// careful lane-by-lane one; lanes beyond the node's children masked off.
    #[inline(always)]
    fn enter<const FINITE: bool>(&self, node: &Node4, t_max: Real) -> Entries {
        let mut e = if FINITE {
            slab4::entries(&node.boxes, &self.slab, t_max)
        } else {
            slab4::entries_careful(&node.boxes, self.ray.origin, self.inv_dir, t_max)
        };
        e.hit &= node.lanes;
        e
    }
}

impl Bvh4 {
    /// How `child`'s shapes are stored. `SPHERES` false only for a tree without sphere packs:
    /// then a leaf's packs can only be triangle packs, and the flag is not tested.
    #[inline(always)]
    fn leaf_packs<const SPHERES: bool>(&self, child: Child) -> LeafPacks {
        debug_assert!(SPHERES || self.spheres.is_empty());
        if SPHERES {
            child.leaf_packs()
        } else if triangle4::ENABLED && child.packs != NO_PACKS {
            LeafPacks::Triangles(child.packs as usize)
        } else {
            LeafPacks::None
        }
    }

    /// The packs of a leaf whose first pack is `first_pack` (triangle or sphere packs alike):
    /// (pack index, index of its first shape in `shapes`, mask of its lanes in use).
    #[inline(always)]
    fn packs_of(child: Child, first_pack: usize) -> impl Iterator<Item = (usize, usize, u32)> {
        let (first, count) = (child.index as usize, child.count as usize);
        (0..count.div_ceil(4)).map(move |j| {
            let n = (count - 4 * j).min(4);
            (first_pack + j, first + 4 * j, (1u32 << n) - 1)
        })
    }

    /// The vertices of shape `i`, a triangle (in a leaf with packs).
    #[inline(always)]
    fn triangle(&self, i: usize) -> [V3; 3] {
        match self.shapes[i] {
            Shape::Triangle { p, .. } => p,
            _ => unreachable!("a leaf with packs holds triangles only"),
        }
    }

    fn traced<'r>(ray: &'r Ray, conservative: bool) -> Option<Traced<'r>> {
        if !(ray.origin.is_finite() && ray.dir.is_finite()) {
            return None;
        }
        let inv_dir = V3::ONE / ray.dir;
        Some(Traced {
            ray,
            slab: SlabRay::new(ray.origin, inv_dir),
            inv_dir,
            conservative,
            shear: None,
        })
    }

    /// The nearest candidate among the BVH's primitives with `t < t_max`, and its primitive.
    #[inline]
    pub fn closest(&self, ray: &Ray, t_max: Real, conservative: bool) -> Option<(Candidate, u32)> {
        let mut tr = Self::traced(ray, conservative)?;
        if self.nodes.is_empty() {
            return None;
        }
        // Specialised for a tree without sphere packs (`SPHERES` false), so the loop over meshes
        // carries no sphere test (inlined, it cost the bunny's closest-hit loop 3 % of its
        // instructions natively, 5 % in wasm); the rare careful form handles both kinds.
        match (tr.inv_dir.is_finite(), self.spheres.is_empty()) {
            (true, true) => self.closest_with::<true, false>(&mut tr, t_max),
            (true, false) => self.closest_with::<true, true>(&mut tr, t_max),
            (false, _) => self.closest_with::<false, true>(&mut tr, t_max),
        }
    }

    #[inline(always)]
    fn closest_with<const FINITE: bool, const SPHERES: bool>(
        &self,
        tr: &mut Traced,
        t_max: Real,
    ) -> Option<(Candidate, u32)> {
        let mut best: Option<(Candidate, u32)> = None;
        let mut t_best = t_max;
        // Not zero-filled (a `memset` per ray): entries below `sp` are written before read.
        let mut stack = [MaybeUninit::<(Child, Real)>::uninit(); STACK];
        let mut sp = 0usize;
        let mut index = 0usize;
        loop {
            let node = &self.nodes[index];
            let e = tr.enter::<FINITE>(node, t_best);
            // The entered lanes by entry distance, nearest first; stable, so equal distances keep
            // lane order.
            let mut near = [(0.0 as Real, 0u32); 4];
            let mut k = 0;
            let mut bits = e.hit;
            while bits != 0 {
                let lane = bits.trailing_zeros();
                bits &= bits - 1;
                let t = e.t[lane as usize];
                let mut j = k;
                while j > 0 && near[j - 1].0 > t {
                    near[j] = near[j - 1];
                    j -= 1;
                }
                near[j] = (t, lane);
                k += 1;
            }
            // The nearest goes on without the stack; the others are stacked farthest first.
            let mut next = None;
            if k > 0 {
                for &(t, lane) in near[1..k].iter().rev() {
                    stack[sp] = MaybeUninit::new((node.child[lane as usize], t));
                    sp += 1;
                }
                next = Some(node.child[near[0].1 as usize]);
            }
            // Until an inner node to descend into, testing the leaves on the way.
            loop {
                let child = match next.take() {
                    Some(child) => child,
                    None => {
                        if sp == 0 {
                            return best;
                        }
                        sp -= 1;
                        // SAFETY: `stack[sp]` was written by the push that raised `sp` above it.
                        let (child, t) = unsafe { stack[sp].assume_init() };
                        if !(t <= t_best) {
                            continue;
                        }
                        child
                    }
                };
                if child.count == 0 {
                    index = child.index as usize;
                    break;
                }
                self.leaf_closest::<SPHERES>(
                    child,
                    tr.ray,
                    &mut tr.shear,
                    tr.conservative,
                    &mut t_best,
                    &mut best,
                );
            }
        }
    }

    /// A leaf's shapes against one ray, as closest-hit tests them: each with the best distance
    /// so far (`t_best`, `best` updated), a shape kept only if strictly nearer; leaves of
    /// triangle or sphere packs four at a time. `SPHERES` as for `leaf_packs`. The packet path (`bvh4_packet.rs`) calls it for each of its lanes, so both
    /// paths test a leaf with the same operations.
    #[inline(always)]
    pub(super) fn leaf_closest<const SPHERES: bool>(
        &self,
        child: Child,
        ray: &Ray,
        shear: &mut Option<Shear>,
        conservative: bool,
        t_best: &mut Real,
        best: &mut Option<(Candidate, u32)>,
    ) {
        match self.leaf_packs::<SPHERES>(child) {
            LeafPacks::Triangles(first_pack) => {
                let shear = *shear.get_or_insert_with(|| Shear::new(ray.dir));
                for (j, base, lanes) in Self::packs_of(child, first_pack) {
                    let t_now = *t_best;
                    let tri = |l: usize| self.triangle(base + l);
                    triangle4::test(
                        &self.packs[j],
                        lanes,
                        ray,
                        &shear,
                        t_now,
                        conservative,
                        tri,
                        |l, h| {
                            *t_best = h.t;
                            *best = Some((h, self.order[base + l]));
                            Some(h.t)
                        },
                    );
                }
            }
            LeafPacks::Spheres(first_pack) => {
                for (j, base, lanes) in Self::packs_of(child, first_pack) {
                    let t_now = *t_best;
                    sphere4::test(&self.spheres[j], lanes, ray, t_now, conservative, |l, h| {
                        *t_best = h.t;
                        *best = Some((h, self.order[base + l]));
                        Some(h.t)
                    });
                }
            }
            LeafPacks::None => {
                let first = child.index as usize;
                let last = first + child.count as usize;
                for (j, shape) in self.shapes[first..last].iter().enumerate() {
                    if let Some(h) = shape.candidate_sheared(ray, shear, *t_best, conservative) {
                        *t_best = h.t;
                        *best = Some((h, self.order[first + j]));
                    }
                }
            }
        }
    }

    /// Whether any BVH primitive lies on the ray with `t < t_max`; stops at the first found.
    #[inline]
    pub fn any_hit(&self, ray: &Ray, t_max: Real, conservative: bool) -> bool {
        let Some(mut tr) = Self::traced(ray, conservative) else {
            return false;
        };
        if self.nodes.is_empty() {
            return false;
        }
        // Specialised as `closest`.
        match (tr.inv_dir.is_finite(), self.spheres.is_empty()) {
            (true, true) => self.any_hit_with::<true, false>(&mut tr, t_max),
            (true, false) => self.any_hit_with::<true, true>(&mut tr, t_max),
            (false, _) => self.any_hit_with::<false, true>(&mut tr, t_max),
        }
    }

    #[inline(always)]
    fn any_hit_with<const FINITE: bool, const SPHERES: bool>(
        &self,
        tr: &mut Traced,
        t_max: Real,
    ) -> bool {
        let mut stack = [MaybeUninit::<Child>::uninit(); STACK];
        let mut sp = 0usize;
        let mut index = 0usize;
        loop {
            let node = &self.nodes[index];
            let mut bits = tr.enter::<FINITE>(node, t_max).hit;
            while bits != 0 {
                let lane = bits.trailing_zeros() as usize;
                bits &= bits - 1;
                stack[sp] = MaybeUninit::new(node.child[lane]);
                sp += 1;
            }
            loop {
                if sp == 0 {
                    return false;
                }
                sp -= 1;
                // SAFETY: `stack[sp]` was written by the push that raised `sp` above it.
                let child = unsafe { stack[sp].assume_init() };
                if child.count == 0 {
                    index = child.index as usize;
                    break;
                }
                if self.leaf_any::<SPHERES>(child, tr, t_max) {
                    return true;
                }
            }
        }
    }

    /// Whether any shape of a leaf lies on the ray with `t < t_max`; stops at the first found.
    #[inline(always)]
    fn leaf_any<const SPHERES: bool>(&self, child: Child, tr: &mut Traced, t_max: Real) -> bool {
        let (ray, conservative) = (tr.ray, tr.conservative);
        match self.leaf_packs::<SPHERES>(child) {
            LeafPacks::Triangles(first_pack) => {
                let shear = *tr.shear.get_or_insert_with(|| Shear::new(ray.dir));
                for (j, base, lanes) in Self::packs_of(child, first_pack) {
                    let tri = |lane: usize| self.triangle(base + lane);
                    let pack = &self.packs[j];
                    if triangle4::test(
                        pack,
                        lanes,
                        ray,
                        &shear,
                        t_max,
                        conservative,
                        tri,
                        |_, _| None,
                    ) {
                        return true;
                    }
                }
            }
            LeafPacks::Spheres(first_pack) => {
                for (j, _, lanes) in Self::packs_of(child, first_pack) {
                    let pack = &self.spheres[j];
                    if sphere4::test(pack, lanes, ray, t_max, conservative, |_, _| None) {
                        return true;
                    }
                }
            }
            LeafPacks::None => {
                let first = child.index as usize;
                let last = first + child.count as usize;
                for shape in &self.shapes[first..last] {
                    if shape
                        .candidate_sheared(ray, &mut tr.shear, t_max, conservative)
                        .is_some()
                    {
                        return true;
                    }
                }
            }
        }
        false
    }
}
