//! The control law against the rigid-body library's own algorithms (which are checked against
//! Pinocchio in tests/python/test_rigid_body_pinocchio.py).

// Joint vectors are indexed by joint number in parallel arrays, as the control law writes them.
#![allow(clippy::needless_range_loop)]

use std::f64::consts::PI;
use std::sync::Arc;

use joint_controller::controller::{
    ComputedTorqueController, ControllerInput, ControllerOutput, limit_share,
};
use rigid_body::test_support::{PANDA_READY_RAD as READY_RAD, repo_robots_dir};
use rigid_body::{
    EffortLimitSet, RobotModel, RobotSpec, Workspace, gravity_torques, mass_matrix,
    nonlinear_effects, rnea,
};

fn model(spec: &RobotSpec) -> Arc<RobotModel> {
    Arc::new(spec.build(Some(&repo_robots_dir())).expect("model builds"))
}

fn at_rest(q: [f64; 7]) -> ControllerInput {
    ControllerInput {
        q_des_rad: q,
        q_rad: q,
        ..ControllerInput::default()
    }
}

fn gravity(model: &RobotModel, q: &[f64]) -> Vec<f64> {
    let mut g = vec![0.0; model.dof()];
    gravity_torques(model, &mut model.workspace(), &q[..model.dof()], &mut g);
    g
}

#[test]
fn at_the_setpoint_and_at_rest_it_returns_gravity_for_each_mounting_and_payload() {
    let upside_down = RobotSpec {
        base_p_world_m: [0.0, 0.0, 2.0],
        base_rpy_world_rad: [PI, 0.0, 0.0],
        ..RobotSpec::default()
    };
    let with_payload = RobotSpec {
        payload_mass_kg: 0.7,
        payload_com_m: [0.01, -0.02, 0.05],
        payload_inertia_kg_m2: [2e-3, 3e-3, 1.5e-3, 1e-4, -2e-4, 3e-4],
        mass_multiplier: 1.5,
        ..RobotSpec::default()
    };
    let mut upright_g = None;
    for spec in [RobotSpec::default(), upside_down, with_payload] {
        let model = model(&spec);
        let g = gravity(&model, &READY_RAD);
        let mut controller = ComputedTorqueController::new(model, 100.0).unwrap();
        let mut out = ControllerOutput::default();
        controller.compute(&at_rest(READY_RAD), &mut out);
        for i in 0..7 {
            assert!(
                (out.tau_unsaturated_n_m[i] - g[i]).abs() < 1e-12,
                "joint {i}"
            );
            assert_eq!(out.tau_n_m[i], out.tau_unsaturated_n_m[i]);
            assert!(!out.saturated[i]);
        }
        // Upside down, gravity reverses: the torques change sign.
        match &upright_g {
            None => upright_g = Some(g),
            Some(up) if spec.base_rpy_world_rad[0] == PI => {
                for i in 0..7 {
                    assert!(
                        (g[i] + up[i]).abs() < 1e-9,
                        "joint {i}: {} vs {}",
                        g[i],
                        up[i]
                    );
                }
            }
            Some(_) => {}
        }
    }
    // Known value (docs: FINDINGS, Pinocchio): joint 4 of the upright Panda at the ready pose.
    assert!((upright_g.unwrap()[3] - 18.57).abs() < 0.01);
}

#[test]
fn the_law_is_inverse_dynamics_at_the_commanded_acceleration() {
    let model = model(&RobotSpec {
        base_rpy_world_rad: [0.3, -0.2, 0.1],
        ..RobotSpec::default()
    });
    let omega_n = 20.0;
    let mut controller = ComputedTorqueController::new(model.clone(), omega_n).unwrap();
    let input = ControllerInput {
        q_des_rad: [0.1, -0.5, 0.2, -2.0, 0.3, 1.4, 0.6],
        dq_des_rad_s: [0.2, -0.1, 0.3, 0.1, -0.4, 0.2, 0.5],
        ddq_des_rad_s2: [1.0, -0.5, 0.2, 0.3, -1.0, 0.7, 2.0],
        q_rad: [0.12, -0.48, 0.21, -2.01, 0.28, 1.41, 0.62],
        dq_rad_s: [0.25, -0.12, 0.28, 0.15, -0.35, 0.18, 0.45],
    };
    let (kp, kd) = (omega_n * omega_n, 2.0 * omega_n);
    let ddq_cmd: Vec<f64> = (0..7)
        .map(|i| {
            input.ddq_des_rad_s2[i]
                + kd * (input.dq_des_rad_s[i] - input.dq_rad_s[i])
                + kp * (input.q_des_rad[i] - input.q_rad[i])
        })
        .collect();
    let mut expected = [0.0; 7];
    rnea(
        &model,
        &mut model.workspace(),
        &input.q_rad,
        &input.dq_rad_s,
        &ddq_cmd,
        &mut expected,
    );
    let mut out = ControllerOutput::default();
    controller.compute(&input, &mut out);
    for i in 0..7 {
        let scale = 1.0 + expected[i].abs();
        assert!(
            (out.tau_unsaturated_n_m[i] - expected[i]).abs() < 1e-10 * scale,
            "joint {i}: {} vs {}",
            out.tau_unsaturated_n_m[i],
            expected[i]
        );
    }
}

#[test]
fn saturation_clamps_at_the_limits_and_flags_only_the_saturated_joints() {
    let model = model(&RobotSpec::default());
    let limits = model.effort_limits_n_m().to_vec();
    assert_eq!(limits, [87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0]);
    let mut controller = ComputedTorqueController::new(model, 100.0).unwrap();
    // A large error on joint 1 (inertia about the vertical axis at the ready pose) and joint 6.
    let mut input = at_rest(READY_RAD);
    input.q_des_rad[0] += 0.5;
    input.q_des_rad[5] -= 0.5;
    let mut out = ControllerOutput::default();
    controller.compute(&input, &mut out);
    assert!(out.saturated[0] && out.saturated[5], "{out:?}");
    assert_eq!(out.tau_n_m[0], 87.0);
    assert_eq!(out.tau_n_m[5], -12.0);
    for i in 0..7 {
        assert!(out.tau_n_m[i].abs() <= limits[i]);
        assert_eq!(
            out.saturated[i],
            out.tau_unsaturated_n_m[i].abs() > limits[i],
            "joint {i}"
        );
        if !out.saturated[i] {
            assert_eq!(out.tau_n_m[i], out.tau_unsaturated_n_m[i]);
        }
    }
    assert!(out.tau_unsaturated_n_m[0] > 87.0 && out.tau_unsaturated_n_m[5] < -12.0);
}

#[test]
fn a_six_joint_robot_ignores_entry_7_and_outputs_zero_there() {
    let model = model(&RobotSpec {
        robot: "ur10".into(),
        ..RobotSpec::default()
    });
    assert_eq!(model.dof(), 6);
    let q = [0.1, -1.2, 1.0, -0.5, 0.4, 0.2, 123.0];
    let g = gravity(&model, &q);
    let mut controller = ComputedTorqueController::new(model, 100.0).unwrap();
    let mut input = at_rest(q);
    input.q_des_rad[6] = -50.0;
    input.dq_rad_s[6] = f64::NAN;
    let mut out = ControllerOutput::default();
    controller.compute(&input, &mut out);
    for i in 0..6 {
        assert!((out.tau_n_m[i] - g[i]).abs() < 1e-12);
    }
    assert_eq!(
        (out.tau_n_m[6], out.tau_unsaturated_n_m[6], out.saturated[6]),
        (0.0, 0.0, false)
    );
    // At rest on the reference the feed-forward torque is gravity too; entry 7 is 0.
    for i in 0..6 {
        assert!((out.tau_feedforward_n_m[i] - g[i]).abs() < 1e-12);
    }
    assert_eq!(out.tau_feedforward_n_m[6], 0.0);
}

#[test]
fn a_bad_natural_frequency_is_refused_with_its_name() {
    let model = model(&RobotSpec::default());
    let err = ComputedTorqueController::new(model, -1.0).unwrap_err();
    assert!(err.contains("omega_n"), "{err}");
    // The per-robot parameters' refusals: rigid-body's tests/robot_spec.rs.
}

/// A reproducible uniform number in [lo, hi) (xorshift64; no extra dependency).
fn uniform(state: &mut u64, lo: f64, hi: f64) -> f64 {
    *state ^= *state << 13;
    *state ^= *state >> 7;
    *state ^= *state << 17;
    lo + (hi - lo) * ((*state >> 11) as f64 / (1u64 << 53) as f64)
}

#[test]
fn one_newton_euler_pass_equals_the_mass_matrix_form_to_rounding() {
    // The law used to be M(q) q̈_cmd (CRBA) + C(q, q̇) q̇ + g(q) (a second RNEA pass); it is now
    // one RNEA pass at q̈_cmd. Both sum the same rigid-body terms in another order, so they may
    // differ by rounding only. The scale of that rounding is the arm's largest torque term,
    // maxᵢ (Σⱼ |M_ij q̈_cmd,j| + |nle_i| + |g_i|), for every joint: the recursions work in base
    // coordinates, where each joint's torque is its axis dotted with a wrench about the base
    // origin of that size (a wrist torque of 0.2 N m comes out of moments of tens of N m), and
    // gravity and the velocity terms can cancel inside nle_i. 1e-13 of it is ~450 ulps: far
    // above the ~10 ulps seen (2e-15), far below any physics difference (leaving out a 0.7 kg
    // payload changes the torques by ~1e-2 of this scale).
    let specs = [
        RobotSpec {
            payload_mass_kg: 0.7,
            ..RobotSpec::default()
        },
        RobotSpec {
            base_rpy_world_rad: [0.3, -0.2, 0.1],
            payload_mass_kg: 1.2,
            payload_com_m: [0.01, -0.02, 0.05],
            payload_inertia_kg_m2: [2e-3, 3e-3, 1.5e-3, 1e-4, -2e-4, 3e-4],
            mass_multiplier: 1.3,
            ..RobotSpec::default()
        },
        RobotSpec {
            robot: "kinova_gen3".into(),
            ..RobotSpec::default()
        },
        RobotSpec {
            robot: "ur10".into(),
            base_rpy_world_rad: [PI, 0.0, 0.0],
            ..RobotSpec::default()
        },
    ];
    let mut rng = 0x9E37_79B9_7F4A_7C15u64;
    let mut largest = 0.0f64;
    for spec in &specs {
        let model = model(spec);
        let n = model.dof();
        let mut ws = model.workspace();
        let omega_n = 100.0;
        let mut controller = ComputedTorqueController::new(model.clone(), omega_n).unwrap();
        for _ in 0..2000 {
            let mut input = ControllerInput::default();
            for i in 0..n {
                input.q_rad[i] = uniform(&mut rng, -PI, PI);
                input.dq_rad_s[i] = uniform(&mut rng, -2.0, 2.0);
                input.q_des_rad[i] = input.q_rad[i] + uniform(&mut rng, -0.01, 0.01);
                input.dq_des_rad_s[i] = input.dq_rad_s[i] + uniform(&mut rng, -0.1, 0.1);
                input.ddq_des_rad_s2[i] = uniform(&mut rng, -10.0, 10.0);
            }
            let mut out = ControllerOutput::default();
            controller.compute(&input, &mut out);
            let (kp, kd) = (omega_n * omega_n, 2.0 * omega_n);
            let ddq_cmd: Vec<f64> = (0..n)
                .map(|i| {
                    input.ddq_des_rad_s2[i]
                        + kd * (input.dq_des_rad_s[i] - input.dq_rad_s[i])
                        + kp * (input.q_des_rad[i] - input.q_rad[i])
                })
                .collect();
            let (q, dq) = (&input.q_rad[..n], &input.dq_rad_s[..n]);
            let mut nle = vec![0.0; n];
            nonlinear_effects(&model, &mut ws, q, dq, &mut nle);
            let mut g = vec![0.0; n];
            gravity_torques(&model, &mut ws, q, &mut g);
            let m = mass_matrix(&model, &mut ws, q).clone();
            let mut reference = vec![0.0; n];
            let mut scale = 0.0f64;
            for i in 0..n {
                reference[i] = nle[i];
                let mut terms = nle[i].abs() + g[i].abs();
                for j in 0..n {
                    reference[i] += m[(i, j)] * ddq_cmd[j];
                    terms += (m[(i, j)] * ddq_cmd[j]).abs();
                }
                scale = scale.max(terms);
            }
            for i in 0..n {
                let difference = (out.tau_unsaturated_n_m[i] - reference[i]).abs();
                largest = largest.max(difference / scale);
                assert!(
                    difference <= 1e-13 * scale,
                    "{} joint {i}: {} vs {} (scale {scale})",
                    spec.robot,
                    out.tau_unsaturated_n_m[i],
                    reference[i]
                );
            }
        }
    }
    eprintln!("largest difference / torque scale: {largest:.1e}");
}

/// The mass matrix, nonlinear effects C(q, q̇) q̇ + g(q) and gravity of `model` at (q, q̇), by
/// the CRBA and RNEA of the rigid-body library (an independent workspace).
struct Dynamics {
    m: Vec<Vec<f64>>,
    nle: Vec<f64>,
    g: Vec<f64>,
}

fn dynamics(model: &RobotModel, ws: &mut Workspace, q: &[f64], dq: &[f64]) -> Dynamics {
    let n = model.dof();
    let (q, dq) = (&q[..n], &dq[..n]);
    let mut nle = vec![0.0; n];
    nonlinear_effects(model, ws, q, dq, &mut nle);
    let mut g = vec![0.0; n];
    gravity_torques(model, ws, q, &mut g);
    let matrix = mass_matrix(model, ws, q);
    let m = (0..n)
        .map(|i| (0..n).map(|j| matrix[(i, j)]).collect())
        .collect();
    Dynamics { m, nle, g }
}

impl Dynamics {
    /// The arm's largest torque term for the acceleration `ddq`: maxᵢ (Σⱼ |M_ij q̈_j| + |nle_i| +
    /// |g_i|), the scale of the rounding of any of its torques (see the test above).
    fn scale(&self, ddq: &[f64]) -> f64 {
        let mut scale = 0.0f64;
        for i in 0..self.nle.len() {
            let mut terms = self.nle[i].abs() + self.g[i].abs();
            for j in 0..self.nle.len() {
                terms += (self.m[i][j] * ddq[j]).abs();
            }
            scale = scale.max(terms);
        }
        scale
    }
}

/// The models of the random-state tests: the scans' Panda with its payload, a tilted heavy
/// Panda with an offset payload, the Kinova Gen3 and an upside-down UR10 (6 joints).
fn random_state_specs() -> [RobotSpec; 4] {
    [
        RobotSpec {
            payload_mass_kg: 0.7,
            ..RobotSpec::default()
        },
        RobotSpec {
            base_rpy_world_rad: [0.3, -0.2, 0.1],
            payload_mass_kg: 1.2,
            payload_com_m: [0.01, -0.02, 0.05],
            payload_inertia_kg_m2: [2e-3, 3e-3, 1.5e-3, 1e-4, -2e-4, 3e-4],
            mass_multiplier: 1.3,
            ..RobotSpec::default()
        },
        RobotSpec {
            robot: "kinova_gen3".into(),
            ..RobotSpec::default()
        },
        RobotSpec {
            robot: "ur10".into(),
            base_rpy_world_rad: [PI, 0.0, 0.0],
            ..RobotSpec::default()
        },
    ]
}

/// A random reference (q_d, q̇_d, q̈_d) for `n` joints, the measurement on it.
fn random_reference(rng: &mut u64, n: usize) -> ControllerInput {
    let mut input = ControllerInput::default();
    for i in 0..n {
        input.q_des_rad[i] = uniform(rng, -PI, PI);
        input.dq_des_rad_s[i] = uniform(rng, -2.0, 2.0);
        input.ddq_des_rad_s2[i] = uniform(rng, -10.0, 10.0);
    }
    input.q_rad = input.q_des_rad;
    input.dq_rad_s = input.dq_des_rad_s;
    input
}

#[test]
fn on_the_reference_the_feedforward_torque_is_the_full_law() {
    // q = q_d and q̇ = q̇_d: the feedback terms vanish, so the law is inverse dynamics along the
    // reference, which is what tau_feedforward is. To rounding relative to the torque scale
    // (the two are one RNEA pass on the same numbers, so in fact equal), whatever ω_n.
    let mut rng = 0x2545_F491_4F6C_DD1Du64;
    let mut largest = 0.0f64;
    for spec in random_state_specs() {
        let model = model(&spec);
        let n = model.dof();
        let mut ws = model.workspace();
        for (k, omega_n) in [0.0, 20.0, 100.0, 400.0]
            .into_iter()
            .cycle()
            .take(1200)
            .enumerate()
        {
            let mut controller = ComputedTorqueController::new(model.clone(), omega_n).unwrap();
            let input = random_reference(&mut rng, n);
            let mut out = ControllerOutput::default();
            controller.compute(&input, &mut out);
            let at_reference = dynamics(&model, &mut ws, &input.q_des_rad, &input.dq_des_rad_s);
            let scale = at_reference.scale(&input.ddq_des_rad_s2[..n]);
            for i in 0..n {
                let difference = (out.tau_feedforward_n_m[i] - out.tau_unsaturated_n_m[i]).abs();
                largest = largest.max(difference / scale);
                assert!(
                    difference <= 1e-13 * scale,
                    "{} state {k} joint {i}: feed-forward {} vs law {} (scale {scale})",
                    spec.robot,
                    out.tau_feedforward_n_m[i],
                    out.tau_unsaturated_n_m[i]
                );
            }
            assert!(out.tau_feedforward_n_m[n..].iter().all(|&t| t == 0.0));
        }
    }
    eprintln!("on the reference: largest |tau_ff - tau_u| / torque scale {largest:.1e}");
}

#[test]
fn off_the_reference_the_law_exceeds_the_feedforward_torque_by_the_feedback_terms() {
    // τ_u − τ_ff = [M(q) q̈_cmd + nle(q, q̇)] − [M(q_d) q̈_d + nle(q_d, q̇_d)]
    //           = M(q) (K_d ė + K_p e) + (M(q) − M(q_d)) q̈_d + nle(q, q̇) − nle(q_d, q̇_d),
    // checked against the CRBA form at both states. τ_ff itself is the CRBA form at the
    // reference (the model's gravity from its mounting, its payload and mass multiplier) and
    // does not move with q, q̇ or ω_n.
    let mut rng = 0x9E37_79B9_7F4A_7C15u64;
    let mut largest = 0.0f64;
    for spec in random_state_specs() {
        let model = model(&spec);
        let n = model.dof();
        let mut ws = model.workspace();
        let omega_n = 100.0;
        let (kp, kd) = (omega_n * omega_n, 2.0 * omega_n);
        let mut controller = ComputedTorqueController::new(model.clone(), omega_n).unwrap();
        let mut other_gains = ComputedTorqueController::new(model.clone(), 7.0).unwrap();
        let mut saturating_states = 0;
        for k in 0..1000 {
            let mut input = random_reference(&mut rng, n);
            // Small and large errors: the large ones saturate.
            let size = if k % 4 == 0 { 0.3 } else { 0.01 };
            for i in 0..n {
                input.q_rad[i] += uniform(&mut rng, -size, size);
                input.dq_rad_s[i] += uniform(&mut rng, -10.0 * size, 10.0 * size);
            }
            let mut out = ControllerOutput::default();
            controller.compute(&input, &mut out);

            let reference = dynamics(&model, &mut ws, &input.q_des_rad, &input.dq_des_rad_s);
            let measured = dynamics(&model, &mut ws, &input.q_rad, &input.dq_rad_s);
            let ddq_des = &input.ddq_des_rad_s2[..n];
            let ddq_cmd: Vec<f64> = (0..n)
                .map(|i| {
                    ddq_des[i]
                        + kd * (input.dq_des_rad_s[i] - input.dq_rad_s[i])
                        + kp * (input.q_des_rad[i] - input.q_rad[i])
                })
                .collect();
            let scale = reference.scale(ddq_des).max(measured.scale(&ddq_cmd));
            let mut feedforward_share = 0.0f64;
            let mut torque_share = 0.0f64;
            for i in 0..n {
                let mut feedforward = reference.nle[i];
                let mut feedback = measured.nle[i] - reference.nle[i];
                for j in 0..n {
                    feedforward += reference.m[i][j] * ddq_des[j];
                    feedback += measured.m[i][j] * (ddq_cmd[j] - ddq_des[j])
                        + (measured.m[i][j] - reference.m[i][j]) * ddq_des[j];
                }
                let ff_error = (out.tau_feedforward_n_m[i] - feedforward).abs();
                let fb_error =
                    (out.tau_unsaturated_n_m[i] - out.tau_feedforward_n_m[i] - feedback).abs();
                largest = largest.max(ff_error.max(fb_error) / scale);
                assert!(
                    ff_error <= 1e-13 * scale && fb_error <= 1e-13 * scale,
                    "{} state {k} joint {i}: feed-forward {} vs {feedforward}, law minus it {} vs \
                     {feedback} (scale {scale})",
                    spec.robot,
                    out.tau_feedforward_n_m[i],
                    out.tau_unsaturated_n_m[i] - out.tau_feedforward_n_m[i]
                );
                let limit = model.effort_limits_n_m()[i];
                feedforward_share = feedforward_share.max(out.tau_feedforward_n_m[i].abs() / limit);
                torque_share = torque_share.max(out.tau_unsaturated_n_m[i].abs() / limit);
            }
            // The shares against the limits.
            assert_eq!(out.feedforward_share, feedforward_share, "state {k}");
            assert_eq!(out.torque_share, torque_share, "state {k}");
            let any_saturated = out.saturated.iter().any(|&s| s);
            saturating_states += usize::from(any_saturated);
            assert!(out.torque_share <= 1.0 || any_saturated, "state {k}");
            assert!(!any_saturated || out.torque_share >= 1.0, "state {k}");
            // Independent of the measurement and the gains: bit for bit.
            let mut moved = input;
            moved.q_rad = input.q_des_rad;
            moved.dq_rad_s = [0.0; 7];
            let mut other = ControllerOutput::default();
            other_gains.compute(&moved, &mut other);
            assert_eq!(
                other.tau_feedforward_n_m, out.tau_feedforward_n_m,
                "state {k}"
            );
            assert_eq!(other.feedforward_share, out.feedforward_share, "state {k}");
        }
        assert!(
            (100..900).contains(&saturating_states),
            "{}: {saturating_states} of 1000 states saturate; the share checks need both kinds",
            spec.robot
        );
    }
    eprintln!("off the reference: largest deviation / torque scale {largest:.1e}");
}

#[test]
fn a_clamped_joint_reports_more_than_the_reference_requires() {
    // The case behind the outputs: at rest on a reachable reference (feed-forward: gravity at
    // q_d, well within the limits) with a large position error, the law asks beyond the
    // limits; the feed-forward share says the reference itself does not.
    let model = model(&RobotSpec {
        payload_mass_kg: 0.7,
        ..RobotSpec::default()
    });
    let g_des = gravity(&model, &READY_RAD);
    let mut controller = ComputedTorqueController::new(model.clone(), 100.0).unwrap();
    let mut input = at_rest(READY_RAD);
    input.q_rad[0] -= 0.5;
    input.q_rad[3] += 0.3;
    let mut out = ControllerOutput::default();
    controller.compute(&input, &mut out);
    let limits = model.effort_limits_n_m();
    for i in 0..7 {
        assert!(
            (out.tau_feedforward_n_m[i] - g_des[i]).abs() < 1e-12,
            "joint {i}"
        );
    }
    let expected = (0..7)
        .map(|i| g_des[i].abs() / limits[i])
        .fold(0.0, f64::max);
    assert!((out.feedforward_share - expected).abs() < 1e-15);
    assert!(out.saturated[0] && out.saturated[3]);
    assert!(
        out.torque_share > 1.0 && out.feedforward_share < 0.5,
        "{out:?}"
    );

    // Without limits both shares are 0, as |τ| / ∞.
    let unlimited = self::model(&RobotSpec {
        payload_mass_kg: 0.7,
        effort_limits: EffortLimitSet::Unlimited,
        ..RobotSpec::default()
    });
    let mut controller = ComputedTorqueController::new(unlimited, 100.0).unwrap();
    controller.compute(&input, &mut out);
    assert_eq!((out.feedforward_share, out.torque_share), (0.0, 0.0));
    assert!(!out.saturated.iter().any(|&s| s));
    assert_eq!(limit_share(0.0, 0.0), 0.0);
    assert_eq!(limit_share(-3.0, 2.0), 1.5);
}
