//! RobotPlant block (thesis §3.8, §4.6): the simulated robot. Forward dynamics (articulated-body
//! algorithm) with the true base mounting, payload and mass multiplier, integrated inside each
//! communication step by Dormand–Prince 5(4) with error control (default) or fixed-step RK4.
//!
//! [`integrator`] is the integrators, free of the robot; [`plant`] is the dynamics, free of
//! FMI; [`fmu`] is the thin FMI 2.0 Co-Simulation wrapper (ports and parameters:
//! `modelDescriptions/RobotPlant.xml`), which reads the per-robot parameters into a
//! [`rigid_body::RobotSpec`] that builds the model.

// Joint vectors are indexed by joint number in parallel arrays, as the dynamics write them.
#![allow(clippy::needless_range_loop)]

pub mod fmu;
pub mod integrator;
pub mod plant;

fmi2_export::export_fmi2!(fmu::RobotPlant, fmu::MODEL);
