//! The FMI 2.0 Co-Simulation face of the block: reads the segment inputs, plans the segment
//! and writes the reference at the instance's time. Stateless: every output is a function of
//! the current inputs, the parameters and time, so `do_step` only advances time (the layer's).

use std::fmt;

use fmi2_export::{Block, BlockError, BlockResult, Context, RealRef, StepOutcome, Variables};
use nalgebra::{Quaternion, UnitQuaternion, Vector3};

use crate::profile::Profile;
use crate::segment::{BoundaryPose, Reference, Segment};

mod generated {
    fmi2_export::include_model!();
}
pub use generated::{GUID, MODEL, MODEL_IDENTIFIER, vr};

/// Quaternion inputs further than this from unit length are reported (and always normalised).
const QUATERNION_NORM_TOLERANCE: f64 = 1e-6;
/// Below this norm a quaternion input has no direction: an error.
const QUATERNION_ZERO_NORM: f64 = 1e-12;

/// Value of parameter `profile` for each time law (documented in the modelDescription).
pub const PROFILE_QUINTIC: i32 = 1;
pub const PROFILE_SEPTIC: i32 = 2;
pub const PROFILE_CUBIC: i32 = 3;
pub const PROFILE_TRAPEZOIDAL: i32 = 4;

/// Which repaired-input warnings are currently active, so that a condition that persists is
/// reported once when it appears rather than at every step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct ActiveWarnings {
    start_quat_not_unit: bool,
    end_quat_not_unit: bool,
    duration_not_positive: bool,
}

#[derive(Clone, Debug)]
pub struct TrajectoryGenerator {
    profile: Profile,
    warnings: ActiveWarnings,
}

impl TrajectoryGenerator {
    fn read_profile(vars: &Variables) -> BlockResult<Profile> {
        let fraction = vars.real(vr::TRAPEZOID_ACCEL_FRACTION);
        match vars.integer(vr::PROFILE) {
            PROFILE_QUINTIC => Ok(Profile::Quintic),
            PROFILE_SEPTIC => Ok(Profile::Septic),
            PROFILE_CUBIC => Ok(Profile::Cubic),
            PROFILE_TRAPEZOIDAL if fraction > 0.0 && fraction <= 0.5 => Ok(Profile::Trapezoidal {
                accel_fraction: fraction,
            }),
            PROFILE_TRAPEZOIDAL => Err(BlockError::new(format!(
                "parameter trapezoid_accel_fraction = {fraction} must be in (0, 0.5]"
            ))),
            other => Err(BlockError::new(format!(
                "parameter profile = {other} is not a profile: 1 quintic, 2 septic, 3 cubic, \
                 4 trapezoidal"
            ))),
        }
    }
}

/// Reports `message` once when `condition` becomes true; clears when it becomes false.
fn warn_on_rise(active: &mut bool, condition: bool, ctx: &Context<'_>, message: fmt::Arguments) {
    if condition && !*active {
        ctx.log.warning(message);
    }
    *active = condition;
}

fn read_vector(vars: &Variables, refs: &[RealRef; 3], name: &str) -> BlockResult<Vector3<f64>> {
    let values = vars.reals(refs);
    if let Some(i) = values.iter().position(|x| !x.is_finite()) {
        return Err(BlockError::new(format!(
            "input {name}[{}] = {} is not finite",
            i + 1,
            values[i]
        )));
    }
    Ok(Vector3::from(values))
}

/// A quaternion input (w, x, y, z), normalised; `Ok((q, norm))`.
fn read_quaternion(
    vars: &Variables,
    refs: &[RealRef; 4],
    name: &str,
) -> BlockResult<(UnitQuaternion<f64>, f64)> {
    let [w, x, y, z] = vars.reals(refs);
    let q = Quaternion::new(w, x, y, z);
    let norm = q.norm();
    if !norm.is_finite() {
        return Err(BlockError::new(format!(
            "input {name}[1..4] = ({w}, {x}, {y}, {z}) is not finite"
        )));
    }
    if norm < QUATERNION_ZERO_NORM {
        return Err(BlockError::new(format!(
            "input {name}[1..4] = ({w}, {x}, {y}, {z}) is a zero quaternion: no orientation"
        )));
    }
    Ok((UnitQuaternion::new_unchecked(q / norm), norm))
}

/// The value references of one segment end, each with its port name for messages.
struct SideRefs {
    p: (&'static [RealRef; 3], &'static str),
    quat: (&'static [RealRef; 4], &'static str),
    v: (&'static [RealRef; 3], &'static str),
    omega: (&'static [RealRef; 3], &'static str),
    a: (&'static [RealRef; 3], &'static str),
    alpha: (&'static [RealRef; 3], &'static str),
}

const START: SideRefs = SideRefs {
    p: (&vr::START_P, "start_p"),
    quat: (&vr::START_QUAT, "start_quat"),
    v: (&vr::START_V, "start_v"),
    omega: (&vr::START_OMEGA, "start_omega"),
    a: (&vr::START_A, "start_a"),
    alpha: (&vr::START_ALPHA, "start_alpha"),
};

const END: SideRefs = SideRefs {
    p: (&vr::END_P, "end_p"),
    quat: (&vr::END_QUAT, "end_quat"),
    v: (&vr::END_V, "end_v"),
    omega: (&vr::END_OMEGA, "end_omega"),
    a: (&vr::END_A, "end_a"),
    alpha: (&vr::END_ALPHA, "end_alpha"),
};

/// Reads one segment end; returns it with the quaternion input's norm before normalisation.
fn read_boundary(vars: &Variables, side: &SideRefs) -> BlockResult<(BoundaryPose, f64)> {
    let vector = |(refs, name): (&[RealRef; 3], &str)| read_vector(vars, refs, name);
    let (orientation, norm) = read_quaternion(vars, side.quat.0, side.quat.1)?;
    let pose = BoundaryPose {
        position_m: vector(side.p)?,
        orientation,
        velocity_m_s: vector(side.v)?,
        angular_velocity_rad_s: vector(side.omega)?,
        acceleration_m_s2: vector(side.a)?,
        angular_acceleration_rad_s2: vector(side.alpha)?,
    };
    Ok((pose, norm))
}

fn write_reference(vars: &mut Variables, r: &Reference) {
    let q = r.orientation.quaternion();
    vars.set_reals(&vr::REF_P, &r.position_m.into());
    vars.set_reals(&vr::REF_QUAT, &[q.w, q.i, q.j, q.k]);
    vars.set_reals(&vr::REF_V, &r.velocity_m_s.into());
    vars.set_reals(&vr::REF_OMEGA, &r.angular_velocity_rad_s.into());
    vars.set_reals(&vr::REF_A, &r.acceleration_m_s2.into());
    vars.set_reals(&vr::REF_ALPHA, &r.angular_acceleration_rad_s2.into());
    vars.set_real(vr::SEG_PROGRESS, r.progress);
}

impl Block for TrajectoryGenerator {
    fn instantiate(_ctx: &Context<'_>) -> BlockResult<Self> {
        Ok(Self {
            profile: Profile::Quintic,
            warnings: ActiveWarnings::default(),
        })
    }

    fn initialize(&mut self, vars: &mut Variables, ctx: &Context<'_>) -> BlockResult<()> {
        self.profile = Self::read_profile(vars)?;
        ctx.log
            .event(format_args!("trajectory profile {:?}", self.profile));
        Ok(())
    }

    fn calculate_outputs(
        &mut self,
        vars: &mut Variables,
        time_s: f64,
        ctx: &Context<'_>,
    ) -> BlockResult<()> {
        let t0 = vars.real(vr::SEG_T0);
        let duration = vars.real(vr::SEG_DURATION);
        if !t0.is_finite() || !duration.is_finite() {
            return Err(BlockError::new(format!(
                "inputs seg_t0 = {t0} s, seg_duration = {duration} s must be finite"
            )));
        }
        let (start, start_norm) = read_boundary(vars, &START)?;
        let (end, end_norm) = read_boundary(vars, &END)?;
        let w = &mut self.warnings;
        warn_on_rise(
            &mut w.start_quat_not_unit,
            (start_norm - 1.0).abs() > QUATERNION_NORM_TOLERANCE,
            ctx,
            format_args!("input start_quat[1..4] has norm {start_norm}: normalised"),
        );
        warn_on_rise(
            &mut w.end_quat_not_unit,
            (end_norm - 1.0).abs() > QUATERNION_NORM_TOLERANCE,
            ctx,
            format_args!("input end_quat[1..4] has norm {end_norm}: normalised"),
        );
        warn_on_rise(
            &mut w.duration_not_positive,
            duration <= 0.0,
            ctx,
            format_args!(
                "input seg_duration = {duration} s is not positive: holding the start state"
            ),
        );
        let segment = Segment::plan(self.profile, t0, duration, &start, &end)
            .map_err(|e| BlockError::new(format!("planning the segment: {e}")))?;
        write_reference(vars, &segment.sample(time_s));
        Ok(())
    }

    fn do_step(
        &mut self,
        _vars: &mut Variables,
        _time_s: f64,
        _step_s: f64,
        _ctx: &Context<'_>,
    ) -> BlockResult<StepOutcome> {
        // Stateless: the layer advances time and recalculates the outputs.
        Ok(StepOutcome::Continue)
    }
}

fmi2_export::export_fmi2!(TrajectoryGenerator, generated::MODEL);
