//! Errors raised while building a [`crate::RobotModel`].

use std::fmt;

/// What went wrong, for callers (and tests) that branch on the cause.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ModelErrorKind {
    /// The URDF file is missing or cannot be read.
    Io,
    /// The text is not well-formed XML, or not a URDF urdf-rs can read.
    MalformedXml,
    /// Base or tip link not in the URDF, or no joint path from base to tip.
    NoPath,
    /// A link moved by a joint has no `<inertial>` and nothing rigidly attached carries mass.
    MissingInertial,
    /// Mass ≤ 0 on a moving link (or < 0 anywhere), or a massless link with non-zero inertia.
    NonPositiveMass,
    /// Inertia tensor not positive definite.
    InertiaNotPositiveDefinite,
    /// Principal moments violate the triangle inequality (I1 + I2 ≥ I3).
    InertiaTriangleInequality,
    /// Joint type outside revolute / continuous / prismatic / fixed on the chain.
    UnsupportedJointType,
    /// A value outside its domain (zero joint axis, lower > upper limit, bad option, wrong length).
    InvalidValue,
    /// [`crate::RobotModel::shipped`] was asked for a robot the project does not ship.
    UnknownRobot,
}

/// Error naming the file (and line, where known) and the URDF element, for example
/// `robots/x.urdf:12: link "panda_link3": inertia is not positive definite`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ModelError {
    kind: ModelErrorKind,
    message: String,
}

impl ModelError {
    pub(crate) fn new(kind: ModelErrorKind, message: impl Into<String>) -> Self {
        Self {
            kind,
            message: message.into(),
        }
    }

    /// The cause, for branching.
    pub fn kind(&self) -> ModelErrorKind {
        self.kind
    }

    /// The full human-readable message (same as `Display`).
    pub fn message(&self) -> &str {
        &self.message
    }
}

impl fmt::Display for ModelError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for ModelError {}
