//! The robot's motion under joint torques: q̈ = ABA(q, q̇, τ_applied − D q̇), with
//! τ_applied = clamp(τ, −τ_max, τ_max) held constant over a communication step (zero-order
//! hold) and D the diagonal viscous damping. Classical RK4 on x = (q, q̇).
//!
//! Substeps: a communication step h is split into n = ⌈h / δ⌉ equal substeps of h / n ≤ δ,
//! δ the `integration_step`, so any h works (it need not be a multiple of δ) and the step ends
//! exactly at t + h. h / δ within 1e-9 of an integer counts as that integer, so that
//! h = 10 δ computed in floating point does not become 11 substeps.

use std::sync::Arc;

use rigid_body::nalgebra::Isometry3;
use rigid_body::{MAX_JOINTS, RobotModel, Workspace, aba, forward_kinematics};

/// Joint positions (rad) and velocities (rad/s); entries beyond the robot's joints stay 0.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct JointState {
    pub q_rad: [f64; MAX_JOINTS],
    pub dq_rad_s: [f64; MAX_JOINTS],
}

/// A joint whose state became NaN or infinite, and when.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NonFiniteState {
    pub joint_index: usize,
    pub time_s: f64,
}

/// Flange and tool frames in the base and world frames.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FramePoses {
    pub flange_in_base: Isometry3<f64>,
    pub flange_in_world: Isometry3<f64>,
    pub tool_in_base: Isometry3<f64>,
    pub tool_in_world: Isometry3<f64>,
}

/// Most RK4 substeps one communication step may need: 10^6 substeps are a 100 s step at the
/// default integration_step of 0.1 ms and take seconds of CPU; a longer step (e.g. h = 10^7 s,
/// 10^11 substeps) is refused by fmi2DoStep instead of hanging the importer.
pub const MAX_SUBSTEPS_PER_STEP: usize = 1_000_000;

/// Number of equal RK4 substeps for a communication step `step_s` with largest substep
/// `integration_step_s` (both > 0).
pub fn substep_count(step_s: f64, integration_step_s: f64) -> usize {
    let ratio = step_s / integration_step_s;
    let n = (ratio - 1e-9 * ratio.max(1.0)).ceil();
    n.max(1.0) as usize
}

/// The plant's dynamics: model, damping, substep and a workspace, so stepping never allocates.
#[derive(Clone, Debug)]
pub struct PlantDynamics {
    model: Arc<RobotModel>,
    workspace: Workspace,
    /// Viscous damping per joint, N m s/rad.
    damping_n_m_s_rad: [f64; MAX_JOINTS],
    /// Largest RK4 substep, s.
    integration_step_s: f64,
}

impl PlantDynamics {
    pub fn new(
        model: Arc<RobotModel>,
        damping_n_m_s_rad: [f64; MAX_JOINTS],
        integration_step_s: f64,
    ) -> Result<Self, String> {
        if model.dof() > MAX_JOINTS {
            return Err(format!(
                "{}: {} joints; the plant handles at most {MAX_JOINTS}",
                model.source_name(),
                model.dof()
            ));
        }
        if !(integration_step_s.is_finite() && integration_step_s > 0.0) {
            return Err(format!(
                "parameter integration_step = {integration_step_s} s must be finite and > 0"
            ));
        }
        for i in 0..model.dof() {
            let d = damping_n_m_s_rad[i];
            if !(d.is_finite() && d >= 0.0) {
                return Err(format!(
                    "parameter joint_damping[{}] = {d} N.m.s/rad must be finite and >= 0",
                    i + 1
                ));
            }
        }
        let workspace = model.workspace();
        Ok(Self {
            model,
            workspace,
            damping_n_m_s_rad,
            integration_step_s,
        })
    }

    pub fn model(&self) -> &RobotModel {
        &self.model
    }

    pub fn integration_step_s(&self) -> f64 {
        self.integration_step_s
    }

    /// τ clamped to the effort limits, N m; entries beyond the robot's joints are 0.
    pub fn applied_torque(&self, tau_n_m: &[f64; MAX_JOINTS]) -> [f64; MAX_JOINTS] {
        let mut out = [0.0; MAX_JOINTS];
        let limits = self.model.effort_limits_n_m();
        for i in 0..self.model.dof() {
            out[i] = tau_n_m[i].clamp(-limits[i], limits[i]);
        }
        out
    }

    /// Joint accelerations (rad/s²) at `state` under the applied torque (damping added here).
    pub fn acceleration(
        &mut self,
        state: &JointState,
        tau_applied_n_m: &[f64; MAX_JOINTS],
    ) -> [f64; MAX_JOINTS] {
        self.derivative(&state.q_rad, &state.dq_rad_s, tau_applied_n_m)
    }

    /// Flange and tool poses at the state's joint positions.
    pub fn frame_poses(&mut self, state: &JointState) -> FramePoses {
        let n = self.model.dof();
        forward_kinematics(&self.model, &mut self.workspace, &state.q_rad[..n]);
        let base_in_world = self.model.options().base_pose_in_world;
        let flange_in_base = *self.workspace.flange_pose_in_base();
        let tool_in_base = self.workspace.tool_pose_in_base();
        FramePoses {
            flange_in_base,
            flange_in_world: base_in_world * flange_in_base,
            tool_in_base,
            tool_in_world: base_in_world * tool_in_base,
        }
    }

    fn derivative(
        &mut self,
        q: &[f64; MAX_JOINTS],
        dq: &[f64; MAX_JOINTS],
        tau_applied: &[f64; MAX_JOINTS],
    ) -> [f64; MAX_JOINTS] {
        let n = self.model.dof();
        let mut tau_net = [0.0; MAX_JOINTS];
        for i in 0..n {
            tau_net[i] = tau_applied[i] - self.damping_n_m_s_rad[i] * dq[i];
        }
        let mut ddq = [0.0; MAX_JOINTS];
        aba(
            &self.model,
            &mut self.workspace,
            &q[..n],
            &dq[..n],
            &tau_net[..n],
            &mut ddq[..n],
        );
        ddq
    }

    /// Advances `state` from `time_s` by `step_s` with `tau_applied` held, in
    /// [`substep_count`] RK4 substeps. Stops at the first substep that leaves a non-finite
    /// state, and says which joint and at what time.
    pub fn step(
        &mut self,
        state: &mut JointState,
        tau_applied_n_m: &[f64; MAX_JOINTS],
        time_s: f64,
        step_s: f64,
    ) -> Result<(), NonFiniteState> {
        let n_sub = substep_count(step_s, self.integration_step_s);
        let h = step_s / n_sub as f64;
        for k in 0..n_sub {
            self.rk4_substep(state, tau_applied_n_m, h);
            let dof = self.model.dof();
            if let Some(joint_index) =
                (0..dof).find(|&i| !(state.q_rad[i].is_finite() && state.dq_rad_s[i].is_finite()))
            {
                return Err(NonFiniteState {
                    joint_index,
                    time_s: time_s + (k + 1) as f64 * h,
                });
            }
        }
        Ok(())
    }

    fn rk4_substep(&mut self, state: &mut JointState, tau: &[f64; MAX_JOINTS], h: f64) {
        let n = self.model.dof();
        let (q0, v0) = (state.q_rad, state.dq_rad_s);
        let offset = |x: &[f64; MAX_JOINTS], dx: &[f64; MAX_JOINTS], s: f64| {
            let mut out = *x;
            for i in 0..n {
                out[i] += s * dx[i];
            }
            out
        };
        // k1..k4 of q are the velocities, of q̇ the accelerations.
        let a1 = self.derivative(&q0, &v0, tau);
        let (q2, v2) = (offset(&q0, &v0, h / 2.0), offset(&v0, &a1, h / 2.0));
        let a2 = self.derivative(&q2, &v2, tau);
        let (q3, v3) = (offset(&q0, &v2, h / 2.0), offset(&v0, &a2, h / 2.0));
        let a3 = self.derivative(&q3, &v3, tau);
        let (q4, v4) = (offset(&q0, &v3, h), offset(&v0, &a3, h));
        let a4 = self.derivative(&q4, &v4, tau);
        for i in 0..n {
            state.q_rad[i] = q0[i] + h / 6.0 * (v0[i] + 2.0 * v2[i] + 2.0 * v3[i] + v4[i]);
            state.dq_rad_s[i] = v0[i] + h / 6.0 * (a1[i] + 2.0 * a2[i] + 2.0 * a3[i] + a4[i]);
        }
    }
}
