//! Mirror reflection and Snell's law, in the lecture's notation.

use crate::real::{Real, V3};

/// `d − 2(d·N)N`: the mirror direction of unit `d` about unit `n`.
#[inline]
pub fn reflect(d: V3, n: V3) -> V3 {
    (d - 2.0 * d.dot(n) * n).normalize()
}

/// What Snell's law says at one interface, for a unit direction `d` arriving at a surface whose
/// unit normal `n` faces the ray's start (`d·n ≤ 0`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Refraction {
    /// `β = n_in / n_out`.
    pub beta: Real,
    /// `cos θin = −d·N`, clamped to [0, 1].
    pub cos_in: Real,
    /// `sin² θout = β² (1 − cos² θin)`; greater than 1 means total internal reflection.
    pub sin2_out: Real,
    /// The transmitted direction, or `None` under total internal reflection.
    pub dir: Option<V3>,
}

/// Snell's law: `n_in sin θin = n_out sin θout`. TIR is decided before any square root, and the
/// cosines are clamped so a grazing ray (cos θin slightly out of [0, 1] by rounding) yields no NaN.
#[inline]
pub fn refract(d: V3, n: V3, n_in: Real, n_out: Real) -> Refraction {
    let beta = n_in / n_out;
    let cos_in = (-d.dot(n)).clamp(0.0, 1.0);
    let sin2_in = (1.0 - cos_in * cos_in).max(0.0);
    let sin2_out = beta * beta * sin2_in;
    if !(sin2_out <= 1.0) {
        return Refraction {
            beta,
            cos_in,
            sin2_out,
            dir: None,
        };
    }
    let cos_out = (1.0 - sin2_out).max(0.0).sqrt();
    let t = beta * d + (beta * cos_in - cos_out) * n;
    Refraction {
        beta,
        cos_in,
        sin2_out,
        dir: Some(t.normalize()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normal_incidence_goes_straight_through() {
        let r = refract(-V3::Y, V3::Y, 1.0, 1.5);
        let t = r.dir.unwrap();
        assert!((t - (-V3::Y)).length() < 1e-6, "{t:?}");
    }

    #[test]
    fn reflection_mirrors_about_the_normal() {
        let d = V3::new(1.0, -1.0, 0.0).normalize();
        let r = reflect(d, V3::Y);
        assert!((r - V3::new(1.0, 1.0, 0.0).normalize()).length() < 1e-6);
    }
}
