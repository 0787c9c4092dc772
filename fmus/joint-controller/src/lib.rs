//! JointController block (thesis §3.7, §4.5): computed-torque PD control of one robot,
//! saturated at its effort limits.
//!
//! [`controller`] is the control law, free of FMI; [`saturation`] decides which saturation
//! warnings to send; [`fmu`] is the thin FMI 2.0 Co-Simulation wrapper (ports and parameters:
//! `modelDescriptions/JointController.xml`), which reads the per-robot parameters into a
//! [`rigid_body::RobotSpec`] that builds the controller's model.

// Joint vectors are indexed by joint number in parallel arrays, as the control law writes them.
#![allow(clippy::needless_range_loop)]

pub mod controller;
pub mod fmu;
pub mod saturation;

fmi2_export::export_fmi2!(fmu::JointController, fmu::MODEL);
