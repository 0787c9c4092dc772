//! RobotPlant block (thesis §3.8, §4.6): the simulated robot. Forward dynamics (articulated-body
//! algorithm) with the true base mounting, payload and mass multiplier, integrated by classical
//! RK4 with a fixed internal step inside each communication step.
//!
//! [`plant`] is the dynamics and integrator, free of FMI; [`fmu`] is the thin FMI 2.0
//! Co-Simulation wrapper (ports and parameters: `modelDescriptions/RobotPlant.xml`), which
//! reads the per-robot parameters into a [`rigid_body::RobotSpec`] that builds the model.

// Joint vectors are indexed by joint number in parallel arrays, as the dynamics write them.
#![allow(clippy::needless_range_loop)]

pub mod fmu;
pub mod plant;

fmi2_export::export_fmi2!(fmu::RobotPlant, fmu::MODEL);
