//! Articulated-body algorithm: forward dynamics q̈ = M(q)⁻¹ (τ − C(q, q̇) q̇ − g(q)) in O(n),
//! in base coordinates (Featherstone 2008, ch. 7).

use nalgebra::Vector3;

use crate::kinematics::update_kinematics;
use crate::model::RobotModel;
use crate::spatial::{Motion, RigidInertia};
use crate::workspace::Workspace;

/// Forward dynamics: joint accelerations (rad/s², m/s² for prismatic) for torques `tau` (N m)
/// at state (q, q̇), with the model's gravity, payload and mass multiplier. Slices have
/// length `model.dof()` (checked by `debug_assert`).
pub fn aba(
    model: &RobotModel,
    ws: &mut Workspace,
    q: &[f64],
    qd: &[f64],
    tau: &[f64],
    qdd_out: &mut [f64],
) {
    let n = model.dof();
    debug_assert_eq!(qd.len(), n);
    debug_assert_eq!(tau.len(), n);
    debug_assert_eq!(qdd_out.len(), n);
    update_kinematics(model, ws, q);
    // Pass 1: velocities, velocity-product accelerations, rigid inertias and bias forces.
    let mut v_parent = Motion::ZERO;
    for i in 0..n {
        let b = &model.bodies[i];
        let inertia = RigidInertia::from_body(
            b.mass_kg,
            &b.com_m,
            &b.inertia_about_com_kg_m2,
            &ws.rotation[i],
            &ws.position_m[i],
        );
        let s_qd = ws.subspace[i].scaled(qd[i]);
        let v = v_parent.add(&s_qd);
        ws.bias_acceleration[i] = v.cross_motion(&s_qd);
        ws.articulated_inertia[i] = inertia.to_symmetric();
        ws.articulated_bias_force[i] = v.cross_force(&inertia.apply(&v));
        v_parent = v;
    }
    // Pass 2: articulated inertias and bias forces, from the tip inwards.
    for i in (0..n).rev() {
        let s = ws.subspace[i];
        let u = ws.articulated_inertia[i].apply(&s);
        let inv_d = 1.0 / s.dot(&u);
        let small_u = tau[i] - s.dot(&ws.articulated_bias_force[i]);
        ws.aba_u[i] = u;
        ws.aba_inv_d[i] = inv_d;
        ws.aba_small_u[i] = small_u;
        if i > 0 {
            let mut ia = ws.articulated_inertia[i];
            ia.sub_rank_one(&u, inv_d);
            let c = ws.bias_acceleration[i];
            let pa = ws.articulated_bias_force[i]
                .add(&ia.apply(&c))
                .add(&u.scaled(small_u * inv_d));
            ws.articulated_inertia[i - 1].add_assign(&ia);
            ws.articulated_bias_force[i - 1] = ws.articulated_bias_force[i - 1].add(&pa);
        }
    }
    // Pass 3: accelerations, from the base outwards; gravity as base acceleration −g.
    let mut a_parent = Motion::new(-model.gravity_in_base_m_s2, Vector3::zeros());
    for i in 0..n {
        let a = a_parent.add(&ws.bias_acceleration[i]);
        let qdd = (ws.aba_small_u[i] - a.dot(&ws.aba_u[i])) * ws.aba_inv_d[i];
        qdd_out[i] = qdd;
        a_parent = a.add(&ws.subspace[i].scaled(qdd));
    }
}
