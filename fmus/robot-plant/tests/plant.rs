//! The plant's integrator and dynamics: equilibrium under g(q), energy bookkeeping, RK4 order,
//! substep rule, torque clamping and the non-finite-state report.

// Joint vectors are indexed by joint number in parallel arrays, as the dynamics write them.
#![allow(clippy::needless_range_loop)]

use std::f64::consts::PI;
use std::sync::Arc;

use rigid_body::nalgebra::Vector3;
use rigid_body::test_support::{PANDA_READY_RAD as READY_RAD, repo_robots_dir};
use rigid_body::{
    ModelOptions, RobotModel, RobotSpec, forward_kinematics, gravity_torques, mass_matrix,
};
use robot_plant::plant::{JointState, PlantDynamics, substep_count};

fn panda(options: &ModelOptions) -> Arc<RobotModel> {
    Arc::new(RobotModel::shipped("panda", &repo_robots_dir(), options).unwrap())
}

fn ready_at_rest() -> JointState {
    JointState {
        q_rad: READY_RAD,
        dq_rad_s: [0.0; 7],
    }
}

/// Kinetic ½ q̇ᵀ M q̇ plus potential −Σ mᵢ g·cᵢ energy, J.
fn total_energy(model: &RobotModel, state: &JointState) -> f64 {
    let mut ws = model.workspace();
    let m = mass_matrix(model, &mut ws, &state.q_rad).clone();
    let dq = &state.dq_rad_s;
    let mut kinetic = 0.0;
    for i in 0..7 {
        for j in 0..7 {
            kinetic += 0.5 * dq[i] * m[(i, j)] * dq[j];
        }
    }
    forward_kinematics(model, &mut ws, &state.q_rad);
    let g = model.gravity_in_base_m_s2();
    let mut potential = 0.0;
    for (i, body) in model.body_inertias().iter().enumerate() {
        let com: Vector3<f64> =
            ws.link_rotation_in_base(i) * body.com_m + ws.link_position_in_base_m(i);
        potential -= body.mass_kg * g.dot(&com);
    }
    kinetic + potential
}

#[test]
fn substeps_cover_the_communication_step_with_at_most_the_integration_step() {
    assert_eq!(substep_count(1e-3, 1e-4), 10);
    assert_eq!(substep_count(0.3, 0.1), 3);
    assert_eq!(substep_count(1.5e-4, 1e-4), 2);
    assert_eq!(substep_count(1e-5, 1e-4), 1);
    assert_eq!(substep_count(1e-4, 1e-4), 1);
    assert_eq!(substep_count(2.0000001e-4, 1e-4), 3);
}

#[test]
fn fed_its_gravity_torques_the_plant_holds_still() {
    for options in [
        ModelOptions::default(),
        RobotSpec {
            base_rpy_world_rad: [PI, 0.0, 0.0],
            payload_mass_kg: 0.7,
            payload_com_m: [0.0, 0.0, 0.05],
            mass_multiplier: 2.0,
            ..RobotSpec::default()
        }
        .model_options()
        .unwrap(),
    ] {
        let model = panda(&options);
        let mut g = [0.0; 7];
        gravity_torques(&model, &mut model.workspace(), &READY_RAD, &mut g);
        // 1 ms substeps keep the debug-build test short; the FMU test runs 0.1 ms.
        let mut plant = PlantDynamics::new(model, [0.0; 7], 1e-3).unwrap();
        let tau = plant.applied_torque(&g);
        assert_eq!(tau, g, "g(q) is within the limits");
        let mut state = ready_at_rest();
        for k in 0..1000 {
            plant.step(&mut state, &tau, k as f64 * 1e-3, 1e-3).unwrap();
        }
        let drift = (0..7)
            .map(|i| (state.q_rad[i] - READY_RAD[i]).abs())
            .fold(0.0, f64::max);
        eprintln!("hold-still drift {drift:e} rad over 1 s");
        assert!(drift < 1e-9, "drift {drift} rad over 1 s");
    }
}

#[test]
fn unpowered_and_undamped_the_plant_keeps_its_energy_with_damping_it_loses_it() {
    let model = panda(&ModelOptions::default());
    let mut free = PlantDynamics::new(model.clone(), [0.0; 7], 5e-4).unwrap();
    let mut damped = PlantDynamics::new(model.clone(), [0.5; 7], 5e-4).unwrap();
    let start = JointState {
        q_rad: READY_RAD,
        dq_rad_s: [0.3, -0.2, 0.4, 0.1, -0.5, 0.3, 0.8],
    };
    let e0 = total_energy(&model, &start);
    let (mut s_free, mut s_damped) = (start, start);
    let mut e_prev = e0;
    let mut worst = 0.0_f64;
    for k in 0..300 {
        let t = k as f64 * 1e-3;
        free.step(&mut s_free, &[0.0; 7], t, 1e-3).unwrap();
        damped.step(&mut s_damped, &[0.0; 7], t, 1e-3).unwrap();
        worst = worst.max((total_energy(&model, &s_free) - e0).abs());
        let e = total_energy(&model, &s_damped);
        assert!(
            e <= e_prev + 1e-9,
            "damped energy rose at t = {t}: {e_prev} -> {e}"
        );
        e_prev = e;
    }
    eprintln!(
        "energy {e0} J, worst drift {worst:e} J undamped, {} J damped at 0.3 s",
        e_prev
    );
    // Falling converts potential into kinetic energy; RK4 at 0.5 ms keeps the sum constant.
    let fallen = (0..7)
        .map(|i| (s_free.q_rad[i] - READY_RAD[i]).abs())
        .fold(0.0, f64::max);
    assert!(fallen > 0.05, "the unpowered robot moved {fallen} rad");
    assert!(worst < 1e-7, "energy drift {worst} J");
    assert!(
        e_prev < e0 - 1e-3,
        "damping removed energy: {e0} -> {e_prev}"
    );
}

#[test]
fn rk4_error_falls_with_the_fourth_power_of_the_substep() {
    let model = panda(&ModelOptions::default());
    let start = JointState {
        q_rad: READY_RAD,
        dq_rad_s: [1.0, -0.5, 0.8, 0.6, -1.0, 0.7, 1.5],
    };
    let run = |delta: f64| {
        let mut plant = PlantDynamics::new(model.clone(), [0.0; 7], delta).unwrap();
        let mut s = start;
        plant
            .step(&mut s, &[1.0, 2.0, 0.5, -1.0, 0.2, 0.1, -0.1], 0.0, 0.2)
            .unwrap();
        s.q_rad
    };
    let reference = run(0.2 / 1600.0);
    let err = |q: [f64; 7]| {
        (0..7)
            .map(|i| (q[i] - reference[i]).abs())
            .fold(0.0, f64::max)
    };
    let (coarse, fine) = (err(run(0.2 / 20.0)), err(run(0.2 / 40.0)));
    let ratio = coarse / fine;
    assert!(
        (12.0..20.0).contains(&ratio),
        "error ratio {ratio} ({coarse} / {fine})"
    );
}

#[test]
fn torques_are_clamped_to_the_effort_limits() {
    let plant = PlantDynamics::new(panda(&ModelOptions::default()), [0.0; 7], 1e-4).unwrap();
    let applied = plant.applied_torque(&[100.0, -100.0, 50.0, -87.5, 12.5, -11.0, 1e9]);
    assert_eq!(applied, [87.0, -87.0, 50.0, -87.0, 12.0, -11.0, 12.0]);
}

#[test]
fn a_non_finite_state_names_the_joint_and_time() {
    let mut plant = PlantDynamics::new(panda(&ModelOptions::default()), [0.0; 7], 1e-4).unwrap();
    let mut state = ready_at_rest();
    state.dq_rad_s[2] = 1e200;
    let err = plant.step(&mut state, &[0.0; 7], 2.0, 1e-3).unwrap_err();
    assert!(err.joint_index < 7);
    assert!((err.time_s - 2.0001).abs() < 1e-12, "{err:?}");
}

#[test]
fn bad_parameters_are_refused_with_their_name() {
    let model = panda(&ModelOptions::default());
    let err = PlantDynamics::new(model.clone(), [0.0; 7], 0.0).unwrap_err();
    assert!(err.contains("integration_step"), "{err}");
    let mut damping = [0.0; 7];
    damping[3] = -1.0;
    let err = PlantDynamics::new(model, damping, 1e-4).unwrap_err();
    assert!(err.contains("joint_damping[4]"), "{err}");
}
