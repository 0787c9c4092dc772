//! The TrajectoryGenerator's block logic without FMI (thesis §3.5, §4.3): [`profile`] holds the
//! time laws, [`so3`] the rotation-group maps, [`segment`] a whole segment (see the
//! `trajectory-generator` crate for the behaviour at and outside the segment's ends).
//!
//! A crate of its own so that other crates' tests can link exactly the reference the FMU
//! outputs without linking a second set of exported `fmi2*` C symbols.

pub mod profile;
pub mod segment;
pub mod so3;
