//! The project's own robot descriptions (the repo's `robots/`, or an FMU's
//! `resources/robots/`): file, base and flange links, and both effort-limit sets.

use std::path::Path;

use crate::error::{ModelError, ModelErrorKind};
use crate::model::RobotModel;
use crate::options::{ChainSpec, ModelOptions};

/// One shipped robot. See `robots/README.md` for where every number comes from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShippedRobot {
    /// Name accepted by [`RobotModel::shipped`].
    pub name: &'static str,
    /// File name inside the robots folder.
    pub file_name: &'static str,
    pub base_link: &'static str,
    /// Flange link.
    pub tip_link: &'static str,
    /// Joint torque limits of the thesis's Table B.1, N m: the scenario defaults.
    pub thesis_effort_limits_n_m: &'static [f64],
    /// Effort limits written in the URDF (upstream description), N m.
    pub upstream_effort_limits_n_m: &'static [f64],
}

/// Panda (Franka Emika), Kinova Gen3 7-DOF, UR10.
pub const SHIPPED_ROBOTS: [ShippedRobot; 3] = [
    ShippedRobot {
        name: "panda",
        file_name: "panda.urdf",
        base_link: "panda_link0",
        tip_link: "panda_link8",
        thesis_effort_limits_n_m: &[87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0],
        upstream_effort_limits_n_m: &[87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0],
    },
    ShippedRobot {
        name: "kinova_gen3",
        file_name: "kinova_gen3.urdf",
        base_link: "base_link",
        tip_link: "end_effector_link",
        thesis_effort_limits_n_m: &[54.0, 54.0, 54.0, 54.0, 34.0, 34.0, 34.0],
        upstream_effort_limits_n_m: &[39.0, 39.0, 39.0, 39.0, 9.0, 9.0, 9.0],
    },
    ShippedRobot {
        name: "ur10",
        file_name: "ur10.urdf",
        base_link: "base_link",
        tip_link: "flange",
        thesis_effort_limits_n_m: &[330.0, 330.0, 150.0, 56.0, 56.0, 56.0],
        upstream_effort_limits_n_m: &[330.0, 330.0, 150.0, 56.0, 56.0, 56.0],
    },
];

/// The shipped robot called `name`, if any.
pub fn shipped_robot(name: &str) -> Option<&'static ShippedRobot> {
    SHIPPED_ROBOTS.iter().find(|r| r.name == name)
}

impl ShippedRobot {
    pub fn chain(&self) -> ChainSpec {
        ChainSpec::new(self.base_link, self.tip_link)
    }
}

impl RobotModel {
    /// One of the shipped robots ("panda", "kinova_gen3", "ur10") from `robots_dir`, with its
    /// documented base and flange links and the thesis's Table B.1 effort limits (use
    /// [`RobotModel::set_effort_limits_n_m`] with
    /// [`ShippedRobot::upstream_effort_limits_n_m`] for the upstream ones).
    pub fn shipped(
        name: &str,
        robots_dir: &Path,
        options: &ModelOptions,
    ) -> Result<RobotModel, ModelError> {
        let robot = shipped_robot(name).ok_or_else(|| {
            let names: Vec<&str> = SHIPPED_ROBOTS.iter().map(|r| r.name).collect();
            ModelError::new(
                ModelErrorKind::UnknownRobot,
                format!("unknown robot \"{name}\" (shipped: {})", names.join(", ")),
            )
        })?;
        let mut model =
            RobotModel::from_urdf_file(&robots_dir.join(robot.file_name), &robot.chain(), options)?;
        model.set_effort_limits_n_m(robot.thesis_effort_limits_n_m)?;
        Ok(model)
    }
}
