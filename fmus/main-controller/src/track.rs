//! A robot's waypoints with the geometry the speed schedule and the velocity targets need,
//! measured against a progress parameter (m): the robot's own path length, or — for the perfect
//! transformation, where both robots share one clock — the leader's path length.

use crate::pose::{Pose, rotation_vector_base};
use nalgebra::Vector3;

#[derive(Debug, Clone)]
pub struct Track {
    pub waypoints: Vec<Pose>,
    /// Progress parameter at each waypoint (m, cumulative; 0 at the first).
    pub progress_m: Vec<f64>,
    /// Base-frame velocity per unit progress rate at each waypoint (m per m of progress): the
    /// velocity target (eq. 4.4) is `w * velocity_per_progress[i]` for a progress rate `w` (m/s).
    /// Central difference over the neighbours, so it is the path tangent (eq. 4.4 uses the chord
    /// to the next waypoint, which makes the velocity jump at every corner of a curved path).
    pub velocity_per_progress: Vec<Vector3<f64>>,
    /// Base-frame angular velocity per unit progress rate (rad per m), from the relative rotation
    /// between the neighbours (eq. 4.5 done on SO(3) instead of Euler-angle differences).
    pub omega_per_progress: Vec<Vector3<f64>>,
    /// Straight distance between consecutive waypoints (m), `len() - 1` entries.
    pub segment_m: Vec<f64>,
    /// Path curvature at each waypoint (1/m): turn angle between the adjacent chords divided by
    /// their mean length; 0 at the ends.
    pub curvature_per_m: Vec<f64>,
}

impl Track {
    /// A track whose progress parameter is its own path length.
    pub fn own(waypoints: Vec<Pose>) -> Self {
        let progress = cumulative_length(&waypoints);
        Self::with_progress(waypoints, progress)
    }

    /// A track driven by another track's progress parameter (same number of waypoints).
    pub fn slaved(waypoints: Vec<Pose>, master_progress_m: &[f64]) -> Self {
        assert_eq!(
            waypoints.len(),
            master_progress_m.len(),
            "slaved track needs one progress value per waypoint"
        );
        Self::with_progress(waypoints, master_progress_m.to_vec())
    }

    fn with_progress(waypoints: Vec<Pose>, progress_m: Vec<f64>) -> Self {
        let n = waypoints.len();
        assert!(n >= 2, "a track needs at least two waypoints");
        let p = |i: usize| waypoints[i].translation.vector;
        let mut velocity = Vec::with_capacity(n);
        let mut omega = Vec::with_capacity(n);
        let mut curvature = Vec::with_capacity(n);
        for i in 0..n {
            let (a, b) = (i.saturating_sub(1), (i + 1).min(n - 1));
            let ds = progress_m[b] - progress_m[a];
            velocity.push((p(b) - p(a)) / ds);
            omega.push(rotation_vector_base(&waypoints[a].rotation, &waypoints[b].rotation) / ds);
            curvature.push(if i == 0 || i == n - 1 {
                0.0
            } else {
                let (c0, c1) = (p(i) - p(i - 1), p(i + 1) - p(i));
                c0.angle(&c1) / (0.5 * (c0.norm() + c1.norm()))
            });
        }
        let segment_m = waypoints
            .windows(2)
            .map(|w| (w[1].translation.vector - w[0].translation.vector).norm())
            .collect();
        Self {
            waypoints,
            progress_m,
            velocity_per_progress: velocity,
            omega_per_progress: omega,
            segment_m,
            curvature_per_m: curvature,
        }
    }

    /// Index of the last waypoint.
    pub fn last(&self) -> usize {
        self.waypoints.len() - 1
    }

    /// Progress-parameter length of segment k (m).
    pub fn progress_segment_m(&self, k: usize) -> f64 {
        self.progress_m[k + 1] - self.progress_m[k]
    }
}

/// Cumulative straight-line length along the waypoints (m).
pub fn cumulative_length(waypoints: &[Pose]) -> Vec<f64> {
    let mut s = Vec::with_capacity(waypoints.len());
    let mut total = 0.0;
    s.push(0.0);
    for w in waypoints.windows(2) {
        total += (w[1].translation.vector - w[0].translation.vector).norm();
        s.push(total);
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::path::PathShape;
    use crate::pose::pose_from_p_rpy;
    use std::f64::consts::PI;

    #[test]
    fn arc_tangent_and_angular_rate_are_those_of_the_rigid_rotation() {
        let start = pose_from_p_rpy([0.5, 0.0, 0.6], [PI, 0.0, 0.0]);
        let center = Vector3::new(0.5, 0.0, 0.3);
        let w = PathShape::Arc {
            start,
            center_m: center,
            axis: Vector3::x_axis(),
            angle_rad: 1.0,
        }
        .resample(0.03)
        .unwrap();
        let t = Track::own(w);
        let i = 5;
        let r = t.waypoints[i].translation.vector - center;
        let tangent = Vector3::x().cross(&r).normalize();
        let v = t.velocity_per_progress[i];
        assert!((v.normalize() - tangent).norm() < 1e-9);
        assert!(
            (v.norm() - (0.05f64).cos()).abs() < 1e-3,
            "central chord over two chords: cos(half the turn)"
        );
        // ω per metre of path = axis / radius
        assert!((t.omega_per_progress[i] - Vector3::x() / 0.3).norm() < 2e-3 / 0.3);
        assert!((t.curvature_per_m[i] - 1.0 / 0.3).abs() < 1e-2);
    }
}
