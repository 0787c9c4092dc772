//! inverse-kinematics
