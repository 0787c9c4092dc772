//! Target poses and the pose error the solver drives to zero.

use rigid_body::nalgebra::{Matrix3, Quaternion, Rotation3, UnitQuaternion, Vector3, Vector6};

/// A desired tool pose in the robot's base frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TargetPose {
    /// Tool origin in the base frame, m.
    pub position_m: Vector3<f64>,
    /// Rotation from the tool axes to the base axes.
    pub rotation: UnitQuaternion<f64>,
}

/// What [`quaternion_from_wxyz`] found wrong with a quaternion input.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum QuaternionIssue {
    /// |‖q‖ − 1| > 1e-6: normalised, the caller should warn. Holds ‖q‖.
    Normalised(f64),
    /// ‖q‖ = 0 (or not finite): no rotation can be made of it.
    Invalid(f64),
}

/// Tolerance on |‖q‖ − 1| below which a quaternion input is taken as unit without a warning
/// (docs/interfaces.md).
pub const QUATERNION_NORM_TOLERANCE: f64 = 1e-6;

/// The unit quaternion of (w, x, y, z), normalised; reports a norm off by more than
/// [`QUATERNION_NORM_TOLERANCE`] or a zero quaternion.
pub fn quaternion_from_wxyz(
    wxyz: &[f64; 4],
) -> Result<(UnitQuaternion<f64>, Option<QuaternionIssue>), QuaternionIssue> {
    let q = Quaternion::new(wxyz[0], wxyz[1], wxyz[2], wxyz[3]);
    let norm = q.norm();
    if !norm.is_finite() || norm < 1e-12 {
        return Err(QuaternionIssue::Invalid(norm));
    }
    let issue = ((norm - 1.0).abs() > QUATERNION_NORM_TOLERANCE)
        .then_some(QuaternionIssue::Normalised(norm));
    Ok((UnitQuaternion::new_unchecked(q / norm), issue))
}

/// (w, x, y, z) of a unit quaternion.
pub fn wxyz(q: &UnitQuaternion<f64>) -> [f64; 4] {
    [q.w, q.i, q.j, q.k]
}

/// Rotation vector (axis · angle, rad, angle in [0, π]) of a unit quaternion, accurate for
/// small angles (atan2 form, no acos).
pub fn rotation_vector(q: &UnitQuaternion<f64>) -> Vector3<f64> {
    // q and −q are the same rotation: take the one with w ≥ 0 so the angle is ≤ π.
    let sign = if q.w < 0.0 { -1.0 } else { 1.0 };
    let v = Vector3::new(q.i, q.j, q.k) * sign;
    let w = q.w * sign;
    let s = v.norm();
    if s < 1e-300 {
        return Vector3::zeros();
    }
    v * (2.0 * s.atan2(w) / s)
}

/// Pose error of the tool (origin `p_m`, rotation `r` in the base frame) with respect to
/// `target`, base frame: [p_ref − p (m); log(R_ref Rᵀ) (rad)]. The angular part is the
/// rotation vector that turns the current tool axes onto the reference ones, expressed in the
/// base frame, so it is integrated by the angular velocity ω of the geometric Jacobian:
/// δe ≈ −J δq for small δq.
pub fn pose_error(target: &TargetPose, p_m: &Vector3<f64>, r: &Matrix3<f64>) -> Vector6<f64> {
    let current = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(*r));
    let relative = target.rotation * current.inverse();
    let dp = target.position_m - p_m;
    let dr = rotation_vector(&relative);
    Vector6::new(dp.x, dp.y, dp.z, dr.x, dr.y, dr.z)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rotation_vector_is_accurate_for_tiny_and_large_angles() {
        let axis = Vector3::new(1.0, -2.0, 0.5).normalize();
        for angle in [1e-12, 1e-7, 0.3, 3.0, std::f64::consts::PI - 1e-9] {
            let q = UnitQuaternion::from_scaled_axis(axis * angle);
            let v = rotation_vector(&q);
            assert!(
                (v - axis * angle).norm() < 1e-15 + 1e-12 * angle,
                "{angle}: {v}"
            );
        }
    }

    #[test]
    fn quaternion_inputs_are_checked() {
        let (q, issue) = quaternion_from_wxyz(&[1.0, 0.0, 0.0, 0.0]).unwrap();
        assert_eq!(q, UnitQuaternion::identity());
        assert!(issue.is_none());
        let (q, issue) = quaternion_from_wxyz(&[0.0, 2.0, 0.0, 0.0]).unwrap();
        assert!((q.i - 1.0).abs() < 1e-15);
        assert_eq!(issue, Some(QuaternionIssue::Normalised(2.0)));
        assert!(quaternion_from_wxyz(&[0.0; 4]).is_err());
    }
}
