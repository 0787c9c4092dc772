//! Physical properties every correct rigid-body implementation has, on the shipped robots with
//! payload and mass multiplier: M symmetric positive definite, ABA inverts RNEA, Ṁ − 2C skew,
//! energy conservation of free motion, gravity and J̇q̇ consistent with their definitions.

mod common;

use common::{ROBOTS, Rng, shipped};
use rigid_body::nalgebra::{DMatrix, DVector, Isometry3, Matrix3, UnitQuaternion, Vector3};
use rigid_body::{
    JacobianFrame, ModelOptions, Payload, RobotModel, aba, coriolis_matrix, gravity_torques,
    jacobian_derivative_times_qd, mass_matrix, nonlinear_effects, rnea, tool_jacobian,
};

fn loaded_options() -> ModelOptions {
    ModelOptions {
        base_pose_in_world: Isometry3::from_parts(
            Vector3::new(0.2, -0.1, 0.8).into(),
            UnitQuaternion::from_euler_angles(0.3, -0.4, 1.0),
        ),
        payload: Some(Payload {
            mass_kg: 0.7,
            com_in_flange_m: Vector3::new(0.01, 0.0, 0.06),
            inertia_about_com_in_flange_kg_m2: Matrix3::from_diagonal(&Vector3::new(
                1e-3, 2e-3, 1.5e-3,
            )),
        }),
        mass_multiplier: 1.3,
        tool_offset_in_flange: Isometry3::translation(0.0, 0.0, 0.1),
        ..ModelOptions::default()
    }
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |m, x| m.max(x.abs()))
}

#[test]
fn mass_matrix_is_symmetric_positive_definite() {
    for robot in ROBOTS {
        let model = shipped(robot, &loaded_options());
        let mut ws = model.workspace();
        let mut rng = Rng::new(1);
        for _ in 0..200 {
            let q = rng.q(&model);
            let m = mass_matrix(&model, &mut ws, &q).clone();
            assert_eq!(m, m.transpose(), "{robot}: M not symmetric");
            let eig = m.symmetric_eigenvalues();
            assert!(
                eig.min() > 0.0,
                "{robot}: M not positive definite, eigenvalues {eig}"
            );
            assert!(m.cholesky().is_some());
        }
    }
}

#[test]
fn aba_inverts_rnea() {
    for robot in ROBOTS {
        let model = shipped(robot, &loaded_options());
        let mut ws = model.workspace();
        let n = model.dof();
        let mut rng = Rng::new(2);
        let (mut tau, mut qdd_back) = (vec![0.0; n], vec![0.0; n]);
        for _ in 0..500 {
            let (q, qd, qdd) = (rng.q(&model), rng.vec(n, 2.0), rng.vec(n, 10.0));
            rnea(&model, &mut ws, &q, &qd, &qdd, &mut tau);
            aba(&model, &mut ws, &q, &qd, &tau, &mut qdd_back);
            let err: Vec<f64> = qdd.iter().zip(&qdd_back).map(|(a, b)| a - b).collect();
            assert!(
                max_abs(&err) <= 1e-9 * max_abs(&qdd),
                "{robot}: ABA(RNEA(qdd)) - qdd = {err:?}"
            );
        }
    }
}

#[test]
fn rnea_splits_into_mass_matrix_and_nonlinear_effects() {
    for robot in ROBOTS {
        let model = shipped(robot, &loaded_options());
        let mut ws = model.workspace();
        let n = model.dof();
        let mut rng = Rng::new(3);
        let (mut tau, mut nle, mut g, mut g0) =
            (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        for _ in 0..200 {
            let (q, qd, qdd) = (rng.q(&model), rng.vec(n, 2.0), rng.vec(n, 10.0));
            rnea(&model, &mut ws, &q, &qd, &qdd, &mut tau);
            nonlinear_effects(&model, &mut ws, &q, &qd, &mut nle);
            let m = mass_matrix(&model, &mut ws, &q).clone();
            let c = coriolis_matrix(&model, &mut ws, &q, &qd).clone();
            gravity_torques(&model, &mut ws, &q, &mut g);
            rnea(&model, &mut ws, &q, &vec![0.0; n], &vec![0.0; n], &mut g0);
            let predicted =
                &m * DVector::from_column_slice(&qdd) + DVector::from_column_slice(&nle);
            let scale = max_abs(&tau);
            for i in 0..n {
                assert!(
                    (predicted[i] - tau[i]).abs() <= 1e-10 * scale,
                    "{robot}: M qdd + nle != rnea"
                );
                assert!(
                    (g[i] - g0[i]).abs() <= 1e-10 * max_abs(&g0),
                    "{robot}: g != rnea(q,0,0)"
                );
            }
            let c_qd = &c * DVector::from_column_slice(&qd);
            for i in 0..n {
                assert!(
                    (c_qd[i] + g[i] - nle[i]).abs() <= 1e-10 * max_abs(&nle),
                    "{robot}: C qd + g != nle"
                );
            }
        }
    }
}

#[test]
fn mdot_minus_two_c_is_skew_symmetric() {
    for robot in ROBOTS {
        let model = shipped(robot, &loaded_options());
        let mut ws = model.workspace();
        let n = model.dof();
        let mut rng = Rng::new(4);
        let h = 1e-6;
        for _ in 0..100 {
            let (q, qd) = (rng.q(&model), rng.vec(n, 2.0));
            let shifted =
                |s: f64| -> Vec<f64> { q.iter().zip(&qd).map(|(a, b)| a + s * b).collect() };
            let m_plus = mass_matrix(&model, &mut ws, &shifted(h)).clone();
            let m_minus = mass_matrix(&model, &mut ws, &shifted(-h)).clone();
            // Ṁ = dM/dq · q̇ by central differences along q̇ (error ~ 1e-9 relative here).
            let m_dot = (m_plus - m_minus) / (2.0 * h);
            let c = coriolis_matrix(&model, &mut ws, &q, &qd).clone();
            let n_mat: DMatrix<f64> = &m_dot - &c * 2.0;
            let sym = &n_mat + n_mat.transpose();
            let scale = m_dot.abs().max().max(c.abs().max());
            assert!(
                sym.abs().max() <= 1e-7 * scale,
                "{robot}: (Ṁ − 2C) + (Ṁ − 2C)ᵀ = {:.3e} (scale {scale:.3e})",
                sym.abs().max()
            );
            // Ṁ = C + Cᵀ is the same statement; it also pins C down beyond C q̇.
            assert!((&m_dot - (&c + c.transpose())).abs().max() <= 1e-7 * scale);
        }
    }
}

/// Kinetic energy ½ q̇ᵀ M q̇, J.
fn kinetic_energy(
    model: &RobotModel,
    ws: &mut rigid_body::Workspace,
    q: &[f64],
    qd: &[f64],
) -> f64 {
    let m = mass_matrix(model, ws, q);
    let v = DVector::from_column_slice(qd);
    0.5 * v.dot(&(m * &v))
}

#[test]
fn free_motion_without_gravity_conserves_energy() {
    let options = ModelOptions {
        gravity_in_world_m_s2: Vector3::zeros(),
        ..loaded_options()
    };
    for robot in ROBOTS {
        let model = shipped(robot, &options);
        let mut ws = model.workspace();
        let n = model.dof();
        let mut rng = Rng::new(5);
        let mut q = rng.q(&model);
        let mut qd = rng.vec(n, 1.5);
        let tau = vec![0.0; n];
        let e0 = kinetic_energy(&model, &mut ws, &q, &qd);
        let dt = 1e-3;
        let mut acc = vec![0.0; n];
        let mut deriv = |q: &[f64], qd: &[f64], ws: &mut rigid_body::Workspace| -> Vec<f64> {
            aba(&model, ws, q, qd, &tau, &mut acc);
            acc.clone()
        };
        for _ in 0..1000 {
            let axpy = |x: &[f64], k: f64, d: &[f64]| -> Vec<f64> {
                x.iter().zip(d).map(|(a, b)| a + k * b).collect()
            };
            let k1v = deriv(&q, &qd, &mut ws);
            let k1q = qd.clone();
            let q2 = axpy(&q, dt / 2.0, &k1q);
            let v2 = axpy(&qd, dt / 2.0, &k1v);
            let k2v = deriv(&q2, &v2, &mut ws);
            let q3 = axpy(&q, dt / 2.0, &v2);
            let v3 = axpy(&qd, dt / 2.0, &k2v);
            let k3v = deriv(&q3, &v3, &mut ws);
            let q4 = axpy(&q, dt, &v3);
            let v4 = axpy(&qd, dt, &k3v);
            let k4v = deriv(&q4, &v4, &mut ws);
            for i in 0..n {
                q[i] += dt / 6.0 * (k1q[i] + 2.0 * v2[i] + 2.0 * v3[i] + v4[i]);
                qd[i] += dt / 6.0 * (k1v[i] + 2.0 * k2v[i] + 2.0 * k3v[i] + k4v[i]);
            }
        }
        let e1 = kinetic_energy(&model, &mut ws, &q, &qd);
        let drift = ((e1 - e0) / e0).abs();
        println!("{robot}: energy {e0:.6} J -> {e1:.6} J over 1 s, relative drift {drift:.2e}");
        assert!(drift < 1e-8, "{robot}: relative energy drift {drift:.3e}");
    }
}

#[test]
fn gravity_follows_the_base_mounting() {
    let upside_down = ModelOptions {
        base_pose_in_world: Isometry3::rotation(Vector3::new(std::f64::consts::PI, 0.0, 0.0)),
        ..ModelOptions::default()
    };
    let doubled = ModelOptions {
        mass_multiplier: 2.0,
        ..ModelOptions::default()
    };
    for robot in ROBOTS {
        let upright = shipped(robot, &ModelOptions::default());
        let flipped = shipped(robot, &upside_down);
        let heavy = shipped(robot, &doubled);
        assert!((flipped.gravity_in_base_m_s2() - Vector3::new(0.0, 0.0, 9.81)).norm() < 1e-12);
        let mut ws = upright.workspace();
        let n = upright.dof();
        let mut rng = Rng::new(6);
        let (mut a, mut b, mut c) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        for _ in 0..50 {
            let q = rng.q(&upright);
            gravity_torques(&upright, &mut ws, &q, &mut a);
            gravity_torques(&flipped, &mut ws, &q, &mut b);
            gravity_torques(&heavy, &mut ws, &q, &mut c);
            for i in 0..n {
                assert!(
                    (a[i] + b[i]).abs() < 1e-12 * (1.0 + a[i].abs()),
                    "{robot}: upside down"
                );
                assert!(
                    (2.0 * a[i] - c[i]).abs() < 1e-12 * (1.0 + a[i].abs()),
                    "{robot}: multiplier"
                );
            }
        }
    }
}

#[test]
fn jacobian_derivative_matches_finite_differences() {
    for robot in ROBOTS {
        let model = shipped(robot, &loaded_options());
        let mut ws = model.workspace();
        let n = model.dof();
        let mut rng = Rng::new(7);
        let h = 1e-6;
        for frame in [JacobianFrame::BaseAligned, JacobianFrame::Local] {
            for _ in 0..50 {
                let (q, qd) = (rng.q(&model), rng.vec(n, 2.0));
                let shifted =
                    |s: f64| -> Vec<f64> { q.iter().zip(&qd).map(|(a, b)| a + s * b).collect() };
                let jp = tool_jacobian(&model, &mut ws, &shifted(h), frame).clone();
                let jm = tool_jacobian(&model, &mut ws, &shifted(-h), frame).clone();
                let fd = (jp - jm) / (2.0 * h) * DVector::from_column_slice(&qd);
                let mut out = [0.0; 6];
                jacobian_derivative_times_qd(&model, &mut ws, &q, &qd, frame, &mut out);
                for k in 0..6 {
                    assert!(
                        (fd[k] - out[k]).abs() < 1e-6 * (1.0 + fd.abs().max()),
                        "{robot} {frame:?}: {fd} vs {out:?}"
                    );
                }
            }
        }
    }
}

#[test]
fn world_aligned_jacobian_is_the_derivative_of_the_world_tool_position() {
    for robot in ROBOTS {
        let model = shipped(robot, &loaded_options());
        let mut ws = model.workspace();
        let n = model.dof();
        let mut rng = Rng::new(8);
        let h = 1e-6;
        for _ in 0..20 {
            let q = rng.q(&model);
            let j = rigid_body::tool_jacobian_world_aligned(&model, &mut ws, &q).clone();
            for k in 0..n {
                let mut qp = q.clone();
                let mut qm = q.clone();
                qp[k] += h;
                qm[k] -= h;
                rigid_body::forward_kinematics(&model, &mut ws, &qp);
                let tp = ws.tool_pose_in_world(&model);
                rigid_body::forward_kinematics(&model, &mut ws, &qm);
                let tm = ws.tool_pose_in_world(&model);
                let v = (tp.translation.vector - tm.translation.vector) / (2.0 * h);
                let w = (tp.rotation * tm.rotation.inverse()).scaled_axis() / (2.0 * h);
                for r in 0..3 {
                    assert!(
                        (j[(r, k)] - v[r]).abs() < 1e-7,
                        "{robot}: linear column {k}"
                    );
                    assert!(
                        (j[(r + 3, k)] - w[r]).abs() < 1e-7,
                        "{robot}: angular column {k}"
                    );
                }
            }
        }
    }
}
