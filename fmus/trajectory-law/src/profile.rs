//! Time-scaling profiles: how a vector quantity moves from its start boundary state to its
//! end boundary state over a segment of duration `T` (seconds).
//!
//! Polynomials are planned in normalised time `s = (t - t0) / T` in [0, 1]: a time derivative of
//! order `j` becomes `T^j` times the `s`-derivative, so the coefficients stay well scaled for any
//! duration. The coefficients of order `0..=k` follow from the start state (Taylor terms), those
//! of order `k+1..=2k+1` from the end state through a constant matrix inverse (rational numbers,
//! exact), which makes every boundary value exact up to rounding.

use nalgebra::Vector3;

/// The time law a segment follows (parameter `profile` of the FMU, see the crate docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Profile {
    /// Degree 3: position and velocity at both ends; acceleration jumps at the segment ends.
    Cubic,
    /// Degree 5: position, velocity and acceleration at both ends (the thesis's choice, §4.3.4).
    Quintic,
    /// Degree 7: position, velocity, acceleration and zero jerk at both ends: continuous jerk
    /// across segments (the thesis's recommendation, §8).
    Septic,
    /// Straight path with a trapezoidal velocity time-scaling: at rest at both ends (the boundary
    /// velocities and accelerations are ignored), constant acceleration, cruise, constant
    /// deceleration; the acceleration jumps at the four phase switches (it is reported as zero
    /// at and outside the segment ends, where the path is at rest). `accel_fraction` is the
    /// fraction of the duration spent accelerating (equal to the decelerating one), in (0, 0.5].
    Trapezoidal { accel_fraction: f64 },
}

/// A boundary state of a vector quantity: value, first and second time derivatives
/// (units: those of the quantity, per s, per s²).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct BoundaryState {
    pub value: Vector3<f64>,
    pub rate: Vector3<f64>,
    pub accel: Vector3<f64>,
}

/// A sampled time law: value and its first three time derivatives.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct LawSample {
    pub value: Vector3<f64>,
    pub rate: Vector3<f64>,
    pub accel: Vector3<f64>,
    pub jerk: Vector3<f64>,
}

/// Error planning a time law.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ProfileError {
    #[error("duration {0} s must be positive and finite")]
    BadDuration(f64),
    #[error("trapezoidal acceleration fraction {0} must be in (0, 0.5]")]
    BadAccelFraction(f64),
}

/// Highest supported polynomial degree plus one.
const MAX_COEFFS: usize = 8;

/// A planned law, evaluated at normalised time `s` in [0, 1].
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum TimeLaw {
    /// `x(s) = sum_j coeffs[j] s^j`, `j < len`.
    Polynomial {
        coeffs: [Vector3<f64>; MAX_COEFFS],
        len: usize,
        duration_s: f64,
    },
    /// `x(s) = start + delta * sigma(s)` with the trapezoidal time-scaling `sigma`.
    Trapezoid {
        start: Vector3<f64>,
        delta: Vector3<f64>,
        scaling: TrapezoidScaling,
        duration_s: f64,
    },
}

impl TimeLaw {
    /// Plans the law from `start` to `end` over `duration_s` seconds.
    pub fn plan(
        profile: Profile,
        duration_s: f64,
        start: &BoundaryState,
        end: &BoundaryState,
    ) -> Result<Self, ProfileError> {
        if !(duration_s > 0.0 && duration_s.is_finite()) {
            return Err(ProfileError::BadDuration(duration_s));
        }
        let t = duration_s;
        // Boundary derivatives in s-units: d^j x / ds^j = T^j d^j x / dt^j.
        let start_s = [start.value, start.rate * t, start.accel * (t * t)];
        let end_s = [
            end.value,
            end.rate * t,
            end.accel * (t * t),
            Vector3::zeros(),
        ];
        let order = match profile {
            Profile::Cubic => 1,
            Profile::Quintic => 2,
            Profile::Septic => 3,
            Profile::Trapezoidal { accel_fraction } => {
                return Ok(TimeLaw::Trapezoid {
                    start: start.value,
                    delta: end.value - start.value,
                    scaling: TrapezoidScaling::new(accel_fraction)?,
                    duration_s,
                });
            }
        };
        Ok(TimeLaw::Polynomial {
            coeffs: hermite_coefficients(order, &start_s, &end_s),
            len: 2 * order + 2,
            duration_s,
        })
    }

    /// Samples the law at normalised time `s` (the caller clamps it to [0, 1]).
    pub fn sample(&self, s: f64) -> LawSample {
        match *self {
            TimeLaw::Polynomial {
                ref coeffs,
                len,
                duration_s,
            } => {
                let d = polynomial_derivatives(&coeffs[..len], s);
                let inv_t = 1.0 / duration_s;
                LawSample {
                    value: d[0],
                    rate: d[1] * inv_t,
                    accel: d[2] * (inv_t * inv_t),
                    jerk: d[3] * (inv_t * inv_t * inv_t),
                }
            }
            TimeLaw::Trapezoid {
                start,
                delta,
                scaling,
                duration_s,
            } => {
                let (sigma, dsigma, ddsigma) = scaling.sample(s);
                let inv_t = 1.0 / duration_s;
                LawSample {
                    value: start + delta * sigma,
                    rate: delta * (dsigma * inv_t),
                    accel: delta * (ddsigma * inv_t * inv_t),
                    // Piecewise constant acceleration: jerk is zero except at the phase switches.
                    jerk: Vector3::zeros(),
                }
            }
        }
    }
}

/// Inverse of the end-condition matrix `M[i][j] = d^i/ds^i s^(k+1+j) at s = 1`, for `k = 1, 2,
/// 3` (cubic, quintic, septic), row-major, zero-padded to 4x4.
const END_MATRIX_INVERSE: [[[f64; 4]; 4]; 3] = [
    [
        [3.0, -1.0, 0.0, 0.0],
        [-2.0, 1.0, 0.0, 0.0],
        [0.0; 4],
        [0.0; 4],
    ],
    [
        [10.0, -4.0, 0.5, 0.0],
        [-15.0, 7.0, -1.0, 0.0],
        [6.0, -3.0, 0.5, 0.0],
        [0.0; 4],
    ],
    [
        [35.0, -15.0, 2.5, -1.0 / 6.0],
        [-84.0, 39.0, -7.0, 0.5],
        [70.0, -34.0, 6.5, -0.5],
        [-20.0, 10.0, -2.0, 1.0 / 6.0],
    ],
];

/// Coefficients of the degree `2k+1` polynomial in `s` meeting the `s`-derivatives of order
/// `0..=k` at `s = 0` (`start`, entries beyond 2 are zero) and at `s = 1` (`end`).
fn hermite_coefficients(
    k: usize,
    start: &[Vector3<f64>; 3],
    end: &[Vector3<f64>; 4],
) -> [Vector3<f64>; MAX_COEFFS] {
    let mut coeffs = [Vector3::zeros(); MAX_COEFFS];
    // Taylor terms at s = 0: c_j = x^(j)(0) / j!; the septic's zero start jerk gives c_3 = 0.
    let factorial = [1.0, 1.0, 2.0, 6.0];
    for j in 0..=k.min(2) {
        coeffs[j] = start[j] / factorial[j];
    }
    // What the low-order part misses at s = 1, per derivative order i.
    let mut residual = [Vector3::zeros(); 4];
    for (i, r) in residual.iter_mut().enumerate().take(k + 1) {
        let mut low = Vector3::zeros();
        for (j, c) in coeffs.iter().enumerate().take(k + 1) {
            low += c * falling_factorial(j, i);
        }
        *r = end[i] - low;
    }
    let inverse = &END_MATRIX_INVERSE[k - 1];
    for row in 0..=k {
        let mut c = Vector3::zeros();
        for (col, r) in residual.iter().enumerate().take(k + 1) {
            c += r * inverse[row][col];
        }
        coeffs[k + 1 + row] = c;
    }
    coeffs
}

/// `j! / (j - i)!`, the factor `d^i/ds^i s^j` carries at `s = 1` (0 when `i > j`).
fn falling_factorial(j: usize, i: usize) -> f64 {
    if i > j {
        return 0.0;
    }
    ((j - i + 1)..=j).map(|m| m as f64).product()
}

/// Value and first three `s`-derivatives of `sum_j coeffs[j] s^j`, by Horner's scheme.
fn polynomial_derivatives(coeffs: &[Vector3<f64>], s: f64) -> [Vector3<f64>; 4] {
    let mut d = [Vector3::zeros(); 4];
    for c in coeffs.iter().rev() {
        d[3] = d[3] * s + d[2] * 3.0;
        d[2] = d[2] * s + d[1] * 2.0;
        d[1] = d[1] * s + d[0];
        d[0] = d[0] * s + c;
    }
    d
}

/// Trapezoidal velocity time-scaling `sigma(s)` from 0 to 1 on `s` in [0, 1]: constant
/// acceleration for `s < f`, cruise, constant deceleration for `s > 1 - f`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrapezoidScaling {
    accel_fraction: f64,
    /// Cruise rate `d sigma / ds = 1 / (1 - f)`.
    cruise_rate: f64,
}

impl TrapezoidScaling {
    pub fn new(accel_fraction: f64) -> Result<Self, ProfileError> {
        if !(accel_fraction > 0.0 && accel_fraction <= 0.5) {
            return Err(ProfileError::BadAccelFraction(accel_fraction));
        }
        Ok(Self {
            accel_fraction,
            cruise_rate: 1.0 / (1.0 - accel_fraction),
        })
    }

    /// `(sigma, d sigma / ds, d² sigma / ds²)` at `s` in [0, 1]; at rest at and beyond the ends.
    pub fn sample(&self, s: f64) -> (f64, f64, f64) {
        let f = self.accel_fraction;
        let v = self.cruise_rate;
        let a = v / f;
        if s <= 0.0 {
            (0.0, 0.0, 0.0)
        } else if s >= 1.0 {
            (1.0, 0.0, 0.0)
        } else if s < f {
            (0.5 * a * s * s, a * s, a)
        } else if s <= 1.0 - f {
            (v * (s - 0.5 * f), v, 0.0)
        } else {
            let rest = 1.0 - s;
            (1.0 - 0.5 * a * rest * rest, a * rest, -a)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn state(x: [f64; 3], v: [f64; 3], a: [f64; 3]) -> BoundaryState {
        BoundaryState {
            value: Vector3::from(x),
            rate: Vector3::from(v),
            accel: Vector3::from(a),
        }
    }

    fn max_abs(v: Vector3<f64>) -> f64 {
        v.amax()
    }

    const START: ([f64; 3], [f64; 3], [f64; 3]) =
        ([0.3, -0.1, 0.5], [0.2, 0.0, -0.4], [1.5, -2.0, 0.7]);
    const END: ([f64; 3], [f64; 3], [f64; 3]) =
        ([0.45, 0.05, 0.42], [-0.1, 0.3, 0.25], [-0.8, 1.1, 3.0]);

    fn plan(profile: Profile, duration: f64) -> TimeLaw {
        let s = state(START.0, START.1, START.2);
        let e = state(END.0, END.1, END.2);
        TimeLaw::plan(profile, duration, &s, &e).unwrap()
    }

    #[test]
    fn quintic_and_septic_meet_position_velocity_acceleration_at_both_ends() {
        for profile in [Profile::Quintic, Profile::Septic] {
            for duration in [0.01, 0.7, 12.0] {
                let law = plan(profile, duration);
                let (a, b) = (law.sample(0.0), law.sample(1.0));
                let tol = 1e-12 * (1.0 + 1.0 / duration);
                assert!(max_abs(a.value - Vector3::from(START.0)) < 1e-14);
                assert!(max_abs(a.rate - Vector3::from(START.1)) < 1e-13);
                assert!(max_abs(a.accel - Vector3::from(START.2)) < 1e-12);
                assert!(
                    max_abs(b.value - Vector3::from(END.0)) < 1e-12,
                    "{profile:?}"
                );
                assert!(max_abs(b.rate - Vector3::from(END.1)) < tol, "{profile:?}");
                assert!(max_abs(b.accel - Vector3::from(END.2)) < tol / duration);
            }
        }
    }

    #[test]
    fn septic_has_zero_jerk_at_both_ends_and_quintic_does_not() {
        let septic = plan(Profile::Septic, 0.8);
        assert!(max_abs(septic.sample(0.0).jerk) < 1e-12);
        assert!(max_abs(septic.sample(1.0).jerk) < 1e-9);
        let quintic = plan(Profile::Quintic, 0.8);
        assert!(max_abs(quintic.sample(0.0).jerk) > 1.0);
    }

    #[test]
    fn cubic_meets_position_and_velocity_only() {
        let law = plan(Profile::Cubic, 0.5);
        let (a, b) = (law.sample(0.0), law.sample(1.0));
        assert!(max_abs(a.value - Vector3::from(START.0)) < 1e-14);
        assert!(max_abs(a.rate - Vector3::from(START.1)) < 1e-13);
        assert!(max_abs(b.value - Vector3::from(END.0)) < 1e-13);
        assert!(max_abs(b.rate - Vector3::from(END.1)) < 1e-12);
        // A cubic with these end states cannot also match the start acceleration.
        assert!(max_abs(a.accel - Vector3::from(START.2)) > 0.1);
    }

    #[test]
    fn polynomial_matches_finite_differences_inside() {
        let law = plan(Profile::Septic, 0.9);
        let h = 1e-5;
        for s in [0.1, 0.37, 0.8] {
            let (m, c, p) = (law.sample(s - h), law.sample(s), law.sample(s + h));
            let dt = h * 0.9;
            assert!(max_abs((p.value - m.value) / (2.0 * dt) - c.rate) < 1e-6);
            assert!(max_abs((p.rate - m.rate) / (2.0 * dt) - c.accel) < 1e-5);
            assert!(max_abs((p.accel - m.accel) / (2.0 * dt) - c.jerk) < 1e-4);
        }
    }

    #[test]
    fn trapezoid_is_a_straight_line_with_zero_end_velocity_and_cruise_rate() {
        let f = 0.25;
        let law = plan(Profile::Trapezoidal { accel_fraction: f }, 2.0);
        let (a, b) = (law.sample(0.0), law.sample(1.0));
        let delta = Vector3::from(END.0) - Vector3::from(START.0);
        assert!(max_abs(a.value - Vector3::from(START.0)) < 1e-15);
        assert!(max_abs(b.value - Vector3::from(END.0)) < 1e-15);
        assert!(max_abs(a.rate) == 0.0 && max_abs(b.rate) == 0.0);
        assert!(max_abs(a.accel) == 0.0 && max_abs(b.accel) == 0.0);
        let a_max = 1.0 / (f * (1.0 - f)) / 4.0;
        assert!(max_abs(law.sample(0.1).accel - delta * a_max) < 1e-14);
        assert!(max_abs(law.sample(0.9).accel + delta * a_max) < 1e-14);
        let mid = law.sample(0.5);
        // Cruise speed covers the path in (1 - f) T.
        assert!(max_abs(mid.rate - delta / (2.0 * (1.0 - f))) < 1e-14);
        assert!((mid.value - Vector3::from(START.0)).cross(&delta).amax() < 1e-15);
        // Continuous position and velocity at the phase switches.
        for switch in [f, 1.0 - f] {
            let (l, r) = (law.sample(switch - 1e-12), law.sample(switch + 1e-12));
            assert!(max_abs(l.value - r.value) < 1e-11);
            assert!(max_abs(l.rate - r.rate) < 1e-10);
        }
    }

    #[test]
    fn bad_duration_and_fraction_are_refused() {
        let s = BoundaryState::default();
        assert_eq!(
            TimeLaw::plan(Profile::Quintic, 0.0, &s, &s),
            Err(ProfileError::BadDuration(0.0))
        );
        assert!(TimeLaw::plan(Profile::Quintic, f64::NAN, &s, &s).is_err());
        assert_eq!(
            TimeLaw::plan(
                Profile::Trapezoidal {
                    accel_fraction: 0.6
                },
                1.0,
                &s,
                &s
            ),
            Err(ProfileError::BadAccelFraction(0.6))
        );
    }
}
