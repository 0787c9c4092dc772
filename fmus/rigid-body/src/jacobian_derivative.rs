//! J̇(q, q̇) q̇ of the tool frame: the tool acceleration at q̈ = 0, so that the tool
//! acceleration is J q̈ + J̇ q̇ in the same frame convention as [`crate::tool_jacobian`].

use crate::jacobian::JacobianFrame;
use crate::kinematics::update_kinematics;
use crate::model::RobotModel;
use crate::spatial::Motion;
use crate::workspace::Workspace;

/// J̇·q̇ = [linear (m/s²); angular (rad/s²)] of the tool frame.
///
/// `BaseAligned`: d/dt of J_BaseAligned q̇ — the classical acceleration of the tool point and
/// the angular acceleration, base axes (Pinocchio `getFrameClassicalAcceleration`,
/// `LOCAL_WORLD_ALIGNED`, at q̈ = 0). `Local`: d/dt of J_Local q̇, the spatial acceleration in
/// tool axes (Pinocchio `getFrameAcceleration`, `LOCAL`); its linear part lacks the ω × v term.
pub fn jacobian_derivative_times_qd(
    model: &RobotModel,
    ws: &mut Workspace,
    q: &[f64],
    qd: &[f64],
    frame: JacobianFrame,
    out: &mut [f64; 6],
) {
    let n = model.dof();
    debug_assert_eq!(qd.len(), n);
    update_kinematics(model, ws, q);
    let mut v = Motion::ZERO;
    let mut a = Motion::ZERO;
    for i in 0..n {
        let s_qd = ws.subspace[i].scaled(qd[i]);
        v = v.add(&s_qd);
        a = a.add(&v.cross_motion(&s_qd));
    }
    let (r_tool, p) = *ws.tool_frame();
    let point_velocity = v.lin + v.ang.cross(&p);
    let spatial_lin = a.lin + a.ang.cross(&p);
    let (lin, ang) = match frame {
        JacobianFrame::BaseAligned => (spatial_lin + v.ang.cross(&point_velocity), a.ang),
        JacobianFrame::Local => {
            let rt = r_tool.transpose();
            (rt * spatial_lin, rt * a.ang)
        }
    };
    out[..3].copy_from_slice(lin.as_slice());
    out[3..].copy_from_slice(ang.as_slice());
}
