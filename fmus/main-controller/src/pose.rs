//! Pose helpers: every pose is an `Isometry3` mapping the named frame into its reference frame
//! (position in m, rotation from the frame's axes to the reference frame's axes).

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

/// A rigid pose (m, unit quaternion) of a frame in a reference frame.
pub type Pose = Isometry3<f64>;

/// Pose from a position (m) and URDF roll-pitch-yaw angles (rad, fixed axes X, Y, Z).
pub fn pose_from_p_rpy(p_m: [f64; 3], rpy_rad: [f64; 3]) -> Pose {
    Isometry3::from_parts(
        Translation3::new(p_m[0], p_m[1], p_m[2]),
        UnitQuaternion::from_euler_angles(rpy_rad[0], rpy_rad[1], rpy_rad[2]),
    )
}

/// Pose from a position (m) and a quaternion (w, x, y, z), normalised.
/// Returns `None` for a zero or non-finite quaternion.
pub fn pose_from_p_quat(p_m: [f64; 3], wxyz: [f64; 4]) -> Option<Pose> {
    let q = nalgebra::Quaternion::new(wxyz[0], wxyz[1], wxyz[2], wxyz[3]);
    let norm = q.norm();
    if !norm.is_finite() || norm < 1e-12 || p_m.iter().any(|x| !x.is_finite()) {
        return None;
    }
    Some(Isometry3::from_parts(
        Translation3::new(p_m[0], p_m[1], p_m[2]),
        UnitQuaternion::new_normalize(q),
    ))
}

/// Quaternion as (w, x, y, z).
pub fn quat_wxyz(q: &UnitQuaternion<f64>) -> [f64; 4] {
    [q.w, q.i, q.j, q.k]
}

/// Rotation vector (rad, reference/base frame) of the rotation taking `from` to `to`:
/// `to = exp([r]x) * from`. Its direction is the axis, its norm the angle (≤ π).
pub fn rotation_vector_base(from: &UnitQuaternion<f64>, to: &UnitQuaternion<f64>) -> Vector3<f64> {
    (to * from.inverse()).scaled_axis()
}

/// Rotation vector (rad, expressed in the frame of `from`) taking `from` to `to`:
/// `to = from * exp([r]x)`.
pub fn rotation_vector_local(from: &UnitQuaternion<f64>, to: &UnitQuaternion<f64>) -> Vector3<f64> {
    (from.inverse() * to).scaled_axis()
}

/// Advances a pose by a base-frame twist (v m/s, ω rad/s) held for `dt_s` seconds.
pub fn advance_by_twist(
    pose: &Pose,
    v_m_s: &Vector3<f64>,
    omega_rad_s: &Vector3<f64>,
    dt_s: f64,
) -> Pose {
    let rotation = UnitQuaternion::from_scaled_axis(omega_rad_s * dt_s) * pose.rotation;
    let translation = Translation3::from(pose.translation.vector + v_m_s * dt_s);
    Isometry3::from_parts(translation, rotation)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rpy_follows_urdf_fixed_axes_convention() {
        // URDF rpy: R = Rz(yaw) * Ry(pitch) * Rx(roll).
        let (r, p, y) = (0.3, -0.4, 1.1);
        let pose = pose_from_p_rpy([0.0; 3], [r, p, y]);
        let expected = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), y)
            * UnitQuaternion::from_axis_angle(&Vector3::y_axis(), p)
            * UnitQuaternion::from_axis_angle(&Vector3::x_axis(), r);
        assert!(pose.rotation.angle_to(&expected) < 1e-12);
    }

    #[test]
    fn rotation_vectors_invert_each_other() {
        let a = UnitQuaternion::from_euler_angles(0.1, 0.2, 0.3);
        let b = UnitQuaternion::from_euler_angles(-0.5, 0.4, 2.9);
        let r = rotation_vector_base(&a, &b);
        assert!((UnitQuaternion::from_scaled_axis(r) * a).angle_to(&b) < 1e-12);
        let l = rotation_vector_local(&a, &b);
        assert!((a * UnitQuaternion::from_scaled_axis(l)).angle_to(&b) < 1e-12);
    }

    #[test]
    fn zero_quaternion_is_refused() {
        assert!(pose_from_p_quat([0.0; 3], [0.0; 4]).is_none());
        assert!(pose_from_p_quat([0.0; 3], [2.0, 0.0, 0.0, 0.0]).is_some());
    }
}
