//! TrajectoryGenerator block (thesis §3.5, §4.3): a smooth reference pose, twist and
//! acceleration between two waypoints, in the robot's base frame.
//!
//! The block logic has no FMI in it: [`profile`] holds the time laws, [`so3`] the rotation-group
//! maps, [`segment`] a whole segment. [`fmu`] is the thin FMI 2.0 Co-Simulation wrapper; its
//! ports and parameters are in `modelDescriptions/TrajectoryGenerator.xml`.
//!
//! # Behaviour
//! - Stateless: the outputs at time `t` are a function of the segment inputs (`seg_t0`,
//!   `seg_duration`, start/end pose, twist, acceleration) and `t`, with
//!   `s = (t - seg_t0) / seg_duration` clamped to [0, 1]. Before the segment the start state is
//!   held; after it the end pose is held at rest: zero twist and acceleration (a segment that
//!   has ended with no successor holds still; the pose never extrapolates). `seg_progress` is
//!   `s`.
//! - Parameter `profile`: 1 quintic (p, v, a met at both ends: the thesis's choice), 2 septic
//!   (p, v, a and zero jerk at both ends: continuous jerk across segments, the thesis's §8
//!   recommendation), 3 cubic (p, v only; the acceleration jumps at segment ends), 4 trapezoidal
//!   (straight line and single-axis rotation with a trapezoidal velocity time-scaling, at rest at
//!   both ends; the boundary velocities and accelerations are ignored; parameter
//!   `trapezoid_accel_fraction` in (0, 0.5] is the accelerating share of the duration).
//! - Orientation: `R(t) = R0 Exp(r(t))` with the rotation vector `r` of `R0ᵀ R(t)` following the
//!   profile from 0 to `Log(R0ᵀ R1)` (shortest path, angle ≤ π), its end rates mapped through the
//!   inverse left Jacobian of SO(3), so `ref_omega = R0 J_l(r) ṙ` and `ref_alpha` meet the
//!   boundary values exactly. `ref_quat` starts at `start_quat` (normalised) and is continuous;
//!   it ends at `end_quat`, or at `-end_quat` (the same rotation) when the two inputs lie in
//!   opposite hemispheres.
//! - Repaired inputs warn once when the condition appears: a quaternion with
//!   `|‖q‖ − 1| > 1e-6` is normalised; `seg_duration ≤ 0` holds the start state. A zero or
//!   non-finite quaternion and any non-finite input are errors naming the variable.

pub mod fmu;
pub use trajectory_law::{profile, segment, so3};
