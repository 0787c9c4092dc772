//! Which robot the block models: a shipped one by name, or a user's URDF chain, with the tool
//! offset (docs/interfaces.md, per-robot parameters). Base pose, payload, mass multiplier and
//! effort limits do not change base-frame kinematics, so the IK block has no such parameters.

use std::path::{Path, PathBuf};

use rigid_body::nalgebra::{Isometry3, Translation3, UnitQuaternion};
use rigid_body::{ChainSpec, ModelOptions, RobotModel};

/// The robot parameters of the block.
#[derive(Clone, Debug, PartialEq)]
pub struct RobotChoice {
    /// Shipped robot name (`panda`, `kinova_gen3`, `ur10`); ignored when `urdf_path` is set.
    pub robot: String,
    /// A user's URDF; empty for a shipped robot.
    pub urdf_path: String,
    pub base_link: String,
    pub tip_link: String,
    /// Tool origin in the flange frame, m.
    pub tool_p_flange_m: [f64; 3],
    /// Tool orientation in the flange frame, URDF roll-pitch-yaw (fixed X, Y, Z), rad.
    pub tool_rpy_flange_rad: [f64; 3],
}

impl RobotChoice {
    /// The model; shipped robots are looked up in `robots_dir` (the FMU's resources/robots).
    pub fn load(&self, robots_dir: Option<&Path>) -> Result<RobotModel, String> {
        let [x, y, z] = self.tool_p_flange_m;
        let [roll, pitch, yaw] = self.tool_rpy_flange_rad;
        let options = ModelOptions {
            tool_offset_in_flange: Isometry3::from_parts(
                Translation3::new(x, y, z),
                UnitQuaternion::from_euler_angles(roll, pitch, yaw),
            ),
            ..ModelOptions::default()
        };
        if !self.urdf_path.is_empty() {
            if self.base_link.is_empty() || self.tip_link.is_empty() {
                return Err(format!(
                    "urdf_path = \"{}\" needs base_link and tip_link (got \"{}\" and \"{}\")",
                    self.urdf_path, self.base_link, self.tip_link
                ));
            }
            let chain = ChainSpec::new(self.base_link.clone(), self.tip_link.clone());
            return RobotModel::from_urdf_file(&PathBuf::from(&self.urdf_path), &chain, &options)
                .map_err(|e| format!("urdf_path: {e}"));
        }
        let dir = robots_dir.ok_or_else(|| {
            format!(
                "robot = \"{}\": the importer gave no resource location, so the shipped robot \
                 descriptions (resources/robots/) cannot be found",
                self.robot
            )
        })?;
        RobotModel::shipped(&self.robot, dir, &options).map_err(|e| format!("robot: {e}"))
    }
}
