//! What a user chooses per robot: which chain of the URDF, base mounting, payload, mass scaling,
//! tool offset (SPEC "per robot, user parameters").

use nalgebra::{Isometry3, Matrix3, Vector3};

/// Which serial chain of a URDF to model: the joints on the path from `base_link` to `tip_link`
/// (the flange). Links hanging off that path are merged as rigid mass (see [`crate::RobotModel`]).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ChainSpec {
    pub base_link: String,
    pub tip_link: String,
}

impl ChainSpec {
    pub fn new(base_link: impl Into<String>, tip_link: impl Into<String>) -> Self {
        Self {
            base_link: base_link.into(),
            tip_link: tip_link.into(),
        }
    }
}

/// A rigid load attached to the flange (tip link) frame; for the thesis's nominal end effector
/// use [`Payload::point_mass`] with 0.7 kg (§5.1).
#[derive(Clone, Debug, PartialEq)]
pub struct Payload {
    /// Mass in kg (≥ 0).
    pub mass_kg: f64,
    /// Centre of mass in the flange frame, m.
    pub com_in_flange_m: Vector3<f64>,
    /// Rotational inertia about the centre of mass, flange-frame axes, kg m².
    pub inertia_about_com_in_flange_kg_m2: Matrix3<f64>,
}

impl Payload {
    /// A point mass (no rotational inertia of its own) at `com_in_flange_m`.
    pub fn point_mass(mass_kg: f64, com_in_flange_m: Vector3<f64>) -> Self {
        Self {
            mass_kg,
            com_in_flange_m,
            inertia_about_com_in_flange_kg_m2: Matrix3::zeros(),
        }
    }
}

/// Per-robot user options. Payload and mass multiplier change dynamics only; base pose changes
/// the gravity direction in the base frame and the world-frame poses; the tool offset moves the
/// frame the Jacobian and tool pose refer to.
#[derive(Clone, Debug, PartialEq)]
pub struct ModelOptions {
    /// Pose of the base link frame in the world frame (upright, tilted, upside down, ...).
    pub base_pose_in_world: Isometry3<f64>,
    /// Gravity in the world frame, m/s²; default (0, 0, −9.81). In the base frame it is
    /// R_world_base⁻¹ g_world (§4.5).
    pub gravity_in_world_m_s2: Vector3<f64>,
    /// Load rigidly attached to the flange (tip) link.
    pub payload: Option<Payload>,
    /// Scales every moving link's mass and rotational inertia (centres of mass unchanged);
    /// not the payload. Default 1 (§5.2).
    pub mass_multiplier: f64,
    /// Tool frame = flange frame ∗ this offset. Default identity.
    pub tool_offset_in_flange: Isometry3<f64>,
}

impl Default for ModelOptions {
    fn default() -> Self {
        Self {
            base_pose_in_world: Isometry3::identity(),
            gravity_in_world_m_s2: Vector3::new(0.0, 0.0, -9.81),
            payload: None,
            mass_multiplier: 1.0,
            tool_offset_in_flange: Isometry3::identity(),
        }
    }
}
