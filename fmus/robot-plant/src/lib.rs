//! robot-plant
