//! The FMI 2.0 Co-Simulation face of the block. Stateless: outputs are a function of this
//! step's inputs (direct feedthrough), computed when the importer reads them; `do_step` only
//! lets time advance. The only memory is which joints have already reported saturation, so
//! the warning comes once per joint, not at every step.

use std::path::PathBuf;
use std::sync::Arc;

use fmi2_export::{
    Block, BlockError, BlockResult, Context, RealRef, StateReader, StateWriter, StepOutcome,
    Variables,
};

use rigid_body::{EffortLimitSet, MAX_JOINTS, RobotSpec};

use crate::controller::{ComputedTorqueController, ControllerInput, ControllerOutput};

mod generated {
    fmi2_export::include_model!();
}
pub use generated::{GUID, MODEL, MODEL_IDENTIFIER, vr};

#[derive(Clone)]
pub struct JointController {
    /// Built by `initialize` from the parameters.
    controller: Option<ComputedTorqueController>,
    /// Joints whose saturation has been reported.
    saturation_reported: [bool; MAX_JOINTS],
    output: ControllerOutput,
}

/// The per-robot parameters as set on the instance.
pub fn read_robot_spec(vars: &Variables) -> BlockResult<RobotSpec> {
    Ok(RobotSpec {
        robot: vars.string(vr::ROBOT).to_owned(),
        urdf_path: vars.string(vr::URDF_PATH).to_owned(),
        base_link: vars.string(vr::BASE_LINK).to_owned(),
        tip_link: vars.string(vr::TIP_LINK).to_owned(),
        base_p_world_m: vars.reals(&vr::BASE_P_WORLD),
        base_rpy_world_rad: vars.reals(&vr::BASE_RPY_WORLD),
        payload_mass_kg: vars.real(vr::PAYLOAD_MASS),
        payload_com_m: vars.reals(&vr::PAYLOAD_COM),
        payload_inertia_kg_m2: vars.reals(&vr::PAYLOAD_INERTIA),
        mass_multiplier: vars.real(vr::MASS_MULTIPLIER),
        // The controller uses dynamics only: a tool offset does not change them.
        tool_p_flange_m: [0.0; 3],
        tool_rpy_flange_rad: [0.0; 3],
        effort_limits: EffortLimitSet::parse(vars.string(vr::EFFORT_LIMITS))
            .map_err(|e| BlockError::new(e.to_string()))?,
    })
}

/// Reads a 7-vector input, refusing non-finite values with the port name.
fn read_joint_input(
    vars: &Variables,
    refs: &[RealRef; MAX_JOINTS],
    name: &str,
    dof: usize,
) -> BlockResult<[f64; MAX_JOINTS]> {
    let values = vars.reals(refs);
    if let Some(i) = values[..dof].iter().position(|v| !v.is_finite()) {
        return Err(BlockError::new(format!(
            "input {name}[{}] = {} is not finite",
            i + 1,
            values[i]
        )));
    }
    Ok(values)
}

impl Block for JointController {
    fn instantiate(_ctx: &Context<'_>) -> BlockResult<Self> {
        Ok(Self {
            controller: None,
            saturation_reported: [false; MAX_JOINTS],
            output: ControllerOutput::default(),
        })
    }

    fn initialize(&mut self, vars: &mut Variables, ctx: &Context<'_>) -> BlockResult<()> {
        let spec = read_robot_spec(vars)?;
        let robots_dir: Option<PathBuf> = ctx.resources_dir.map(|d| d.join("robots"));
        let model = spec
            .build(robots_dir.as_deref())
            .map_err(|e| BlockError::new(e.to_string()))?;
        ctx.log.event(format_args!(
            "JointController: model {} ({} joints, effort limits {:?} N m, gravity in base {:?} m/s2)",
            model.source_name(),
            model.dof(),
            model.effort_limits_n_m(),
            model.gravity_in_base_m_s2().as_slice()
        ));
        self.controller = Some(ComputedTorqueController::new(
            Arc::new(model),
            vars.real(vr::OMEGA_N),
        )?);
        self.saturation_reported = [false; MAX_JOINTS];
        Ok(())
    }

    fn calculate_outputs(
        &mut self,
        vars: &mut Variables,
        time_s: f64,
        ctx: &Context<'_>,
    ) -> BlockResult<()> {
        let controller = self.controller.as_mut().ok_or_else(|| {
            BlockError::new("JointController: outputs read before initialization")
        })?;
        // omega_n is tunable: read it at every evaluation.
        controller.set_natural_frequency(vars.real(vr::OMEGA_N))?;
        let dof = controller.model().dof();
        let input = ControllerInput {
            q_des_rad: read_joint_input(vars, &vr::Q_DES, "q_des", dof)?,
            dq_des_rad_s: read_joint_input(vars, &vr::DQ_DES, "dq_des", dof)?,
            ddq_des_rad_s2: read_joint_input(vars, &vr::DDQ_DES, "ddq_des", dof)?,
            q_rad: read_joint_input(vars, &vr::Q, "q", dof)?,
            dq_rad_s: read_joint_input(vars, &vr::DQ, "dq", dof)?,
        };
        controller.compute(&input, &mut self.output);
        let out = &self.output;
        for i in 0..dof {
            if out.saturated[i] && !self.saturation_reported[i] {
                self.saturation_reported[i] = true;
                let model = controller.model();
                ctx.log.warning(format_args!(
                    "joint {} (tau[{}]) saturates at t = {time_s} s: computed {} N m, limit {} N m \
                     (reported once per joint)",
                    model.joint_names()[i],
                    i + 1,
                    out.tau_unsaturated_n_m[i],
                    model.effort_limits_n_m()[i]
                ));
            }
        }
        vars.set_reals(&vr::TAU, &out.tau_n_m);
        vars.set_reals(&vr::TAU_UNSATURATED, &out.tau_unsaturated_n_m);
        vars.set_booleans(&vr::SATURATED, &out.saturated);
        vars.set_reals(&vr::TAU_FEEDFORWARD, &out.tau_feedforward_n_m);
        vars.set_real(vr::FEEDFORWARD_SHARE, out.feedforward_share);
        vars.set_real(vr::TORQUE_SHARE, out.torque_share);
        Ok(())
    }

    fn do_step(
        &mut self,
        _vars: &mut Variables,
        _time_s: f64,
        _step_s: f64,
        _ctx: &Context<'_>,
    ) -> BlockResult<StepOutcome> {
        Ok(StepOutcome::Continue)
    }

    fn save_state(&self, out: &mut StateWriter<'_>) {
        for &reported in &self.saturation_reported {
            out.bool(reported);
        }
    }

    fn load_state(&mut self, input: &mut StateReader<'_>) -> BlockResult<()> {
        for reported in &mut self.saturation_reported {
            *reported = input.bool()?;
        }
        Ok(())
    }
}
