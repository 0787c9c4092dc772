//! Reference deviation (thesis §4.2.6): the IK's residual |FK(q) − x_ref| tells whether the
//! reference is reachable (inside the workspace it stays below 1 µm). Above a threshold, or when
//! the IK reports the reference unreachable, the policy either allows it and moves on (warning
//! only) or stops the run holding the current pose.

/// What to do when the reference deviates.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DeviationPolicy {
    Allow,
    Stop,
}

impl DeviationPolicy {
    pub fn parse(name: &str) -> Option<Self> {
        match name.trim().to_ascii_lowercase().as_str() {
            "allow" => Some(Self::Allow),
            "stop" => Some(Self::Stop),
            _ => None,
        }
    }
}

/// Thresholds on the IK residual.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DeviationLimits {
    /// Position residual above which the reference deviates (m); default 0.1 mm, a tenth of the
    /// 1 mm goal and 100× the in-workspace residual.
    pub position_m: f64,
    /// Orientation residual above which the reference deviates (rad); default 1 mrad.
    pub orientation_rad: f64,
}

impl Default for DeviationLimits {
    fn default() -> Self {
        Self {
            position_m: 1e-4,
            orientation_rad: 1e-3,
        }
    }
}

/// A detected deviation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Deviation {
    Position { residual_m: f64 },
    Orientation { residual_rad: f64 },
    Unreachable,
}

/// Checks one robot's IK outputs. A non-finite residual counts as a deviation.
pub fn check(
    residual_position_m: f64,
    residual_orientation_rad: f64,
    reachable: bool,
    limits: &DeviationLimits,
) -> Option<Deviation> {
    if !reachable {
        Some(Deviation::Unreachable)
    } else if residual_position_m.is_nan() || residual_position_m > limits.position_m {
        Some(Deviation::Position {
            residual_m: residual_position_m,
        })
    } else if residual_orientation_rad.is_nan() || residual_orientation_rad > limits.orientation_rad
    {
        Some(Deviation::Orientation {
            residual_rad: residual_orientation_rad,
        })
    } else {
        None
    }
}

/// Message naming the robot, the waypoint and the phase.
pub fn describe(
    robot: &str,
    deviation: &Deviation,
    limits: &DeviationLimits,
    waypoint: usize,
    waypoint_count: usize,
    phase: &str,
) -> String {
    let what = match deviation {
        Deviation::Position { residual_m } => format!(
            "IK position residual {:.3} mm exceeds {:.3} mm",
            residual_m * 1e3,
            limits.position_m * 1e3
        ),
        Deviation::Orientation { residual_rad } => format!(
            "IK orientation residual {:.3} mrad exceeds {:.3} mrad",
            residual_rad * 1e3,
            limits.orientation_rad * 1e3
        ),
        Deviation::Unreachable => "IK reports the reference unreachable".to_string(),
    };
    format!(
        "{robot}: reference deviation ({what}) on the way to waypoint {waypoint} of {waypoint_count} in phase '{phase}'"
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thresholds_and_nan_are_detected() {
        let l = DeviationLimits::default();
        assert_eq!(check(1e-7, 1e-7, true, &l), None);
        assert_eq!(
            check(2e-4, 0.0, true, &l),
            Some(Deviation::Position { residual_m: 2e-4 })
        );
        assert!(matches!(
            check(f64::NAN, 0.0, true, &l),
            Some(Deviation::Position { .. })
        ));
        assert_eq!(check(0.0, 0.0, false, &l), Some(Deviation::Unreachable));
        assert_eq!(
            check(0.0, 5e-3, true, &l),
            Some(Deviation::Orientation { residual_rad: 5e-3 })
        );
    }

    #[test]
    fn message_names_robot_and_waypoint() {
        let l = DeviationLimits::default();
        let m = describe(
            "leader",
            &Deviation::Position { residual_m: 3.2e-3 },
            &l,
            17,
            40,
            "towards",
        );
        assert_eq!(
            m,
            "leader: reference deviation (IK position residual 3.200 mm exceeds 0.100 mm) on the way to waypoint 17 of 40 in phase 'towards'"
        );
    }
}
