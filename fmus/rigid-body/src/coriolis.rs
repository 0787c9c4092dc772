//! Coriolis matrix C(q, q̇) with Ṁ − 2C skew-symmetric (the factorisation of Echeandia &
//! Wensing 2021, which Pinocchio's `computeCoriolisMatrix` also uses).
//!
//! M = Σ_k J_kᵀ I_k J_k over bodies k (J_k: body k's Jacobian in base coordinates), and
//! C = Σ_k J_kᵀ (I_k J̇_k + B_k J_k) with B_k = ½ (v_k×* I_k − I_k v_k× + (I_k v_k)×̄*).
//! Then Ṁ − 2C = Σ_k [J̇_kᵀ I_k J_k − J_kᵀ I_k J̇_k − J_kᵀ (I_k v_k)×̄* J_k], skew-symmetric.

use nalgebra::{DMatrix, Matrix6};

use crate::kinematics::update_kinematics;
use crate::model::RobotModel;
use crate::spatial::{
    Force, Motion, RigidInertia, force_cross_bar_matrix, force_cross_matrix, motion_cross_matrix,
};
use crate::workspace::Workspace;

/// Coriolis/centrifugal matrix C(q, q̇), N m s (so C q̇ in N m), dof × dof; C q̇ + g(q) equals
/// [`crate::nonlinear_effects`]. Also kept in [`Workspace::coriolis_matrix`].
pub fn coriolis_matrix<'w>(
    model: &RobotModel,
    ws: &'w mut Workspace,
    q: &[f64],
    qd: &[f64],
) -> &'w DMatrix<f64> {
    let n = model.dof();
    debug_assert_eq!(qd.len(), n);
    update_kinematics(model, ws, q);
    let mut v = Motion::ZERO;
    for i in 0..n {
        let s = ws.subspace[i];
        v = v.add(&s.scaled(qd[i]));
        ws.velocity[i] = v;
        // S_i moves with body i: Ṡ_i = v_i × S_i.
        ws.subspace_derivative[i] = v.cross_motion(&s);
    }
    let mut composite_i = Matrix6::zeros();
    let mut composite_b = Matrix6::zeros();
    for i in (0..n).rev() {
        let b = &model.bodies[i];
        let inertia = RigidInertia::from_body(
            b.mass_kg,
            &b.com_m,
            &b.inertia_about_com_kg_m2,
            &ws.rotation[i],
            &ws.position_m[i],
        );
        let dense = inertia.to_matrix6();
        let v = ws.velocity[i];
        let momentum: Force = inertia.apply(&v);
        let b_k = (force_cross_matrix(&v) * dense - dense * motion_cross_matrix(&v)
            + force_cross_bar_matrix(&momentum))
            * 0.5;
        composite_i += dense;
        composite_b += b_k;
        ws.coriolis_composite_inertia[i] = composite_i;
        ws.coriolis_composite_b[i] = composite_b;
    }
    for j in 0..n {
        let sj = ws.subspace[j].to_vector6();
        let sdj = ws.subspace_derivative[j].to_vector6();
        for i in 0..n {
            let k = i.max(j);
            let col = ws.coriolis_composite_inertia[k] * sdj + ws.coriolis_composite_b[k] * sj;
            ws.coriolis_matrix[(i, j)] = ws.subspace[i].to_vector6().dot(&col);
        }
    }
    &ws.coriolis_matrix
}
