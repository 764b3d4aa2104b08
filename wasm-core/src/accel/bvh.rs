//! A bounding volume hierarchy over the scene's bounded primitives: binned SAH build, nodes
//! flattened depth-first (left child next to its parent), ordered traversal with early exit for
//! closest hits and any-hit traversal for shadow rays. Planes are unbounded and stay outside it.

use std::mem::MaybeUninit;
use std::ops::{Add, Div, Mul};

use crate::geometry::{Candidate, Prim, Ray, Shape};
use crate::real::{self, gamma, BoxV, Real, V3};

/// Primitives per leaf at most (up to 4× that when the SAH finds a leaf cheaper); and the bin
/// count of the SAH sweep.
const MAX_LEAF: usize = 4;
const BINS: usize = 12;
/// Below this depth, splits are by median count: with at most 2^22 primitives the tree then stays
/// under 40 + 22 levels, inside the fixed traversal stack of `STACK` entries. More primitives
/// lower it (`median_depth`), so any count fits.
const MEDIAN_BELOW_DEPTH: usize = 40;
const STACK: usize = 64;

/// The depth from which splits are by median count for a tree over `n` primitives: halving by
/// count then reaches leaves of `MAX_LEAF` within `ceil(log2(n / MAX_LEAF))` more levels, and
/// the traversal stack (one entry per level at most) must hold them all.
fn median_depth(n: usize) -> usize {
    let halvings = (n.div_ceil(MAX_LEAF).max(1) - 1)
        .checked_ilog2()
        .map_or(0, |l| l as usize + 1);
    MEDIAN_BELOW_DEPTH.min(STACK - 2 - halvings)
}

/// The arithmetic of the SAH costs: the tracer's `Real` (`Narrow`), as every scene whose costs
/// fit in it is built, or f64 (`Wide`) for a node whose area × primitive count overflows `Real`
/// (a box of side ~10^19 in f32): there an infinite cost would compare equal to every other and
/// the split would be lost.
trait Precision {
    type F: Copy
        + PartialOrd
        + Add<Output = Self::F>
        + Mul<Output = Self::F>
        + Div<Output = Self::F>;
    const ZERO: Self::F;
    const INFINITY: Self::F;
    const HALF: Self::F;
    const MIN_POSITIVE: Self::F;
    fn area(b: &Aabb) -> Self::F;
    fn count(n: usize) -> Self::F;
}

struct Narrow;
struct Wide;

impl Precision for Narrow {
    type F = Real;
    const ZERO: Real = 0.0;
    const INFINITY: Real = Real::INFINITY;
    const HALF: Real = 0.5;
    const MIN_POSITIVE: Real = Real::MIN_POSITIVE;
    fn area(b: &Aabb) -> Real {
        b.area()
    }
    fn count(n: usize) -> Real {
        n as Real
    }
}

impl Precision for Wide {
    type F = f64;
    const ZERO: f64 = 0.0;
    const INFINITY: f64 = f64::INFINITY;
    const HALF: f64 = 0.5;
    const MIN_POSITIVE: f64 = f64::MIN_POSITIVE;
    fn area(b: &Aabb) -> f64 {
        b.area_wide()
    }
    fn count(n: usize) -> f64 {
        n as f64
    }
}

#[derive(Debug, Clone, Copy)]
struct Aabb {
    min: V3,
    max: V3,
}

impl Aabb {
    const EMPTY: Aabb = Aabb {
        min: V3::splat(Real::INFINITY),
        max: V3::splat(Real::NEG_INFINITY),
    };

    // `vmin`/`vmax`, not `V3::min`/`max`: v128's `pmin`/`pmax` order their operands the other
    // way round from SSE and `Vec3`, which differs on ±0, and every build must build one tree.
    fn grow(&mut self, o: &Aabb) {
        self.min = real::vmin(self.min, o.min);
        self.max = real::vmax(self.max, o.max);
    }

    fn grow_point(&mut self, p: V3) {
        self.min = real::vmin(self.min, p);
        self.max = real::vmax(self.max, p);
    }

    fn area(&self) -> Real {
        let d = self.max - self.min;
        if d.x < 0.0 {
            return 0.0;
        }
        2.0 * (d.x * d.y + d.y * d.z + d.z * d.x)
    }

    /// `area` in f64, finite for every finite box.
    fn area_wide(&self) -> f64 {
        let d = crate::real::to_world(self.max) - crate::real::to_world(self.min);
        if d.x < 0.0 {
            return 0.0;
        }
        2.0 * (d.x * d.y + d.y * d.z + d.z * d.x)
    }
}

/// A flattened node. `count > 0`: a leaf of `count` primitives from `first`. Otherwise an
/// interior node whose left child is the next node and whose right child is `first`.
#[derive(Debug, Clone, Copy)]
pub struct Node {
    pub(super) min: BoxV,
    pub(super) max: BoxV,
    pub(super) first: u32,
    /// As wide as `first`: a leaf of any size keeps all its primitives (a `u16` here once
    /// dropped all but the count modulo 65,536 of a leaf the SAH could not split).
    pub(super) count: u32,
}

/// The binary tree: what the SAH build makes and `Bvh4::collapse` turns into the 4-wide tree the
/// tracer traverses. Its own traversal stays as the reference the 4-wide one is tested against.
#[derive(Debug, Clone)]
pub struct Bvh {
    pub(super) nodes: Vec<Node>,
    /// Indices into the scene's `prims`, in leaf order.
    pub(super) order: Vec<u32>,
    /// The shapes of `order`, copied in leaf order so a leaf's tests read one contiguous run.
    pub(super) shapes: Vec<Shape>,
}

/// The bounds of a bounded primitive; `None` for planes.
fn bounds(shape: &Shape) -> Option<Aabb> {
    match *shape {
        Shape::Sphere { center, radius } => Some(Aabb {
            min: center - V3::splat(radius),
            max: center + V3::splat(radius),
        }),
        Shape::Triangle { p, .. } => Some(Aabb {
            min: real::vmin(real::vmin(p[0], p[1]), p[2]),
            max: real::vmax(real::vmax(p[0], p[1]), p[2]),
        }),
        Shape::Plane { .. } => None,
    }
}

pub fn is_bounded(shape: &Shape) -> bool {
    bounds(shape).is_some()
}

struct Item {
    bounds: Aabb,
    centroid: V3,
    prim: u32,
}

impl Bvh {
    /// Builds over the bounded primitives among `prims` (the caller keeps the unbounded ones).
    pub fn build(prims: &[Prim]) -> Bvh {
        let mut items: Vec<Item> = prims
            .iter()
            .enumerate()
            .filter_map(|(i, p)| {
                bounds(&p.shape).map(|b| Item {
                    bounds: b,
                    centroid: 0.5 * (b.min + b.max),
                    prim: i as u32,
                })
            })
            .collect();
        let mut bvh = Bvh {
            nodes: Vec::with_capacity(2 * items.len() / MAX_LEAF + 1),
            order: Vec::with_capacity(items.len()),
            shapes: Vec::new(),
        };
        if !items.is_empty() {
            let n = items.len();
            bvh.build_range(&mut items, 0, n, 0, median_depth(n));
        }
        bvh.shapes = bvh.order.iter().map(|&i| prims[i as usize].shape).collect();
        bvh
    }

    pub fn node_count(&self) -> usize {
        self.nodes.len()
    }

    /// Builds the subtree of `items[lo..hi]` at `depth` (by median count from `median_from`);
    /// returns its node index.
    fn build_range(
        &mut self,
        items: &mut [Item],
        lo: usize,
        hi: usize,
        depth: usize,
        median_from: usize,
    ) -> usize {
        let mut b = Aabb::EMPTY;
        let mut cb = Aabb::EMPTY;
        for it in &items[lo..hi] {
            b.grow(&it.bounds);
            cb.grow_point(it.centroid);
        }
        let index = self.nodes.len();
        self.nodes.push(Node {
            min: BoxV::from(b.min),
            max: BoxV::from(b.max),
            first: 0,
            count: 0,
        });
        let n = hi - lo;
        let extent = cb.max - cb.min;
        let axis = if extent.x >= extent.y && extent.x >= extent.z {
            0
        } else if extent.y >= extent.z {
            1
        } else {
            2
        };
        let median = |items: &mut [Item]| {
            // Halving by count bounds the depth (and so the traversal stack) by log2 of the
            // primitive count.
            items[lo..hi].select_nth_unstable_by(n / 2, |a, b| {
                a.centroid[axis].total_cmp(&b.centroid[axis])
            });
            Some(lo + n / 2)
        };
        let split = if n <= MAX_LEAF {
            None
        } else if !(extent[axis] > 0.0) || depth >= median_from {
            // Coincident centroids, or a lopsided tree.
            median(items)
        } else {
            let area = b.area();
            let sah = if (area * n as Real).is_finite() {
                self.sah_split::<Narrow>(&mut items[lo..hi], axis, cb, area)
            } else {
                self.sah_split::<Wide>(&mut items[lo..hi], axis, cb, b.area_wide())
            };
            match sah {
                Some(m) => Some(lo + m),
                // The SAH found no split (a NaN or infinite centroid bound): a leaf only if
                // it is a small one.
                None if n <= MAX_LEAF * 4 => None,
                None => median(items),
            }
        };
        match split {
            None => {
                self.nodes[index].first = self.order.len() as u32;
                self.nodes[index].count = n as u32;
                self.order.extend(items[lo..hi].iter().map(|it| it.prim));
            }
            Some(mid) => {
                self.build_range(items, lo, mid, depth + 1, median_from);
                let right = self.build_range(items, mid, hi, depth + 1, median_from);
                self.nodes[index].first = right as u32;
            }
        }
        index
    }

    /// Partitions `items` at the cheapest of the binned SAH candidates along `axis`; returns the
    /// split position, or `None` when a leaf is cheaper (and small enough to be one) or no
    /// candidate has a finite cost.
    fn sah_split<P: Precision>(
        &self,
        items: &mut [Item],
        axis: usize,
        cb: Aabb,
        area: P::F,
    ) -> Option<usize> {
        let lo = cb.min[axis];
        let scale = BINS as Real / (cb.max[axis] - lo);
        let bin_of = |c: V3| (((c[axis] - lo) * scale) as usize).min(BINS - 1);
        let mut counts = [0usize; BINS];
        let mut boxes = [Aabb::EMPTY; BINS];
        for it in items.iter() {
            let k = bin_of(it.centroid);
            counts[k] += 1;
            boxes[k].grow(&it.bounds);
        }
        // Sweep from the right to get the cost of every split plane in one pass each way.
        let mut right_area = [P::ZERO; BINS];
        let mut right_count = [0usize; BINS];
        let mut acc = Aabb::EMPTY;
        let mut cnt = 0;
        for k in (1..BINS).rev() {
            acc.grow(&boxes[k]);
            cnt += counts[k];
            right_area[k] = P::area(&acc);
            right_count[k] = cnt;
        }
        let mut best = (P::INFINITY, 0usize);
        let mut acc = Aabb::EMPTY;
        let mut cnt = 0;
        for k in 1..BINS {
            acc.grow(&boxes[k - 1]);
            cnt += counts[k - 1];
            if cnt == 0 || right_count[k] == 0 {
                continue;
            }
            let cost = P::area(&acc) * P::count(cnt) + right_area[k] * P::count(right_count[k]);
            if cost < best.0 {
                best = (cost, k);
            }
        }
        let n = items.len();
        // Traversal cost 1 against intersection cost 1 per primitive, relative to the node's area.
        let area = if area > P::MIN_POSITIVE {
            area
        } else {
            P::MIN_POSITIVE
        };
        let split_cost = P::HALF + best.0 / area;
        if best.1 == 0 || (split_cost >= P::count(n) && n <= MAX_LEAF * 4) {
            return None;
        }
        let mut mid = 0;
        for i in 0..n {
            if bin_of(items[i].centroid) < best.1 {
                items.swap(i, mid);
                mid += 1;
            }
        }
        Some(mid)
    }

    /// `entry_fast` for a ray with a zero direction component (an infinite `inv_dir`
    /// component). On that axis the ray never crosses a slab plane; when its origin lies exactly
    /// on one, `0·∞` makes a slab distance NaN, and the axis must then not restrict the interval
    /// (the ray runs inside the box's face plane and can touch what lies on it). A plain
    /// min/max would take the other plane's ±∞ for both ends and cull the box.
    #[inline(always)]
    fn entry_careful(node: &Node, origin: V3, inv_dir: V3, t_max: Real) -> Real {
        let t0 = (V3::from(node.min) - origin) * inv_dir;
        let t1 = (V3::from(node.max) - origin) * inv_dir;
        let mut t_near: Real = 0.0;
        let mut t_far = t_max;
        for i in 0..3 {
            let (a, b) = (t0[i], t1[i]);
            // Both comparisons fail only on NaN: then the axis leaves the interval as it is.
            let (lo, hi) = if a <= b {
                (a, b)
            } else if b < a {
                (b, a)
            } else {
                continue;
            };
            t_near = real::max_r(lo, t_near);
            t_far = real::min_r(hi * (1.0 + 2.0 * gamma(3)), t_far);
        }
        if t_near <= t_far {
            t_near
        } else {
            Real::INFINITY
        }
    }

    /// `entry_fast` on v128 lanes (the simd128 build; elsewhere the scalar form below): the same operations and, for a finite
    /// `inv_dir` (the only case it is used for), the same result.
    #[inline(always)]
    #[cfg(lanes_v128)]
    // The reference traversal's own v128 form (this tree is not the one the tracer traverses):
    // `pmin`/`pmax` here are what this form is, and it is tested against the scalar one.
    #[allow(clippy::disallowed_methods)]
    fn entry_fast(node: &Node, origin: BoxV, inv_dir: BoxV, t_max: Real) -> Real {
        let t0 = (node.min - origin) * inv_dir;
        let t1 = (node.max - origin) * inv_dir;
        let near = t0.min(t1);
        let far = t0.max(t1) * (1.0 + 2.0 * gamma(3));
        let t_near = real::max_r(near.max_element(), 0.0);
        let t_far = real::min_r(far.min_element(), t_max);
        if t_near <= t_far {
            t_near
        } else {
            Real::INFINITY
        }
    }

    /// Slab test against the node's box, widened by 2γ(3) so a hit on the box boundary is never
    /// lost to rounding (pbrt-v4), for a ray whose `inv_dir` is finite (so no slab distance is
    /// NaN). Compare-and-select `min_r`/`max_r`: wasm has no minNum instruction. Returns the
    /// entry distance (≥ 0), or +∞ for a miss.
    #[inline(always)]
    #[cfg(not(lanes_v128))]
    fn entry_fast(node: &Node, origin: BoxV, inv_dir: BoxV, t_max: Real) -> Real {
        let t0 = (V3::from(node.min) - origin) * inv_dir;
        let t1 = (V3::from(node.max) - origin) * inv_dir;
        let near = real::vmin(t0, t1);
        let far = real::vmax(t0, t1) * (1.0 + 2.0 * gamma(3));
        let t_near = real::max_r(real::max_elem(near), 0.0);
        let t_far = real::min_r(real::min_elem(far), t_max);
        if t_near <= t_far {
            t_near
        } else {
            Real::INFINITY
        }
    }

    /// `entry_fast` when `FINITE` (`inv_dir` has no infinite component), else `entry_careful`.
    #[inline(always)]
    fn entry<const FINITE: bool>(node: &Node, origin: BoxV, inv_dir: BoxV, t_max: Real) -> Real {
        if FINITE {
            Self::entry_fast(node, origin, inv_dir, t_max)
        } else {
            Self::entry_careful(node, V3::from(origin), V3::from(inv_dir), t_max)
        }
    }

    /// The nearest candidate among the BVH's primitives with `t < t_max` (not yet finished).
    /// Both children's boxes are tested at their parent; the nearer entered child is visited
    /// first and the other is stacked with its entry distance, skipped when popped if a hit
    /// nearer than that has been found since.
    #[inline]
    pub fn closest(&self, ray: &Ray, t_max: Real, conservative: bool) -> Option<(Candidate, u32)> {
        if self.nodes.is_empty() || !(ray.origin.is_finite() && ray.dir.is_finite()) {
            return None;
        }
        let inv_dir = V3::ONE / ray.dir;
        if inv_dir.is_finite() {
            self.closest_with::<true>(ray, inv_dir, t_max, conservative)
        } else {
            self.closest_with::<false>(ray, inv_dir, t_max, conservative)
        }
    }

    #[inline(always)]
    fn closest_with<const FINITE: bool>(
        &self,
        ray: &Ray,
        inv_dir: V3,
        t_max: Real,
        conservative: bool,
    ) -> Option<(Candidate, u32)> {
        let inv_dir = BoxV::from(inv_dir);
        let origin = BoxV::from(ray.origin);
        let mut shear = None;
        let mut best: Option<(Candidate, u32)> = None;
        let mut t_best = t_max;
        if Self::entry::<FINITE>(&self.nodes[0], origin, inv_dir, t_best) == Real::INFINITY {
            return None;
        }
        // Not zero-filled: 512 bytes per ray cost a `memset` call (2 % of a frame). Entries below
        // `sp` are always written before they are read.
        let mut stack = [MaybeUninit::<(u32, Real)>::uninit(); STACK];
        let mut sp = 0usize;
        let mut index = 0usize;
        loop {
            let node = &self.nodes[index];
            if node.count > 0 {
                let first = node.first as usize;
                let last = first + node.count as usize;
                for (k, shape) in self.shapes[first..last].iter().enumerate() {
                    if let Some(h) = shape.candidate_sheared(ray, &mut shear, t_best, conservative)
                    {
                        t_best = h.t;
                        best = Some((h, self.order[first + k]));
                    }
                }
            } else {
                let (a, b) = (index + 1, node.first as usize);
                let ta = Self::entry::<FINITE>(&self.nodes[a], origin, inv_dir, t_best);
                let tb = Self::entry::<FINITE>(&self.nodes[b], origin, inv_dir, t_best);
                let (near, t_near, far, t_far) = if ta <= tb {
                    (a, ta, b, tb)
                } else {
                    (b, tb, a, ta)
                };
                if t_near != Real::INFINITY {
                    if t_far != Real::INFINITY {
                        stack[sp] = MaybeUninit::new((far as u32, t_far));
                        sp += 1;
                    }
                    index = near;
                    continue;
                }
            }
            // Pop the next stacked node that can still hold a hit nearer than the best so far.
            loop {
                if sp == 0 {
                    return best;
                }
                sp -= 1;
                // SAFETY: `stack[sp]` was written by the push that raised `sp` above it.
                let (i, t) = unsafe { stack[sp].assume_init() };
                if t <= t_best {
                    index = i as usize;
                    break;
                }
            }
        }
    }

    /// Whether any BVH primitive lies on the ray with `t < t_max`; stops at the first found.
    #[inline]
    pub fn any_hit(&self, ray: &Ray, t_max: Real, conservative: bool) -> bool {
        if self.nodes.is_empty() || !(ray.origin.is_finite() && ray.dir.is_finite()) {
            return false;
        }
        let inv_dir = V3::ONE / ray.dir;
        if inv_dir.is_finite() {
            self.any_hit_with::<true>(ray, inv_dir, t_max, conservative)
        } else {
            self.any_hit_with::<false>(ray, inv_dir, t_max, conservative)
        }
    }

    #[inline(always)]
    fn any_hit_with<const FINITE: bool>(
        &self,
        ray: &Ray,
        inv_dir: V3,
        t_max: Real,
        conservative: bool,
    ) -> bool {
        let inv_dir = BoxV::from(inv_dir);
        let origin = BoxV::from(ray.origin);
        let mut shear = None;
        let mut stack = [0u32; STACK];
        let mut sp = 0usize;
        let mut index = 0usize;
        loop {
            let node = &self.nodes[index];
            if Self::entry::<FINITE>(node, origin, inv_dir, t_max) != Real::INFINITY {
                if node.count > 0 {
                    let first = node.first as usize;
                    for shape in &self.shapes[first..first + node.count as usize] {
                        if shape
                            .candidate_sheared(ray, &mut shear, t_max, conservative)
                            .is_some()
                        {
                            return true;
                        }
                    }
                } else {
                    stack[sp] = node.first;
                    sp += 1;
                    index += 1;
                    continue;
                }
            }
            if sp == 0 {
                return false;
            }
            sp -= 1;
            index = stack[sp] as usize;
        }
    }
}

#[cfg(test)]
mod tests {
    /// Up to 2^23 primitives the median depth is the fixed 40 (the trees of every scene so far are
    /// unchanged); past it, it drops so that 40 SAH levels plus the halvings by count to leaves of
    /// `MAX_LEAF` never outgrow the traversal stack, whatever the count.
    #[test]
    fn the_median_depth_keeps_every_tree_inside_the_stack() {
        use super::{median_depth, MAX_LEAF, MEDIAN_BELOW_DEPTH, STACK};
        for n in [1, 4, 5, 1000, 1 << 20, 1 << 22, 1 << 23] {
            assert_eq!(median_depth(n), MEDIAN_BELOW_DEPTH, "{n}");
        }
        for n in [
            1usize,
            5,
            1 << 23,
            (1 << 23) + 1,
            1 << 26,
            1 << 32,
            usize::MAX / 2,
        ] {
            // Halving n by count reaches leaves of MAX_LEAF after this many levels.
            let (mut m, mut levels) = (n, 0);
            while m > MAX_LEAF {
                m = m.div_ceil(2);
                levels += 1;
            }
            assert!(
                median_depth(n) + levels <= STACK - 2,
                "{n}: {}",
                median_depth(n)
            );
        }
    }
}
