//! Cost of one `ComputedTorqueController::compute` (the JointController's per-step work: the
//! control law, the saturation, and the reference's feed-forward torque, a second RNEA pass)
//! on random states of the scans' Panda (0.7 kg payload), ns per
//! call, beside the mass-matrix form the law used before (CRBA M(q) times q̈_cmd plus the
//! nonlinear effects, a second RNEA pass; the law alone, without the feed-forward torque) on the
//! same states, and the largest difference between the two laws (rounding only). The best (minimum) of <repeats> timed passes over the
//! states, robust against other processes on a shared machine. Not a timed test.
//!
//! Usage: cargo bench -p joint-controller --bench compute [-- <repeats (200)>]

// Joint vectors are indexed by joint number in parallel arrays, as the control law writes them.
#![allow(clippy::needless_range_loop)]

use std::f64::consts::PI;
use std::hint::black_box;
use std::sync::Arc;
use std::time::{Duration, Instant};

use joint_controller::controller::{ComputedTorqueController, ControllerInput, ControllerOutput};
use rigid_body::test_support::repo_robots_dir;
use rigid_body::{
    MAX_JOINTS, RobotModel, RobotSpec, Workspace, mass_matrix, nonlinear_effects, rnea,
};

/// States per timed pass.
const STATES: usize = 1000;
const OMEGA_N_RAD_S: f64 = 100.0;

/// A reproducible uniform number in [lo, hi) (xorshift64).
fn uniform(state: &mut u64, lo: f64, hi: f64) -> f64 {
    *state ^= *state << 13;
    *state ^= *state >> 7;
    *state ^= *state << 17;
    lo + (hi - lo) * ((*state >> 11) as f64 / (1u64 << 53) as f64)
}

/// The law as it was computed before: M(q) q̈_cmd + C(q, q̇) q̇ + g(q), unsaturated (N m).
fn mass_matrix_form(
    model: &RobotModel,
    ws: &mut Workspace,
    input: &ControllerInput,
    tau_n_m: &mut [f64; MAX_JOINTS],
) {
    let n = model.dof();
    let (kp, kd) = (OMEGA_N_RAD_S * OMEGA_N_RAD_S, 2.0 * OMEGA_N_RAD_S);
    let mut ddq_cmd = [0.0; MAX_JOINTS];
    for i in 0..n {
        ddq_cmd[i] = input.ddq_des_rad_s2[i]
            + kd * (input.dq_des_rad_s[i] - input.dq_rad_s[i])
            + kp * (input.q_des_rad[i] - input.q_rad[i]);
    }
    let (q, dq) = (&input.q_rad[..n], &input.dq_rad_s[..n]);
    let mut nle = [0.0; MAX_JOINTS];
    nonlinear_effects(model, ws, q, dq, &mut nle[..n]);
    let m = mass_matrix(model, ws, q);
    for i in 0..n {
        tau_n_m[i] = nle[i];
        for j in 0..n {
            tau_n_m[i] += m[(i, j)] * ddq_cmd[j];
        }
    }
}

/// The law and its saturation as `compute` evaluated them before the feed-forward torque was
/// added (one RNEA pass at q̈_cmd, then the clamp): the cost of the second pass is the
/// difference, measured in the same run.
fn law_only(
    model: &RobotModel,
    ws: &mut Workspace,
    input: &ControllerInput,
    tau_n_m: &mut [f64; MAX_JOINTS],
) {
    let n = model.dof();
    let (kp, kd) = (OMEGA_N_RAD_S * OMEGA_N_RAD_S, 2.0 * OMEGA_N_RAD_S);
    let mut ddq_cmd = [0.0; MAX_JOINTS];
    for i in 0..n {
        ddq_cmd[i] = input.ddq_des_rad_s2[i]
            + kd * (input.dq_des_rad_s[i] - input.dq_rad_s[i])
            + kp * (input.q_des_rad[i] - input.q_rad[i]);
    }
    let (q, dq) = (&input.q_rad[..n], &input.dq_rad_s[..n]);
    rnea(model, ws, q, dq, &ddq_cmd[..n], &mut tau_n_m[..n]);
    let limits = model.effort_limits_n_m();
    for i in 0..n {
        tau_n_m[i] = tau_n_m[i].clamp(-limits[i], limits[i]);
    }
}

/// The best time of `repeats` passes of `f` over all states, ns per state.
fn best_ns(repeats: usize, mut pass: impl FnMut()) -> f64 {
    let mut best = Duration::MAX;
    for _ in 0..repeats {
        let t0 = Instant::now();
        pass();
        best = best.min(t0.elapsed());
    }
    best.as_nanos() as f64 / STATES as f64
}

fn main() {
    let repeats: usize = std::env::args()
        .skip(1)
        .find(|a| a != "--bench")
        .map_or(200, |a| a.parse().expect("repeats: a number"));
    let model = Arc::new(
        RobotSpec {
            payload_mass_kg: 0.7,
            ..RobotSpec::default()
        }
        .build(Some(&repo_robots_dir()))
        .expect("panda"),
    );
    let n = model.dof();
    // Anywhere in the joint range, moving, tracking errors of a few mrad.
    let mut rng = 0x2545_F491_4F6C_DD1Du64;
    let states: Vec<ControllerInput> = (0..STATES)
        .map(|_| {
            let mut s = ControllerInput::default();
            for i in 0..n {
                s.q_rad[i] = uniform(&mut rng, -PI, PI);
                s.dq_rad_s[i] = uniform(&mut rng, -2.0, 2.0);
                s.q_des_rad[i] = s.q_rad[i] + uniform(&mut rng, -0.005, 0.005);
                s.dq_des_rad_s[i] = s.dq_rad_s[i] + uniform(&mut rng, -0.05, 0.05);
                s.ddq_des_rad_s2[i] = uniform(&mut rng, -10.0, 10.0);
            }
            s
        })
        .collect();
    let mut controller = ComputedTorqueController::new(model.clone(), OMEGA_N_RAD_S).unwrap();
    let mut ws = model.workspace();
    let mut out = ControllerOutput::default();
    let mut tau = [0.0; MAX_JOINTS];
    // The largest difference, relative to the largest torque of the state.
    let mut largest = 0.0f64;
    for s in &states {
        controller.compute(s, &mut out);
        mass_matrix_form(&model, &mut ws, s, &mut tau);
        let scale = tau[..n].iter().fold(0.0f64, |m, t| m.max(t.abs()));
        for i in 0..n {
            largest = largest.max((out.tau_unsaturated_n_m[i] - tau[i]).abs() / scale);
        }
    }
    let compute_ns = best_ns(repeats, || {
        for s in &states {
            controller.compute(black_box(s), &mut out);
            black_box(&out);
        }
    });
    let reference_ns = best_ns(repeats, || {
        for s in &states {
            mass_matrix_form(&model, &mut ws, black_box(s), &mut tau);
            black_box(&tau);
        }
    });
    let law_ns = best_ns(repeats, || {
        for s in &states {
            law_only(&model, &mut ws, black_box(s), &mut tau);
            black_box(&tau);
        }
    });
    println!(
        "JointController compute (the law's RNEA pass + saturation + the feed-forward RNEA pass): \
         {compute_ns:.0} ns per call; without the feed-forward pass: {law_ns:.0} ns; the law alone in the mass-matrix form (CRBA + nonlinear \
         effects, unsaturated): {reference_ns:.0} ns \
         (best of {repeats} passes over {STATES} random Panda states); largest difference \
         {largest:.1e} of the state's largest torque"
    );
}
