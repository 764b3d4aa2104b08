//! The scene's closest-hit query for a packet of four rays (a 2×2 pixel block's primary rays):
//! `Scene::closest_hit4` gives each lane exactly what `Scene::closest_hit` gives its ray alone
//! (same primitive, the same hit bit for bit), with the BVH walked once for the packet
//! (`accel/bvh4_packet.rs`). The unbounded primitives (`Scene::loose`) are tested lane by lane
//! first, as `closest_hit_with` does, so each lane enters the BVH with the same best distance.
//! This is the packet entry a renderer calls for primary rays; secondary rays stay single.

use crate::geometry::{Candidate, GeomHit, Ray};
use crate::real::Real;
use crate::scene::Scene;

/// A lane's result: `Scene::closest_hit`'s.
pub type LaneGeomHit = Option<(GeomHit, u32)>;

impl Scene {
    /// `closest_hit` for each lane of `active` (a mask of `0..4`); the other lanes `None`.
    #[inline]
    pub fn closest_hit4(&self, rays: &[Ray; 4], t_max: [Real; 4], active: u32) -> [LaneGeomHit; 4] {
        self.closest_hit4_with(rays, t_max, active, true)
    }

    /// `closest_hit_with` for each lane of `active`; the other lanes `None`.
    pub fn closest_hit4_with(
        &self,
        rays: &[Ray; 4],
        t_max: [Real; 4],
        active: u32,
        conservative: bool,
    ) -> [LaneGeomHit; 4] {
        let active = active & 0xF;
        let mut best: [Option<(Candidate, u32)>; 4] = [None; 4];
        let mut t_best = t_max;
        for l in (0..4).filter(|l| active & (1 << l) != 0) {
            for &i in &self.loose {
                if let Some(c) =
                    self.prims[i as usize]
                        .shape
                        .candidate(&rays[l], t_best[l], conservative)
                {
                    t_best[l] = c.t;
                    best[l] = Some((c, i));
                }
            }
        }
        if let Some(bvh) = &self.bvh {
            let hits = bvh.closest4(rays, t_best, active, conservative);
            for (b, h) in best.iter_mut().zip(hits) {
                if h.is_some() {
                    *b = h;
                }
            }
        }
        std::array::from_fn(|l| {
            let (c, i) = best[l]?;
            self.prims[i as usize]
                .shape
                .finish(&rays[l], &c)
                .map(|h| (h, i))
        })
    }
}
