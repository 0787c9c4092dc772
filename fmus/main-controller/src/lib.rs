//! main-controller
