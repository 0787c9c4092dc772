//! The segment command a TrajectoryGenerator receives: start and end pose with boundary twists
//! and accelerations, a start time and a duration (port names `seg_*`, docs/interfaces.md).
//! All poses and twists are in the robot's base frame.

use crate::pose::Pose;
use nalgebra::Vector3;

/// Duration (s) of a segment that only holds a pose.
pub const HOLD_DURATION_S: f64 = 1.0;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SegmentCommand {
    /// Time the segment starts (s).
    pub t0_s: f64,
    /// Duration (s), > 0.
    pub duration_s: f64,
    pub start: Pose,
    /// Start linear velocity (m/s) and angular velocity (rad/s), base frame.
    pub start_v: Vector3<f64>,
    pub start_omega: Vector3<f64>,
    /// Start linear (m/s²) and angular (rad/s²) acceleration: zero at every waypoint (§4.2.3).
    pub start_a: Vector3<f64>,
    pub start_alpha: Vector3<f64>,
    pub end: Pose,
    pub end_v: Vector3<f64>,
    pub end_omega: Vector3<f64>,
    pub end_a: Vector3<f64>,
    pub end_alpha: Vector3<f64>,
}

impl SegmentCommand {
    /// A segment that keeps `pose` at rest from `t0_s` on.
    pub fn hold(pose: Pose, t0_s: f64) -> Self {
        let zero = Vector3::zeros();
        Self {
            t0_s,
            duration_s: HOLD_DURATION_S,
            start: pose,
            start_v: zero,
            start_omega: zero,
            start_a: zero,
            start_alpha: zero,
            end: pose,
            end_v: zero,
            end_omega: zero,
            end_a: zero,
            end_alpha: zero,
        }
    }

    /// A move with zero boundary accelerations.
    pub fn moving(
        t0_s: f64,
        duration_s: f64,
        start: Pose,
        start_twist: Twist,
        end: Pose,
        end_twist: Twist,
    ) -> Self {
        let zero = Vector3::zeros();
        Self {
            t0_s,
            duration_s,
            start,
            start_v: start_twist.v_m_s,
            start_omega: start_twist.omega_rad_s,
            start_a: zero,
            start_alpha: zero,
            end,
            end_v: end_twist.v_m_s,
            end_omega: end_twist.omega_rad_s,
            end_a: zero,
            end_alpha: zero,
        }
    }

    /// Time the segment ends (s).
    pub fn t_end_s(&self) -> f64 {
        self.t0_s + self.duration_s
    }

    /// Speed at the end (m/s).
    pub fn end_speed_m_s(&self) -> f64 {
        self.end_v.norm()
    }
}

/// Base-frame twist: linear (m/s) and angular (rad/s) velocity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Twist {
    pub v_m_s: Vector3<f64>,
    pub omega_rad_s: Vector3<f64>,
}

impl Twist {
    pub fn zero() -> Self {
        Self {
            v_m_s: Vector3::zeros(),
            omega_rad_s: Vector3::zeros(),
        }
    }
}
