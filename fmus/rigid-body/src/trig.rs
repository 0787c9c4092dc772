//! An inlinable sine/cosine pair for joint angles. libm's `sin`/`cos` are opaque calls that
//! cost as much as the whole frame recursion (and force its registers onto the stack); this
//! one is a few dozen flops, accurate to about one ulp for |x| < 2²⁰ rad (libm otherwise).

use std::f64::consts::FRAC_2_PI;

/// π/2 split in three parts of 25 significant bits (the last the rounded remainder), so that
/// k · part is exact for the quadrant numbers k of any |x| < 2²⁰ (Cody-Waite reduction).
const FRAC_PI_2_HI: f64 = 1.5707963109016418;
const FRAC_PI_2_MID: f64 = 1.5893254712295857e-8;
const FRAC_PI_2_LO: f64 = 6.123233995736766e-17;

/// Taylor coefficients (−1)ⁿ/(2n+1)! and (−1)ⁿ/(2n)!; on |r| ≤ π/4 the first omitted term is
/// below 1e-19.
const SIN: [f64; 8] = [
    -1.0 / 6.0,
    1.0 / 120.0,
    -1.0 / 5040.0,
    1.0 / 362880.0,
    -1.0 / 39916800.0,
    1.0 / 6227020800.0,
    -1.0 / 1307674368000.0,
    1.0 / 355687428096000.0,
];
const COS: [f64; 9] = [
    -1.0 / 2.0,
    1.0 / 24.0,
    -1.0 / 720.0,
    1.0 / 40320.0,
    -1.0 / 3628800.0,
    1.0 / 479001600.0,
    -1.0 / 87178291200.0,
    1.0 / 20922789888000.0,
    -1.0 / 6402373705728000.0,
];

/// (sin x, cos x).
#[inline(always)]
pub(crate) fn sin_cos(x: f64) -> (f64, f64) {
    if x.abs() >= 1048576.0 || !x.is_finite() {
        return x.sin_cos();
    }
    // Round to nearest by the 1.5·2⁵² trick: `f64::round` is a libm call without SSE4.1.
    const ROUNDER: f64 = 6755399441055744.0;
    let k = (x * FRAC_2_PI + ROUNDER) - ROUNDER;
    let r = ((x - k * FRAC_PI_2_HI) - k * FRAC_PI_2_MID) - k * FRAC_PI_2_LO;
    let r2 = r * r;
    let mut ps = SIN[7];
    for c in SIN[..7].iter().rev() {
        ps = ps * r2 + c;
    }
    let s = r + r * r2 * ps;
    let mut pc = COS[8];
    for c in COS[..8].iter().rev() {
        pc = pc * r2 + c;
    }
    let c = 1.0 + r2 * pc;
    match (k as i64) & 3 {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    }
}

#[cfg(test)]
mod tests {
    use super::sin_cos;

    #[test]
    fn agrees_with_libm_to_a_few_ulp() {
        let mut worst: f64 = 0.0;
        let n = 2_000_000;
        for i in 0..=n {
            let x = -40.0 + 80.0 * (i as f64) / (n as f64);
            let (s, c) = sin_cos(x);
            worst = worst.max((s - x.sin()).abs()).max((c - x.cos()).abs());
        }
        assert!(worst <= 4.5e-16, "largest deviation from libm {worst:e}");
        for x in [
            0.0,
            -0.0,
            1e-300,
            std::f64::consts::FRAC_PI_2,
            3.0e6,
            f64::NAN,
        ] {
            let (s, c) = sin_cos(x);
            let (s0, c0) = x.sin_cos();
            assert!(
                (s - s0).abs() <= 4.5e-16 || (s.is_nan() && s0.is_nan()),
                "{x}"
            );
            assert!(
                (c - c0).abs() <= 4.5e-16 || (c.is_nan() && c0.is_nan()),
                "{x}"
            );
        }
    }
}
