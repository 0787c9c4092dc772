//! MainController block (thesis §3.4, §4.2): the brain of the leader-follower architecture.
//!
//! Pure logic, one job per module; the FMI 2.0 wrapper lives in [`fmu`].
//! - [`path`]: leader paths (line, arc, circle, waypoint CSV) resampled at a spacing (§4.1.2)
//! - [`phases`], [`scenario`]: a trajectory of phases, each with its algorithm and limits
//! - [`follower`]: follower waypoints by eq. 4.2 (§4.1.3)
//! - [`track`], [`schedule`]: waypoint geometry and the speed schedule (§4.2.3, §4.2.4, §4.2.8, §6)
//! - [`reference_model`]: the TG's translational polynomial, to continue it exactly at a switch
//! - [`switching`], [`segment`]: waypoint switching with the bump rule and the segment commands (§4.2.1-4.2.2)
//! - [`errors`]: position, orientation, projection, sender/receiver/total errors (§4.2.5)
//! - [`deviation`]: reference deviation from the IK residual (§4.2.6)
//! - [`time_scaling`]: eq. 4.11 with its conditions (§4.2.7)
//! - [`leader_follower`]: conventional, leaderless, perfect transformation (§4.2.9)
//! - [`intended_path`], [`beam`], [`path_quality`]: each tool's distance from its intended
//!   continuous path and the X-ray beam figures, every step
//! - [`controller`]: the state machine tying them together

pub mod beam;
pub mod controller;
pub mod deviation;
pub mod errors;
pub mod fmu;
pub mod follower;
pub mod intended_path;
pub mod leader_follower;
pub mod path;
pub mod path_quality;
pub mod phases;
pub mod pose;
pub mod reference_model;
pub mod scenario;
pub mod schedule;
pub mod segment;
pub mod switching;
pub mod time_scaling;
pub mod track;
