//! Test support: a model of the TrajectoryGenerator (quintic per axis, orientation as a quintic
//! rotation vector about the start, clamped after the end) and an ideal robot that follows its
//! reference exactly, to drive the MainController in closed loop.
#![allow(dead_code)]

use main_controller::controller::{Inputs, MainController, Outputs, RobotInputs};
use main_controller::pose::{Pose, rotation_vector_base};
use main_controller::segment::SegmentCommand;
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

/// Reference pose, velocity and acceleration at one time.
#[derive(Debug, Clone, Copy)]
pub struct Reference {
    pub pose: Pose,
    pub v: Vector3<f64>,
    pub a: Vector3<f64>,
}

#[allow(clippy::too_many_arguments)]
fn quintic(
    p0: f64,
    v0: f64,
    a0: f64,
    p1: f64,
    v1: f64,
    a1: f64,
    t_total: f64,
    t: f64,
) -> (f64, f64, f64) {
    let tt = t_total;
    let dp = p1 - p0;
    let c = [
        p0,
        v0 * tt,
        0.5 * a0 * tt * tt,
        10.0 * dp - (6.0 * v0 + 4.0 * v1) * tt - (1.5 * a0 - 0.5 * a1) * tt * tt,
        -15.0 * dp + (8.0 * v0 + 7.0 * v1) * tt + (1.5 * a0 - a1) * tt * tt,
        6.0 * dp - 3.0 * (v0 + v1) * tt - 0.5 * (a0 - a1) * tt * tt,
    ];
    let s = (t / tt).clamp(0.0, 1.0);
    let p = c[0] + s * (c[1] + s * (c[2] + s * (c[3] + s * (c[4] + s * c[5]))));
    let dp_ds = c[1] + s * (2.0 * c[2] + s * (3.0 * c[3] + s * (4.0 * c[4] + s * 5.0 * c[5])));
    let d2p = 2.0 * c[2] + s * (6.0 * c[3] + s * (12.0 * c[4] + s * 20.0 * c[5]));
    if t >= tt {
        (p1, v1, a1)
    } else {
        (p, dp_ds / tt, d2p / (tt * tt))
    }
}

/// The reference a quintic TrajectoryGenerator outputs for `seg` at time `t_s`.
pub fn evaluate(seg: &SegmentCommand, t_s: f64) -> Reference {
    let t = (t_s - seg.t0_s).max(0.0);
    let mut p = Vector3::zeros();
    let mut v = Vector3::zeros();
    let mut a = Vector3::zeros();
    for k in 0..3 {
        let (pk, vk, ak) = quintic(
            seg.start.translation.vector[k],
            seg.start_v[k],
            seg.start_a[k],
            seg.end.translation.vector[k],
            seg.end_v[k],
            seg.end_a[k],
            seg.duration_s,
            t,
        );
        p[k] = pk;
        v[k] = vk;
        a[k] = ak;
    }
    let phi_end = rotation_vector_base(&seg.start.rotation, &seg.end.rotation);
    let mut phi = Vector3::zeros();
    for k in 0..3 {
        phi[k] = quintic(
            0.0,
            seg.start_omega[k],
            0.0,
            phi_end[k],
            seg.end_omega[k],
            0.0,
            seg.duration_s,
            t,
        )
        .0;
    }
    let rotation = if t >= seg.duration_s {
        seg.end.rotation
    } else {
        UnitQuaternion::from_scaled_axis(phi) * seg.start.rotation
    };
    Reference {
        pose: Isometry3::from_parts(Translation3::from(p), rotation),
        v,
        a,
    }
}

/// One sample of a closed-loop run.
#[derive(Debug, Clone, Copy)]
pub struct Sample {
    pub t_s: f64,
    pub leader: Reference,
    pub follower: Reference,
    pub leader_progress: f64,
    pub follower_progress: f64,
    pub leader_seg: SegmentCommand,
    pub follower_seg: SegmentCommand,
    pub total_error_m: f64,
    pub leader_position_error_m: f64,
    pub phase: i32,
}

impl Sample {
    /// The sample at `t_s` of the controller's outputs `o` and the two references there.
    pub fn of(t_s: f64, o: &Outputs, leader: Reference, follower: Reference) -> Self {
        Sample {
            t_s,
            leader,
            follower,
            leader_progress: o.leader.progress,
            follower_progress: o.follower.progress,
            leader_seg: o.leader.segment,
            follower_seg: o.follower.segment,
            total_error_m: o.scan.total_m,
            leader_position_error_m: o.leader.error.position_m,
            phase: o.phase,
        }
    }
}

/// How the simulated robot's measured tool pose relates to its reference.
pub type RobotModel = dyn FnMut(&Reference) -> Pose;

/// Runs the controller with robots given by `leader_robot` / `follower_robot` until done,
/// stopped or `t_max_s`.
pub fn run(
    mc: &mut MainController,
    h_s: f64,
    t_max_s: f64,
    leader_robot: &mut RobotModel,
    follower_robot: &mut RobotModel,
) -> Vec<Sample> {
    let mut samples = Vec::new();
    let mut t = 0.0;
    let mut k = 0u64;
    while t <= t_max_s {
        let o = mc.outputs().clone();
        let rl = evaluate(&o.leader.segment, t);
        let rf = evaluate(&o.follower.segment, t);
        samples.push(Sample::of(t, &o, rl, rf));
        if o.done || o.stopped {
            break;
        }
        let mut li = RobotInputs::ideal(rl.pose);
        li.tool = leader_robot(&rl);
        let mut fi = RobotInputs::ideal(rf.pose);
        fi.tool = follower_robot(&rf);
        mc.step(
            t,
            h_s,
            &Inputs {
                leader: li,
                follower: fi,
            },
        );
        k += 1;
        t = k as f64 * h_s;
    }
    samples
}

/// An ideal robot: exactly on its reference.
pub fn ideal() -> Box<RobotModel> {
    Box::new(|r: &Reference| r.pose)
}

/// Largest acceleration magnitude over samples (m/s²).
pub fn peak_acceleration(samples: &[Sample], leader: bool) -> f64 {
    samples
        .iter()
        .map(|s| {
            if leader {
                s.leader.a.norm()
            } else {
                s.follower.a.norm()
            }
        })
        .fold(0.0, f64::max)
}
