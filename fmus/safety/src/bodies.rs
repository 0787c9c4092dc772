//! Collision volumes of one robot: a capsule per link between consecutive joint frames, the
//! tool bracket (flange to tool frame) and the device at the tool frame (the X-ray source or
//! detector, a sphere), placed in the world by the robot's forward kinematics.
//!
//! The shipped URDFs carry no collision elements (robots/README.md), so the links are capsules
//! on the segments joining the joint frame origins: link 0 from the base frame to joint 1, link
//! i from joint i to joint i + 1, the last link from the last joint to the flange. The radii of
//! the shipped robots ([`shipped_link_radii_m`]) are estimates, documented in the crate README.

use rigid_body::nalgebra::{Isometry3, Vector3};
use rigid_body::{MAX_JOINTS, RobotModel, Workspace, forward_kinematics};

use crate::geometry::Capsule;

/// Volumes per robot: the links (base + one per joint), the tool bracket and the device.
pub const MAX_BODIES: usize = MAX_JOINTS + 3;

/// Link radii (m) of a shipped robot, link 0 (the base) first, one per link; `None` for another
/// name. Estimates of the casings' half widths (rounded up to the next 5 mm), not measured and not
/// from a maker's drawing: see the crate README.
pub fn shipped_link_radii_m(robot: &str) -> Option<&'static [f64]> {
    match robot {
        // Franka Emika Panda: ~0.13 m wide shoulder and elbow housings, ~0.11 m wrist.
        "panda" => Some(&[0.075, 0.07, 0.07, 0.07, 0.07, 0.065, 0.06, 0.055]),
        // Kinova Gen3: ~0.10 m large actuators (joints 1-4), ~0.08 m small ones (5-7).
        "kinova_gen3" => Some(&[0.06, 0.055, 0.055, 0.055, 0.055, 0.045, 0.045, 0.045]),
        // UR10: ~0.15 m base and shoulder, ~0.12 m elbow, ~0.09 m wrists.
        "ur10" => Some(&[0.08, 0.08, 0.065, 0.06, 0.05, 0.05, 0.05]),
        _ => None,
    }
}

/// Settings of one robot's volumes.
#[derive(Debug, Clone, PartialEq)]
pub struct BodySettings {
    /// "leader" or "follower": the first word of every body's name.
    pub role: String,
    /// One radius per link (dof + 1), m.
    pub link_radii_m: Vec<f64>,
    /// Radius of the bracket capsule from the flange to the tool frame origin, m.
    pub tool_radius_m: f64,
    /// Name and radius of the device sphere at the tool frame origin (0: none), m.
    pub device_name: String,
    pub device_radius_m: f64,
}

/// One robot's collision volumes, updated from its joint positions.
#[derive(Debug, Clone)]
pub struct RobotBodies {
    model: RobotModel,
    workspace: Workspace,
    base_in_world: Isometry3<f64>,
    /// "leader link3", ..., "leader tool", "leader source".
    names: Vec<String>,
    radii_m: Vec<f64>,
    /// World-frame capsules, in the order of `names`.
    capsules: Vec<Capsule>,
}

impl RobotBodies {
    /// `model` carries the base pose in the world and the tool offset (its options).
    pub fn new(model: RobotModel, settings: &BodySettings) -> Result<Self, String> {
        let dof = model.dof();
        if settings.link_radii_m.len() != dof + 1 {
            return Err(format!(
                "{}: {} link radii for {} links (the base and {dof} joints)",
                settings.role,
                settings.link_radii_m.len(),
                dof + 1
            ));
        }
        for (what, r) in settings
            .link_radii_m
            .iter()
            .map(|r| ("link radius", *r))
            .chain([
                ("tool_radius", settings.tool_radius_m),
                ("device_radius", settings.device_radius_m),
            ])
        {
            if !(r.is_finite() && r >= 0.0) {
                return Err(format!(
                    "{}: {what} = {r} m must be finite and >= 0",
                    settings.role
                ));
            }
        }
        let mut names: Vec<String> = (0..=dof)
            .map(|i| format!("{} link{i}", settings.role))
            .collect();
        let mut radii_m = settings.link_radii_m.clone();
        names.push(format!("{} tool", settings.role));
        radii_m.push(settings.tool_radius_m);
        if settings.device_radius_m > 0.0 {
            names.push(format!("{} {}", settings.role, settings.device_name));
            radii_m.push(settings.device_radius_m);
        }
        let capsules = radii_m
            .iter()
            .map(|&r| Capsule {
                a_m: Vector3::zeros(),
                b_m: Vector3::zeros(),
                radius_m: r,
            })
            .collect();
        Ok(Self {
            base_in_world: model.options().base_pose_in_world,
            workspace: model.workspace(),
            model,
            names,
            radii_m,
            capsules,
        })
    }

    pub fn dof(&self) -> usize {
        self.model.dof()
    }

    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// The volumes in the world frame at the last [`Self::update`].
    pub fn capsules(&self) -> &[Capsule] {
        &self.capsules
    }

    /// Places every volume at joint positions `q` (rad; the first `dof` entries are used).
    pub fn update(&mut self, q: &[f64; MAX_JOINTS]) {
        let dof = self.model.dof();
        forward_kinematics(&self.model, &mut self.workspace, &q[..dof]);
        let world = |p: &Vector3<f64>| self.base_in_world.transform_point(&(*p).into()).coords;
        // Frame origins in order: base, joints 1..dof, flange, tool.
        let mut previous = world(&Vector3::zeros());
        for i in 0..dof {
            let next = world(self.workspace.link_position_in_base_m(i));
            self.capsules[i].a_m = previous;
            self.capsules[i].b_m = next;
            previous = next;
        }
        let flange = world(self.workspace.flange_position_in_base_m());
        self.capsules[dof].a_m = previous;
        self.capsules[dof].b_m = flange;
        let tool = world(self.workspace.tool_position_in_base_m());
        self.capsules[dof + 1].a_m = flange;
        self.capsules[dof + 1].b_m = tool;
        if let Some(device) = self.capsules.get_mut(dof + 2) {
            device.a_m = tool;
            device.b_m = tool;
        }
        debug_assert_eq!(self.radii_m.len(), self.capsules.len());
    }
}
