//! Rotation-group tools for orientation interpolation on SO(3).
//!
//! Rotation vectors `r` (axis times angle, rad) map to rotations by the exponential map. With
//! `R(t) = R0 Exp(r(t))`, the angular velocity in the frame of `R0`'s reference (the base frame)
//! is `omega = R0 J_l(r) r_dot`, where `J_l` is the left Jacobian of SO(3)
//! (`d/dt Exp(r) = [J_l(r) r_dot]x Exp(r)`). Closed forms follow Chirikjian's and Barfoot's
//! texts; small angles use Taylor series so no quotient loses precision.

use nalgebra::{Matrix3, Quaternion, UnitQuaternion, Vector3};

/// Below this angle (rad) the Jacobian coefficients use their Taylor series.
const SERIES_ANGLE_RAD: f64 = 0.1;

/// Unit quaternion of the rotation vector `r` (rad).
pub fn exp(r: &Vector3<f64>) -> UnitQuaternion<f64> {
    let angle = r.norm();
    let half = 0.5 * angle;
    // sin(half) / angle, exact to rounding also for tiny angles.
    let k = if angle < 1e-4 {
        0.5 - angle * angle / 48.0
    } else {
        half.sin() / angle
    };
    UnitQuaternion::new_unchecked(Quaternion::new(half.cos(), r.x * k, r.y * k, r.z * k))
}

/// Rotation vector (rad) of `q`, angle in [0, pi]: the shortest path (the sign of the
/// quaternion does not matter). Uses `atan2`, which keeps full precision near zero and pi.
pub fn log(q: &UnitQuaternion<f64>) -> Vector3<f64> {
    let (w, v) = if q.w >= 0.0 {
        (q.w, q.vector().into_owned())
    } else {
        (-q.w, -q.vector().into_owned())
    };
    let sin_half = v.norm();
    if sin_half < 1e-300 {
        return Vector3::zeros();
    }
    let angle = 2.0 * sin_half.atan2(w);
    v * (angle / sin_half)
}

/// Skew-symmetric (cross-product) matrix of `v`.
pub fn hat(v: &Vector3<f64>) -> Matrix3<f64> {
    v.cross_matrix()
}

/// Coefficients `(a, b)` of `J_l(r) = I + a [r]x + b [r]x²`:
/// `a = (1 - cos θ) / θ²`, `b = (θ - sin θ) / θ³`.
fn jacobian_coefficients(angle: f64) -> (f64, f64) {
    if angle < SERIES_ANGLE_RAD {
        let t2 = angle * angle;
        let a = 0.5 - t2 / 24.0 * (1.0 - t2 / 30.0 * (1.0 - t2 / 56.0));
        let b = 1.0 / 6.0 - t2 / 120.0 * (1.0 - t2 / 42.0 * (1.0 - t2 / 72.0));
        (a, b)
    } else {
        let t2 = angle * angle;
        (
            (1.0 - angle.cos()) / t2,
            (angle - angle.sin()) / (t2 * angle),
        )
    }
}

/// `(a'(θ) / θ, b'(θ) / θ)`: with `θ_dot = rᵀ r_dot / θ`, `a_dot = (a'/θ) rᵀ r_dot`.
fn jacobian_coefficient_slopes(angle: f64) -> (f64, f64) {
    let t2 = angle * angle;
    if angle < SERIES_ANGLE_RAD {
        let da = -1.0 / 12.0 + t2 / 180.0 - t2 * t2 / 6720.0 + t2 * t2 * t2 / 453_600.0;
        let db = -1.0 / 60.0 + t2 / 1260.0 - t2 * t2 / 60480.0 + t2 * t2 * t2 / 4_989_600.0;
        (da, db)
    } else {
        let (s, c) = angle.sin_cos();
        let t4 = t2 * t2;
        (
            (angle * s - 2.0 * (1.0 - c)) / t4,
            (3.0 * s - 2.0 * angle - angle * c) / (t4 * angle),
        )
    }
}

/// Left Jacobian `J_l(r)` of SO(3).
pub fn left_jacobian(r: &Vector3<f64>) -> Matrix3<f64> {
    let (a, b) = jacobian_coefficients(r.norm());
    let k = hat(r);
    Matrix3::identity() + k * a + k * k * b
}

/// Inverse left Jacobian `J_l(r)⁻¹ = I - ½[r]x + c [r]x²`, `c = (1 - (θ/2) cot(θ/2)) / θ²`.
/// Regular for `θ < 2π`; callers pass rotation vectors with `θ <= π`.
pub fn left_jacobian_inverse(r: &Vector3<f64>) -> Matrix3<f64> {
    let c = inverse_jacobian_coefficient(r.norm());
    let k = hat(r);
    Matrix3::identity() - k * 0.5 + k * k * c
}

/// `c = (1 - (θ/2) cot(θ/2)) / θ²` of the inverse left Jacobian.
fn inverse_jacobian_coefficient(angle: f64) -> f64 {
    if angle < SERIES_ANGLE_RAD {
        let t2 = angle * angle;
        1.0 / 12.0 + t2 / 720.0 + t2 * t2 / 30240.0 + t2 * t2 * t2 / 1_209_600.0
    } else {
        let half = 0.5 * angle;
        (1.0 - half * half.cos() / half.sin()) / (angle * angle)
    }
}

/// Time derivative of `J_l(r(t))` given `r` and `r_dot`.
pub fn left_jacobian_rate(r: &Vector3<f64>, r_dot: &Vector3<f64>) -> Matrix3<f64> {
    let angle = r.norm();
    let (a, b) = jacobian_coefficients(angle);
    let (da, db) = jacobian_coefficient_slopes(angle);
    let radial = r.dot(r_dot);
    let k = hat(r);
    let k_dot = hat(r_dot);
    k * (da * radial) + k_dot * a + k * k * (db * radial) + (k_dot * k + k * k_dot) * b
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn exp_log_round_trip_from_tiny_to_pi() {
        let axis = Vector3::new(0.3, -0.5, 0.8).normalize();
        for angle in [0.0, 1e-12, 1e-7, 1e-3, 0.05, 0.1, 0.7, 2.0, 3.0, PI - 1e-9] {
            let r = axis * angle;
            let back = log(&exp(&r));
            assert!(
                (back - r).amax() < 1e-15 * (1.0 + angle) * 4.0,
                "{angle}: {back}"
            );
            let reference = UnitQuaternion::from_scaled_axis(r);
            assert!(exp(&r).angle_to(&reference) < 1e-15 + 1e-15 * angle);
        }
    }

    #[test]
    fn log_takes_the_shorter_way_for_either_quaternion_sign() {
        let q = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 3.0);
        let flipped = UnitQuaternion::new_unchecked(-q.into_inner());
        assert!((log(&q) - log(&flipped)).amax() < 1e-15);
        // 190 degrees about z is -170 degrees: the short way.
        let long = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 190f64.to_radians());
        assert!((log(&long) - Vector3::z() * (-170f64).to_radians()).amax() < 1e-14);
    }

    /// Left Jacobian against the definition `d/dt Exp(r) = [J_l r_dot]x Exp(r)`.
    #[test]
    fn left_jacobian_matches_finite_differences_of_exp() {
        let r_dot = Vector3::new(0.4, 1.1, -0.7);
        for r in [
            Vector3::new(0.01, -0.02, 0.03),
            Vector3::new(0.05, 0.06, -0.04),
            Vector3::new(0.9, -1.2, 0.4),
            Vector3::new(0.0, 0.0, 3.1),
        ] {
            let h = 1e-6;
            let ahead = exp(&(r + r_dot * h)).to_rotation_matrix();
            let behind = exp(&(r - r_dot * h)).to_rotation_matrix();
            let rot = exp(&r).to_rotation_matrix();
            let dr = (ahead.matrix() - behind.matrix()) / (2.0 * h);
            let omega_hat = dr * rot.matrix().transpose();
            let omega = Vector3::new(omega_hat[(2, 1)], omega_hat[(0, 2)], omega_hat[(1, 0)]);
            assert!((omega - left_jacobian(&r) * r_dot).amax() < 1e-8, "{r}");
            assert!(
                (left_jacobian_inverse(&r) * left_jacobian(&r) - Matrix3::identity()).amax()
                    < 1e-14
            );
        }
    }

    #[test]
    fn left_jacobian_rate_matches_finite_differences() {
        let r_dot = Vector3::new(-0.3, 0.8, 0.5);
        for r in [
            Vector3::new(0.02, 0.01, -0.03),
            Vector3::new(0.06, -0.05, 0.04),
            Vector3::new(1.0, 0.5, -2.0),
        ] {
            let h = 1e-6;
            let fd =
                (left_jacobian(&(r + r_dot * h)) - left_jacobian(&(r - r_dot * h))) / (2.0 * h);
            assert!((fd - left_jacobian_rate(&r, &r_dot)).amax() < 1e-9, "{r}");
        }
    }

    #[test]
    fn series_and_closed_forms_agree_at_the_switch() {
        let below = SERIES_ANGLE_RAD * (1.0 - 1e-12);
        let above = SERIES_ANGLE_RAD * (1.0 + 1e-12);
        let (a0, b0) = jacobian_coefficients(below);
        let (a1, b1) = jacobian_coefficients(above);
        assert!((a0 - a1).abs() < 1e-14 && (b0 - b1).abs() < 1e-14);
        let (da0, db0) = jacobian_coefficient_slopes(below);
        let (da1, db1) = jacobian_coefficient_slopes(above);
        assert!((da0 - da1).abs() < 1e-12 && (db0 - db1).abs() < 1e-11);
        let (c0, c1) = (
            inverse_jacobian_coefficient(below),
            inverse_jacobian_coefficient(above),
        );
        assert!((c0 - c1).abs() < 1e-13);
    }
}
