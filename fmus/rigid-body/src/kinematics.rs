//! Forward kinematics: every joint (child link) frame, the flange and the tool frame in the
//! base frame, and each joint's motion subspace in base coordinates (used by all dynamics).

use nalgebra::{Matrix3, Vector3};

use crate::model::{JointKind, RobotModel};
use crate::spatial::Motion;
use crate::workspace::Workspace;

/// Forward kinematics at joint positions `q` (rad, m for prismatic; length `model.dof()`,
/// checked by `debug_assert`). Results: [`Workspace::link_pose_in_base`],
/// [`Workspace::flange_pose_in_base`], [`Workspace::tool_pose_in_base`].
pub fn forward_kinematics(model: &RobotModel, ws: &mut Workspace, q: &[f64]) {
    update_kinematics(model, ws, q);
}

/// Rotation about the unit `axis` by the angle with sine `s` and cosine `c` (Rodrigues).
#[inline]
fn axis_angle_rotation(axis: &Vector3<f64>, s: f64, c: f64) -> Matrix3<f64> {
    let k = crate::spatial::skew(axis);
    Matrix3::identity() + k * s + k * k * (1.0 - c)
}

/// Shared first pass of every algorithm: poses and motion subspaces at `q`.
#[inline]
pub(crate) fn update_kinematics(model: &RobotModel, ws: &mut Workspace, q: &[f64]) {
    let n = model.dof();
    debug_assert_eq!(
        q.len(),
        n,
        "q has {} entries, the model has {n} joints",
        q.len()
    );
    debug_assert_eq!(ws.dof, n, "workspace made for another model");
    for (i, joint) in model.joints.iter().enumerate() {
        if joint.kind.is_rotational() {
            let (s, c) = crate::trig::sin_cos(q[i]);
            ws.sin_q[i] = s;
            ws.cos_q[i] = c;
        }
    }
    let mut r_parent = Matrix3::identity();
    let mut p_parent = Vector3::zeros();
    for (i, joint) in model.joints.iter().enumerate() {
        let r_fixed = r_parent * joint.placement_rotation;
        let mut p = r_parent * joint.placement_translation_m + p_parent;
        let axis_in_base;
        let r = match joint.kind {
            JointKind::Revolute | JointKind::Continuous => {
                if joint.axis_is_z {
                    let (s, c) = (ws.sin_q[i], ws.cos_q[i]);
                    let a0 = r_fixed.column(0);
                    let a1 = r_fixed.column(1);
                    let col0 = a0 * c + a1 * s;
                    let col1 = a1 * c - a0 * s;
                    axis_in_base = r_fixed.column(2).into_owned();
                    Matrix3::from_columns(&[col0, col1, axis_in_base])
                } else {
                    axis_in_base = r_fixed * joint.axis;
                    r_fixed * axis_angle_rotation(&joint.axis, ws.sin_q[i], ws.cos_q[i])
                }
            }
            JointKind::Prismatic => {
                axis_in_base = r_fixed * joint.axis;
                p += axis_in_base * q[i];
                r_fixed
            }
        };
        ws.subspace[i] = if joint.kind.is_rotational() {
            Motion::new(p.cross(&axis_in_base), axis_in_base)
        } else {
            Motion::new(axis_in_base, Vector3::zeros())
        };
        ws.rotation[i] = r;
        ws.position_m[i] = p;
        r_parent = r;
        p_parent = p;
    }
    ws.flange_in_last_joint = (model.flange_rotation, model.flange_translation_m);
    ws.tool_in_last_joint = (model.tool_rotation, model.tool_translation_m);
    ws.flange_cache.take();
    ws.tool_cache.take();
    for cell in ws.link_pose_cache.iter_mut() {
        cell.take();
    }
    ws.flange_pose_cache.take();
}
