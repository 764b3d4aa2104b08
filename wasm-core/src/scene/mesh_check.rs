//! Is a triangle mesh a thick object? The lecture's rule: a closed surface of counter-clockwise
//! triangles whose fronts all face out. Closed and consistently oriented means every edge is used
//! exactly once in each direction; the sign of the enclosed volume tells outward from inward.

use std::collections::HashMap;

#[derive(Debug, Clone, PartialEq)]
pub struct MeshCheck {
    /// Every edge is shared by exactly two triangles.
    pub closed: bool,
    /// No edge is traversed twice in the same direction (no flipped triangle).
    pub consistent: bool,
    /// Number of edges used by one triangle only (holes).
    pub boundary_edges: usize,
    /// Triangles whose orientation disagrees with a neighbour's (first few).
    pub flipped_examples: Vec<usize>,
    /// Signed volume enclosed (positive when fronts face out); meaningful only when closed.
    pub signed_volume: f64,
}

pub fn check(positions: &[[f64; 3]], triangles: &[[usize; 3]]) -> MeshCheck {
    // Directed edge (a, b) → (count, first triangle using it).
    let mut directed: HashMap<(usize, usize), (u32, usize)> = HashMap::new();
    for (ti, t) in triangles.iter().enumerate() {
        for (a, b) in [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])] {
            directed.entry((a, b)).or_insert((0, ti)).0 += 1;
        }
    }
    let mut boundary_edges = 0;
    let mut closed = true;
    let mut consistent = true;
    let mut flipped_examples = Vec::new();
    for (&(a, b), &(count, ti)) in &directed {
        let reverse = directed.get(&(b, a)).map_or(0, |r| r.0);
        if count > 1 {
            consistent = false;
            if flipped_examples.len() < 3 && !flipped_examples.contains(&ti) {
                flipped_examples.push(ti);
            }
        }
        if count + reverse != 2 {
            closed = false;
            if count + reverse == 1 {
                boundary_edges += 1;
            }
        }
    }
    flipped_examples.sort_unstable();
    let mut signed_volume = 0.0;
    for t in triangles {
        let [p0, p1, p2] = t.map(|i| glam::DVec3::from(positions[i]));
        signed_volume += p0.dot(p1.cross(p2)) / 6.0;
    }
    MeshCheck {
        closed,
        consistent,
        boundary_edges,
        flipped_examples,
        signed_volume,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::box_mesh::box_triangles;

    #[test]
    fn a_box_is_closed_consistent_and_outward() {
        let (p, t) = box_triangles([-1.0, -2.0, -3.0], [1.0, 2.0, 3.0]);
        let c = check(&p, &t);
        assert!(c.closed && c.consistent, "{c:?}");
        assert!((c.signed_volume - 48.0).abs() < 1e-9, "{c:?}");
    }

    #[test]
    fn a_flipped_triangle_is_found_and_a_missing_one_opens_the_mesh() {
        let (p, mut t) = box_triangles([0.0; 3], [1.0; 3]);
        t[3].swap(1, 2);
        let c = check(&p, &t);
        assert!(!c.consistent);
        assert!(!c.flipped_examples.is_empty());
        let (p, mut t) = box_triangles([0.0; 3], [1.0; 3]);
        t.pop();
        let c = check(&p, &t);
        assert!(!c.closed);
        assert_eq!(c.boundary_edges, 3);
    }
}
