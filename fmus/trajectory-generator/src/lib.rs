//! TrajectoryGenerator block (thesis §3.5, §4.3): a smooth reference pose, twist and
//! acceleration between two waypoints, in the robot's base frame.
//!
//! The block logic has no FMI in it: [`profile`] holds the time laws, [`so3`] the rotation-group
//! maps, [`segment`] a whole segment. [`fmu`] is the thin FMI 2.0 Co-Simulation wrapper
//! (ports and parameters: `modelDescriptions/TrajectoryGenerator.xml`).

pub mod fmu;
pub mod profile;
pub mod segment;
pub mod so3;
