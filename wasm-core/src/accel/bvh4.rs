//! The 4-wide BVH the tracer traverses: the binary SAH tree (`bvh.rs`) collapsed so each node
//! holds up to four children's boxes side by side (`Boxes4`), tested in one 4-lane slab test
//! (`slab4.rs`). The collapse keeps the SAH build's boxes and leaves as they are; it only removes
//! binary levels: a node's children start as the binary node's two, and while fewer than four,
//! the child with the largest surface area that is an inner node is replaced by its two children
//! (the bigger a box, the likelier a ray enters it, so its level is the one most worth skipping).
//! Leaves and their shapes keep the binary tree's leaf order.

use super::bvh::{Bvh, Node};
use super::slab4::Boxes4;
use crate::geometry::sphere4::Sphere4;
use crate::geometry::triangle4::{self, Tri4};
use crate::geometry::Shape;
use crate::real::{to_world, Real, V3};

/// One child of a `Node4`: an inner node (`count == 0`; `index` into `Bvh4::nodes`) or a leaf of
/// `count` shapes from `index` (into `Bvh4::shapes`).
#[derive(Debug, Clone, Copy)]
pub struct Child {
    pub index: u32,
    pub count: u32,
    /// For a leaf of triangles only or of spheres only, where packs are built
    /// (`triangle4::ENABLED`): its first pack (`count.div_ceil(4)` of them, in the leaf's order)
    /// in `Bvh4::packs`, or with `SPHERE_PACKS` set in `Bvh4::spheres`; else `NO_PACKS`.
    /// Read it with `Child::leaf_packs`.
    pub packs: u32,
}

pub const NO_PACKS: u32 = u32::MAX;

/// The flag in `Child::packs` for sphere packs (the node stays 12 bytes a child: a leaf is of
/// one kind, and fewer than 2³¹ packs fit in memory anyway).
pub const SPHERE_PACKS: u32 = 1 << 31;

/// The fewest spheres a leaf is packed with.
const MIN_SPHERE_PACK: usize = 3;

/// How a leaf's shapes are stored for its test.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LeafPacks {
    /// Shape by shape from `Bvh4::shapes` (mixed leaves, and targets without packs).
    None,
    /// Triangle packs from this index in `Bvh4::packs`.
    Triangles(usize),
    /// Sphere packs from this index in `Bvh4::spheres`.
    Spheres(usize),
}

impl Child {
    /// How this child's shapes are stored (`None` for an inner node too).
    #[inline(always)]
    pub fn leaf_packs(self) -> LeafPacks {
        if !triangle4::ENABLED || self.packs == NO_PACKS {
            LeafPacks::None
        } else if self.packs & SPHERE_PACKS != 0 {
            LeafPacks::Spheres((self.packs & !SPHERE_PACKS) as usize)
        } else {
            LeafPacks::Triangles(self.packs as usize)
        }
    }
}

/// Up to four children: lanes `0..n` of `boxes` and `child` are used.
#[derive(Debug, Clone, Copy)]
#[repr(C, align(16))]
pub struct Node4 {
    pub boxes: Boxes4,
    pub child: [Child; 4],
    /// Children in use (1 to 4); `lanes` is the mask of their lanes.
    pub n: u32,
    pub lanes: u32,
}

#[derive(Debug, Clone)]
pub struct Bvh4 {
    /// Node 0 is the root (for a binary tree that is one leaf: one node with that leaf as its
    /// only child, so the root's box is tested like any other).
    pub(super) nodes: Vec<Node4>,
    /// Indices into the scene's `prims`, in leaf order.
    pub(super) order: Vec<u32>,
    /// The shapes of `order`, in leaf order: a leaf's tests read one contiguous run.
    pub(super) shapes: Vec<Shape>,
    /// The triangles of the leaves of triangles, four to a pack (`Child::packs`).
    pub(super) packs: Vec<Tri4>,
    /// The spheres of the leaves of spheres, four to a pack (`Child::packs`, `SPHERE_PACKS`).
    pub(super) spheres: Vec<Sphere4>,
}

/// A binary node's surface area in f64 (finite for every finite box), for the collapse's choice.
fn area(node: &Node) -> f64 {
    let d = to_world(V3::from(node.max)) - to_world(V3::from(node.min));
    2.0 * (d.x * d.y + d.y * d.z + d.z * d.x)
}

impl Bvh4 {
    /// Builds the binary SAH tree over the bounded primitives among `prims` (the caller keeps
    /// the unbounded ones) and collapses it.
    pub fn build(prims: &[crate::geometry::Prim]) -> Bvh4 {
        Bvh4::collapse(Bvh::build(prims))
    }

    /// The 4-wide form of `bin` (which must have at least one node).
    pub fn collapse(bin: Bvh) -> Bvh4 {
        let mut out = Bvh4 {
            nodes: Vec::with_capacity(bin.nodes.len() / 2 + 1),
            order: Vec::new(),
            shapes: Vec::new(),
            packs: Vec::new(),
            spheres: Vec::new(),
        };
        if !bin.nodes.is_empty() {
            out.collapse_node(&bin.nodes, &bin.shapes, 0);
        }
        out.order = bin.order;
        out.shapes = bin.shapes;
        out
    }

    pub fn node_count(&self) -> usize {
        self.nodes.len()
    }

    /// Makes the 4-wide node for binary node `b` and, depth-first, those below it; returns its
    /// index. The recursion is as deep as the binary tree (under 64 levels: `bvh.rs`).
    fn collapse_node(&mut self, bin: &[Node], shapes: &[Shape], b: usize) -> u32 {
        let is_leaf = |k: usize| bin[k].count > 0;
        let mut kids: Vec<usize> = if is_leaf(b) {
            vec![b]
        } else {
            vec![b + 1, bin[b].first as usize]
        };
        while kids.len() < 4 {
            // The inner child with the largest area; the first of equals.
            let mut pick: Option<(usize, f64)> = None;
            for (i, &k) in kids.iter().enumerate() {
                if !is_leaf(k) && pick.is_none_or(|(_, a)| area(&bin[k]) > a) {
                    pick = Some((i, area(&bin[k])));
                }
            }
            let Some((i, _)) = pick else { break };
            let k = kids[i];
            kids[i] = k + 1;
            kids.insert(i + 1, bin[k].first as usize);
        }
        let index = self.nodes.len();
        self.nodes.push(Node4 {
            boxes: Boxes4 {
                min: [[Real::INFINITY; 4]; 3],
                max: [[Real::NEG_INFINITY; 4]; 3],
            },
            child: [Child {
                index: 0,
                count: 0,
                packs: NO_PACKS,
            }; 4],
            n: kids.len() as u32,
            lanes: (1u32 << kids.len()) - 1,
        });
        for (lane, &k) in kids.iter().enumerate() {
            let (lo, hi) = (V3::from(bin[k].min), V3::from(bin[k].max));
            let child = if is_leaf(k) {
                Child {
                    index: bin[k].first,
                    count: bin[k].count,
                    packs: self.pack_leaf(shapes, bin[k].first, bin[k].count),
                }
            } else {
                Child {
                    index: self.collapse_node(bin, shapes, k),
                    count: 0,
                    packs: NO_PACKS,
                }
            };
            let node = &mut self.nodes[index];
            for axis in 0..3 {
                node.boxes.min[axis][lane] = lo[axis];
                node.boxes.max[axis][lane] = hi[axis];
            }
            node.child[lane] = child;
        }
        index as u32
    }

    /// The packs of the leaf of `count` shapes from `first`, if packs are built here and the
    /// leaf holds triangles only or spheres only: its `Child::packs`, else `NO_PACKS`.
    fn pack_leaf(&mut self, shapes: &[Shape], first: u32, count: u32) -> u32 {
        if !triangle4::ENABLED {
            return NO_PACKS;
        }
        let leaf = &shapes[first as usize..(first + count) as usize];
        let tris: Vec<[V3; 3]> = leaf
            .iter()
            .filter_map(|s| match *s {
                Shape::Triangle { p, .. } => Some(p),
                _ => None,
            })
            .collect();
        if tris.len() == leaf.len() {
            let index = self.packs.len() as u32;
            self.packs.extend(tris.chunks(4).map(Tri4::new));
            return index;
        }
        let balls: Vec<(V3, Real)> = leaf
            .iter()
            .filter_map(|s| match *s {
                Shape::Sphere { center, radius } => Some((center, radius)),
                _ => None,
            })
            .collect();
        // Two spheres are tested faster one by one than as a pack of four lanes (bunny +1.5 %
        // instructions with its leaf of two as a pack).
        if balls.len() == leaf.len() && balls.len() >= MIN_SPHERE_PACK {
            let index = self.spheres.len() as u32;
            assert!(index < SPHERE_PACKS, "sphere packs past 2^31");
            self.spheres.extend(balls.chunks(4).map(Sphere4::new));
            return index | SPHERE_PACKS;
        }
        NO_PACKS
    }
}
