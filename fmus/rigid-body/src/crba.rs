//! Composite-rigid-body algorithm: the joint-space mass matrix M(q).

use nalgebra::DMatrix;

use crate::kinematics::update_kinematics;
use crate::model::RobotModel;
use crate::spatial::RigidInertia;
use crate::workspace::Workspace;

/// Mass matrix M(q) (kg m², kg for prismatic rows), full and symmetric, dof × dof; also kept
/// in [`Workspace::mass_matrix`]. Payload and mass multiplier included.
pub fn mass_matrix<'w>(model: &RobotModel, ws: &'w mut Workspace, q: &[f64]) -> &'w DMatrix<f64> {
    update_kinematics(model, ws, q);
    composite_inertias(model, ws);
    let n = model.dof();
    for i in 0..n {
        // Force the composite body beyond joint i needs for unit q̈_i; its power on joint j ≤ i
        // is M[j, i].
        let f = ws.composite_inertia[i].apply(&ws.subspace[i]);
        for j in 0..=i {
            let m = ws.subspace[j].dot(&f);
            ws.mass_matrix[(j, i)] = m;
            ws.mass_matrix[(i, j)] = m;
        }
    }
    &ws.mass_matrix
}

/// Body and composite (this body and all outer bodies) inertias in base coordinates.
pub(crate) fn composite_inertias(model: &RobotModel, ws: &mut Workspace) {
    let n = model.dof();
    let mut composite = RigidInertia::ZERO;
    for i in (0..n).rev() {
        let b = &model.bodies[i];
        let body = RigidInertia::from_body(
            b.mass_kg,
            &b.com_m,
            &b.inertia_about_com_kg_m2,
            &ws.rotation[i],
            &ws.position_m[i],
        );
        ws.body_inertia[i] = body;
        composite.add_assign(&body);
        ws.composite_inertia[i] = composite;
    }
}
