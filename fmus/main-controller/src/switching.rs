//! Waypoint switching (thesis §4.2.1, eq. 4.3; §4.2.2, eq. 4.4-4.5).
//!
//! A robot has reached its target waypoint when its measured tool position is within the
//! tolerance (1 mm) of it, or has crossed the waypoint's normal plane within the tolerance of the
//! path ([`crossed`]). The next segment then starts from the *reference* at that moment plus
//! a bump of one communication step of travel (eq. 4.3): the reference at the hit is the one of
//! this communication point, the new segment is evaluated from the next one on, so starting at
//! the reference itself would repeat one sample (the flat step of Fig. 4.6b). Eq. 4.3 uses
//! V_EE/f along the chord; here the bump is the waypoint's scheduled twist times the actual step
//! size (variable communication steps allowed), which is eq. 4.3 when the speed is V_EE.

use crate::pose::{Pose, advance_by_twist};
use crate::segment::Twist;
use crate::track::Track;
use nalgebra::Vector3;

/// Thesis waypoint tolerance (m).
pub const DEFAULT_TOLERANCE_M: f64 = 1e-3;

/// Whether the measured tool position is within `tolerance_m` of the waypoint.
pub fn reached(measured: &Pose, waypoint: &Pose, tolerance_m: f64) -> bool {
    (measured.translation.vector - waypoint.translation.vector).norm() <= tolerance_m
}

/// Whether the measured tool has crossed the waypoint's normal plane (the plane through it
/// perpendicular to the path tangent `tangent`) within `tolerance_m` of the path: a tool that
/// lags along the path by more than the tolerance (unmodelled friction, a payload error) but
/// stays on it passes the waypoint here instead of never entering its sphere. A tool farther
/// than the tolerance from the path at the crossing has missed the waypoint.
pub fn crossed(measured: &Pose, waypoint: &Pose, tangent: &Vector3<f64>, tolerance_m: f64) -> bool {
    let Some(t) = tangent.try_normalize(1e-12) else {
        return false;
    };
    let d = measured.translation.vector - waypoint.translation.vector;
    let along = d.dot(&t);
    along >= 0.0 && (d - t * along).norm() <= tolerance_m
}

/// Velocity target at waypoint `i` for progress rate `w_m_s` (eq. 4.4 and 4.5, base frame).
pub fn waypoint_twist(track: &Track, i: usize, w_m_s: f64) -> Twist {
    Twist {
        v_m_s: track.velocity_per_progress[i] * w_m_s,
        omega_rad_s: track.omega_per_progress[i] * w_m_s,
    }
}

/// Acceleration the path needs at waypoint `i` at a constant progress rate `w_m_s`: zero along
/// the path (§4.2.3: the speed does not change at a waypoint), the centripetal part across it;
/// linear (m/s²) and angular (rad/s²), base frame.
pub fn waypoint_acceleration(track: &Track, i: usize, w_m_s: f64) -> (Vector3<f64>, Vector3<f64>) {
    let w2 = w_m_s * w_m_s;
    (
        track.acceleration_per_progress_sq[i] * w2,
        track.angular_acceleration_per_progress_sq[i] * w2,
    )
}

/// Start pose of the next segment: the reference at the hit advanced by the waypoint twist over
/// one communication step `h_s` (eq. 4.3).
pub fn bumped_start(reference_at_hit: &Pose, twist: &Twist, h_s: f64) -> Pose {
    advance_by_twist(reference_at_hit, &twist.v_m_s, &twist.omega_rad_s, h_s)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::path::PathShape;
    use crate::pose::pose_from_p_rpy;

    #[test]
    fn bump_is_one_step_of_travel_along_the_path_eq_4_3() {
        let a = pose_from_p_rpy([0.4, 0.0, 0.4], [0.0; 3]);
        let b = pose_from_p_rpy([0.4, 0.3, 0.8], [0.0; 3]);
        let track = Track::own(PathShape::Line { start: a, end: b }.resample(0.03).unwrap());
        let v_ee = 0.5;
        let f_hz = 1000.0;
        let twist = waypoint_twist(&track, 3, v_ee);
        let reference = track.waypoints[3];
        let start = bumped_start(&reference, &twist, 1.0 / f_hz);
        let bump = start.translation.vector - reference.translation.vector;
        // eq. 4.3: V_EE / f · (des − curr) / |des − curr|
        let chord = track.waypoints[4].translation.vector - track.waypoints[3].translation.vector;
        let expected = v_ee / f_hz * chord / chord.norm();
        assert!((bump - expected).norm() < 1e-15);
    }

    #[test]
    fn bump_turns_the_orientation_by_omega_dt() {
        let reference = pose_from_p_rpy([0.0; 3], [0.1, 0.2, 0.3]);
        let twist = Twist {
            v_m_s: Vector3::zeros(),
            omega_rad_s: Vector3::new(0.0, 0.0, 2.0),
        };
        let start = bumped_start(&reference, &twist, 0.001);
        assert!((start.rotation.angle_to(&reference.rotation) - 0.002).abs() < 1e-12);
    }

    #[test]
    fn crossing_the_normal_plane_near_the_path_counts_and_a_lateral_miss_does_not() {
        let w = pose_from_p_rpy([0.0; 3], [0.0; 3]);
        let t = Vector3::new(0.0, 0.0, 2.0);
        let at = |x: f64, z: f64| pose_from_p_rpy([x, 0.0, z], [0.0; 3]);
        // 3 mm behind: not yet; 0.1 mm past, 0.9 mm aside: crossed; 1.1 mm aside: missed.
        assert!(!crossed(&at(0.0, -3e-3), &w, &t, 1e-3));
        assert!(crossed(&at(0.9e-3, 0.1e-3), &w, &t, 1e-3));
        assert!(!crossed(&at(1.1e-3, 0.1e-3), &w, &t, 1e-3));
        assert!(crossed(&at(0.0, 0.02), &w, &t, 1e-3));
        assert!(!crossed(&at(0.0, 0.02), &w, &Vector3::zeros(), 1e-3));
    }

    #[test]
    fn tolerance_is_position_only() {
        let w = pose_from_p_rpy([0.0; 3], [0.0; 3]);
        let m = pose_from_p_rpy([0.0006, 0.0007, 0.0], [0.5, 0.0, 0.0]);
        assert!(reached(&m, &w, 1e-3));
        assert!(!reached(&m, &w, 0.9e-3));
    }
}
