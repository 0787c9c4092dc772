//! The constant robot model (like Pinocchio's `Model`): joints of the base→tip chain, the rigid
//! body each joint moves (fixed-joint links merged in), limits and the user options applied.

use nalgebra::{Isometry3, Matrix3, Translation3, UnitQuaternion, Vector3};

use crate::error::{ModelError, ModelErrorKind};
use crate::options::{ChainSpec, ModelOptions};
use crate::workspace::Workspace;

/// How a joint moves its child body.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointKind {
    /// Rotation about the axis; q in rad.
    Revolute,
    /// URDF `continuous`: a revolute joint without position limits (one coordinate, not cos/sin).
    Continuous,
    /// Translation along the axis; q in m.
    Prismatic,
}

impl JointKind {
    pub fn is_rotational(self) -> bool {
        !matches!(self, JointKind::Prismatic)
    }
}

/// One moving joint of the chain.
#[derive(Clone, Debug)]
pub struct Joint {
    pub name: String,
    pub kind: JointKind,
    /// Unit axis in the joint (= child link) frame.
    pub axis: Vector3<f64>,
    /// True when `axis` is exactly +z, which lets kinematics skip a general rotation.
    pub(crate) axis_is_z: bool,
    /// Joint frame at q = 0 in the previous joint's frame (the base frame for the first joint):
    /// rotation and translation (m). Fixed joints between them are composed in.
    pub(crate) placement_rotation: Matrix3<f64>,
    pub(crate) placement_translation_m: Vector3<f64>,
}

/// Inertial parameters of the rigid body a joint moves, in that joint's frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BodyInertia {
    pub mass_kg: f64,
    pub com_m: Vector3<f64>,
    pub inertia_about_com_kg_m2: Matrix3<f64>,
}

impl BodyInertia {
    pub const ZERO: BodyInertia = BodyInertia {
        mass_kg: 0.0,
        com_m: Vector3::new(0.0, 0.0, 0.0),
        inertia_about_com_kg_m2: Matrix3::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
    };

    /// This body expressed in a parent frame in which its frame has rotation `r`, origin `p`.
    pub fn transformed(&self, r: &Matrix3<f64>, p: &Vector3<f64>) -> BodyInertia {
        BodyInertia {
            mass_kg: self.mass_kg,
            com_m: r * self.com_m + p,
            inertia_about_com_kg_m2: r * self.inertia_about_com_kg_m2 * r.transpose(),
        }
    }

    /// Sum of two bodies given in the same frame (parallel-axis theorem about the joint CoM).
    pub fn combined(&self, o: &BodyInertia) -> BodyInertia {
        let m = self.mass_kg + o.mass_kg;
        if m <= 0.0 {
            return BodyInertia::ZERO;
        }
        let com = (self.com_m * self.mass_kg + o.com_m * o.mass_kg) / m;
        let shift = |b: &BodyInertia| {
            let d = b.com_m - com;
            (Matrix3::identity() * d.norm_squared() - d * d.transpose()) * b.mass_kg
        };
        BodyInertia {
            mass_kg: m,
            com_m: com,
            inertia_about_com_kg_m2: self.inertia_about_com_kg_m2
                + o.inertia_about_com_kg_m2
                + shift(self)
                + shift(o),
        }
    }

    fn scaled(&self, k: f64) -> BodyInertia {
        BodyInertia {
            mass_kg: self.mass_kg * k,
            com_m: self.com_m,
            inertia_about_com_kg_m2: self.inertia_about_com_kg_m2 * k,
        }
    }
}

/// Constant robot model of one serial chain (like Pinocchio's `Model`); `Clone + Send + Sync`.
///
/// Built from a URDF by [`RobotModel::from_urdf_file`] / [`RobotModel::from_urdf_str`] /
/// [`RobotModel::shipped`]. The model's root is the chain's base link frame: every pose and
/// Jacobian is in that base frame unless its name says world. Links rigidly attached to a chain
/// link (fixed joints, and off-chain joints, which are locked at q = 0) are merged into the body
/// of the nearest moving joint above them, as Pinocchio merges fixed links; links before the
/// first moving joint belong to the fixed base and do not enter the dynamics.
#[derive(Clone, Debug)]
pub struct RobotModel {
    pub(crate) source_name: String,
    pub(crate) chain: ChainSpec,
    pub(crate) joints: Vec<Joint>,
    pub(crate) joint_names: Vec<String>,
    /// Bodies as in the URDF (without options), in each joint's frame.
    pub(crate) urdf_bodies: Vec<BodyInertia>,
    /// Bodies with the options applied (mass multiplier, payload on the last body).
    pub(crate) bodies: Vec<BodyInertia>,
    /// Flange (tip link) frame in the last joint's frame.
    pub(crate) flange_rotation: Matrix3<f64>,
    pub(crate) flange_translation_m: Vector3<f64>,
    /// Tool frame in the last joint's frame (flange ∗ tool offset).
    pub(crate) tool_rotation: Matrix3<f64>,
    pub(crate) tool_translation_m: Vector3<f64>,
    pub(crate) lower_limits: Vec<f64>,
    pub(crate) upper_limits: Vec<f64>,
    pub(crate) velocity_limits: Vec<f64>,
    pub(crate) effort_limits: Vec<f64>,
    pub(crate) options: ModelOptions,
    pub(crate) gravity_in_base_m_s2: Vector3<f64>,
}

impl RobotModel {
    /// Number of moving joints (degrees of freedom).
    pub fn dof(&self) -> usize {
        self.joints.len()
    }

    /// The file (or source name) the model was read from.
    pub fn source_name(&self) -> &str {
        &self.source_name
    }

    pub fn chain(&self) -> &ChainSpec {
        &self.chain
    }

    pub fn joints(&self) -> &[Joint] {
        &self.joints
    }

    pub fn joint_names(&self) -> &[String] {
        &self.joint_names
    }

    /// Lower position limits, rad (m for prismatic joints); −∞ for continuous joints.
    pub fn lower_position_limits_rad(&self) -> &[f64] {
        &self.lower_limits
    }

    /// Upper position limits, rad (m for prismatic joints); +∞ for continuous joints.
    pub fn upper_position_limits_rad(&self) -> &[f64] {
        &self.upper_limits
    }

    /// Velocity limits, rad/s (m/s for prismatic); +∞ where the URDF gives none.
    pub fn velocity_limits_rad_s(&self) -> &[f64] {
        &self.velocity_limits
    }

    /// Effort (torque) limits, N m (N for prismatic). For shipped robots the thesis's
    /// Table B.1 values; for other URDFs the `<limit effort>` values (+∞ where absent).
    pub fn effort_limits_n_m(&self) -> &[f64] {
        &self.effort_limits
    }

    /// Replace the effort limits (N m), e.g. by the upstream URDF values. Each must be > 0.
    pub fn set_effort_limits_n_m(&mut self, limits: &[f64]) -> Result<(), ModelError> {
        if limits.len() != self.dof() {
            return Err(ModelError::new(
                ModelErrorKind::InvalidValue,
                format!(
                    "{}: effort limits: {} values given, the chain has {} joints",
                    self.source_name,
                    limits.len(),
                    self.dof()
                ),
            ));
        }
        if let Some((i, v)) = limits
            .iter()
            .enumerate()
            .find(|(_, v)| v.is_nan() || **v <= 0.0)
        {
            return Err(ModelError::new(
                ModelErrorKind::InvalidValue,
                format!(
                    "{}: joint \"{}\": effort limit {v} N m is not positive",
                    self.source_name, self.joint_names[i]
                ),
            ));
        }
        self.effort_limits.copy_from_slice(limits);
        Ok(())
    }

    pub fn options(&self) -> &ModelOptions {
        &self.options
    }

    /// Change the options (base pose, gravity, payload, mass multiplier, tool offset).
    pub fn set_options(&mut self, options: &ModelOptions) -> Result<(), ModelError> {
        validate_options(&self.source_name, options)?;
        let k = options.mass_multiplier;
        let mut bodies: Vec<BodyInertia> = self.urdf_bodies.iter().map(|b| b.scaled(k)).collect();
        if let (Some(p), Some(last)) = (&options.payload, bodies.last_mut())
            && p.mass_kg > 0.0
        {
            let payload = BodyInertia {
                mass_kg: p.mass_kg,
                com_m: p.com_in_flange_m,
                inertia_about_com_kg_m2: p.inertia_about_com_in_flange_kg_m2,
            }
            .transformed(&self.flange_rotation, &self.flange_translation_m);
            *last = last.combined(&payload);
        }
        self.bodies = bodies;
        let tool = &options.tool_offset_in_flange;
        let r_off = tool.rotation.to_rotation_matrix().into_inner();
        self.tool_rotation = self.flange_rotation * r_off;
        self.tool_translation_m =
            self.flange_rotation * tool.translation.vector + self.flange_translation_m;
        self.gravity_in_base_m_s2 = options
            .base_pose_in_world
            .rotation
            .inverse_transform_vector(&options.gravity_in_world_m_s2);
        self.options = options.clone();
        Ok(())
    }

    /// Gravity in the base frame, m/s²: R_world_base⁻¹ g_world.
    pub fn gravity_in_base_m_s2(&self) -> Vector3<f64> {
        self.gravity_in_base_m_s2
    }

    /// Inertial parameters of each joint's body in its joint frame, options applied.
    pub fn body_inertias(&self) -> &[BodyInertia] {
        &self.bodies
    }

    /// Flange (tip link) frame in the last joint's frame.
    pub fn flange_in_last_joint(&self) -> Isometry3<f64> {
        isometry(&self.flange_rotation, &self.flange_translation_m)
    }

    /// Total mass of the moving bodies incl. payload, kg.
    pub fn moving_mass_kg(&self) -> f64 {
        self.bodies.iter().map(|b| b.mass_kg).sum()
    }

    /// A workspace for this model: allocates once, so algorithm calls never allocate.
    pub fn workspace(&self) -> Workspace {
        Workspace::new(self.dof())
    }
}

pub(crate) fn validate_options(source: &str, o: &ModelOptions) -> Result<(), ModelError> {
    let bad = |what: String| {
        Err(ModelError::new(
            ModelErrorKind::InvalidValue,
            format!("{source}: options: {what}"),
        ))
    };
    if !(o.mass_multiplier.is_finite() && o.mass_multiplier > 0.0) {
        return bad(format!(
            "mass multiplier {} must be finite and > 0",
            o.mass_multiplier
        ));
    }
    if !o.gravity_in_world_m_s2.iter().all(|g| g.is_finite()) {
        return bad("gravity must be finite".into());
    }
    if let Some(p) = &o.payload {
        if !(p.mass_kg.is_finite() && p.mass_kg >= 0.0) {
            return bad(format!(
                "payload mass {} kg must be finite and ≥ 0",
                p.mass_kg
            ));
        }
        let i = &p.inertia_about_com_in_flange_kg_m2;
        if (i - i.transpose()).abs().max() > 1e-12 * (1.0 + i.abs().max()) {
            return bad("payload inertia must be symmetric".into());
        }
        let eig = i.symmetric_eigenvalues();
        if eig.min() < -1e-12 * (1.0 + i.abs().max()) {
            return bad("payload inertia must be positive semi-definite".into());
        }
    }
    Ok(())
}

pub(crate) fn isometry(r: &Matrix3<f64>, p: &Vector3<f64>) -> Isometry3<f64> {
    let rot = nalgebra::Rotation3::from_matrix_unchecked(*r);
    Isometry3::from_parts(
        Translation3::from(*p),
        UnitQuaternion::from_rotation_matrix(&rot),
    )
}
