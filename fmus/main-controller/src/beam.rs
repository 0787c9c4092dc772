//! The X-ray beam of two measured tool poses (world frame): the source is the leader tool, the
//! detector the follower tool, and the beam the line through their origins. Planned: the two
//! origins `planned_distance_m` apart, the tool z axes opposed, the isocentre on the beam.

use crate::pose::Pose;
use nalgebra::Vector3;

/// Beam figures at one instant.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct BeamFigures {
    /// Source-detector distance: leader tool origin to follower tool origin (m).
    pub distance_m: f64,
    /// `distance_m` minus the planned distance (m; > 0: too far apart).
    pub distance_error_m: f64,
    /// π minus the angle between the two tool z axes (rad; 0: exactly facing).
    pub axis_angle_error_rad: f64,
    /// Distance of the isocentre from the line through the two tool origins (m).
    pub isocentre_offset_m: f64,
}

/// The beam figures of a source and a detector pose, both in the frame of `isocentre_m`.
pub fn beam_figures(
    source: &Pose,
    detector: &Pose,
    planned_distance_m: f64,
    isocentre_m: &Vector3<f64>,
) -> BeamFigures {
    let a = source.translation.vector;
    let b = detector.translation.vector;
    let distance_m = (b - a).norm();
    let z_source = source.rotation * Vector3::z();
    let z_detector = detector.rotation * Vector3::z();
    // atan2 of |cross| and dot keeps full precision near π, where acos of the dot loses half
    // the digits (the figure is ~1e-5 rad).
    let between = z_source
        .cross(&z_detector)
        .norm()
        .atan2(z_source.dot(&z_detector));
    BeamFigures {
        distance_m,
        distance_error_m: distance_m - planned_distance_m,
        axis_angle_error_rad: std::f64::consts::PI - between,
        isocentre_offset_m: distance_to_line(isocentre_m, &a, &b),
    }
}

/// Distance (m) of `x` from the line through `a` and `b` (from `a` when they coincide).
pub fn distance_to_line(x: &Vector3<f64>, a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    let d = b - a;
    let length = d.norm();
    if length > 0.0 {
        (x - a).cross(&d).norm() / length
    } else {
        (x - a).norm()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pose::pose_from_p_rpy;
    use std::f64::consts::PI;

    // Exact geometry at the 0.1-1 m scale: 1e-12 allows for rounding in a few rotations.
    const TOL: f64 = 1e-12;

    #[test]
    fn facing_tools_at_the_planned_distance_through_the_isocentre_have_no_error() {
        // Source at y = -0.3 looking along +y (tool z = world y), detector at +0.3 looking back.
        let source = pose_from_p_rpy([0.0, -0.3, 1.05], [-PI / 2.0, 0.0, 0.0]);
        let detector = pose_from_p_rpy([0.0, 0.3, 1.05], [PI / 2.0, 0.0, 0.0]);
        assert!(((source.rotation * Vector3::z()) - Vector3::y()).norm() < TOL);
        let f = beam_figures(&source, &detector, 0.6, &Vector3::new(0.0, 0.0, 1.05));
        assert!((f.distance_m - 0.6).abs() < TOL && f.distance_error_m.abs() < TOL);
        assert!(f.axis_angle_error_rad.abs() < TOL && f.isocentre_offset_m < TOL);
    }

    #[test]
    fn a_shifted_tilted_detector_shows_each_figure() {
        let source = pose_from_p_rpy([0.0, -0.3, 1.05], [-PI / 2.0, 0.0, 0.0]);
        // Detector 2 mm up and 1 mm further, its axis tilted by 0.01 rad about world x.
        let detector = pose_from_p_rpy([0.0, 0.301, 1.052], [PI / 2.0 + 0.01, 0.0, 0.0]);
        let f = beam_figures(&source, &detector, 0.6, &Vector3::new(0.0, 0.0, 1.05));
        let distance = (0.601f64.powi(2) + 0.002f64.powi(2)).sqrt();
        assert!((f.distance_m - distance).abs() < TOL);
        assert!((f.distance_error_m - (distance - 0.6)).abs() < TOL);
        assert!(
            (f.axis_angle_error_rad - 0.01).abs() < TOL,
            "{}",
            f.axis_angle_error_rad
        );
        // The line from the source rises 2 mm over 0.601 m: at y = 0 it is 0.3 × 2/0.601 mm
        // above the isocentre, at right angles to the line slightly less.
        let rise: f64 = 0.002 / 0.601;
        let expected = 0.3 * rise / (1.0 + rise * rise).sqrt();
        assert!((f.isocentre_offset_m - expected).abs() < TOL);
    }

    #[test]
    fn coincident_points_measure_from_the_point() {
        let a = Vector3::new(0.1, 0.2, 0.3);
        assert!((distance_to_line(&Vector3::zeros(), &a, &a) - a.norm()).abs() < TOL);
    }
}
