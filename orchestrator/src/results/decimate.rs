//! Fewer points for drawing a curve without losing what the eye sees: per bucket of consecutive
//! samples (a pixel column of a plot, a time slot of the view's charts) its extremes, in time
//! order, so every peak survives. For drawing only: results keep every row.
//!
//! Every kept point is a sample of the data (nothing is interpolated or averaged), so a drawn
//! curve never leaves the data's range; non-finite samples are never kept.

/// The bucket (of `buckets` equal ones over `x0..=x1`) of `x`; the last bucket is closed.
fn bucket_of(x: f64, x0: f64, x1: f64, buckets: usize) -> usize {
    let span = x1 - x0;
    if span > 0.0 {
        // `as` saturates: below x0 (or NaN) is bucket 0.
        (((x - x0) / span * buckets as f64) as usize).min(buckets - 1)
    } else {
        0
    }
}

/// The curve of `values` (sampled at increasing `xs`) to draw over `buckets` pixel columns: one
/// run of sample indices per stretch of consecutive finite samples (a non-finite value or time
/// ends a run: the gap stays a gap), and within a run, per bucket, the bucket's first sample,
/// its minimum, its maximum and its last sample in time order (the M4 reduction: a polyline
/// through them covers the same pixels per column as the polyline through every sample). Each
/// run keeps its first and last sample; at most 4 samples per bucket a run touches.
pub fn min_max_runs(xs: &[f64], values: &[f64], buckets: usize) -> Vec<Vec<usize>> {
    let n = xs.len().min(values.len());
    let finite = |i: usize| values[i].is_finite() && xs[i].is_finite();
    let buckets = buckets.max(1);
    let (Some(first), Some(last)) = (
        (0..n).find(|&i| xs[i].is_finite()),
        (0..n).rev().find(|&i| xs[i].is_finite()),
    ) else {
        return Vec::new();
    };
    let (x0, x1) = (xs[first], xs[last]);
    let mut runs = Vec::new();
    let mut i = 0;
    while i < n {
        if !finite(i) {
            i += 1;
            continue;
        }
        let start = i;
        while i < n && finite(i) {
            i += 1;
        }
        let mut run = Vec::new();
        let mut k = start;
        while k < i {
            let bucket = bucket_of(xs[k], x0, x1, buckets);
            let mut end = k + 1;
            while end < i && bucket_of(xs[end], x0, x1, buckets) == bucket {
                end += 1;
            }
            let (mut lo, mut hi) = (k, k);
            for j in k + 1..end {
                if values[j] < values[lo] {
                    lo = j;
                }
                if values[j] > values[hi] {
                    hi = j;
                }
            }
            let mut kept = [k, lo, hi, end - 1];
            kept.sort_unstable();
            for j in kept {
                if run.last() != Some(&j) {
                    run.push(j);
                }
            }
            k = end;
        }
        runs.push(run);
    }
    runs
}

/// The indices to draw of `values` (sampled at increasing `xs`), the x range cut into `buckets`
/// equal buckets: per bucket the indices of its minimum and maximum, in x order. Non-finite
/// values are left out (the curve is joined across them). At most 2 × buckets samples: all the
/// finite ones. The 3-D view's charts; the plots use [`min_max_runs`].
pub fn min_max_indices(xs: &[f64], values: &[f64], buckets: usize) -> Vec<usize> {
    let n = xs.len().min(values.len());
    let finite = |i: &usize| values[*i].is_finite() && xs[*i].is_finite();
    if n <= 2 * buckets.max(1) {
        return (0..n).filter(finite).collect();
    }
    let (x0, x1) = (xs[0], xs[n - 1]);
    let mut out = Vec::with_capacity(2 * buckets + 2);
    let mut start = 0;
    while start < n {
        // The bucket of sample `start`, and every following sample in the same bucket.
        let bucket = bucket_of(xs[start], x0, x1, buckets);
        let mut end = start + 1;
        while end < n && bucket_of(xs[end], x0, x1, buckets) == bucket {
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

    /// A small deterministic generator (no dependency): uniform in [0, 1).
    fn noise(n: usize, seed: u64) -> Vec<f64> {
        let mut s = seed;
        (0..n)
            .map(|_| {
                s = s
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                (s >> 11) as f64 / (1u64 << 53) as f64
            })
            .collect()
    }

    #[test]
    fn runs_keep_every_extreme_add_nothing_and_keep_gaps() {
        let n = 200_000;
        let xs: Vec<f64> = (0..n).map(|k| k as f64 * 1e-4).collect();
        let mut v = noise(n, 7);
        v[12_345] = 50.0;
        v[12_346] = -40.0;
        v[150_000] = 1e300;
        for x in &mut v[80_000..90_000] {
            *x = f64::NAN;
        }
        v[120_000] = f64::INFINITY;
        let buckets = 1000;
        let runs = min_max_runs(&xs, &v, buckets);
        // Gaps stay gaps: three runs, split at the NaN stretch and at the infinity.
        assert_eq!(runs.len(), 3);
        assert_eq!(
            (runs[0][0], *runs[0].last().unwrap()),
            (0, 79_999),
            "first and last kept"
        );
        assert_eq!((runs[1][0], *runs[1].last().unwrap()), (90_000, 119_999));
        assert_eq!((runs[2][0], *runs[2].last().unwrap()), (120_001, n - 1));
        let all: Vec<usize> = runs.iter().flatten().copied().collect();
        assert!(all.windows(2).all(|w| w[0] < w[1]), "time order");
        assert!(all.iter().all(|&i| v[i].is_finite()));
        assert!(all.len() <= 4 * buckets + 8);
        for k in [12_345, 12_346, 150_000] {
            assert!(all.contains(&k), "extreme {k} kept");
        }
        // Per bucket and run, the kept extremes are the true ones.
        for run in &runs {
            let (a, b) = (run[0], *run.last().unwrap());
            let mut start = a;
            while start <= b {
                let bucket = bucket_of(xs[start], xs[0], xs[n - 1], buckets);
                let mut end = start;
                while end <= b && bucket_of(xs[end], xs[0], xs[n - 1], buckets) == bucket {
                    end += 1;
                }
                let slice = &v[start..end];
                let (lo, hi) = slice
                    .iter()
                    .fold((f64::MAX, f64::MIN), |(l, h), &x| (l.min(x), h.max(x)));
                let kept: Vec<f64> = run
                    .iter()
                    .filter(|&&i| (start..end).contains(&i))
                    .map(|&i| v[i])
                    .collect();
                assert!(kept.contains(&lo) && kept.contains(&hi));
                start = end;
            }
        }
    }

    #[test]
    fn runs_of_short_and_odd_input() {
        assert!(min_max_runs(&[], &[], 10).is_empty());
        assert!(min_max_runs(&[0.0, 1.0], &[f64::NAN, f64::NAN], 10).is_empty());
        assert_eq!(min_max_runs(&[0.0], &[3.0], 10), vec![vec![0]]);
        assert_eq!(
            min_max_runs(&[0.0, 1.0, 2.0, 3.0], &[1.0, f64::NAN, 2.0, 3.0], 0),
            vec![vec![0], vec![2, 3]]
        );
        // All samples at one time: one bucket, its first, extremes and last.
        assert_eq!(
            min_max_runs(&[1.0; 5], &[0.0, 5.0, -5.0, 1.0, 2.0], 10),
            vec![vec![0, 1, 2, 4]]
        );
    }
}
