//! Mirror reflection and Snell's law, in the lecture's notation.

use crate::real::{Real, V3};

/// `d − 2(d·N)N`: the mirror direction of unit `d` about unit `n`.
#[inline]
pub fn reflect(d: V3, n: V3) -> V3 {
    crate::real::unit(d - 2.0 * d.dot(n) * n)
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
///
/// The TIR test is `β²(1 − cos²θin) > 1` decided (nearly) exactly for the `beta` and `cos_in` it
/// reports, and `cos θout` comes from the same accurate `1 − sin²θout`: see `snell_excess`.
#[inline]
pub fn refract(d: V3, n: V3, n_in: Real, n_out: Real) -> Refraction {
    let beta = n_in / n_out;
    let cos_in = (-d.dot(n)).clamp(0.0, 1.0);
    let excess = snell_excess(beta, cos_in);
    // NaN (a NaN direction or normal) fails `<= 0`: no transmitted ray rather than a NaN one.
    if !(excess <= 0.0) {
        let mut sin2_out = (1.0 + excess) as Real;
        // Rounding can bring a value just above 1 down to 1; keep `sin2_out > 1 ⇔ TIR`.
        if sin2_out <= 1.0 {
            sin2_out = crate::real::next_up(1.0);
        }
        return Refraction {
            beta,
            cos_in,
            sin2_out,
            dir: None,
        };
    }
    let sin2_out = (1.0 + excess) as Real;
    // cos²θout = 1 − sin²θout = −excess, without a second cancellation.
    let cos_out = (-excess).sqrt() as Real;
    let t = beta * d + (beta * cos_in - cos_out) * n;
    Refraction {
        beta,
        cos_in,
        sin2_out,
        dir: Some(crate::real::unit(t)),
    }
}

/// `β²(1 − cos²) − 1`, whose sign decides total internal reflection (positive: TIR).
///
/// In f32, `1 − cos²` cancels badly near grazing and near 1: with β = 1.0001 the f32 test was
/// off by up to ~2000 ulps of the cosine, and for β = 1.5 by a few (hard case 6: 6013 of 66138
/// decisions near the critical angle differed from the exact predicate). Here it is evaluated
/// in f64 with error-free transformations: β² and cos² as exact double-f64 products (Dekker
/// residuals; for f32 inputs the low parts are 0), the rounding of `1 − cos²` recovered by
/// Fast2Sum, that of the product by its Dekker residual, and `p − 1` exact near the boundary
/// (Sterbenz): the sign is exact but for terms of relative size ~2^-100 (f64 build) or exactly
/// (f32 build, checked against integer arithmetic in hard case 6).
#[inline]
#[allow(clippy::unnecessary_cast)] // `as f64` is a no-op only in the f64 build
fn snell_excess(beta: Real, cos_in: Real) -> f64 {
    let b = beta as f64;
    let c = cos_in as f64;
    let b2 = b * b;
    let c2 = c * c;
    // f32 inputs have 24-bit significands, so their f64 squares are exact: no residual to find.
    #[cfg(not(feature = "f64"))]
    let (b2_lo, c2_lo) = (0.0, 0.0);
    #[cfg(feature = "f64")]
    let (b2_lo, c2_lo) = (product_error(b, b, b2), product_error(c, c, c2));
    let s = 1.0 - c2;
    let s_lo = (-c2 - (s - 1.0)) - c2_lo;
    let p = b2 * s;
    let p_lo = product_error(b2, s, p) + (b2 * s_lo + b2_lo * s);
    (p - 1.0) + p_lo
}

/// `a·b − p` exactly, for `p = fl(a·b)`, by Dekker's product with Veltkamp's splitting (exact
/// unless `a·b` over- or underflows; here |a·b| ≤ 10^8). Not `mul_add`: neither wasm32 nor
/// baseline x86-64 has an FMA instruction, and wasm's software `fma` was 4 % of a frame.
#[inline]
fn product_error(a: f64, b: f64, p: f64) -> f64 {
    // 2^27 + 1 splits a 53-bit significand into two halves of at most 26 bits.
    const SPLIT: f64 = 134_217_729.0;
    let split = |x: f64| {
        let c = SPLIT * x;
        let hi = c - (c - x);
        (hi, x - hi)
    };
    let (a_hi, a_lo) = split(a);
    let (b_hi, b_lo) = split(b);
    ((a_hi * b_hi - p) + a_hi * b_lo + a_lo * b_hi) + a_lo * b_lo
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
    fn dekker_product_error_is_exact() {
        // (1 + 2^-30)^2 = 1 + 2^-29 + 2^-60: the f64 product drops the 2^-60.
        let a = 1.0 + 2f64.powi(-30);
        let p = a * a;
        assert_eq!(product_error(a, a, p), 2f64.powi(-60));
        let (x, y) = (0.1f64, 1.7f64);
        assert_eq!(product_error(x, y, x * y), x.mul_add(y, -(x * y)));
    }

    #[test]
    fn reflection_mirrors_about_the_normal() {
        let d = crate::real::unit(V3::new(1.0, -1.0, 0.0));
        let r = reflect(d, V3::Y);
        assert!((r - crate::real::unit(V3::new(1.0, 1.0, 0.0))).length() < 1e-6);
    }
}
