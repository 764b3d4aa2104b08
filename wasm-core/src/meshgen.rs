//! Procedural meshes for tests and benchmarks: closed, counter-clockwise seen from outside.

use std::collections::HashMap;

pub type Mesh = (Vec<[f64; 3]>, Vec<[usize; 3]>);

/// A unit icosahedron subdivided `subdivisions` times (20·4^s triangles), vertices on the sphere
/// of `radius` around `center`.
pub fn icosphere(subdivisions: u32, center: [f64; 3], radius: f64) -> Mesh {
    let t = (1.0 + 5f64.sqrt()) / 2.0;
    let mut pos: Vec<[f64; 3]> = vec![
        [-1.0, t, 0.0],
        [1.0, t, 0.0],
        [-1.0, -t, 0.0],
        [1.0, -t, 0.0],
        [0.0, -1.0, t],
        [0.0, 1.0, t],
        [0.0, -1.0, -t],
        [0.0, 1.0, -t],
        [t, 0.0, -1.0],
        [t, 0.0, 1.0],
        [-t, 0.0, -1.0],
        [-t, 0.0, 1.0],
    ];
    let mut tris: Vec<[usize; 3]> = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    let normalize = |p: [f64; 3]| {
        let l = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
        [p[0] / l, p[1] / l, p[2] / l]
    };
    for p in pos.iter_mut() {
        *p = normalize(*p);
    }
    for _ in 0..subdivisions {
        let mut mid: HashMap<(usize, usize), usize> = HashMap::new();
        let mut next = Vec::with_capacity(tris.len() * 4);
        let mut midpoint = |a: usize, b: usize, pos: &mut Vec<[f64; 3]>| -> usize {
            let key = (a.min(b), a.max(b));
            *mid.entry(key).or_insert_with(|| {
                let (p, q) = (pos[a], pos[b]);
                pos.push(normalize([
                    (p[0] + q[0]) / 2.0,
                    (p[1] + q[1]) / 2.0,
                    (p[2] + q[2]) / 2.0,
                ]));
                pos.len() - 1
            })
        };
        for [a, b, c] in tris {
            let ab = midpoint(a, b, &mut pos);
            let bc = midpoint(b, c, &mut pos);
            let ca = midpoint(c, a, &mut pos);
            next.extend([[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
        }
        tris = next;
    }
    let pos = pos
        .into_iter()
        .map(|p| {
            [
                center[0] + radius * p[0],
                center[1] + radius * p[1],
                center[2] + radius * p[2],
            ]
        })
        .collect();
    (pos, tris)
}

/// A torus around the y axis through `center`: tube radius `minor`, ring radius `major`,
/// `nu` segments around the ring and `nv` around the tube (2·nu·nv triangles).
pub fn torus(center: [f64; 3], major: f64, minor: f64, nu: usize, nv: usize) -> Mesh {
    let mut pos = Vec::with_capacity(nu * nv);
    for i in 0..nu {
        let u = i as f64 / nu as f64 * std::f64::consts::TAU;
        for j in 0..nv {
            let v = j as f64 / nv as f64 * std::f64::consts::TAU;
            let r = major + minor * v.cos();
            pos.push([
                center[0] + r * u.cos(),
                center[1] + minor * v.sin(),
                center[2] + r * u.sin(),
            ]);
        }
    }
    let idx = |i: usize, j: usize| (i % nu) * nv + (j % nv);
    let mut tris = Vec::with_capacity(2 * nu * nv);
    for i in 0..nu {
        for j in 0..nv {
            let (a, b, c, d) = (idx(i, j), idx(i + 1, j), idx(i + 1, j + 1), idx(i, j + 1));
            tris.push([a, c, b]);
            tris.push([a, d, c]);
        }
    }
    (pos, tris)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::mesh_check::check;

    #[test]
    fn generated_meshes_are_closed_and_face_out() {
        for (name, (p, t)) in [
            ("icosphere", icosphere(2, [1.0, 2.0, 3.0], 2.0)),
            ("torus", torus([0.0; 3], 2.0, 0.5, 24, 12)),
        ] {
            let c = check(&p, &t);
            assert!(c.closed && c.consistent, "{name}: {c:?}");
            assert!(
                c.signed_volume > 0.0,
                "{name}: inside out ({})",
                c.signed_volume
            );
        }
        assert_eq!(icosphere(3, [0.0; 3], 1.0).1.len(), 20 * 64);
    }
}
