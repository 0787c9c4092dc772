//! A user's URDF `<collision>` elements as capsules attached to the robot's frames: every link
//! of the chain (and every link fixed to one) that carries collision geometry. Each primitive
//! becomes the capsule that holds it, so a clearance is never overstated: a sphere and a capsule
//! exactly, a cylinder as the capsule on its axis with its radius, a box as the capsule along its
//! longest edge with half its cross-section's diagonal as radius, a mesh (STL or OBJ) as the
//! capsule holding the box of its vertices (module mesh_bounds).

use crate::mesh_bounds::{mesh_bounds, mesh_path};
use rigid_body::nalgebra::{Isometry3, Vector3};
use rigid_body::{RobotModel, pose_from_xyz_rpy};
use std::path::Path;

/// Most collision volumes one robot may have: each is checked against every volume of the other
/// robot and every obstacle at each step.
pub const MAX_COLLISION_VOLUMES: usize = 64;

/// The robot frame a volume moves with.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Frame {
    /// The base frame (the chain's base link).
    Base,
    /// The frame of moving joint i of the chain (its child link's frame), 0-based.
    Joint(usize),
}

/// One collision capsule: its segment's end points in `frame` (m) and its radius (m).
#[derive(Debug, Clone, PartialEq)]
pub struct CollisionCapsule {
    /// "<link>" or "<link>#<k>" when the link has several collision elements.
    pub name: String,
    pub frame: Frame,
    pub a_in_frame_m: Vector3<f64>,
    pub b_in_frame_m: Vector3<f64>,
    pub radius_m: f64,
}

/// The collision capsules of the chain of `model` in the URDF text (`source` names it in errors;
/// `base_dir`, the URDF file's folder, resolves relative mesh paths). An empty list when no link
/// of the chain has collision elements.
pub fn collision_capsules(
    urdf_xml: &str,
    source: &str,
    base_dir: Option<&Path>,
    model: &RobotModel,
) -> Result<Vec<CollisionCapsule>, String> {
    let robot = urdf_rs::read_from_string(urdf_xml).map_err(|e| format!("{source}: {e}"))?;
    let chain_joints = model.joint_names();
    // Every link that moves with a frame of the chain, and its pose in that frame: from the base
    // link along fixed joints and the chain's own moving joints. Each pass attaches at least one
    // more link, so at most one pass per joint.
    let mut attached: Vec<(String, Frame, Isometry3<f64>)> = vec![(
        model.chain().base_link.clone(),
        Frame::Base,
        Isometry3::identity(),
    )];
    for _ in 0..robot.joints.len() {
        let mut grew = false;
        for joint in &robot.joints {
            if attached.iter().any(|(l, _, _)| *l == joint.child.link) {
                continue;
            }
            let Some((_, frame, parent_in_frame)) = attached
                .iter()
                .find(|(l, _, _)| *l == joint.parent.link)
                .cloned()
            else {
                continue;
            };
            let placement = pose_from_xyz_rpy(&joint.origin.xyz.0, &joint.origin.rpy.0);
            let child = if joint.joint_type == urdf_rs::JointType::Fixed {
                Some((frame, parent_in_frame * placement))
            } else {
                chain_joints
                    .iter()
                    .position(|n| *n == joint.name)
                    .map(|k| (Frame::Joint(k), Isometry3::identity()))
            };
            if let Some((frame, pose)) = child {
                attached.push((joint.child.link.clone(), frame, pose));
                grew = true;
            }
        }
        if !grew {
            break;
        }
    }
    let mut out = Vec::new();
    for (link_name, frame, link_in_frame) in &attached {
        let Some(link) = robot.links.iter().find(|l| l.name == *link_name) else {
            continue;
        };
        for (k, c) in link.collision.iter().enumerate() {
            if out.len() == MAX_COLLISION_VOLUMES {
                return Err(format!(
                    "{source}: more than MAX_COLLISION_VOLUMES = {MAX_COLLISION_VOLUMES} \
                     collision elements in the chain"
                ));
            }
            let what = format!("{source}: link '{link_name}' collision {}", k + 1);
            let pose = link_in_frame * pose_from_xyz_rpy(&c.origin.xyz.0, &c.origin.rpy.0);
            let (center, half_axis, radius) = bounding_capsule(&c.geometry, base_dir, &what)?;
            out.push(CollisionCapsule {
                name: if link.collision.len() > 1 {
                    format!("{link_name}#{}", k + 1)
                } else {
                    link_name.clone()
                },
                frame: *frame,
                a_in_frame_m: pose.transform_point(&(center - half_axis).into()).coords,
                b_in_frame_m: pose.transform_point(&(center + half_axis).into()).coords,
                radius_m: radius,
            });
        }
    }
    Ok(out)
}

/// The capsule holding a primitive, in the primitive's frame: its centre, half its axis (the
/// segment is centre ± half_axis) and its radius (m).
fn bounding_capsule(
    geometry: &urdf_rs::Geometry,
    base_dir: Option<&Path>,
    what: &str,
) -> Result<(Vector3<f64>, Vector3<f64>, f64), String> {
    let positive = |values: &[f64]| -> Result<(), String> {
        if values.iter().all(|v| v.is_finite() && *v > 0.0) {
            Ok(())
        } else {
            Err(format!(
                "{what}: dimensions {values:?} m must be finite and > 0"
            ))
        }
    };
    match geometry {
        urdf_rs::Geometry::Sphere { radius } => {
            positive(&[*radius])?;
            Ok((Vector3::zeros(), Vector3::zeros(), *radius))
        }
        // The URDF capsule (and cylinder) axis is z; `length` is the cylindrical part.
        urdf_rs::Geometry::Capsule { radius, length }
        | urdf_rs::Geometry::Cylinder { radius, length } => {
            positive(&[*radius, *length])?;
            Ok((
                Vector3::zeros(),
                Vector3::new(0.0, 0.0, 0.5 * length),
                *radius,
            ))
        }
        urdf_rs::Geometry::Box { size } => {
            let s = size.0;
            positive(&s)?;
            let (half_axis, radius) = box_capsule(Vector3::from(s));
            Ok((Vector3::zeros(), half_axis, radius))
        }
        urdf_rs::Geometry::Mesh { filename, scale } => {
            let scale = scale.map_or([1.0; 3], |s| s.0);
            if !scale.iter().all(|x| x.is_finite() && *x != 0.0) {
                return Err(format!(
                    "{what}: mesh '{filename}' scale {scale:?} must be finite and nonzero"
                ));
            }
            let bounds = mesh_path(filename, base_dir)
                .and_then(|path| mesh_bounds(&path, scale))
                .map_err(|e| format!("{what}: {e}"))?;
            let (min, max) = (Vector3::from(bounds.min_m), Vector3::from(bounds.max_m));
            // A flat mesh (one extent 0) is held by a capsule of the box's other two extents.
            let (half_axis, radius) = box_capsule(max - min);
            Ok((0.5 * (min + max), half_axis, radius))
        }
    }
}

/// The capsule holding a box of edge lengths `size` centred at the origin: along its longest
/// edge, radius half the diagonal of the other two.
fn box_capsule(size: Vector3<f64>) -> (Vector3<f64>, f64) {
    let s = size;
    let longest = if s[0] >= s[1] && s[0] >= s[2] {
        0
    } else if s[1] >= s[2] {
        1
    } else {
        2
    };
    let mut half_axis = Vector3::zeros();
    half_axis[longest] = 0.5 * s[longest];
    let (i, j) = ((longest + 1) % 3, (longest + 2) % 3);
    (half_axis, 0.5 * s[i].hypot(s[j]))
}
