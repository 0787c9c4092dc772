//! TrajectoryGenerator block (thesis §3.5, §4.3): a smooth reference pose, twist and
//! acceleration between two waypoints, in the robot's base frame.
//!
//! The block logic has no FMI in it: [`profile`] holds the time laws, [`so3`] the rotation-group
//! maps, [`segment`] a whole segment. The FMU wrapper lives in `fmu`.

pub mod profile;
pub mod segment;
pub mod so3;
