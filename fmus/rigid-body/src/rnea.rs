//! Recursive Newton-Euler inverse dynamics, and its special cases gravity g(q) and nonlinear
//! effects C(q, q̇) q̇ + g(q). Base coordinates throughout: gravity enters as a base
//! acceleration −g (Featherstone's trick), forces of outer bodies add without transforms.

use nalgebra::Vector3;

use crate::kinematics::update_kinematics;
use crate::model::RobotModel;
use crate::spatial::{Force, Motion, RigidInertia};
use crate::workspace::Workspace;

/// Inverse dynamics τ = M(q) q̈ + C(q, q̇) q̇ + g(q), N m (N for prismatic joints), with the
/// model's gravity in the base frame, payload and mass multiplier. All slices have length
/// `model.dof()` (checked by `debug_assert`).
pub fn rnea(
    model: &RobotModel,
    ws: &mut Workspace,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
    tau_out: &mut [f64],
) {
    rnea_general(model, ws, q, qd, Some(qdd), true, tau_out);
}

/// Nonlinear effects C(q, q̇) q̇ + g(q), N m: [`rnea`] with q̈ = 0.
pub fn nonlinear_effects(
    model: &RobotModel,
    ws: &mut Workspace,
    q: &[f64],
    qd: &[f64],
    out: &mut [f64],
) {
    rnea_general(model, ws, q, qd, None, true, out);
}

/// Core RNEA; `qdd = None` means zero acceleration, `with_gravity = false` drops g(q).
pub(crate) fn rnea_general(
    model: &RobotModel,
    ws: &mut Workspace,
    q: &[f64],
    qd: &[f64],
    qdd: Option<&[f64]>,
    with_gravity: bool,
    tau_out: &mut [f64],
) {
    let n = model.dof();
    debug_assert_eq!(qd.len(), n);
    debug_assert_eq!(tau_out.len(), n);
    debug_assert!(qdd.is_none_or(|a| a.len() == n));
    update_kinematics(model, ws, q);
    let g = if with_gravity {
        model.gravity_in_base_m_s2
    } else {
        Vector3::zeros()
    };
    let mut v_parent = Motion::ZERO;
    let mut a_parent = Motion::new(-g, Vector3::zeros());
    for i in 0..n {
        let b = &model.bodies[i];
        let inertia = RigidInertia::from_body(
            b.mass_kg,
            &b.com_m,
            &b.inertia_about_com_kg_m2,
            &ws.rotation[i],
            &ws.position_m[i],
        );
        let s = ws.subspace[i];
        let s_qd = s.scaled(qd[i]);
        let v = v_parent.add(&s_qd);
        let mut a = a_parent.add(&v.cross_motion(&s_qd));
        if let Some(qdd) = qdd {
            a = a.add(&s.scaled(qdd[i]));
        }
        let momentum = inertia.apply(&v);
        ws.force[i] = inertia.apply(&a).add(&v.cross_force(&momentum));
        v_parent = v;
        a_parent = a;
    }
    let mut f = Force::ZERO;
    for i in (0..n).rev() {
        f = f.add(&ws.force[i]);
        tau_out[i] = ws.subspace[i].dot(&f);
    }
}

/// Gravity torques g(q), N m: the torques that hold the robot still at `q` under the model's
/// base-frame gravity (payload and mass multiplier included). Uses only composite masses and
/// first moments, so it costs little more than forward kinematics.
pub fn gravity_torques(model: &RobotModel, ws: &mut Workspace, q: &[f64], tau_out: &mut [f64]) {
    let n = model.dof();
    debug_assert_eq!(tau_out.len(), n);
    update_kinematics(model, ws, q);
    let g = model.gravity_in_base_m_s2;
    let mut mass = 0.0;
    let mut first_moment = Vector3::zeros();
    for i in (0..n).rev() {
        let b = &model.bodies[i];
        mass += b.mass_kg;
        first_moment += (ws.rotation[i] * b.com_m + ws.position_m[i]) * b.mass_kg;
        // Wrench that outer bodies need from joint i to hold them against gravity.
        let holding = Force {
            lin: -g * mass,
            ang: -first_moment.cross(&g),
        };
        tau_out[i] = ws.subspace[i].dot(&holding);
    }
}
