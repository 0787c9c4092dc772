//! The FMI 2.0 C types and function signatures as the importer sees them: defined once in
//! `fmi2_export::types` (shared with the export layer, which needs only std), in the variant
//! whose `fmi2Status` is the raw C `int`, so an out-of-range status from a faulty FMU is not UB.

pub use fmi2_export::types::import::*;
