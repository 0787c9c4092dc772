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
    // The frame recursion is a function of (model, q) alone: skip it when both are those of
    // the last pass (bitwise: -0.0 is not 0.0; a NaN matches only its own bit pattern, whose result is the
    // same NaN frames). The flange and
    // tool come from the model's options, which may have changed in place: always re-read.
    let model_address = model as *const RobotModel as usize;
    let same = ws.kinematics_model == Some(model_address)
        && ws
            .kinematics_q_bits
            .iter()
            .zip(q)
            .all(|(b, x)| *b == x.to_bits());
    if !same {
        frame_recursion(model, ws, q);
        ws.kinematics_model = Some(model_address);
        for (b, x) in ws.kinematics_q_bits.iter_mut().zip(q) {
            *b = x.to_bits();
        }
        for cell in ws.link_pose_cache.iter_mut() {
            cell.take();
        }
    }
    ws.flange_in_last_joint = (model.flange_rotation, model.flange_translation_m);
    ws.tool_in_last_joint = (model.tool_rotation, model.tool_translation_m);
    ws.flange_cache.take();
    ws.tool_cache.take();
    ws.flange_pose_cache.take();
}

/// Joint frames and motion subspaces at `q`.
#[inline]
fn frame_recursion(model: &RobotModel, ws: &mut Workspace, q: &[f64]) {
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
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ModelOptions;
    use crate::test_support::{PANDA_READY_RAD, repo_robots_dir};

    fn panda(options: &ModelOptions) -> RobotModel {
        RobotModel::shipped("panda", &repo_robots_dir(), options).unwrap()
    }

    #[test]
    fn a_repeated_pass_reuses_the_frames_only_for_the_same_model_and_q() {
        let model = panda(&ModelOptions::default());
        let mut other_q = PANDA_READY_RAD;
        other_q[3] += 0.3;
        let fresh = |q: &[f64]| {
            let mut ws = model.workspace();
            forward_kinematics(&model, &mut ws, q);
            (*ws.link_pose_in_base(6), ws.tool_pose_in_base())
        };
        let mut ws = model.workspace();
        for q in [
            &PANDA_READY_RAD,
            &PANDA_READY_RAD,
            &other_q,
            &PANDA_READY_RAD,
        ] {
            forward_kinematics(&model, &mut ws, q);
            assert_eq!((*ws.link_pose_in_base(6), ws.tool_pose_in_base()), fresh(q));
        }
        // The same model (address) with its tool offset changed in place, at the same q: the
        // frames are reused, the tool frame follows the new offset.
        let mut model = model.clone();
        let mut ws = model.workspace();
        forward_kinematics(&model, &mut ws, &PANDA_READY_RAD);
        let before = ws.tool_pose_in_base();
        let mut options = ModelOptions::default();
        options.tool_offset_in_flange.translation.vector.z = 0.2;
        model.set_options(&options).unwrap();
        forward_kinematics(&model, &mut ws, &PANDA_READY_RAD);
        let after = ws.tool_pose_in_base();
        assert!((after.translation.vector - before.translation.vector).norm() > 0.19);
        // A NaN state gives NaN frames, and the next finite q its own frames again.
        let model = panda(&ModelOptions::default());
        let mut nan_q = PANDA_READY_RAD;
        nan_q[0] = f64::NAN;
        forward_kinematics(&model, &mut ws, &nan_q);
        forward_kinematics(&model, &mut ws, &nan_q);
        assert!(ws.tool_position_in_base_m().x.is_nan());
        forward_kinematics(&model, &mut ws, &PANDA_READY_RAD);
        assert_eq!(ws.tool_pose_in_base(), fresh(&PANDA_READY_RAD).1);
    }
}
