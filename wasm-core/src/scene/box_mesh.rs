//! A box as the 12-triangle closed mesh the lecture builds thick objects from: two
//! counter-clockwise triangles per face, seen from outside, so every front faces out.

/// Vertices (8) and triangles (12) of the axis-aligned box `[min, max]`.
pub fn box_triangles(min: [f64; 3], max: [f64; 3]) -> (Vec<[f64; 3]>, Vec<[usize; 3]>) {
    // Corner index bit k set means "max" along axis k.
    let corner =
        |i: usize| -> [f64; 3] { [0, 1, 2].map(|k| if i >> k & 1 == 1 { max[k] } else { min[k] }) };
    let positions: Vec<[f64; 3]> = (0..8).map(corner).collect();
    let mut triangles = Vec::with_capacity(12);
    for k in 0..3 {
        // Tangent axes with u × v = +e_k.
        let u = (k + 1) % 3;
        let v = (k + 2) % 3;
        for side in [0usize, 1] {
            let base = side << k;
            let c = |a: usize, b: usize| base | (a << u) | (b << v);
            let (c00, c10, c11, c01) = (c(0, 0), c(1, 0), c(1, 1), c(0, 1));
            if side == 1 {
                // Outward normal +e_k: counter-clockwise around it is 00 → 10 → 11 → 01.
                triangles.push([c00, c10, c11]);
                triangles.push([c00, c11, c01]);
            } else {
                // Outward normal −e_k: the reverse order.
                triangles.push([c00, c11, c10]);
                triangles.push([c00, c01, c11]);
            }
        }
    }
    (positions, triangles)
}
