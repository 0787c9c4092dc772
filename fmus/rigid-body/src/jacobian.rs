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
