//! The algorithms never allocate once the workspace exists (per-step hot paths of the FMUs).
//! A counting global allocator sees every heap allocation of this test's thread.

mod common;

use rigid_body::test_support::{CountingAllocator, allocations_during};
use rigid_body::{
    JacobianFrame, ModelOptions, aba, coriolis_matrix, forward_kinematics, gravity_torques,
    jacobian_derivative_times_qd, manipulability, manipulability_sqrt, mass_matrix,
    nonlinear_effects, rnea, tool_jacobian,
};

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

#[test]
fn algorithms_do_not_allocate() {
    for robot in common::ROBOTS {
        let model = common::shipped(robot, &ModelOptions::default());
        let mut ws = model.workspace();
        let n = model.dof();
        let mut rng = common::Rng::new(9);
        let (q, qd, qdd) = (rng.q(&model), rng.vec(n, 1.0), rng.vec(n, 1.0));
        let (mut out, mut out2) = (vec![0.0; n], [0.0; 6]);
        let allocations = allocations_during(|| {
            forward_kinematics(&model, &mut ws, &q);
            let _ = ws.link_pose_in_base(n - 1);
            let _ = ws.flange_pose_in_base();
            let _ = ws.tool_pose_in_world(&model);
            let j = tool_jacobian(&model, &mut ws, &q, JacobianFrame::Local);
            let _ = manipulability(j) + manipulability_sqrt(j);
            jacobian_derivative_times_qd(
                &model,
                &mut ws,
                &q,
                &qd,
                JacobianFrame::BaseAligned,
                &mut out2,
            );
            rnea(&model, &mut ws, &q, &qd, &qdd, &mut out);
            gravity_torques(&model, &mut ws, &q, &mut out);
            nonlinear_effects(&model, &mut ws, &q, &qd, &mut out);
            let _ = mass_matrix(&model, &mut ws, &q);
            let _ = coriolis_matrix(&model, &mut ws, &q, &qd);
            aba(&model, &mut ws, &q, &qd, &qdd, &mut out);
        });
        assert_eq!(allocations, 0, "{robot}: {allocations} heap allocations");
    }
}
