//! Tracking errors (thesis §4.2.5, eq. 4.6-4.10).
//!
//! Per robot: the position error |p_ref − p_meas| (m) and the orientation error of the measured
//! tool against the reference, as the rotation vector of R_measᵀ R_ref in the measured tool
//! frame: components e_γ, e_β, e_α about the tool's x, y, z axes (eq. 4.10 done on SO(3): for
//! small errors these are the angle differences about each axis, without the ±π jumps of Euler
//! differences). The projection error (eq. 4.9) amplifies the sender's orientation error over the
//! distance to the receiver, with d = receiver − sender expressed in the sender's tool frame:
//! e_proj = |d_x|(|e_α|+|e_β|) + |d_y|(|e_α|+|e_γ|) + |d_z|(|e_β|+|e_γ|).
//! Sender error = position + projection (eq. 4.7), receiver error = position (eq. 4.8),
//! total = sender + receiver (eq. 4.6).

use crate::pose::{Pose, rotation_vector_local};
use nalgebra::Vector3;

/// Which robot sends the scan signal (§4.2.5: user selectable).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Sender {
    Leader,
    Follower,
}

impl Sender {
    pub fn parse(name: &str) -> Option<Self> {
        match name.trim().to_ascii_lowercase().as_str() {
            "leader" => Some(Self::Leader),
            "follower" => Some(Self::Follower),
            _ => None,
        }
    }
}

/// One robot's error against its reference.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PoseError {
    /// |p_ref − p_meas| (m).
    pub position_m: f64,
    /// Rotation angle between measured and reference orientation (rad).
    pub orientation_rad: f64,
    /// Orientation error about the measured tool's x (γ), y (β), z (α) axes (rad).
    pub about_tool_xyz_rad: Vector3<f64>,
}

/// Error of `measured` against `reference` (both in the same base frame).
pub fn pose_error(reference: &Pose, measured: &Pose) -> PoseError {
    let about = rotation_vector_local(&measured.rotation, &reference.rotation);
    PoseError {
        position_m: (reference.translation.vector - measured.translation.vector).norm(),
        orientation_rad: about.norm(),
        about_tool_xyz_rad: about,
    }
}

/// Receiver position minus sender position in the sender's tool frame (m); both poses measured,
/// in the sender's base frame.
pub fn offset_in_sender_tool(
    sender_tool: &Pose,
    receiver_tool_in_sender_base: &Pose,
) -> Vector3<f64> {
    sender_tool.rotation.inverse()
        * (receiver_tool_in_sender_base.translation.vector - sender_tool.translation.vector)
}

/// Eq. 4.9 (m).
pub fn projection_error(sender: &PoseError, offset_in_sender_tool_m: &Vector3<f64>) -> f64 {
    let [e_gamma, e_beta, e_alpha] = [
        sender.about_tool_xyz_rad.x.abs(),
        sender.about_tool_xyz_rad.y.abs(),
        sender.about_tool_xyz_rad.z.abs(),
    ];
    let d = offset_in_sender_tool_m.abs();
    d.x * (e_alpha + e_beta) + d.y * (e_alpha + e_gamma) + d.z * (e_beta + e_gamma)
}

/// Sender, receiver and total scan error (m), eq. 4.6-4.8.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ScanError {
    pub sender_m: f64,
    pub receiver_m: f64,
    pub total_m: f64,
}

pub fn scan_error(
    sender_position_m: f64,
    sender_projection_m: f64,
    receiver_position_m: f64,
) -> ScanError {
    let sender_m = sender_position_m + sender_projection_m;
    ScanError {
        sender_m,
        receiver_m: receiver_position_m,
        total_m: sender_m + receiver_position_m,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pose::pose_from_p_rpy;
    use nalgebra::{Isometry3, Translation3, UnitQuaternion};
    use std::f64::consts::PI;

    #[test]
    fn orientation_components_are_about_the_tool_axes() {
        let measured = pose_from_p_rpy([0.1, 0.2, 0.3], [PI, 0.3, 0.0]);
        // reference = measured turned by 2 mrad about the tool's own y axis
        let reference = Isometry3::from_parts(
            measured.translation,
            measured.rotation * UnitQuaternion::from_axis_angle(&Vector3::y_axis(), 2e-3),
        );
        let e = pose_error(&reference, &measured);
        assert!(e.position_m < 1e-15);
        assert!((e.about_tool_xyz_rad - Vector3::new(0.0, 2e-3, 0.0)).norm() < 1e-12);
        assert!((e.orientation_rad - 2e-3).abs() < 1e-12);
    }

    #[test]
    fn projection_error_is_the_beam_displacement_for_small_tilts() {
        // Receiver 0.4 m along the sender's z; a tilt of θ about the sender's x moves the beam's
        // hit point by ≈ 0.4 θ: eq. 4.9 gives d_z (|e_β| + |e_γ|) = 0.4 θ.
        let sender = pose_from_p_rpy([0.5, 0.0, 0.6], [PI, 0.0, 0.0]);
        let receiver = Isometry3::from_parts(
            Translation3::from(
                sender.translation.vector + sender.rotation * Vector3::new(0.0, 0.0, 0.4),
            ),
            sender.rotation,
        );
        let theta = 1e-3;
        let reference = Isometry3::from_parts(
            sender.translation,
            sender.rotation * UnitQuaternion::from_axis_angle(&Vector3::x_axis(), theta),
        );
        let e = pose_error(&reference, &sender);
        let d = offset_in_sender_tool(&sender, &receiver);
        assert!((d - Vector3::new(0.0, 0.0, 0.4)).norm() < 1e-12);
        assert!((projection_error(&e, &d) - 0.4 * theta).abs() < 1e-12);
        let s = scan_error(0.2e-3, 0.4e-3, 0.3e-3);
        assert!((s.sender_m - 0.6e-3).abs() < 1e-15 && (s.total_m - 0.9e-3).abs() < 1e-15);
    }
}
