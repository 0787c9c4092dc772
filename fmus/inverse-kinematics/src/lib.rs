//! # inverse-kinematics
//!
//! The InverseKinematics block of the thesis's architecture (§4.4), one per robot: a reference
//! tool pose, twist and acceleration in the robot's base frame (from the TrajectoryGenerator)
//! become desired joint positions `q_des`, velocities and accelerations for the JointController.
//!
//! - Position level ([`solver`]): Levenberg–Marquardt / damped least squares on the weighted
//!   pose error, adaptive damping, joint limits by projection; warm-started every step from a
//!   second-order predictor along the previous solution's J⁺ẋ motion ([`tracker`], §4.4.1);
//!   optional reset on failure (§4.4.3); the initial configuration solved from the first
//!   reference pose (§4.1.4) or given.
//! - Velocity level: `dq_des_pinv` = J⁺ [v; ω] with the base-aligned geometric Jacobian at the
//!   tool point and the angular velocity ω (eq. 4.12), and `dq_des_derivative`, a backward
//!   difference of `q_des` (fourth order, variable-step weights, lower order in the first
//!   samples after the start or a reset); both are output, `velocity_method` picks which is
//!   `dq_des`. From the fifth sample on they agree to below 1e-7 rad/s at 0.5 m/s, 1 ms steps
//!   (a second-order difference alone would be 1.2e-6 rad/s off) — see [`tracker`] for why
//!   the thesis saw a 35× gap and what avoids it.
//! - `ddq_des` is the time derivative of J⁺ẋ: J⁺([a; α] − J̇q̇) + (I − J⁺J) J̇ᵀ(J Jᵀ)⁻¹ẋ.
//! - Diagnostics: residuals |FK(q_des) − reference| (§4.2.6), manipulability det(J Jᵀ) and its
//!   square root, `reachable`.
//!
//! Per step nothing allocates: the Jacobian is a fixed 6 × 7 matrix, every pseudo-inverse a
//! 6 × 6 Cholesky solve ([`pinv`]), and the outputs factorise J Jᵀ at the solution once. The
//! cost per step and its benchmark: README.md. [`fmu`] wraps it all as an FMI 2.0
//! Co-Simulation FMU (`modelDescriptions/InverseKinematics.xml`).

pub mod fmu;
pub mod pinv;
pub mod pose;
pub mod solver;
pub mod tracker;

pub use pinv::{JointVector, MAX_DOF};
pub use pose::TargetPose;
pub use solver::{PositionSolver, SolveReport, SolverSettings};
pub use tracker::{
    IkOutputs, IkSettings, InitialConfiguration, InverseKinematics, Reference, VelocityMethod,
};
