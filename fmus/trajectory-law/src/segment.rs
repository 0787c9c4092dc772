//! One waypoint-to-waypoint segment: reference pose, twist and acceleration at time `t`.
//!
//! Position follows the profile per base-frame axis. Orientation follows
//! `R(t) = R0 Exp(r(t))`, where the rotation vector `r` of `R0ᵀ R(t)` follows the same profile
//! from `0` to `r1 = Log(R0ᵀ R1)` (shortest path). Its boundary rates are the boundary angular
//! velocities and accelerations mapped through the left Jacobian of SO(3), so the output
//! angular velocity `omega = R0 J_l(r) r_dot` and acceleration meet them exactly; nothing is
//! an Euler-angle difference.
//!
//! Time outside the segment: before `t0` the start state is held; after `t0 + T` the end pose is
//! held at rest (zero twist and acceleration: a segment that has ended with no successor holds
//! still; at `t0 + T` itself the end state with its twist and acceleration is output).

use nalgebra::{UnitQuaternion, Vector3};

use crate::profile::{BoundaryState, Profile, ProfileError, TimeLaw};
use crate::so3;

/// A boundary pose with its twist and acceleration, all in the robot's base frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BoundaryPose {
    /// Position (m).
    pub position_m: Vector3<f64>,
    /// Orientation: rotation from the frame's axes to the base axes.
    pub orientation: UnitQuaternion<f64>,
    /// Linear velocity (m/s).
    pub velocity_m_s: Vector3<f64>,
    /// Angular velocity (rad/s).
    pub angular_velocity_rad_s: Vector3<f64>,
    /// Linear acceleration (m/s²).
    pub acceleration_m_s2: Vector3<f64>,
    /// Angular acceleration (rad/s²).
    pub angular_acceleration_rad_s2: Vector3<f64>,
}

impl BoundaryPose {
    /// At rest at `position_m` with `orientation`.
    pub fn at_rest(position_m: Vector3<f64>, orientation: UnitQuaternion<f64>) -> Self {
        Self {
            position_m,
            orientation,
            velocity_m_s: Vector3::zeros(),
            angular_velocity_rad_s: Vector3::zeros(),
            acceleration_m_s2: Vector3::zeros(),
            angular_acceleration_rad_s2: Vector3::zeros(),
        }
    }
}

/// The reference at one instant (base frame).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Reference {
    pub position_m: Vector3<f64>,
    pub orientation: UnitQuaternion<f64>,
    pub velocity_m_s: Vector3<f64>,
    pub angular_velocity_rad_s: Vector3<f64>,
    pub acceleration_m_s2: Vector3<f64>,
    pub angular_acceleration_rad_s2: Vector3<f64>,
    /// `(t - t0) / T` clamped to [0, 1].
    pub progress: f64,
}

impl Reference {
    fn holding(pose: &BoundaryPose, progress: f64) -> Self {
        Self {
            position_m: pose.position_m,
            orientation: pose.orientation,
            velocity_m_s: pose.velocity_m_s,
            angular_velocity_rad_s: pose.angular_velocity_rad_s,
            acceleration_m_s2: pose.acceleration_m_s2,
            angular_acceleration_rad_s2: pose.angular_acceleration_rad_s2,
            progress,
        }
    }
}

/// A planned segment.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Segment {
    start: BoundaryPose,
    /// `None` when the duration is not positive: the start state is held (the caller warns).
    motion: Option<Motion>,
}

#[derive(Clone, Copy, Debug, PartialEq)]
struct Motion {
    start_time_s: f64,
    duration_s: f64,
    start_orientation: UnitQuaternion<f64>,
    position: TimeLaw,
    /// Law of the rotation vector of `R0ᵀ R(t)` (rad), in the start frame's axes.
    rotation: TimeLaw,
}

impl Segment {
    /// Plans the segment from `start` to `end`, starting at `start_time_s`, lasting
    /// `duration_s`. Orientations must be unit quaternions (the FMU normalises its inputs).
    pub fn plan(
        profile: Profile,
        start_time_s: f64,
        duration_s: f64,
        start: &BoundaryPose,
        end: &BoundaryPose,
    ) -> Result<Self, ProfileError> {
        if duration_s <= 0.0 {
            return Ok(Segment {
                start: *start,
                motion: None,
            });
        }
        let position = TimeLaw::plan(
            profile,
            duration_s,
            &BoundaryState {
                value: start.position_m,
                rate: start.velocity_m_s,
                accel: start.acceleration_m_s2,
            },
            &BoundaryState {
                value: end.position_m,
                rate: end.velocity_m_s,
                accel: end.acceleration_m_s2,
            },
        )?;
        let r0_inv = start.orientation.inverse();
        let r_end = so3::log(&(r0_inv * end.orientation));
        // Start: r = 0, J_l = I and J_l_dot r_dot = ½ r_dot x r_dot = 0.
        let rate_start = r0_inv * start.angular_velocity_rad_s;
        let accel_start = r0_inv * start.angular_acceleration_rad_s2;
        // End: omega = R0 J_l r_dot, alpha = R0 (J_l r_ddot + J_l_dot r_dot).
        let jl_inv = so3::left_jacobian_inverse(&r_end);
        let rate_end = jl_inv * (r0_inv * end.angular_velocity_rad_s);
        let accel_end = jl_inv
            * (r0_inv * end.angular_acceleration_rad_s2
                - so3::left_jacobian_rate(&r_end, &rate_end) * rate_end);
        let rotation = TimeLaw::plan(
            profile,
            duration_s,
            &BoundaryState {
                value: Vector3::zeros(),
                rate: rate_start,
                accel: accel_start,
            },
            &BoundaryState {
                value: r_end,
                rate: rate_end,
                accel: accel_end,
            },
        )?;
        Ok(Segment {
            start: *start,
            motion: Some(Motion {
                start_time_s,
                duration_s,
                start_orientation: start.orientation,
                position,
                rotation,
            }),
        })
    }

    /// Whether the segment only holds its start state (duration not positive).
    pub fn holds_start(&self) -> bool {
        self.motion.is_none()
    }

    /// The reference at time `t_s`.
    pub fn sample(&self, t_s: f64) -> Reference {
        match &self.motion {
            None => Reference::holding(&self.start, 0.0),
            Some(motion) => motion.sample(t_s),
        }
    }
}

impl Motion {
    fn sample(&self, t_s: f64) -> Reference {
        let s = ((t_s - self.start_time_s) / self.duration_s).clamp(0.0, 1.0);
        let mut reference = self.sample_at(s);
        // (Within a nanosecond of the end is the end: masters count time differently.)
        if t_s > self.start_time_s + self.duration_s + 1e-9 {
            // Ended with no successor: hold the end pose still. Holding the end twist instead
            // makes a tracking controller settle past the end (by 2 v / omega_n for a critically
            // damped PD fed that twist) while the pose stays put.
            let end = BoundaryPose::at_rest(reference.position_m, reference.orientation);
            reference = Reference::holding(&end, 1.0);
        }
        reference
    }

    fn sample_at(&self, s: f64) -> Reference {
        let p = self.position.sample(s);
        let r = self.rotation.sample(s);
        let r0 = &self.start_orientation;
        let jl = so3::left_jacobian(&r.value);
        let jl_rate = so3::left_jacobian_rate(&r.value, &r.rate);
        Reference {
            position_m: p.value,
            orientation: r0 * so3::exp(&r.value),
            velocity_m_s: p.rate,
            angular_velocity_rad_s: r0 * (jl * r.rate),
            acceleration_m_s2: p.accel,
            angular_acceleration_rad_s2: r0 * (jl * r.accel + jl_rate * r.rate),
            progress: s,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn panda_ready_orientation() -> UnitQuaternion<f64> {
        // diag(1, -1, -1) (pi about x) then -45 degrees about the base z axis.
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), -PI / 4.0)
            * UnitQuaternion::from_axis_angle(&Vector3::x_axis(), PI)
    }

    fn moving_boundaries() -> (BoundaryPose, BoundaryPose) {
        let start = BoundaryPose {
            position_m: Vector3::new(0.3069, 0.0, 0.5903),
            orientation: panda_ready_orientation(),
            velocity_m_s: Vector3::new(0.05, -0.02, 0.01),
            angular_velocity_rad_s: Vector3::new(0.3, -0.2, 0.5),
            acceleration_m_s2: Vector3::new(0.4, 0.1, -0.3),
            angular_acceleration_rad_s2: Vector3::new(-1.0, 0.7, 0.2),
        };
        let end = BoundaryPose {
            position_m: Vector3::new(0.4069, 0.05, 0.55),
            orientation: UnitQuaternion::from_euler_angles(0.4, -0.3, 1.2) * start.orientation,
            velocity_m_s: Vector3::new(-0.1, 0.08, 0.0),
            angular_velocity_rad_s: Vector3::new(-0.4, 0.6, 0.1),
            acceleration_m_s2: Vector3::new(-0.2, 0.5, 0.9),
            angular_acceleration_rad_s2: Vector3::new(0.8, -1.5, 0.6),
        };
        (start, end)
    }

    fn assert_matches(reference: &Reference, pose: &BoundaryPose, tol: f64) {
        assert!((reference.position_m - pose.position_m).amax() <= tol);
        assert!(reference.orientation.angle_to(&pose.orientation) <= tol);
        assert!((reference.velocity_m_s - pose.velocity_m_s).amax() <= tol);
        let omega = reference.angular_velocity_rad_s - pose.angular_velocity_rad_s;
        assert!(omega.amax() <= tol, "omega error {omega}");
        assert!((reference.acceleration_m_s2 - pose.acceleration_m_s2).amax() <= tol);
        let alpha = reference.angular_acceleration_rad_s2 - pose.angular_acceleration_rad_s2;
        assert!(alpha.amax() <= tol, "alpha error {alpha}");
    }

    #[test]
    fn quintic_and_septic_meet_full_boundary_states_at_both_ends() {
        let (start, end) = moving_boundaries();
        for profile in [Profile::Quintic, Profile::Septic] {
            let segment = Segment::plan(profile, 2.0, 0.8, &start, &end).unwrap();
            assert_matches(&segment.sample(2.0), &start, 1e-12);
            assert_matches(&segment.sample(2.8), &end, 1e-12);
            // Held outside the segment, no extrapolation.
            assert_matches(&segment.sample(-5.0), &start, 1e-12);
            // After the end: the end pose at rest (zero twist and acceleration).
            let rest = BoundaryPose::at_rest(end.position_m, end.orientation);
            assert_matches(&segment.sample(9.0), &rest, 1e-12);
            assert_matches(&segment.sample(2.8 + 1e-6), &rest, 1e-12);
            assert_eq!(segment.sample(9.0).progress, 1.0);
            assert!((segment.sample(2.2).progress - 0.25).abs() < 1e-15);
        }
    }

    /// Output twist and acceleration are the time derivatives of the output pose.
    #[test]
    fn twist_and_acceleration_are_derivatives_of_the_pose() {
        let (start, end) = moving_boundaries();
        let segment = Segment::plan(Profile::Septic, 0.0, 1.3, &start, &end).unwrap();
        let h = 1e-5;
        for t in [0.1, 0.5, 0.9, 1.2] {
            let (m, c, p) = (
                segment.sample(t - h),
                segment.sample(t),
                segment.sample(t + h),
            );
            let v = (p.position_m - m.position_m) / (2.0 * h);
            assert!((v - c.velocity_m_s).amax() < 1e-8);
            // omega from dR/dt Rᵀ.
            let dr = (p.orientation.to_rotation_matrix().into_inner()
                - m.orientation.to_rotation_matrix().into_inner())
                / (2.0 * h);
            let w = dr * c.orientation.to_rotation_matrix().into_inner().transpose();
            let omega = Vector3::new(w[(2, 1)], w[(0, 2)], w[(1, 0)]);
            assert!((omega - c.angular_velocity_rad_s).amax() < 1e-8, "t={t}");
            let alpha = (p.angular_velocity_rad_s - m.angular_velocity_rad_s) / (2.0 * h);
            assert!((alpha - c.angular_acceleration_rad_s2).amax() < 1e-6);
            let a = (p.velocity_m_s - m.velocity_m_s) / (2.0 * h);
            assert!((a - c.acceleration_m_s2).amax() < 1e-7);
        }
    }

    #[test]
    fn rotation_through_pi_takes_the_short_way_without_jumps() {
        // From +170 to -170 degrees about z: 20 degrees through 180, not 340 back.
        let z = Vector3::z_axis();
        let start = BoundaryPose::at_rest(
            Vector3::zeros(),
            UnitQuaternion::from_axis_angle(&z, 170f64.to_radians()),
        );
        let end = BoundaryPose::at_rest(
            Vector3::zeros(),
            UnitQuaternion::from_axis_angle(&z, -170f64.to_radians()),
        );
        let segment = Segment::plan(Profile::Quintic, 0.0, 1.0, &start, &end).unwrap();
        let mut previous = segment.sample(0.0).orientation;
        let mut travelled = 0.0;
        for i in 1..=1000 {
            let q = segment.sample(i as f64 * 1e-3).orientation;
            // The quaternion itself moves continuously (no sign flip).
            assert!((q.into_inner() - previous.into_inner()).norm() < 1e-3);
            travelled += q.angle_to(&previous);
            previous = q;
        }
        assert!((travelled - 20f64.to_radians()).abs() < 1e-9);
        assert!(previous.angle_to(&end.orientation) < 1e-12);
        let omega = segment.sample(0.5).angular_velocity_rad_s;
        assert!(omega.z > 0.0 && omega.x.abs() < 1e-15 && omega.y.abs() < 1e-15);
    }

    #[test]
    fn trapezoid_rotates_about_a_fixed_axis_and_ends_at_rest() {
        let (mut start, mut end) = moving_boundaries();
        for b in [&mut start, &mut end] {
            *b = BoundaryPose::at_rest(b.position_m, b.orientation);
        }
        let profile = Profile::Trapezoidal {
            accel_fraction: 0.3,
        };
        let segment = Segment::plan(profile, 0.0, 1.0, &start, &end).unwrap();
        assert_matches(&segment.sample(0.0), &start, 1e-12);
        assert_matches(&segment.sample(1.0), &end, 1e-12);
        let axis = start.orientation * so3::log(&(start.orientation.inverse() * end.orientation));
        let omega = segment.sample(0.5).angular_velocity_rad_s;
        assert!(omega.cross(&axis).amax() < 1e-12 && omega.dot(&axis) > 0.0);
    }

    #[test]
    fn non_positive_duration_holds_the_start() {
        let (start, end) = moving_boundaries();
        let segment = Segment::plan(Profile::Quintic, 0.0, 0.0, &start, &end).unwrap();
        assert!(segment.holds_start());
        assert_matches(&segment.sample(3.0), &start, 1e-15);
        assert_eq!(segment.sample(3.0).progress, 0.0);
    }
}
