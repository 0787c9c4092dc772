//! Computed-torque PD control (thesis eq. 4.13) with saturation at the effort limits:
//!
//! τ_u = M(q) [q̈_d + K_d (q̇_d − q̇) + K_p (q_d − q)] + C(q, q̇) q̇ + g(q),  K_p = ω_n², K_d = 2 ω_n,
//! τ_i = clamp(τ_u,i, −τ_max,i, τ_max,i).
//!
//! With a perfect model the closed loop is ë + 2ω_n ė + ω_n² e = 0 per joint (critically
//! damped). The model here is the controller's own (its base mounting, payload, mass
//! multiplier), which may differ from the plant's (thesis §5.1–5.2).
//!
//! τ_u is inverse dynamics at the commanded acceleration q̈_cmd (the bracket), so it is computed
//! as one recursive Newton-Euler pass, τ_u = rnea(q, q̇, q̈_cmd), rather than M(q) from the CRBA
//! times q̈_cmd plus the nonlinear effects (a second pass): the same rigid-body physics (no
//! friction or damping term in either: the plant's joint damping is unknown to the controller),
//! equal to rounding, in about half the time (`benches/compute.rs`).
//!
//! Beside the law, `compute` evaluates what the reference alone requires: the feed-forward
//! torque τ_ff = rnea(q_d, q̇_d, q̈_d) (the same model: gravity from the base mounting, the
//! controller's payload and mass multiplier; no feedback term), and the largest use of the
//! effort limits by τ_ff and by τ_u: maxᵢ |τ_ff,i| / τ_max,i and maxᵢ |τ_u,i| / τ_max,i. After a
//! joint clamps, τ_u also holds the PD's reaction to the growing error; τ_ff does not, so it
//! says whether the reference itself asks for more than the limits. One more RNEA pass.

use std::sync::Arc;

use rigid_body::{MAX_JOINTS, RobotModel, Workspace, rnea};

/// Joint-space setpoint and measurement, 7 entries each (entries beyond the robot's joints
/// are ignored).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ControllerInput {
    pub q_des_rad: [f64; MAX_JOINTS],
    pub dq_des_rad_s: [f64; MAX_JOINTS],
    pub ddq_des_rad_s2: [f64; MAX_JOINTS],
    pub q_rad: [f64; MAX_JOINTS],
    pub dq_rad_s: [f64; MAX_JOINTS],
}

/// Torques of one evaluation; entries beyond the robot's joints are 0 / false.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ControllerOutput {
    /// After saturation, N m.
    pub tau_n_m: [f64; MAX_JOINTS],
    /// The control law before saturation, N m.
    pub tau_unsaturated_n_m: [f64; MAX_JOINTS],
    /// |τ_u,i| exceeded the effort limit, so τ_i is clamped.
    pub saturated: [bool; MAX_JOINTS],
    /// Inverse dynamics of the controller's model along the reference alone,
    /// rnea(q_d, q̇_d, q̈_d), N m: no feedback term.
    pub tau_feedforward_n_m: [f64; MAX_JOINTS],
    /// maxᵢ |τ_ff,i| / τ_max,i over the robot's joints (0 with no limits).
    pub feedforward_share: f64,
    /// maxᵢ |τ_u,i| / τ_max,i over the robot's joints: above 1 only when a joint saturates,
    /// and at least 1 when one does (the division rounds; it is monotone).
    pub torque_share: f64,
}

/// |τ| / τ_max: 0 for τ = 0 (also at a zero limit) and for an infinite limit (none set).
pub fn limit_share(tau_n_m: f64, limit_n_m: f64) -> f64 {
    let magnitude = tau_n_m.abs();
    if magnitude == 0.0 {
        0.0
    } else {
        magnitude / limit_n_m
    }
}

/// The controller: its robot model, gains and a workspace, so `compute` never allocates.
#[derive(Clone, Debug)]
pub struct ComputedTorqueController {
    model: Arc<RobotModel>,
    workspace: Workspace,
    /// K_p = ω_n², 1/s².
    kp_per_s2: f64,
    /// K_d = 2 ω_n, 1/s.
    kd_per_s: f64,
}

impl ComputedTorqueController {
    /// A controller for `model` (at most 7 joints) with natural frequency `omega_n_rad_s`.
    pub fn new(model: Arc<RobotModel>, omega_n_rad_s: f64) -> Result<Self, String> {
        if model.dof() > MAX_JOINTS {
            return Err(format!(
                "{}: {} joints; the controller handles at most {MAX_JOINTS}",
                model.source_name(),
                model.dof()
            ));
        }
        let workspace = model.workspace();
        let mut controller = Self {
            model,
            workspace,
            kp_per_s2: 0.0,
            kd_per_s: 0.0,
        };
        controller.set_natural_frequency(omega_n_rad_s)?;
        Ok(controller)
    }

    /// Sets K_p = ω_n², K_d = 2 ω_n. ω_n must be finite and ≥ 0 (0: feedforward only).
    pub fn set_natural_frequency(&mut self, omega_n_rad_s: f64) -> Result<(), String> {
        if !(omega_n_rad_s.is_finite() && omega_n_rad_s >= 0.0) {
            return Err(format!(
                "parameter omega_n = {omega_n_rad_s} rad/s must be finite and >= 0"
            ));
        }
        self.kp_per_s2 = omega_n_rad_s * omega_n_rad_s;
        self.kd_per_s = 2.0 * omega_n_rad_s;
        Ok(())
    }

    pub fn model(&self) -> &RobotModel {
        &self.model
    }

    /// Evaluates the control law, its saturation and the feed-forward torque of the reference.
    /// Inputs must be finite (the FMU layer checks). Allocates nothing.
    pub fn compute(&mut self, input: &ControllerInput, out: &mut ControllerOutput) {
        let n = self.model.dof();
        let q = &input.q_rad[..n];
        let dq = &input.dq_rad_s[..n];
        // Commanded acceleration of the error dynamics.
        let mut ddq_cmd = [0.0; MAX_JOINTS];
        for i in 0..n {
            ddq_cmd[i] = input.ddq_des_rad_s2[i]
                + self.kd_per_s * (input.dq_des_rad_s[i] - dq[i])
                + self.kp_per_s2 * (input.q_des_rad[i] - q[i]);
        }
        let mut tau_u = [0.0; MAX_JOINTS];
        rnea(
            &self.model,
            &mut self.workspace,
            q,
            dq,
            &ddq_cmd[..n],
            &mut tau_u[..n],
        );
        // The reference alone: the same model and workspace, no feedback term.
        let mut tau_ff = [0.0; MAX_JOINTS];
        rnea(
            &self.model,
            &mut self.workspace,
            &input.q_des_rad[..n],
            &input.dq_des_rad_s[..n],
            &input.ddq_des_rad_s2[..n],
            &mut tau_ff[..n],
        );
        let limits = self.model.effort_limits_n_m();
        *out = ControllerOutput::default();
        for i in 0..n {
            let tau = tau_u[i];
            let limit = limits[i];
            out.tau_unsaturated_n_m[i] = tau;
            out.tau_n_m[i] = tau.clamp(-limit, limit);
            out.saturated[i] = tau.abs() > limit;
            out.tau_feedforward_n_m[i] = tau_ff[i];
            out.torque_share = out.torque_share.max(limit_share(tau, limit));
            out.feedforward_share = out.feedforward_share.max(limit_share(tau_ff[i], limit));
        }
    }
}
