//! Geometric Jacobian of the tool frame.

use nalgebra::DMatrix;

use crate::kinematics::update_kinematics;
use crate::model::RobotModel;
use crate::workspace::Workspace;

/// Axes in which a tool Jacobian (or J̇q̇) is expressed. Both take the velocity of the tool
/// frame's origin, rows [linear (m/s); angular (rad/s)] per unit q̇.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JacobianFrame {
    /// Origin at the tool point, axes of the base frame (Pinocchio `LOCAL_WORLD_ALIGNED`).
    BaseAligned,
    /// Origin at the tool point, axes of the tool frame (Pinocchio `LOCAL`).
    Local,
}

/// Geometric Jacobian of the tool frame (flange ∗ tool offset; the flange when the offset is
/// identity): 6 × dof, rows [linear (m/s); angular (rad/s)], so [v; ω] = J q̇. Runs forward
/// kinematics itself; the result is also kept in [`Workspace::jacobian`].
pub fn tool_jacobian<'w>(
    model: &RobotModel,
    ws: &'w mut Workspace,
    q: &[f64],
    frame: JacobianFrame,
) -> &'w DMatrix<f64> {
    update_kinematics(model, ws, q);
    let (r_tool, p_tool) = *ws.tool_frame();
    let r_tool_t = r_tool.transpose();
    for i in 0..model.dof() {
        let s = &ws.subspace[i];
        // Velocity of the tool point: v_origin + ω × p_tool.
        let mut lin = s.lin + s.ang.cross(&p_tool);
        let mut ang = s.ang;
        if frame == JacobianFrame::Local {
            lin = r_tool_t * lin;
            ang = r_tool_t * ang;
        }
        let mut col = ws.jacobian.column_mut(i);
        col[0] = lin.x;
        col[1] = lin.y;
        col[2] = lin.z;
        col[3] = ang.x;
        col[4] = ang.y;
        col[5] = ang.z;
    }
    &ws.jacobian
}

/// Geometric Jacobian of the tool frame with world axes (origin at the tool point): the
/// [`JacobianFrame::BaseAligned`] Jacobian with both row blocks rotated by R_world_base. (The
/// base is fixed in the world, so J̇q̇ in world axes is R_world_base times each half of the
/// `BaseAligned` [`crate::jacobian_derivative_times_qd`].)
pub fn tool_jacobian_world_aligned<'w>(
    model: &RobotModel,
    ws: &'w mut Workspace,
    q: &[f64],
) -> &'w DMatrix<f64> {
    tool_jacobian(model, ws, q, JacobianFrame::BaseAligned);
    let r = model
        .options
        .base_pose_in_world
        .rotation
        .to_rotation_matrix()
        .into_inner();
    for i in 0..model.dof() {
        let mut col = ws.jacobian.column_mut(i);
        let lin = r * nalgebra::Vector3::new(col[0], col[1], col[2]);
        let ang = r * nalgebra::Vector3::new(col[3], col[4], col[5]);
        col.fixed_rows_mut::<3>(0).copy_from(&lin);
        col.fixed_rows_mut::<3>(3).copy_from(&ang);
    }
    &ws.jacobian
}
