//! FMI 2.0 Co-Simulation wrapper (fmi2-export): parameters → [`ControllerConfig`], inputs →
//! [`Inputs`], [`Outputs`] → output variables. No direct feedthrough: `calculate_outputs` only
//! publishes the state `do_step` computed from the previous communication point's inputs.

use crate::controller::{ControllerConfig, Inputs, MainController, RobotInputs, RobotOutputs};
use crate::deviation::{DeviationLimits, DeviationPolicy};
use crate::errors::Sender;
use crate::follower::FollowerRelation;
use crate::leader_follower::Algorithm;
use crate::path::PathShape;
use crate::phases::Phase;
use crate::pose::{Pose, pose_from_p_quat, pose_from_p_rpy, quat_wxyz};
use crate::scenario::{ScenarioDefaults, read_scenario};
use crate::schedule::{MotionLimits, Profile};
use crate::time_scaling::TimeScalingConfig;
use fmi2_export::{
    Block, BlockError, BlockResult, Context, StateReader, StateWriter, StepOutcome, Variables,
    export_fmi2,
};
use std::path::{Path, PathBuf};
use std::sync::Arc;

// The generated start values include π (the default tool and base orientations).
#[allow(clippy::approx_constant)]
mod model {
    fmi2_export::include_model!();
}
use model::vr;

/// Value references of one robot's ports.
struct RobotPorts {
    tool_p: [vr_t::RealRef; 3],
    tool_quat: [vr_t::RealRef; 4],
    ref_p: [vr_t::RealRef; 3],
    ref_quat: [vr_t::RealRef; 4],
    residual_position: vr_t::RealRef,
    residual_orientation: vr_t::RealRef,
    reachable: vr_t::BooleanRef,
    manipulability: vr_t::RealRef,
    seg_t0: vr_t::RealRef,
    seg_duration: vr_t::RealRef,
    start_p: [vr_t::RealRef; 3],
    start_quat: [vr_t::RealRef; 4],
    start_v: [vr_t::RealRef; 3],
    start_omega: [vr_t::RealRef; 3],
    start_a: [vr_t::RealRef; 3],
    start_alpha: [vr_t::RealRef; 3],
    end_p: [vr_t::RealRef; 3],
    end_quat: [vr_t::RealRef; 4],
    end_v: [vr_t::RealRef; 3],
    end_omega: [vr_t::RealRef; 3],
    end_a: [vr_t::RealRef; 3],
    end_alpha: [vr_t::RealRef; 3],
    position_error: vr_t::RealRef,
    orientation_error: vr_t::RealRef,
    projection_error: vr_t::RealRef,
    progress: vr_t::RealRef,
    speed_target: vr_t::RealRef,
}

mod vr_t {
    pub use fmi2_export::{BooleanRef, RealRef};
}

macro_rules! robot_ports {
    ($($field:ident = $vr:ident),* $(,)?) => { RobotPorts { $($field: vr::$vr),* } };
}

const LEADER: RobotPorts = robot_ports!(
    tool_p = LEADER_TOOL_P,
    tool_quat = LEADER_TOOL_QUAT,
    ref_p = LEADER_REF_P,
    ref_quat = LEADER_REF_QUAT,
    residual_position = LEADER_RESIDUAL_POSITION,
    residual_orientation = LEADER_RESIDUAL_ORIENTATION,
    reachable = LEADER_REACHABLE,
    manipulability = LEADER_MANIPULABILITY,
    seg_t0 = LEADER_SEG_T0,
    seg_duration = LEADER_SEG_DURATION,
    start_p = LEADER_START_P,
    start_quat = LEADER_START_QUAT,
    start_v = LEADER_START_V,
    start_omega = LEADER_START_OMEGA,
    start_a = LEADER_START_A,
    start_alpha = LEADER_START_ALPHA,
    end_p = LEADER_END_P,
    end_quat = LEADER_END_QUAT,
    end_v = LEADER_END_V,
    end_omega = LEADER_END_OMEGA,
    end_a = LEADER_END_A,
    end_alpha = LEADER_END_ALPHA,
    position_error = LEADER_POSITION_ERROR,
    orientation_error = LEADER_ORIENTATION_ERROR,
    projection_error = LEADER_PROJECTION_ERROR,
    progress = LEADER_PROGRESS,
    speed_target = LEADER_SPEED_TARGET,
);

const FOLLOWER: RobotPorts = robot_ports!(
    tool_p = FOLLOWER_TOOL_P,
    tool_quat = FOLLOWER_TOOL_QUAT,
    ref_p = FOLLOWER_REF_P,
    ref_quat = FOLLOWER_REF_QUAT,
    residual_position = FOLLOWER_RESIDUAL_POSITION,
    residual_orientation = FOLLOWER_RESIDUAL_ORIENTATION,
    reachable = FOLLOWER_REACHABLE,
    manipulability = FOLLOWER_MANIPULABILITY,
    seg_t0 = FOLLOWER_SEG_T0,
    seg_duration = FOLLOWER_SEG_DURATION,
    start_p = FOLLOWER_START_P,
    start_quat = FOLLOWER_START_QUAT,
    start_v = FOLLOWER_START_V,
    start_omega = FOLLOWER_START_OMEGA,
    start_a = FOLLOWER_START_A,
    start_alpha = FOLLOWER_START_ALPHA,
    end_p = FOLLOWER_END_P,
    end_quat = FOLLOWER_END_QUAT,
    end_v = FOLLOWER_END_V,
    end_omega = FOLLOWER_END_OMEGA,
    end_a = FOLLOWER_END_A,
    end_alpha = FOLLOWER_END_ALPHA,
    position_error = FOLLOWER_POSITION_ERROR,
    orientation_error = FOLLOWER_ORIENTATION_ERROR,
    projection_error = FOLLOWER_PROJECTION_ERROR,
    progress = FOLLOWER_PROGRESS,
    speed_target = FOLLOWER_SPEED_TARGET,
);

#[derive(Clone)]
pub struct MainControllerFmu {
    controller: Option<Arc<MainController>>,
    /// Length of the stop reason last written to the output (written only when it changes).
    published_reason: usize,
}

impl Block for MainControllerFmu {
    fn instantiate(_ctx: &Context<'_>) -> BlockResult<Self> {
        Ok(Self {
            controller: None,
            published_reason: usize::MAX,
        })
    }

    fn initialize(&mut self, vars: &mut Variables, ctx: &Context<'_>) -> BlockResult<()> {
        let config = config_from(vars, ctx)?;
        let mc = MainController::new(config, ctx.start_time_s).map_err(BlockError::new)?;
        let plans = mc.plans();
        ctx.log.event(format_args!(
            "{} phase(s), {} leader waypoints in phase 1 ('{}', {})",
            plans.len(),
            plans[0].leader.waypoints.len(),
            plans[0].name,
            plans[0].algorithm.name()
        ));
        self.controller = Some(Arc::new(mc));
        self.published_reason = usize::MAX;
        Ok(())
    }

    fn calculate_outputs(
        &mut self,
        vars: &mut Variables,
        _time_s: f64,
        _ctx: &Context<'_>,
    ) -> BlockResult<()> {
        let mc = self
            .controller
            .as_ref()
            .ok_or("calculate_outputs before initialize")?;
        let o = mc.outputs();
        write_robot(vars, &LEADER, &o.leader);
        write_robot(vars, &FOLLOWER, &o.follower);
        vars.set_real(vr::SENDER_ERROR, o.scan.sender_m);
        vars.set_real(vr::RECEIVER_ERROR, o.scan.receiver_m);
        vars.set_real(vr::TOTAL_ERROR, o.scan.total_m);
        vars.set_integer(vr::PHASE, o.phase);
        vars.set_boolean(vr::DONE, o.done);
        vars.set_boolean(vr::STOPPED, o.stopped);
        vars.set_integer(vr::STOP_CODE, o.stop_code);
        if self.published_reason != o.stop_reason.len() {
            vars.set_string(vr::STOP_REASON, &o.stop_reason);
            self.published_reason = o.stop_reason.len();
        }
        Ok(())
    }

    fn do_step(
        &mut self,
        vars: &mut Variables,
        time_s: f64,
        step_s: f64,
        ctx: &Context<'_>,
    ) -> BlockResult<StepOutcome> {
        let inputs = Inputs {
            leader: read_robot(vars, &LEADER, "leader", ctx)?,
            follower: read_robot(vars, &FOLLOWER, "follower", ctx)?,
        };
        let arc = self
            .controller
            .as_mut()
            .ok_or("do_step before initialize")?;
        // Copy-on-write: an FMU state snapshot may share the controller.
        let mc = Arc::make_mut(arc);
        let phase_before = mc.phase_index();
        mc.step(time_s, step_s, &inputs);
        for w in mc.drain_warnings() {
            ctx.log.warning(format_args!("t = {time_s} s: {w}"));
        }
        if mc.phase_index() != phase_before {
            let p = &mc.plans()[mc.phase_index()];
            ctx.log.event(format_args!(
                "t = {:.6} s: phase {} '{}' ({})",
                time_s + step_s,
                mc.phase_index() + 1,
                p.name,
                p.algorithm.name()
            ));
        }
        Ok(StepOutcome::Continue)
    }

    fn save_state(&self, out: &mut StateWriter<'_>) {
        let Some(mc) = self.controller.as_ref() else {
            out.u32(0);
            return;
        };
        let mut numbers = Vec::new();
        mc.save_state(&mut numbers);
        out.u32(numbers.len() as u32);
        out.f64s(&numbers);
        out.bytes(mc.stop_reason().as_bytes());
    }

    fn load_state(&mut self, input: &mut StateReader<'_>) -> BlockResult<()> {
        // Bounded by the bytes left (8 per number) before the vector is sized.
        let n = input.length(8, "MainController state numbers")?;
        if n == 0 {
            return Ok(());
        }
        let numbers = input.f64s_vec("MainController state numbers")?;
        if numbers.len() != n {
            return Err(BlockError::new(format!(
                "serialized MainController state announces {n} numbers but holds {}",
                numbers.len()
            )));
        }
        let reason = String::from_utf8_lossy(input.bytes()?).into_owned();
        let arc = self
            .controller
            .as_mut()
            .ok_or("FMU state restored before initialize")?;
        Arc::make_mut(arc)
            .load_state(&numbers, &reason)
            .map_err(BlockError::new)?;
        self.published_reason = usize::MAX;
        Ok(())
    }
}

fn read_robot(
    vars: &Variables,
    ports: &RobotPorts,
    name: &str,
    ctx: &Context<'_>,
) -> BlockResult<RobotInputs> {
    let pose = |p: [f64; 3], q: [f64; 4], what: &str| -> BlockResult<Pose> {
        let norm = q.iter().map(|x| x * x).sum::<f64>().sqrt();
        if norm.is_finite() && (norm - 1.0).abs() > 1e-6 && norm > 1e-12 {
            ctx.log.event(format_args!(
                "{name}_{what}_quat has norm {norm}: normalised"
            ));
        }
        pose_from_p_quat(p, q).ok_or_else(|| BlockError::new(format!("input {name}_{what}_p / {name}_{what}_quat is not finite or the quaternion is zero: p = {p:?}, quat = {q:?}")))
    };
    Ok(RobotInputs {
        tool: pose(
            vars.reals(&ports.tool_p),
            vars.reals(&ports.tool_quat),
            "tool",
        )?,
        reference: pose(vars.reals(&ports.ref_p), vars.reals(&ports.ref_quat), "ref")?,
        residual_position_m: vars.real(ports.residual_position),
        residual_orientation_rad: vars.real(ports.residual_orientation),
        reachable: vars.boolean(ports.reachable),
        manipulability: vars.real(ports.manipulability),
    })
}

fn write_robot(vars: &mut Variables, ports: &RobotPorts, o: &RobotOutputs) {
    let s = &o.segment;
    let v3 = |v: &nalgebra::Vector3<f64>| [v.x, v.y, v.z];
    vars.set_real(ports.seg_t0, s.t0_s);
    vars.set_real(ports.seg_duration, s.duration_s);
    vars.set_reals(&ports.start_p, &v3(&s.start.translation.vector));
    vars.set_reals(&ports.start_quat, &quat_wxyz(&s.start.rotation));
    vars.set_reals(&ports.start_v, &v3(&s.start_v));
    vars.set_reals(&ports.start_omega, &v3(&s.start_omega));
    vars.set_reals(&ports.start_a, &v3(&s.start_a));
    vars.set_reals(&ports.start_alpha, &v3(&s.start_alpha));
    vars.set_reals(&ports.end_p, &v3(&s.end.translation.vector));
    vars.set_reals(&ports.end_quat, &quat_wxyz(&s.end.rotation));
    vars.set_reals(&ports.end_v, &v3(&s.end_v));
    vars.set_reals(&ports.end_omega, &v3(&s.end_omega));
    vars.set_reals(&ports.end_a, &v3(&s.end_a));
    vars.set_reals(&ports.end_alpha, &v3(&s.end_alpha));
    vars.set_real(ports.position_error, o.error.position_m);
    vars.set_real(ports.orientation_error, o.error.orientation_rad);
    vars.set_real(ports.projection_error, o.projection_error_m);
    vars.set_real(ports.progress, o.progress);
    vars.set_real(ports.speed_target, o.speed_target_m_s);
}

/// The values of parameter vector `name` if all are finite numbers; else an error naming the
/// element.
fn finite<const N: usize>(
    vars: &Variables,
    refs: &[fmi2_export::RealRef; N],
    name: &str,
) -> BlockResult<[f64; N]> {
    let values = vars.reals(refs);
    match values.iter().position(|x| !x.is_finite()) {
        None => Ok(values),
        Some(i) => Err(BlockError::new(format!(
            "parameter {name}[{}] = {}: must be a finite number",
            i + 1,
            values[i]
        ))),
    }
}

fn positive(vars: &Variables, r: fmi2_export::RealRef, name: &str) -> BlockResult<f64> {
    let x = vars.real(r);
    if x.is_finite() && x > 0.0 {
        Ok(x)
    } else {
        Err(BlockError::new(format!(
            "parameter {name} = {x} must be > 0"
        )))
    }
}

fn config_from(vars: &Variables, ctx: &Context<'_>) -> BlockResult<ControllerConfig> {
    let algorithm_name = vars.string(vr::ALGORITHM);
    let algorithm = Algorithm::parse(algorithm_name).ok_or_else(|| BlockError::new(format!("parameter algorithm = '{algorithm_name}': expected conventional, leaderless or perfect_transformation")))?;
    let sender_name = vars.string(vr::SENDER);
    let sender = Sender::parse(sender_name).ok_or_else(|| {
        BlockError::new(format!(
            "parameter sender = '{sender_name}': expected leader or follower"
        ))
    })?;
    let policy_name = vars.string(vr::DEVIATION_POLICY);
    let deviation_policy = DeviationPolicy::parse(policy_name).ok_or_else(|| {
        BlockError::new(format!(
            "parameter deviation_policy = '{policy_name}': expected stop or allow"
        ))
    })?;
    let profile_name = vars.string(vr::TG_PROFILE);
    let profile = Profile::parse(profile_name).ok_or_else(|| {
        BlockError::new(format!(
            "parameter tg_profile = '{profile_name}': expected quintic or septic"
        ))
    })?;
    let leader = MotionLimits {
        speed_m_s: positive(vars, vr::LEADER_SPEED, "leader_speed")?,
        acceleration_m_s2: positive(vars, vr::LEADER_ACCELERATION, "leader_acceleration")?,
    };
    let follower = MotionLimits {
        speed_m_s: positive(vars, vr::FOLLOWER_SPEED, "follower_speed")?,
        acceleration_m_s2: positive(vars, vr::FOLLOWER_ACCELERATION, "follower_acceleration")?,
    };
    let spacing_m = positive(vars, vr::WAYPOINT_SPACING, "waypoint_spacing")?;
    let tolerance_m = positive(vars, vr::WAYPOINT_TOLERANCE, "waypoint_tolerance")?;
    let relation = FollowerRelation::from_world_bases(
        &pose_from_p_rpy(
            finite(vars, &vr::LEADER_BASE_P_WORLD, "leader_base_p_world")?,
            finite(vars, &vr::LEADER_BASE_RPY_WORLD, "leader_base_rpy_world")?,
        ),
        &pose_from_p_rpy(
            finite(vars, &vr::FOLLOWER_BASE_P_WORLD, "follower_base_p_world")?,
            finite(
                vars,
                &vr::FOLLOWER_BASE_RPY_WORLD,
                "follower_base_rpy_world",
            )?,
        ),
        pose_from_p_rpy(
            finite(vars, &vr::EE_RELATION_P, "ee_relation_p")?,
            finite(vars, &vr::EE_RELATION_RPY, "ee_relation_rpy")?,
        ),
    );
    let scenario = vars.string(vr::SCENARIO).trim();
    let phases = if scenario.is_empty() {
        let start = pose_from_p_rpy(
            finite(vars, &vr::DEFAULT_START_P, "default_start_p")?,
            finite(vars, &vr::DEFAULT_START_RPY, "default_start_rpy")?,
        );
        let end_p = finite(vars, &vr::DEFAULT_END_P, "default_end_p")?;
        let end = Pose::from_parts(
            nalgebra::Translation3::new(end_p[0], end_p[1], end_p[2]),
            start.rotation,
        );
        let leader_waypoints = PathShape::Line { start, end }
            .resample(spacing_m)
            .map_err(|e| {
                BlockError::new(format!(
                    "default trajectory (default_start_p → default_end_p): {e}"
                ))
            })?;
        vec![Phase {
            name: "default line".into(),
            algorithm,
            leader_limits: leader,
            follower_limits: follower,
            leader_waypoints,
        }]
    } else {
        let path = locate(scenario, ctx.resources_dir).ok_or_else(|| BlockError::new(format!("parameter scenario = '{scenario}': no such file (as a path, nor in the FMU resources {:?})", ctx.resources_dir)))?;
        read_scenario(
            &path,
            &ScenarioDefaults {
                spacing_m,
                algorithm,
                leader,
                follower,
            },
        )
        .map_err(BlockError::new)?
    };
    let time_scaling = if vars.boolean(vr::TIME_SCALING) {
        let desired = positive(vars, vr::DESIRED_ERROR, "desired_error")?;
        let max_speed = positive(vars, vr::TIME_SCALING_MAX_SPEED, "time_scaling_max_speed")?;
        Some(TimeScalingConfig {
            desired_error_m: desired,
            ..TimeScalingConfig::thesis(max_speed / leader.speed_m_s)
        })
    } else {
        None
    };
    Ok(ControllerConfig {
        phases,
        relation,
        tolerance_m,
        sender,
        deviation_policy,
        deviation_limits: DeviationLimits {
            position_m: positive(
                vars,
                vr::DEVIATION_POSITION_THRESHOLD,
                "deviation_position_threshold",
            )?,
            orientation_rad: positive(
                vars,
                vr::DEVIATION_ORIENTATION_THRESHOLD,
                "deviation_orientation_threshold",
            )?,
        },
        time_scaling,
        profile,
    })
}

/// A scenario given as a path (absolute or relative to the working directory) or as a file name
/// in the FMU's resources/.
fn locate(name: &str, resources: Option<&Path>) -> Option<PathBuf> {
    let direct = PathBuf::from(name);
    if direct.is_file() {
        return Some(direct);
    }
    resources.map(|r| r.join(name)).filter(|p| p.is_file())
}

export_fmi2!(MainControllerFmu, model::MODEL);
