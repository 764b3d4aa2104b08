//! Closest-hit traversal of the 4-wide BVH for a packet of four rays (a 2×2 pixel block's primary
//! rays): the packet walks the tree once, and each node's four child boxes are tested against
//! every ray of the packet that reached it, each ray with its own nearest hit so far. Each lane
//! reports exactly what `Bvh4::closest` (`bvh4_trace.rs`) reports for its ray alone — the same
//! primitive, the same `t` and barycentrics bit for bit — so the image does not depend on
//! whether a pixel was traced in a packet (invariant 9).
//!
//! Why that holds. The single-ray traversal's result depends on the order it visits leaves in:
//! a shape is accepted only if strictly nearer than the best so far, and the triangle test's
//! `t < t_max` is made on the scaled `t` (`triangle::within`), so among equally (or, within an
//! ulp, nearly) near shapes the visiting order decides. The packet therefore makes every lane
//! run the single-ray traversal's own sequence of operations, only interleaved with the other
//! lanes':
//! - a node's four boxes are tested box by box against the four rays (`slab_rays4::entries`, a
//!   ray per lane), each ray with its own best distance: lane for lane the operations of the
//!   single path's `slab4::entries`, so the lane enters the same children with the same entry
//!   distances (`slab_rays4.rs` tests it);
//! - the packet visits a node's entered children in one common order `P` (the entry distances
//!   of the first lane that entered any, ties by child lane). For each lane, `P` restricted to the
//!   children it entered must be its own order (by its entry distance, ties by child lane: the
//!   single path's stable sort). A lane for which it is not **leaves the packet** there: its
//!   single-ray stack is exactly the packet stack's entries it is in (in order, with its own
//!   entry distances), so it finishes alone from that node, with the single path's loop
//!   (`finish_alone`), and the packet goes on without it;
//! - a stacked child is skipped for a lane, when popped, if the lane has found a hit nearer than
//!   its entry distance since (the single path's test). The single path does not test the child
//!   it descends into directly; the packet may stack that child for a lane (when `P` puts first
//!   a child that lane did not enter), but then the lane's best distance has not changed since
//!   its node test, which put the entry distance at or below it, so the test passes;
//! - leaves are tested for each lane that reached them, in the single path's way
//!   (`leaf_closest`, the single path's own leaf test, `bvh4_trace.rs`).
//!
//! A ray with a zero direction component (the careful slab test) is traced alone from the start.
//! What is amortised: the walk itself (stack, branches,
//! child ordering), the node and pack loads shared by four rays. Primary rays of neighbouring
//! pixels enter the same children in the same order almost everywhere, so lanes rarely leave.

use std::mem::MaybeUninit;

use super::bvh4::{Bvh4, Child};
use super::bvh4_trace::STACK;
use super::slab4::{self, Entries, SlabRay};
use super::slab_rays4::{self, Rays4};
use crate::geometry::{triangle::Shear, Candidate, Ray};
use crate::real::{Real, V3};

#[cfg(test)]
thread_local! {
    /// Lanes that left a packet (for the tests: that the path is exercised).
    pub(super) static LEFT_PACKET: std::cell::Cell<usize> = const { std::cell::Cell::new(0) };
}

/// A lane's result: `Bvh4::closest`'s.
pub type LaneHit = Option<(Candidate, u32)>;

/// One lane's ray as the traversal reads it.
#[derive(Clone, Copy)]
struct Lane<'r> {
    ray: &'r Ray,
    slab: SlabRay,
}

/// A stacked child of the packet: the lanes that entered it and each one's entry distance
/// (`t[l]` meaningful for the lanes of `mask`).
#[derive(Clone, Copy)]
struct Entry {
    child: Child,
    mask: u32,
    t: [Real; 4],
}

/// The lanes `l` of `0..4` in `bits`, lowest first.
#[inline(always)]
fn lanes_of(mut bits: u32) -> impl Iterator<Item = usize> {
    std::iter::from_fn(move || {
        (bits != 0).then(|| {
            let l = bits.trailing_zeros() as usize;
            bits &= bits - 1;
            l
        })
    })
}

/// The children of `hit` (a mask) ordered by `t`, nearest first, equal distances in child-lane
/// order: the single path's insertion sort. Returns the children and their count.
#[inline(always)]
fn order(hit: u32, t: &[Real; 4]) -> ([usize; 4], usize) {
    let mut near = [(0.0 as Real, 0usize); 4];
    let mut k = 0;
    for c in lanes_of(hit) {
        let tc = t[c];
        let mut j = k;
        while j > 0 && near[j - 1].0 > tc {
            near[j] = near[j - 1];
            j -= 1;
        }
        near[j] = (tc, c);
        k += 1;
    }
    (near.map(|(_, c)| c), k)
}

impl Bvh4 {
    /// `closest` for each lane of `active` (a mask of `0..4`): lane `l` gets exactly
    /// `self.closest(&rays[l], t_max[l], conservative)`; the other lanes `None`. The rays should
    /// be coherent (a 2×2 pixel block) for the packet to pay; any rays give the right result.
    pub fn closest4(
        &self,
        rays: &[Ray; 4],
        t_max: [Real; 4],
        active: u32,
        conservative: bool,
    ) -> [LaneHit; 4] {
        let mut out: [LaneHit; 4] = [None; 4];
        if self.nodes.is_empty() {
            return out;
        }
        // Every lane's slab ray is made (an inactive lane's is tested and masked off, which is
        // cheaper than a branch per lane and node); finiteness in one comparison each: `x·0` is
        // 0 for a finite `x` and NaN otherwise, and a sum with a NaN is NaN.
        let zero = |v: V3| v.x * 0.0 + v.y * 0.0 + v.z * 0.0;
        let mut packet = 0u32;
        let inv_dir: [V3; 4] = std::array::from_fn(|l| V3::ONE / rays[l].dir);
        for (l, ray) in rays.iter().enumerate() {
            // What `closest` does first: a non-finite ray hits nothing.
            if active >> l & 1 != 0 && zero(ray.origin) + zero(ray.dir) == 0.0 {
                if zero(inv_dir[l]) == 0.0 {
                    packet |= 1 << l;
                } else {
                    // The careful lane-by-lane slab test: alone.
                    out[l] = self.closest(ray, t_max[l], conservative);
                }
            }
        }
        let lanes: [Lane; 4] = std::array::from_fn(|l| Lane {
            ray: &rays[l],
            slab: SlabRay::new(rays[l].origin, inv_dir[l]),
        });
        let rays4 = Rays4::new(rays.map(|r| r.origin), inv_dir);
        if packet == 0 {
            return out;
        }
        // Made at a lane's first triangle, as the single path does.
        let mut shear: [Option<Shear>; 4] = [None; 4];
        let mut t_best = t_max;
        let mut best: [LaneHit; 4] = [None; 4];
        // The lanes still in the packet (the others have left and have their result in `out`).
        let mut alive = packet;
        let mut stack = [MaybeUninit::<Entry>::uninit(); STACK];
        let mut sp = 0usize;
        let mut index = 0usize;
        // The lanes that reached the node `index`.
        let mut mask = packet;
        loop {
            let node = &self.nodes[index];
            // Per child: the rays of `mask` that enter it (bit l for lane l), and their entry
            // distances (`t[c][l]`).
            let mut rays_in = [0u32; 4];
            let mut t = [[0.0 as Real; 4]; 4];
            for c in 0..4 {
                let (hit, tc) = slab_rays4::entries(&node.boxes, c, &rays4, &t_best);
                rays_in[c] = hit & mask & 0u32.wrapping_sub(node.lanes >> c & 1);
                t[c] = tc;
            }
            let union = (rays_in[0] != 0) as u32
                | ((rays_in[1] != 0) as u32) << 1
                | ((rays_in[2] != 0) as u32) << 2
                | ((rays_in[3] != 0) as u32) << 3;
            let mut next = None;
            if union != 0 {
                // The common order: by the first entering lane's entry distances.
                let entering = (rays_in[0] | rays_in[1]) | (rays_in[2] | rays_in[3]);
                let r = entering.trailing_zeros() as usize;
                let (p, k) = order(union, &[t[0][r], t[1][r], t[2][r], t[3][r]]);
                // A lane leaves the packet if it entered two children that `p` orders otherwise
                // than it does (by entry distance, ties by child lane; entered children's
                // distances are never NaN). One lane, or one child, always agrees.
                let mut leave = 0u32;
                if k > 1 && !entering.is_power_of_two() {
                    for a in 0..k - 1 {
                        for b in a + 1..k {
                            let (ca, cb) = (p[a], p[b]);
                            let both = rays_in[ca] & rays_in[cb];
                            // `ca` before `cb` for lane l: t[ca] < t[cb], or equal and ca < cb.
                            let before = |l: usize| {
                                let (ta, tb) = (t[ca][l], t[cb][l]);
                                (if ca < cb { ta <= tb } else { ta < tb }) as u32
                            };
                            let own = before(0) | before(1) << 1 | before(2) << 2 | before(3) << 3;
                            leave |= both & !own;
                        }
                    }
                }
                if leave != 0 {
                    #[cfg(test)]
                    LEFT_PACKET.with(|c| c.set(c.get() + leave.count_ones() as usize));
                    for l in lanes_of(leave) {
                        // SAFETY: entries below `sp` were written by the pushes that raised it.
                        let below = stack[..sp].iter().map(|s| unsafe { s.assume_init() });
                        out[l] = self.finish_alone(
                            &lanes[l],
                            &mut shear[l],
                            conservative,
                            (t_best[l], best[l]),
                            below
                                .filter(|s| s.mask & (1 << l) != 0)
                                .map(|s| (s.child, s.t[l])),
                            (
                                node.child,
                                Entries {
                                    hit: (0..4).map(|c| (rays_in[c] >> l & 1) << c).sum(),
                                    t: [t[0][l], t[1][l], t[2][l], t[3][l]],
                                },
                            ),
                        );
                    }
                    alive &= !leave;
                }
                // The children in the common order, each with the lanes that entered it; the
                // first goes on without the stack, the others are stacked farthest first.
                let keep = !leave;
                let masks = p.map(|c| rays_in[c] & keep);
                if let Some(f) = (0..k).find(|&j| masks[j] != 0) {
                    for j in (f + 1..k).rev() {
                        if masks[j] != 0 {
                            let c = p[j];
                            stack[sp] = MaybeUninit::new(Entry {
                                child: node.child[c],
                                mask: masks[j],
                                t: t[c],
                            });
                            sp += 1;
                        }
                    }
                    next = Some((node.child[p[f]], masks[f]));
                }
            }
            // Until an inner node to descend into, testing the leaves on the way.
            loop {
                let (child, m) = match next.take() {
                    Some(x) => x,
                    None => {
                        if sp == 0 {
                            for l in lanes_of(alive) {
                                out[l] = best[l];
                            }
                            return out;
                        }
                        sp -= 1;
                        // SAFETY: `stack[sp]` was written by the push that raised `sp` above it.
                        let s = unsafe { stack[sp].assume_init() };
                        let near = |l: usize| (s.t[l] <= t_best[l]) as u32;
                        let m =
                            s.mask & alive & (near(0) | near(1) << 1 | near(2) << 2 | near(3) << 3);
                        if m == 0 {
                            continue;
                        }
                        (s.child, m)
                    }
                };
                if child.count == 0 {
                    index = child.index as usize;
                    mask = m;
                    break;
                }
                for l in lanes_of(m) {
                    self.leaf_closest_either(
                        child,
                        lanes[l].ray,
                        &mut shear[l],
                        conservative,
                        &mut t_best[l],
                        &mut best[l],
                    );
                }
            }
        }
    }

    /// The rest of the single path's traversal for a lane that leaves the packet at a node:
    /// `(t_best, best)` its state, `below` its stack (bottom first: the children it stacked and
    /// has not visited, with their entry distances), `here` the node's children and the lane's
    /// test of them. The loop is `closest_with::<true>`'s (`bvh4_trace.rs`).
    #[inline(never)]
    fn finish_alone(
        &self,
        lane: &Lane,
        shear: &mut Option<Shear>,
        conservative: bool,
        (mut t_best, mut best): (Real, LaneHit),
        below: impl Iterator<Item = (Child, Real)>,
        here: ([Child; 4], Entries),
    ) -> LaneHit {
        let mut stack = [MaybeUninit::<(Child, Real)>::uninit(); STACK];
        let mut sp = 0usize;
        for s in below {
            stack[sp] = MaybeUninit::new(s);
            sp += 1;
        }
        let (mut children, mut e) = here;
        loop {
            let (near, k) = order(e.hit, &e.t);
            let mut next = None;
            if k > 0 {
                for &c in near[1..k].iter().rev() {
                    stack[sp] = MaybeUninit::new((children[c], e.t[c]));
                    sp += 1;
                }
                next = Some(children[near[0]]);
            }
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
                    let node = &self.nodes[child.index as usize];
                    e = slab4::entries(&node.boxes, &lane.slab, t_best);
                    e.hit &= node.lanes;
                    children = node.child;
                    break;
                }
                self.leaf_closest_either(
                    child,
                    lane.ray,
                    shear,
                    conservative,
                    &mut t_best,
                    &mut best,
                );
            }
        }
    }

    /// `leaf_closest`, specialised as the single path is (`Bvh4::closest`) for a tree without
    /// sphere packs; the branch goes the same way on every leaf of a tree.
    #[inline(always)]
    fn leaf_closest_either(
        &self,
        child: Child,
        ray: &Ray,
        shear: &mut Option<Shear>,
        conservative: bool,
        t_best: &mut Real,
        best: &mut Option<(Candidate, u32)>,
    ) {
        if self.spheres.is_empty() {
            self.leaf_closest::<false>(child, ray, shear, conservative, t_best, best)
        } else {
            self.leaf_closest::<true>(child, ray, shear, conservative, t_best, best)
        }
    }
}
