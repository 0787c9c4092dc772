//! The robot's motion under joint torques: q̈ = ABA(q, q̇, τ_applied − D q̇), with
//! τ_applied = clamp(τ, −τ_max, τ_max) held constant over a communication step (zero-order
//! hold) and D the diagonal viscous damping, integrated on x = (q, q̇) by the chosen
//! [`crate::integrator`] (Dormand–Prince 5(4) by default, or fixed-substep RK4).
//!
//! The last forward-dynamics evaluation is remembered: Dormand–Prince's last stage is at the
//! new state under the step's torque, which is exactly the q̈ output read after the step, and
//! its kinematics pass is the one the pose outputs need; so reading the outputs after a step
//! costs neither an ABA nor a forward-kinematics pass.

use std::sync::Arc;

use rigid_body::nalgebra::Isometry3;
use rigid_body::{MAX_JOINTS, RobotModel, Workspace, aba, forward_kinematics};

use crate::integrator::{
    BOGACKI_SHAMPINE_32, DORMAND_PRINCE_54, IntegratorKind, IntegratorMemory, IntegratorSettings,
    JointVector, RK4_FSAL_43, StepError, advance_embedded, advance_rk4,
};

/// Joint positions (rad) and velocities (rad/s); entries beyond the robot's joints stay 0.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct JointState {
    pub q_rad: [f64; MAX_JOINTS],
    pub dq_rad_s: [f64; MAX_JOINTS],
}

/// Flange and tool frames in the base and world frames.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FramePoses {
    pub flange_in_base: Isometry3<f64>,
    pub flange_in_world: Isometry3<f64>,
    pub tool_in_base: Isometry3<f64>,
    pub tool_in_world: Isometry3<f64>,
}

/// The last forward-dynamics evaluation: its arguments (q rad, q̇ rad/s, τ_applied N m) and
/// result q̈ (rad/s²). Arguments compare by bits, so a hit returns exactly what recomputing
/// would, and a restored FMU state continues bit-identically without saving this.
#[derive(Clone, Copy, Debug)]
struct LastEvaluation {
    q_rad: JointVector,
    dq_rad_s: JointVector,
    tau_applied_n_m: JointVector,
    ddq_rad_s2: JointVector,
}

fn same_bits(a: &JointVector, b: &JointVector) -> bool {
    a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
}

/// The plant's dynamics: model, damping, integrator and a workspace, so stepping never
/// allocates.
#[derive(Clone, Debug)]
pub struct PlantDynamics {
    model: Arc<RobotModel>,
    workspace: Workspace,
    /// Viscous damping per joint, N m s/rad.
    damping_n_m_s_rad: [f64; MAX_JOINTS],
    settings: IntegratorSettings,
    memory: IntegratorMemory,
    last_evaluation: Option<LastEvaluation>,
    /// Joint positions (rad) of the workspace's last kinematics pass.
    workspace_q_rad: Option<JointVector>,
    /// ABA evaluations so far (the cost measure of the benchmark; not part of the FMU state).
    forward_dynamics_evaluations: u64,
}

impl PlantDynamics {
    pub fn new(
        model: Arc<RobotModel>,
        damping_n_m_s_rad: [f64; MAX_JOINTS],
        settings: IntegratorSettings,
    ) -> Result<Self, String> {
        if model.dof() > MAX_JOINTS {
            return Err(format!(
                "{}: {} joints; the plant handles at most {MAX_JOINTS}",
                model.source_name(),
                model.dof()
            ));
        }
        settings.validate()?;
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
            settings,
            memory: IntegratorMemory::new(&settings),
            last_evaluation: None,
            workspace_q_rad: None,
            forward_dynamics_evaluations: 0,
        })
    }

    pub fn model(&self) -> &RobotModel {
        &self.model
    }

    pub fn settings(&self) -> &IntegratorSettings {
        &self.settings
    }

    /// What the integrator carries to the next step, and the last step's statistics.
    pub fn integrator_memory(&self) -> IntegratorMemory {
        self.memory
    }

    /// Restores what [`Self::integrator_memory`] returned (FMU state), after checking it.
    pub fn set_integrator_memory(&mut self, memory: IntegratorMemory) -> Result<(), String> {
        memory.validate()?;
        self.memory = memory;
        Ok(())
    }

    /// Forward-dynamics (ABA) evaluations since construction, those answered by the last
    /// evaluation not counted.
    pub fn forward_dynamics_evaluations(&self) -> u64 {
        self.forward_dynamics_evaluations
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
        if !self
            .workspace_q_rad
            .is_some_and(|q| same_bits(&q, &state.q_rad))
        {
            forward_kinematics(&self.model, &mut self.workspace, &state.q_rad[..n]);
            self.workspace_q_rad = Some(state.q_rad);
        }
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
        q: &JointVector,
        dq: &JointVector,
        tau_applied: &JointVector,
    ) -> JointVector {
        if let Some(last) = &self.last_evaluation
            && same_bits(&last.q_rad, q)
            && same_bits(&last.dq_rad_s, dq)
            && same_bits(&last.tau_applied_n_m, tau_applied)
        {
            return last.ddq_rad_s2;
        }
        let ddq = forward_dynamics(
            &self.model,
            &mut self.workspace,
            &self.damping_n_m_s_rad,
            q,
            dq,
            tau_applied,
        );
        self.forward_dynamics_evaluations += 1;
        self.workspace_q_rad = Some(*q);
        self.last_evaluation = Some(LastEvaluation {
            q_rad: *q,
            dq_rad_s: *dq,
            tau_applied_n_m: *tau_applied,
            ddq_rad_s2: ddq,
        });
        ddq
    }

    /// Advances `state` from `time_s` by `step_s` with `tau_applied` held, by the configured
    /// integrator. On [`StepError::NonFinite`] the state is left at the non-finite value.
    pub fn step(
        &mut self,
        state: &mut JointState,
        tau_applied_n_m: &[f64; MAX_JOINTS],
        time_s: f64,
        step_s: f64,
    ) -> Result<(), StepError> {
        let dof = self.model.dof();
        let settings = self.settings;
        let mut memory = self.memory;
        let tau = *tau_applied_n_m;
        let mut acceleration = |q: &JointVector, dq: &JointVector| self.derivative(q, dq, &tau);
        let (q, dq) = (&mut state.q_rad, &mut state.dq_rad_s);
        let result = match settings.kind {
            IntegratorKind::Rk4 => advance_rk4(
                &mut acceleration,
                q,
                dq,
                dof,
                settings.integration_step_s,
                time_s,
                step_s,
            )
            .map(|substeps| {
                memory.accepted_steps = substeps;
                memory.rejected_steps = 0;
            }),
            IntegratorKind::Rk43
            | IntegratorKind::DormandPrince54
            | IntegratorKind::BogackiShampine32 => advance_embedded(
                match settings.kind {
                    IntegratorKind::Rk43 => &RK4_FSAL_43,
                    IntegratorKind::BogackiShampine32 => &BOGACKI_SHAMPINE_32,
                    _ => &DORMAND_PRINCE_54,
                },
                &mut acceleration,
                q,
                dq,
                dof,
                settings.tolerance,
                &mut memory,
                time_s,
                step_s,
            ),
        };
        self.memory = memory;
        result
    }
}

/// q̈ (rad/s²) = ABA(q, q̇, τ_applied − D q̇) on the first `model.dof()` joints.
fn forward_dynamics(
    model: &RobotModel,
    workspace: &mut Workspace,
    damping_n_m_s_rad: &JointVector,
    q: &JointVector,
    dq: &JointVector,
    tau_applied: &JointVector,
) -> JointVector {
    let n = model.dof();
    let mut tau_net = [0.0; MAX_JOINTS];
    for i in 0..n {
        tau_net[i] = tau_applied[i] - damping_n_m_s_rad[i] * dq[i];
    }
    let mut ddq = [0.0; MAX_JOINTS];
    aba(
        model,
        workspace,
        &q[..n],
        &dq[..n],
        &tau_net[..n],
        &mut ddq[..n],
    );
    ddq
}
