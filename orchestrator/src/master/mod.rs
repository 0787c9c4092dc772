//! The master algorithm: evaluation order, execution plan and the fixed-step loop.

pub mod graph;
pub mod plan;
pub mod realtime;
pub mod run;
pub mod slave;
pub mod timing;

pub use graph::{AlgebraicLoop, Node, sorted_order};
pub use plan::{Algorithm, Buffers, Column, Plan, build};
pub use run::{EndRequest, Observer, Settings, Summary, simulate, simulate_timed};
pub use slave::{CallError, CallResult, Slave};
pub use timing::{StepTimer, monotonic_ns};

#[cfg(test)]
mod tests;
