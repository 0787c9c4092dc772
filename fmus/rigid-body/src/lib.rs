//! rigid-body
