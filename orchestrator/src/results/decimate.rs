//! Fewer points for drawing a curve without losing what the eye sees: per bucket of consecutive
//! samples (a pixel column of a plot, a time slot of the view's charts) its minimum and its
//! maximum, in time order, so every peak survives. For drawing only: results keep every row.

/// The indices to draw of `values` (sampled at increasing `xs`), the x range cut into `buckets`
/// equal buckets: per bucket the indices of its minimum and maximum, in x order. Non-finite
/// values are left out. At most 2 × buckets samples: all the finite ones.
pub fn min_max_indices(xs: &[f64], values: &[f64], buckets: usize) -> Vec<usize> {
    let n = xs.len().min(values.len());
    let finite = |i: &usize| values[*i].is_finite() && xs[*i].is_finite();
    if n <= 2 * buckets.max(1) {
        return (0..n).filter(finite).collect();
    }
    let (x0, x1) = (xs[0], xs[n - 1]);
    let width = (x1 - x0) / buckets as f64;
    let mut out = Vec::with_capacity(2 * buckets + 2);
    let mut start = 0;
    while start < n {
        // The bucket of sample `start`, and every following sample in the same bucket.
        let bucket = if width > 0.0 {
            (((xs[start] - x0) / width) as usize).min(buckets - 1)
        } else {
            0
        };
        let mut end = start + 1;
        while end < n
            && (width <= 0.0 || (((xs[end] - x0) / width) as usize).min(buckets - 1) == bucket)
        {
            end += 1;
        }
        let mut lo: Option<usize> = None;
        let mut hi: Option<usize> = None;
        for i in (start..end).filter(finite) {
            if lo.is_none_or(|l| values[i] < values[l]) {
                lo = Some(i);
            }
            if hi.is_none_or(|h| values[i] > values[h]) {
                hi = Some(i);
            }
        }
        if let (Some(lo), Some(hi)) = (lo, hi) {
            out.push(lo.min(hi));
            if lo != hi {
                out.push(lo.max(hi));
            }
        }
        start = end;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn peaks_survive_and_points_are_bounded() {
        let xs: Vec<f64> = (0..100_000).map(|k| k as f64 * 1e-3).collect();
        let mut v: Vec<f64> = xs.iter().map(|t| (t * 3.0).sin()).collect();
        v[54_321] = 7.0; // one-sample spike
        v[77_777] = -9.0;
        v[100] = f64::NAN;
        let kept = min_max_indices(&xs, &v, 900);
        assert!(kept.len() <= 2 * 900);
        assert!(kept.contains(&54_321) && kept.contains(&77_777));
        assert!(!kept.contains(&100), "non-finite values are left out");
        assert!(kept.windows(2).all(|w| w[0] < w[1]), "in x order");
        // The extremes of the smooth part are within one bucket of the true ones.
        let max_kept = kept
            .iter()
            .filter(|&&i| i != 54_321)
            .map(|&i| v[i])
            .fold(f64::MIN, f64::max);
        assert!((max_kept - 1.0).abs() < 1e-3);
    }

    #[test]
    fn short_series_are_kept_whole() {
        let xs = [0.0, 1.0, 2.0];
        let v = [1.0, f64::INFINITY, 3.0];
        assert_eq!(min_max_indices(&xs, &v, 10), vec![0, 2]);
        assert!(min_max_indices(&[], &[], 10).is_empty());
    }
}
