//! The plant's integrators and dynamics: equilibrium under g(q), energy bookkeeping, RK4 order,
//! substep rule, Dormand–Prince error control (tolerance kept, exact end, step size carried,
//! work bound), torque clamping and the non-finite-state report.

// Joint vectors are indexed by joint number in parallel arrays, as the dynamics write them.
#![allow(clippy::needless_range_loop)]

use std::f64::consts::PI;
use std::sync::Arc;

use rigid_body::nalgebra::Vector3;
use rigid_body::test_support::{PANDA_READY_RAD as READY_RAD, repo_robots_dir};
use rigid_body::{
    ModelOptions, RobotModel, RobotSpec, forward_kinematics, gravity_torques, mass_matrix,
};
use robot_plant::integrator::{IntegratorSettings, StepError, substep_count};
use robot_plant::plant::{JointState, PlantDynamics};

fn rk4(step_s: f64) -> IntegratorSettings {
    IntegratorSettings::rk4(step_s)
}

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
        let mut plant = PlantDynamics::new(model, [0.0; 7], rk4(1e-3)).unwrap();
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
    let mut free = PlantDynamics::new(model.clone(), [0.0; 7], rk4(5e-4)).unwrap();
    let mut damped = PlantDynamics::new(model.clone(), [0.5; 7], rk4(5e-4)).unwrap();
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
        let mut plant = PlantDynamics::new(model.clone(), [0.0; 7], rk4(delta)).unwrap();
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
    let plant = PlantDynamics::new(panda(&ModelOptions::default()), [0.0; 7], rk4(1e-4)).unwrap();
    let applied = plant.applied_torque(&[100.0, -100.0, 50.0, -87.5, 12.5, -11.0, 1e9]);
    assert_eq!(applied, [87.0, -87.0, 50.0, -87.0, 12.0, -11.0, 12.0]);
}

#[test]
fn a_non_finite_state_names_the_joint_and_time() {
    let mut plant =
        PlantDynamics::new(panda(&ModelOptions::default()), [0.0; 7], rk4(1e-4)).unwrap();
    let mut state = ready_at_rest();
    state.dq_rad_s[2] = 1e200;
    let err = plant.step(&mut state, &[0.0; 7], 2.0, 1e-3).unwrap_err();
    let StepError::NonFinite {
        joint_index,
        time_s,
    } = err
    else {
        panic!("{err:?}")
    };
    assert!(joint_index < 7);
    assert!((time_s - 2.0001).abs() < 1e-12, "{err:?}");
    // Dormand–Prince: no step size repairs a non-finite acceleration, reported at once.
    let mut plant =
        PlantDynamics::new(panda(&ModelOptions::default()), [0.0; 7], dopri5(1e-9)).unwrap();
    let mut state = ready_at_rest();
    state.dq_rad_s[2] = 1e200;
    let err = plant.step(&mut state, &[0.0; 7], 2.0, 1e-3).unwrap_err();
    let StepError::NonFinite {
        joint_index,
        time_s,
    } = err
    else {
        panic!("{err:?}")
    };
    assert!(joint_index < 7 && !state.dq_rad_s[joint_index].is_finite());
    assert!(time_s > 2.0 && time_s <= 2.001, "{err:?}");
}

#[test]
fn bad_parameters_are_refused_with_their_name() {
    let model = panda(&ModelOptions::default());
    let err = PlantDynamics::new(model.clone(), [0.0; 7], rk4(0.0)).unwrap_err();
    assert!(err.contains("integration_step"), "{err}");
    for tolerance in [0.0, 1e-15, 0.1, f64::NAN] {
        let err = PlantDynamics::new(model.clone(), [0.0; 7], dopri5(tolerance)).unwrap_err();
        assert!(err.contains("integration_tolerance"), "{err}");
    }
    let mut damping = [0.0; 7];
    damping[3] = -1.0;
    let err = PlantDynamics::new(model, damping, rk4(1e-4)).unwrap_err();
    assert!(err.contains("joint_damping[4]"), "{err}");
}

fn dopri5(tolerance: f64) -> IntegratorSettings {
    IntegratorSettings::dopri5(tolerance)
}

/// A moving start and a torque that makes the Panda swing (the profile of the RK4 order test).
fn swinging() -> (JointState, [f64; 7]) {
    (
        JointState {
            q_rad: READY_RAD,
            dq_rad_s: [1.0, -0.5, 0.8, 0.6, -1.0, 0.7, 1.5],
        },
        [1.0, 2.0, 0.5, -1.0, 0.2, 0.1, -0.1],
    )
}

fn largest_difference(a: &JointState, b: &JointState) -> f64 {
    (0..7)
        .map(|i| {
            (a.q_rad[i] - b.q_rad[i])
                .abs()
                .max((a.dq_rad_s[i] - b.dq_rad_s[i]).abs())
        })
        .fold(0.0, f64::max)
}

/// 0.2 s of swinging in communication steps of `step_s`.
fn swing(settings: IntegratorSettings, step_s: f64) -> (JointState, u32) {
    let (mut state, tau) = swinging();
    let mut plant =
        PlantDynamics::new(panda(&ModelOptions::default()), [0.0; 7], settings).unwrap();
    let n = (0.2 / step_s).round() as usize;
    let mut steps = 0;
    for k in 0..n {
        plant
            .step(&mut state, &tau, k as f64 * step_s, step_s)
            .unwrap();
        steps +=
            plant.integrator_memory().accepted_steps + plant.integrator_memory().rejected_steps;
    }
    (state, steps)
}

/// The swing by RK4 at 10 µs, computed once for the tests that compare with it.
fn swing_reference() -> JointState {
    static REFERENCE: std::sync::OnceLock<JointState> = std::sync::OnceLock::new();
    *REFERENCE.get_or_init(|| swing(rk4(1e-5), 0.05).0)
}

/// The error-controlled pairs: the default (rk43) and dopri5.
fn embedded(tolerance: f64) -> [IntegratorSettings; 2] {
    [IntegratorSettings::rk43(tolerance), dopri5(tolerance)]
}

#[test]
fn embedded_pairs_keep_their_tolerance_and_work_less_for_a_looser_one() {
    // Reference: RK4 at 10 µs, whose error (~1e-12 rad, from the fourth-power law of the test
    // above) is far below the tolerances checked.
    let reference = swing_reference();
    for k in 0..2 {
        let mut previous_steps = u32::MAX;
        for tolerance in [1e-11, 1e-9, 1e-7] {
            // One communication step of 0.05 s: the controller alone picks the step sizes.
            let settings = embedded(tolerance)[k];
            let (state, steps) = swing(settings, 0.05);
            let error = largest_difference(&state, &reference);
            eprintln!(
                "{} tolerance {tolerance:e}: {steps} steps, error {error:e}",
                settings.kind.name()
            );
            // Local errors of at most tolerance (1 + |x|) (|x| < 3) add up over the steps: the
            // global error stays within a small multiple of tolerance times the step count.
            assert!(error < 3.0 * tolerance * steps as f64, "error {error:e}");
            // And it is not trivially exact: the tolerance is used, not ignored.
            assert!(
                error > 1e-3 * tolerance,
                "error {error:e} suspiciously small"
            );
            assert!(steps < previous_steps, "{steps} steps at {tolerance:e}");
            previous_steps = steps;
        }
    }
}

#[test]
fn dopri5_ends_exactly_at_the_step_end_for_any_step_and_carries_its_step_size() {
    let reference = swing_reference();
    // 0.2 s in 7 uneven communication steps (not multiples of anything).
    let steps = [0.013, 0.0377, 0.001, 0.05, 0.0093, 0.06, 0.029];
    assert!((steps.iter().sum::<f64>() - 0.2).abs() < 1e-15);
    let (mut state, tau) = swinging();
    let mut plant =
        PlantDynamics::new(panda(&ModelOptions::default()), [0.0; 7], dopri5(1e-10)).unwrap();
    let mut t = 0.0;
    for h in steps {
        let before = plant.integrator_memory().proposed_step_s;
        plant.step(&mut state, &tau, t, h).unwrap();
        let memory = plant.integrator_memory();
        assert!(memory.accepted_steps >= 1);
        assert!(memory.proposed_step_s > 0.0 && memory.proposed_step_s <= 0.01);
        eprintln!(
            "h {h}: started at {before:e} s, {} accepted, {} rejected, next {:e} s",
            memory.accepted_steps, memory.rejected_steps, memory.proposed_step_s
        );
        t += h;
    }
    // Ending anywhere but at each t + h would shift the motion by ~|q̇| × the miss, ≥ 1e-6 rad
    // for a miss of 1 µs; the integration error at 1e-10 is ~1e-9.
    let error = largest_difference(&state, &reference);
    assert!(error < 1e-8, "error {error:e}");
}

#[test]
fn embedded_pairs_are_one_step_per_millisecond_on_the_scan_and_refuse_unbounded_work() {
    // At the default tolerance a 1 ms communication step of smooth motion is a single step:
    // the carried step size is above 1 ms after the first steps, so none is split or rejected.
    for settings in embedded(IntegratorSettings::DEFAULT_TOLERANCE) {
        let (mut state, tau) = swinging();
        let mut plant =
            PlantDynamics::new(panda(&ModelOptions::default()), [0.0; 7], settings).unwrap();
        for k in 0..200 {
            plant.step(&mut state, &tau, k as f64 * 1e-3, 1e-3).unwrap();
            if k >= 5 {
                let m = plant.integrator_memory();
                assert_eq!(
                    (m.accepted_steps, m.rejected_steps),
                    (1, 0),
                    "{} step {k}",
                    settings.kind.name()
                );
            }
        }
    }
    let settings = dopri5(1e-9);
    assert!(settings.excess_work(1e3).is_none());
    assert!(settings.excess_work(1e7).is_some_and(|n| n > 1e6));
    assert!(settings.excess_work(f64::NAN).is_some());
    assert!(rk4(1e-4).excess_work(101.0).is_some() && rk4(1e-4).excess_work(99.0).is_none());
}

#[test]
fn a_restored_integrator_memory_continues_bit_identically() {
    let (mut state, tau) = swinging();
    let mut plant =
        PlantDynamics::new(panda(&ModelOptions::default()), [0.0; 7], dopri5(1e-9)).unwrap();
    for k in 0..3 {
        plant.step(&mut state, &tau, k as f64 * 2e-3, 2e-3).unwrap();
    }
    let memory = plant.integrator_memory();
    let (mut s1, mut s2) = (state, state);
    plant.step(&mut s1, &tau, 6e-3, 2e-3).unwrap();
    let mut fresh =
        PlantDynamics::new(panda(&ModelOptions::default()), [0.0; 7], dopri5(1e-9)).unwrap();
    fresh.set_integrator_memory(memory).unwrap();
    fresh.step(&mut s2, &tau, 6e-3, 2e-3).unwrap();
    assert_eq!(s1, s2);
    // Without the memory the fresh plant starts from the first trial step: another path.
    let mut s3 = state;
    let mut forgetful =
        PlantDynamics::new(panda(&ModelOptions::default()), [0.0; 7], dopri5(1e-9)).unwrap();
    forgetful.step(&mut s3, &tau, 6e-3, 2e-3).unwrap();
    assert_ne!(s1, s3);
    let mut bad = memory;
    bad.proposed_step_s = f64::NAN;
    assert!(fresh.set_integrator_memory(bad).is_err());
    bad.proposed_step_s = 1.0;
    assert!(fresh.set_integrator_memory(bad).is_err());
}
