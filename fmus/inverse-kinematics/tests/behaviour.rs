//! Behaviour of the IK logic on the shipped Panda (no FMI): convergence, joint limits,
//! unreachable targets, velocity consistency, warm-start continuity.

use std::path::PathBuf;
use std::sync::Arc;

use inverse_kinematics::pinv::Jacobian;
use inverse_kinematics::{
    IkSettings, InverseKinematics, JointVector, PositionSolver, Reference, TargetPose,
};
use rigid_body::nalgebra::{UnitQuaternion, Vector3, Vector6};
use rigid_body::{ModelOptions, RobotModel};

fn panda() -> Arc<RobotModel> {
    let robots = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../robots");
    Arc::new(RobotModel::shipped("panda", &robots, &ModelOptions::default()).unwrap())
}

fn ready() -> JointVector {
    IkSettings::panda_defaults().q_seed
}

/// Straight line of `length_m` from the ready-pose flange pose along `direction` at constant
/// `speed_m_s`, turning at constant angular velocity `omega_rad_s` (base frame).
struct Line {
    p0: Vector3<f64>,
    r0: UnitQuaternion<f64>,
    velocity: Vector3<f64>,
    omega: Vector3<f64>,
}

impl Line {
    fn new(
        solver: &mut PositionSolver,
        direction: Vector3<f64>,
        speed: f64,
        omega: Vector3<f64>,
    ) -> Self {
        let start = solver.tool_pose(&ready());
        Line {
            p0: start.position_m,
            r0: start.rotation,
            velocity: direction.normalize() * speed,
            omega,
        }
    }
    fn at(&self, t: f64) -> Reference {
        Reference {
            pose: TargetPose {
                position_m: self.p0 + self.velocity * t,
                rotation: UnitQuaternion::from_scaled_axis(self.omega * t) * self.r0,
            },
            twist: Vector6::new(
                self.velocity.x,
                self.velocity.y,
                self.velocity.z,
                self.omega.x,
                self.omega.y,
                self.omega.z,
            ),
            acceleration: Vector6::zeros(),
        }
    }
}

#[test]
fn converges_from_a_nearby_seed() {
    let model = panda();
    let mut solver = PositionSolver::new(model);
    let q_true = JointVector::from_column_slice(&[0.3, -0.5, 0.2, -2.0, 0.1, 1.8, 0.6]);
    let target = solver.tool_pose(&q_true);
    let seed = q_true + JointVector::from_column_slice(&[0.1, -0.08, 0.05, 0.1, -0.1, 0.07, -0.1]);
    let report = solver.solve(&seed, &target, &Default::default(), 100);
    assert!(report.converged, "{report:?}");
    assert!(report.residual_position_m < 1e-10 && report.residual_orientation_rad < 1e-10);
    assert!(report.iterations < 20, "{} iterations", report.iterations);
    let reached = solver.tool_pose(&report.q);
    assert!((reached.position_m - target.position_m).norm() < 1e-10);
}

#[test]
fn joint_limits_are_never_violated() {
    let model = panda();
    let mut solver = PositionSolver::new(model.clone());
    let lower = model.lower_position_limits_rad().to_vec();
    let upper = model.upper_position_limits_rad().to_vec();
    // Targets reached from configurations beyond the limits (joint 4 and 6 over their ranges),
    // targets out of reach, and seeds outside the limits.
    let mut cases = Vec::new();
    for k in 0..12 {
        let s = k as f64;
        let q_outside = JointVector::from_column_slice(&[
            3.2 * (s * 0.7).sin(),
            1.9 * (s * 1.3).cos(),
            3.1 * (s * 0.4).sin(),
            0.3 - 0.4 * s,
            2.9 * (s * 0.9).cos(),
            -0.5 + 0.4 * s,
            3.0 * (s * 1.7).sin(),
        ]);
        let target = solver.tool_pose(&q_outside);
        cases.push((q_outside, target));
        let far = TargetPose {
            position_m: Vector3::new(0.2 * s, 1.5, 0.3),
            rotation: UnitQuaternion::identity(),
        };
        cases.push((ready(), far));
    }
    for (seed, target) in cases {
        let report = solver.solve(&seed, &target, &Default::default(), 200);
        for i in 0..7 {
            assert!(
                report.q[i] >= lower[i] && report.q[i] <= upper[i],
                "joint {} = {} outside [{}, {}]",
                i + 1,
                report.q[i],
                lower[i],
                upper[i]
            );
        }
    }
}

#[test]
fn unreachable_pose_is_flagged_and_manipulability_drops() {
    let model = panda();
    let mut ik = InverseKinematics::new(model, IkSettings::panda_defaults()).unwrap();
    let mut solver = PositionSolver::new(panda());
    // Straight up from the ready pose at 0.5 m/s for 1.2 s: past full reach (~1.19 m high).
    let line = Line::new(&mut solver, Vector3::z(), 0.5, Vector3::zeros());
    let h = 1e-3;
    let first = ik.evaluate(0.0, &line.at(0.0));
    assert!(first.reachable);
    ik.commit(0.0, &first);
    let mut last = first;
    let mut min_manip_reachable = f64::INFINITY;
    for n in 1..=1200 {
        let t = n as f64 * h;
        let out = ik.evaluate(t, &line.at(t));
        ik.commit(t, &out);
        if out.reachable {
            min_manip_reachable = min_manip_reachable.min(out.manipulability);
        }
        last = out;
    }
    assert!(!last.reachable, "end of line still reachable: {last:?}");
    assert!(last.residual_position_m > 1e-3);
    assert!(
        last.manipulability < 0.01 * first.manipulability,
        "manipulability {} vs {} at the start",
        last.manipulability,
        first.manipulability
    );
}

#[test]
fn pinv_velocity_equals_finite_difference_of_fk() {
    let model = panda();
    let mut ik = InverseKinematics::new(model, IkSettings::panda_defaults()).unwrap();
    let mut solver = PositionSolver::new(panda());
    let line = Line::new(
        &mut solver,
        Vector3::new(0.3, -1.0, 0.2),
        0.5,
        Vector3::new(0.2, -0.4, 0.6),
    );
    let reference = line.at(0.0);
    let out = ik.evaluate(0.0, &reference);
    let q = out.q_des;
    let eps = 1e-6;
    let plus = solver.tool_pose(&(q + out.dq_des_pinv * eps));
    let minus = solver.tool_pose(&(q - out.dq_des_pinv * eps));
    let v = (plus.position_m - minus.position_m) / (2.0 * eps);
    let omega =
        inverse_kinematics::pose::rotation_vector(&(plus.rotation * minus.rotation.inverse()))
            / (2.0 * eps);
    let twist = Vector6::new(v.x, v.y, v.z, omega.x, omega.y, omega.z);
    let gap = (twist - reference.twist).amax();
    assert!(
        gap < 1e-8,
        "FK finite difference of J+ xdot misses the twist by {gap}"
    );
}

/// Samples after the start of the path whose backward difference is still of lower order
/// (1 to 3) or reaches the start-up samples (Euler and Adams–Bashforth 2 warm starts): the
/// velocity methods are compared from sample `SETTLED` on.
const SETTLED: usize = 5;

/// Runs the line at steps of `h` and returns the largest |dq_derivative − dq_pinv| from
/// sample `SETTLED` on, the largest joint step and the largest position residual.
fn run_line(ik: &mut InverseKinematics, line: &Line, steps: usize, h: f64) -> (f64, f64, f64) {
    let mut max_gap: f64 = 0.0;
    let mut max_jump: f64 = 0.0;
    let mut max_residual: f64 = 0.0;
    let mut previous: Option<JointVector> = None;
    for n in 0..=steps {
        let t = n as f64 * h;
        let out = ik.evaluate(t, &line.at(t));
        if n >= SETTLED {
            max_gap = max_gap.max((out.dq_des_derivative - out.dq_des_pinv).amax());
        }
        if let Some(p) = previous {
            max_jump = max_jump.max((out.q_des - p).amax());
        }
        max_residual = max_residual.max(out.residual_position_m);
        previous = Some(out.q_des);
        ik.commit(t, &out);
    }
    (max_gap, max_jump, max_residual)
}

#[test]
fn velocity_methods_agree_and_warm_start_is_continuous() {
    // 10 cm at 0.5 m/s (0.2 s), 1 ms steps: forward turning at 0.2 rad/s about z, and
    // sideways-down turning about y and z (where the second-order difference alone was off by
    // 1.2e-6 rad/s).
    let lines = [
        ("forward", Vector3::x(), Vector3::new(0.0, 0.0, 0.2)),
        (
            "sideways",
            Vector3::new(0.0, 1.0, -0.5),
            Vector3::new(0.0, 0.3, 0.4),
        ),
    ];
    for (name, direction, omega) in lines {
        let mut solver = PositionSolver::new(panda());
        let line = Line::new(&mut solver, direction, 0.5, omega);
        let mut ik = InverseKinematics::new(panda(), IkSettings::panda_defaults()).unwrap();
        let (gap, jump, residual) = run_line(&mut ik, &line, 200, 1e-3);
        println!(
            "{name} line: max |dq_derivative - dq_pinv| from sample {SETTLED} = {gap:e} rad/s, max joint step {jump:e} rad, max residual {residual:e} m"
        );
        assert!(gap < 1e-6, "{name}: velocity methods differ by {gap} rad/s");
        // Continuity: a joint moves at most ~|q̇| h per step (|q̇| < 2 rad/s here).
        assert!(jump < 2e-3, "{name}: joint step of {jump} rad");
        assert!(residual < 1e-9, "{name}: residual {residual} m");
    }
}

/// The derivative method is a fourth-order backward difference. The second-order one of the
/// same q_des would miss J⁺ẋ by its truncation error h²/3·q''' (1.2e-6 rad/s at 0.5 m/s and
/// 1 ms on this sideways line; a quarter of it at h/2), not by an inconsistency: q_des follows
/// the J⁺ẋ flow to high order, so the output gap is the fourth-order one, far below 1e-6.
#[test]
fn q_des_follows_the_pinv_flow_to_high_order() {
    let mut solver = PositionSolver::new(panda());
    let line = Line::new(
        &mut solver,
        Vector3::new(0.0, 1.0, -0.5),
        0.5,
        Vector3::new(0.0, 0.3, 0.4),
    );
    let mut bdf2_gaps = Vec::new();
    for h in [1e-3_f64, 5e-4] {
        let mut ik = InverseKinematics::new(panda(), IkSettings::panda_defaults()).unwrap();
        let steps = (0.2 / h).round() as usize;
        let mut q = Vec::new();
        let mut output_gap: f64 = 0.0;
        let mut bdf2_gap: f64 = 0.0;
        for n in 0..=steps {
            let t = n as f64 * h;
            let out = ik.evaluate(t, &line.at(t));
            q.push(out.q_des);
            // Past the start-up samples, for both differences alike.
            if n >= 2 * SETTLED {
                output_gap = output_gap.max((out.dq_des_derivative - out.dq_des_pinv).amax());
                let bdf2 = (q[n] * 3.0 - q[n - 1] * 4.0 + q[n - 2]) / (2.0 * h);
                bdf2_gap = bdf2_gap.max((bdf2 - out.dq_des_pinv).amax());
            }
            ik.commit(t, &out);
        }
        println!(
            "h = {h} s: output (4th-order) gap {output_gap:e} rad/s, 2nd-order gap {bdf2_gap:e} rad/s"
        );
        assert!(
            output_gap < 1e-8,
            "q_des leaves the J+ xdot flow: {output_gap}"
        );
        bdf2_gaps.push(bdf2_gap);
    }
    assert!(
        bdf2_gaps[0] > 1e-6,
        "2nd-order truncation error {}",
        bdf2_gaps[0]
    );
    let ratio = bdf2_gaps[0] / bdf2_gaps[1];
    assert!(
        (3.5..4.5).contains(&ratio),
        "2nd-order gap ratio {ratio} for h halved"
    );
}

/// Steps that differ: the difference stays consistent (variable-step weights), and a jump
/// (a cleared history, as after a reset) is never differenced across.
#[test]
fn backward_difference_handles_uneven_steps_and_restarts() {
    let mut solver = PositionSolver::new(panda());
    let line = Line::new(
        &mut solver,
        Vector3::new(0.0, 1.0, -0.5),
        0.5,
        Vector3::new(0.0, 0.3, 0.4),
    );
    let mut ik = InverseKinematics::new(panda(), IkSettings::panda_defaults()).unwrap();
    // 1 ms, then alternating 0.7 ms and 1.3 ms (full order), then one 0.2 ms step (ratio 5:
    // the stencils reaching over it shorten to second order) and 1 ms again.
    let mut times = vec![0.0];
    for k in 0..60 {
        let h = match k {
            0..10 => 1e-3,
            10..40 if k % 2 == 0 => 0.7e-3,
            10..40 => 1.3e-3,
            40 => 0.2e-3,
            _ => 1e-3,
        };
        times.push(times.last().unwrap() + h);
    }
    let mut worst: f64 = 0.0;
    for (n, &t) in times.iter().enumerate() {
        let out = ik.evaluate(t, &line.at(t));
        if n >= SETTLED {
            worst = worst.max((out.dq_des_derivative - out.dq_des_pinv).amax());
        }
        ik.commit(t, &out);
    }
    // What remains (up to ~7e-7 rad/s) comes from q_des, not the difference: on unequal
    // steps the warm start is Adams–Bashforth 2, whose O(h³) null-space error kinks the path.
    println!("uneven steps: max |dq_derivative - dq_pinv| = {worst:e} rad/s");
    assert!(worst < 1e-6, "{worst}");

    // A fresh path: its first sample has no derivative of its own (J⁺ẋ stands in), the
    // next one a first-order difference from it only.
    let t_jump = times.last().unwrap() + 1e-3;
    ik.clear_history();
    let first = ik.evaluate(t_jump, &line.at(t_jump + 0.05));
    assert_eq!(first.dq_des_derivative, first.dq_des_pinv);
    ik.commit(t_jump, &first);
    let next = ik.evaluate(t_jump + 1e-3, &line.at(t_jump + 0.051));
    let first_order = (next.q_des - first.q_des) / 1e-3;
    assert!((next.dq_des_derivative - first_order).amax() < 1e-9);
}

/// Without the J⁺ẋ predictor (warm start = previous solution) the redundant arm drifts in the
/// null space differently from J⁺ẋ: the gap is O(v² h), orders of magnitude larger.
#[test]
fn plain_warm_start_would_disagree_with_pinv() {
    let mut solver = PositionSolver::new(panda());
    let line = Line::new(
        &mut solver,
        Vector3::new(0.0, 1.0, -0.5),
        0.5,
        Vector3::new(0.0, 0.3, 0.4),
    );
    let settings = IkSettings::panda_defaults();
    let h = 1e-3;
    let mut q = ready();
    let mut q_hist: Vec<JointVector> = Vec::new();
    let mut max_gap: f64 = 0.0;
    let mut jac = Jacobian::zeros();
    for n in 0..=200 {
        let t = n as f64 * h;
        let r = line.at(t);
        let rep = solver.solve(&q, &r.pose, &settings.solver, 1000);
        q = rep.q;
        q_hist.push(q);
        if n > 2 {
            solver.jacobian(&q, &mut jac);
            let (pinv, _) = settings.pinv.apply(&jac, &r.twist);
            let k = q_hist.len() - 1;
            let deriv = (q_hist[k] * 3.0 - q_hist[k - 1] * 4.0 + q_hist[k - 2]) / (2.0 * h);
            max_gap = max_gap.max((deriv - pinv).amax());
        }
    }
    println!("plain warm start: max |dq_derivative - dq_pinv| = {max_gap:e} rad/s");
    assert!(
        max_gap > 1e-5,
        "expected a visible null-space gap, got {max_gap}"
    );
}

#[test]
fn acceleration_is_the_derivative_of_the_pinv_velocity() {
    let mut solver = PositionSolver::new(panda());
    let line = Line::new(
        &mut solver,
        Vector3::new(1.0, 0.5, 0.0),
        0.5,
        Vector3::new(0.4, 0.0, -0.3),
    );
    let mut ik = InverseKinematics::new(panda(), IkSettings::panda_defaults()).unwrap();
    let h = 1e-3;
    let mut outs = Vec::new();
    for n in 0..=100 {
        let t = n as f64 * h;
        let out = ik.evaluate(t, &line.at(t));
        ik.commit(t, &out);
        outs.push(out);
    }
    let mut max_gap: f64 = 0.0;
    let mut max_ddq: f64 = 0.0;
    for k in 5..outs.len() - 1 {
        let fd = (outs[k + 1].dq_des_pinv - outs[k - 1].dq_des_pinv) / (2.0 * h);
        max_gap = max_gap.max((fd - outs[k].ddq_des).amax());
        max_ddq = max_ddq.max(outs[k].ddq_des.amax());
    }
    println!("max |ddq_des - d/dt dq_pinv| = {max_gap:e} rad/s2 (max |ddq| {max_ddq:e})");
    assert!(max_ddq > 0.05, "the path should need joint accelerations");
    assert!(
        max_gap < 1e-5,
        "ddq_des differs from d/dt J+xdot by {max_gap}"
    );
}

#[test]
fn reset_on_failure_recovers_a_pose_the_warm_start_cannot() {
    let model = panda();
    let mut settings = IkSettings::panda_defaults();
    settings.reset_on_failure = true;
    let mut ik = InverseKinematics::new(model, settings).unwrap();
    let mut solver = PositionSolver::new(panda());
    let start = solver.tool_pose(&ready());
    let out0 = ik.evaluate(
        0.0,
        &Reference {
            pose: start,
            twist: Vector6::zeros(),
            acceleration: Vector6::zeros(),
        },
    );
    ik.commit(0.0, &out0);
    // A reachable pose behind the robot: joint 1 turned by ~π, far from the warm start.
    let q_far = JointVector::from_column_slice(&[2.6, -0.3, 0.0, -2.0, 0.0, 1.8, 0.8]);
    let far = solver.tool_pose(&q_far);
    let reference = Reference {
        pose: far,
        twist: Vector6::zeros(),
        acceleration: Vector6::zeros(),
    };
    let mut without = InverseKinematics::new(
        panda(),
        IkSettings {
            max_iterations: 3,
            ..IkSettings::panda_defaults()
        },
    )
    .unwrap();
    without.commit(0.0, &out0);
    let failed = without.evaluate(1e-3, &reference);
    assert!(!failed.reachable);
    let mut with = InverseKinematics::new(
        panda(),
        IkSettings {
            max_iterations: 3,
            reset_on_failure: true,
            ..IkSettings::panda_defaults()
        },
    )
    .unwrap();
    with.commit(0.0, &out0);
    let recovered = with.evaluate(1e-3, &reference);
    assert!(recovered.reachable, "{recovered:?}");
    assert!(recovered.reset);
    let _ = ik.evaluate(1e-3, &reference);
}
