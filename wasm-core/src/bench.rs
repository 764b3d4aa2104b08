//! Speed against error: comparing a render with a reference image and finding the settings that
//! no other setting beats on both time and error (the Pareto front). Pure functions; the
//! `raytree bench` command does the timing and I/O.

use serde::Serialize;

/// How far an 8-bit RGBA image is from a reference of the same size, over the RGB channels.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ImageError {
    /// The largest difference of any channel, in 8-bit levels.
    pub max_diff: u8,
    /// Root-mean-square difference over all RGB channels, in 8-bit levels.
    pub rmse: f64,
    /// Share of pixels (0…1) with some channel more than one level off.
    pub share_over_one: f64,
}

/// Compares two RGBA8 buffers of equal length (alpha is ignored).
pub fn image_error(actual: &[u8], reference: &[u8]) -> ImageError {
    assert_eq!(actual.len(), reference.len(), "images differ in size");
    let mut max_diff = 0u8;
    let mut sum_sq = 0f64;
    let mut over = 0usize;
    let pixels = actual.len() / 4;
    for (a, r) in actual.chunks_exact(4).zip(reference.chunks_exact(4)) {
        let mut worst = 0u8;
        for c in 0..3 {
            let d = a[c].abs_diff(r[c]);
            worst = worst.max(d);
            sum_sq += (d as f64) * (d as f64);
        }
        max_diff = max_diff.max(worst);
        if worst > 1 {
            over += 1;
        }
    }
    let n = (pixels * 3).max(1) as f64;
    ImageError {
        max_diff,
        rmse: (sum_sq / n).sqrt(),
        share_over_one: over as f64 / pixels.max(1) as f64,
    }
}

/// For each (time, error) point, whether no other point is at least as good on both and strictly
/// better on one.
pub fn pareto_front(points: &[(f64, f64)]) -> Vec<bool> {
    points
        .iter()
        .map(|&(t, e)| {
            !points
                .iter()
                .any(|&(t2, e2)| t2 <= t && e2 <= e && (t2 < t || e2 < e))
        })
        .collect()
}

/// The median of a non-empty list of timings.
pub fn median(values: &mut [f64]) -> f64 {
    values.sort_by(|a, b| a.total_cmp(b));
    let n = values.len();
    if n % 2 == 1 {
        values[n / 2]
    } else {
        0.5 * (values[n / 2 - 1] + values[n / 2])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn error_of_identical_images_is_zero_and_counts_levels() {
        let a = vec![10u8, 20, 30, 255, 0, 0, 0, 255];
        assert_eq!(image_error(&a, &a).max_diff, 0);
        let mut b = a.clone();
        b[0] = 13;
        let e = image_error(&b, &a);
        assert_eq!(e.max_diff, 3);
        assert!((e.rmse - (9.0f64 / 6.0).sqrt()).abs() < 1e-12);
        assert_eq!(e.share_over_one, 0.5);
    }

    #[test]
    fn pareto_keeps_only_undominated_points() {
        let pts = [(1.0, 5.0), (2.0, 1.0), (3.0, 1.0), (1.5, 6.0), (0.5, 9.0)];
        assert_eq!(pareto_front(&pts), vec![true, true, false, false, true]);
    }

    #[test]
    fn median_of_odd_and_even_lists() {
        assert_eq!(median(&mut [3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(&mut [4.0, 1.0, 2.0, 3.0]), 2.5);
    }
}
