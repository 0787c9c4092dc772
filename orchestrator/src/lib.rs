//! Runs SSP 1.0 systems of FMI 2.0 Co-Simulation FMUs.
//!
//! - [`ssp`] reads the system structure (SSD in a folder or an `.ssp` zip),
//! - [`fmu`] imports FMUs (safe extraction, modelDescription, library, instances),
//! - [`system`] matches the two and checks types, causalities and units,
//! - [`master`] orders the evaluation by the FMUs' dependencies and runs the fixed-step loop,
//! - [`results`] selects signals, writes CSV and plots,
//! - [`app`] holds the `run`, `check` and `info` commands.

pub mod app;
pub mod archive;
pub mod consistency;
pub mod error;
pub mod files;
pub mod fmu;
pub mod interrupt;
pub mod log;
pub mod master;
pub mod overrides;
pub mod results;
pub mod run_folder;
pub mod ssp;
pub mod sweep;
pub mod system;
pub mod units;
pub mod value;

#[cfg(test)]
mod testing;

pub use error::{Error, Result, exit_code};
