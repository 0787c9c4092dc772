//! joint-controller
