//! Cost and accuracy of one RobotPlant communication step per integrator: ns per step (the step
//! and the outputs read after it: q̈ and the frame poses), internal steps per communication
//! step and the largest tool position deviation from RK4 at 1e-6 s on the same torques, at 1 ms
//! and 10 ms communication steps,
//! on a Panda tracking a smooth joint-space motion under a PD law plus gravity (the torque the
//! JointController gives: smooth between steps, held over each). The best (minimum) of
//! <repeats> timed runs, robust against other processes on a shared machine. Not a timed test.
//!
//! With `--replay <results.csv> <component>` the torques and the initial state are instead the
//! recorded `<component>.tau_applied[i]`, `.q[i]` and `.dq[i]` of an orchestrator run (e.g.
//! `leader_plant` of dual_panda_xray): the plant is timed on exactly the scan's inputs.
//!
//! Usage: cargo bench -p robot-plant --bench plant_step [-- [--replay <csv> <component>] [<repeats (5)>]]

use std::hint::black_box;
use std::sync::Arc;
use std::time::{Duration, Instant};

use rigid_body::nalgebra::Vector3;
use rigid_body::test_support::{PANDA_READY_RAD, repo_robots_dir};
use rigid_body::{RobotModel, RobotSpec, gravity_torques};
use robot_plant::integrator::IntegratorSettings;
use robot_plant::plant::{JointState, PlantDynamics};

/// 1.5 s of 1 ms steps, about the dual scan's 1.442 s.
const STEP_S: f64 = 1e-3;
const STEPS: usize = 1500;

/// The torques of one run, so every integrator is timed on the same inputs (recorded with the
/// reference integrator: the PD law's torque depends on the state only through smooth terms).
fn torque_profile(model: &Arc<RobotModel>) -> Vec<[f64; 7]> {
    let mut plant =
        PlantDynamics::new(model.clone(), [0.0; 7], IntegratorSettings::rk4(1e-5)).expect("plant");
    let mut ws = model.workspace();
    let mut state = JointState {
        q_rad: PANDA_READY_RAD,
        dq_rad_s: [0.0; 7],
    };
    let mut out = Vec::with_capacity(STEPS);
    for k in 0..STEPS {
        let t = k as f64 * STEP_S;
        let mut g = [0.0; 7];
        gravity_torques(model, &mut ws, &state.q_rad, &mut g);
        let mut tau = [0.0; 7];
        for i in 0..7 {
            // A 0.3 rad swing per joint at about 1 Hz, PD gains of a stiff position loop.
            let phase = 2.0 * std::f64::consts::PI * (0.7 + 0.1 * i as f64) * t;
            let q_ref = PANDA_READY_RAD[i] + 0.3 * phase.sin();
            tau[i] = g[i] + 400.0 * (q_ref - state.q_rad[i]) - 40.0 * state.dq_rad_s[i];
        }
        let tau = plant.applied_torque(&tau);
        plant
            .step(&mut state, &tau, t, STEP_S)
            .expect("reference step");
        out.push(tau);
    }
    out
}

/// The recorded torques (N m) of `component` in an orchestrator results.csv, and its state
/// (rad, rad/s) in the first row.
fn recorded_profile(csv_path: &str, component: &str) -> (Vec<[f64; 7]>, JointState) {
    let text = std::fs::read_to_string(csv_path).unwrap_or_else(|e| panic!("{csv_path}: {e}"));
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().expect("a header row").split(',').collect();
    let column = |name: String| {
        header
            .iter()
            .position(|h| *h == name)
            .unwrap_or_else(|| panic!("{csv_path}: no column {name}"))
    };
    let tau: Vec<usize> = (1..=7)
        .map(|i| column(format!("{component}.tau_applied[{i}]")))
        .collect();
    let q: Vec<usize> = (1..=7)
        .map(|i| column(format!("{component}.q[{i}]")))
        .collect();
    let dq: Vec<usize> = (1..=7)
        .map(|i| column(format!("{component}.dq[{i}]")))
        .collect();
    let rows: Vec<Vec<f64>> = lines
        .map(|l| {
            l.split(',')
                .map(|x| x.parse().unwrap_or(f64::NAN))
                .collect()
        })
        .collect();
    let mut start = JointState::default();
    for i in 0..7 {
        start.q_rad[i] = rows[0][q[i]];
        start.dq_rad_s[i] = rows[0][dq[i]];
    }
    // Row k + 1 holds the torque applied over the step from row k (outputs after the step).
    let torques = rows[1..]
        .iter()
        .map(|r| std::array::from_fn(|i| r[tau[i]]))
        .collect();
    (torques, start)
}

fn main() {
    let args: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| a != "--bench")
        .collect();
    let (recording, rest) = match args.first().map(String::as_str) {
        Some("--replay") => (Some((args[1].clone(), args[2].clone())), &args[3..]),
        _ => (None, &args[..]),
    };
    let repeats: usize = rest
        .first()
        .map_or(5, |a| a.parse().expect("repeats: a number"));
    let model = Arc::new(
        RobotSpec {
            payload_mass_kg: 0.7,
            tool_p_flange_m: [0.0, 0.0, 0.1],
            ..RobotSpec::default()
        }
        .build(Some(&repo_robots_dir()))
        .expect("panda"),
    );
    let (torques, start) = match &recording {
        Some((csv, component)) => recorded_profile(csv, component),
        None => (
            torque_profile(&model),
            JointState {
                q_rad: PANDA_READY_RAD,
                dq_rad_s: [0.0; 7],
            },
        ),
    };
    let configs = [
        (
            "rk4, integration_step 1e-4 s (the old default)",
            IntegratorSettings::rk4(1e-4),
        ),
        (
            "rk4, integration_step 1e-3 s",
            IntegratorSettings::rk4(1e-3),
        ),
        ("rk43, tolerance 1e-2", IntegratorSettings::rk43(1e-2)),
        ("rk43, tolerance 1e-6", IntegratorSettings::rk43(1e-6)),
        ("rk43, tolerance 1e-9", IntegratorSettings::rk43(1e-9)),
        ("rk43, tolerance 1e-12", IntegratorSettings::rk43(1e-12)),
        ("dopri5, tolerance 1e-2", IntegratorSettings::dopri5(1e-2)),
        ("dopri5, tolerance 1e-6", IntegratorSettings::dopri5(1e-6)),
        (
            "dopri5, tolerance 1e-9 (default)",
            IntegratorSettings::dopri5(1e-9),
        ),
        ("dopri5, tolerance 1e-12", IntegratorSettings::dopri5(1e-12)),
        ("dopri5, tolerance 1e-14", IntegratorSettings::dopri5(1e-14)),
        ("bs3, tolerance 1e-6", IntegratorSettings::bs3(1e-6)),
        ("bs3, tolerance 1e-9", IntegratorSettings::bs3(1e-9)),
        ("bs3, tolerance 1e-12", IntegratorSettings::bs3(1e-12)),
    ];
    for hold in [1, 10] {
        // Every `hold`-th torque held over `hold` ms: a master with a longer communication step.
        let held: Vec<[f64; 7]> = torques.iter().step_by(hold).copied().collect();
        let step_s = hold as f64 * STEP_S;
        let (reference, _, _) = replay(&model, IntegratorSettings::rk4(1e-6), &held, start, step_s);
        println!(
            "\ncommunication step {step_s} s, {} steps; deviation: largest tool position \
             difference from RK4 at 1e-6 s on the same torques (open loop)",
            held.len()
        );
        println!(
            "| integrator | internal steps per communication step | ABA evaluations per \
             communication step | largest tool position deviation (m) | ns per plant step \
             (step + outputs) |"
        );
        println!("|---|---:|---:|---:|---:|");
        for (label, settings) in configs {
            let mut best = Duration::MAX;
            let (mut tool, mut internal_steps, mut evaluations) = (Vec::new(), 0, 0);
            for _ in 0..repeats {
                let t0 = Instant::now();
                (tool, internal_steps, evaluations) =
                    replay(&model, settings, &held, start, step_s);
                best = best.min(t0.elapsed());
            }
            let deviation = tool
                .iter()
                .zip(&reference)
                .map(|(a, b)| (a - b).norm())
                .fold(0.0, f64::max);
            println!(
                "| {label} | {:.2} | {:.2} | {deviation:.1e} | {:.0} |",
                internal_steps as f64 / held.len() as f64,
                evaluations as f64 / held.len() as f64,
                best.as_nanos() as f64 / held.len() as f64
            );
        }
    }
}

/// The plant driven by `torques` (one per communication step of `step_s`) from `start`: the
/// tool positions (world frame, m) after each step and the internal steps taken.
fn replay(
    model: &Arc<RobotModel>,
    settings: IntegratorSettings,
    torques: &[[f64; 7]],
    start: JointState,
    step_s: f64,
) -> (Vec<Vector3<f64>>, u64, u64) {
    let mut plant = PlantDynamics::new(model.clone(), [0.0; 7], settings).expect("plant");
    let mut state = start;
    let mut internal_steps = 0u64;
    let mut tool = Vec::with_capacity(torques.len());
    for (k, tau) in torques.iter().enumerate() {
        plant
            .step(&mut state, black_box(tau), k as f64 * step_s, step_s)
            .expect("step");
        let ddq = plant.acceleration(&state, tau);
        let poses = plant.frame_poses(&state);
        black_box(ddq);
        tool.push(poses.tool_in_world.translation.vector);
        let m = plant.integrator_memory();
        internal_steps += u64::from(m.accepted_steps + m.rejected_steps);
    }
    (tool, internal_steps, plant.forward_dynamics_evaluations())
}
