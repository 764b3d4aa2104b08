//! The power in the lecture's specular term, `max(0, R·V)^shininess`.

use crate::real::Real;

/// `x^shininess` for `x` in [0, 1] and `shininess` in [0, 10^5] (the scene format's range).
///
/// An integer shininess (what scenes use) is raised by binary powering in f64: at most 34
/// multiplications, the same on every platform, where `powf` is a software routine in wasm (8 %
/// of a frame) and glibc's elsewhere, so native and wasm images could differ in the last bit.
/// Squaring doubles the relative error, so it grows to about `shininess` f64 roundings (≤ 10^-11
/// for 10^5): the result is `x^n` correctly rounded to f32 but for ties. `0^0 = 1`, as `powf` gives.
#[inline]
pub fn specular_power(x: Real, shininess: Real) -> Real {
    // Saturating cast; `shininess ≤ 10^5` keeps it exact for integers.
    let n = shininess as u32;
    if n as Real == shininess {
        pow_int(x, n)
    } else {
        x.powf(shininess)
    }
}

#[inline]
#[allow(clippy::unnecessary_cast)] // `as f64` is a no-op only in the f64 build
fn pow_int(x: Real, mut n: u32) -> Real {
    let mut x = x as f64;
    let mut r = 1.0f64;
    while n > 0 {
        if n & 1 == 1 {
            r *= x;
        }
        n >>= 1;
        if n > 0 {
            x *= x;
        }
    }
    r as Real
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn agrees_with_powf_within_its_bound() {
        for &s in &[0.0, 1.0, 2.0, 7.0, 20.0, 40.0, 120.0, 200.0, 1000.0, 1e5] {
            for i in 0..=1000 {
                let x = i as Real / 1000.0;
                let got = specular_power(x, s);
                let want = (x as f64).powf(s as f64);
                // One rounding to Real, plus the f64 error (≤ 10^-11 relative).
                let bound = (Real::EPSILON as f64) * want + 1e-11 * want + 1e-40;
                assert!(
                    (got as f64 - want).abs() <= bound,
                    "{x}^{s}: {got} vs {want}"
                );
            }
        }
        assert_eq!(specular_power(0.0, 0.0), 1.0);
        assert_eq!(specular_power(0.0, 3.0), 0.0);
        assert_eq!(specular_power(0.5, 2.5), (0.5 as Real).powf(2.5));
    }
}
