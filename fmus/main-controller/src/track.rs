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
    /// Base-frame acceleration per squared progress rate at each waypoint (m per m²): at a
    /// constant rate `w` the path alone needs `w² · acceleration_per_progress_sq[i]` (the
    /// centripetal part on curves). Zero at the ends.
    pub acceleration_per_progress_sq: Vec<Vector3<f64>>,
    /// Angular counterpart (rad per m²).
    pub angular_acceleration_per_progress_sq: Vec<Vector3<f64>>,
    /// Path length of each segment (m): chord lengthened for the turn of the tangents.
    pub segment_m: Vec<f64>,
    /// Path curvature at each waypoint (1/m): turn angle between the adjacent chords divided by
    /// their mean length; 0 at the ends.
    pub curvature_per_m: Vec<f64>,
}

impl Track {
    /// A track whose progress parameter is its own path length.
    pub fn own(waypoints: Vec<Pose>) -> Self {
        let tangents = unit_tangents(&waypoints);
        let segment_m = arc_lengths(&waypoints, &tangents);
        let progress = cumulative(&segment_m);
        Self::with_progress(waypoints, progress, tangents, segment_m)
    }

    /// A track driven by another track's progress parameter (same number of waypoints).
    pub fn slaved(waypoints: Vec<Pose>, master_progress_m: &[f64]) -> Self {
        let tangents = unit_tangents(&waypoints);
        Self::slaved_with_tangents(waypoints, tangents, master_progress_m)
    }

    /// [`Track::own`] with the unit tangents given (see [`split_waypoints`]).
    pub fn own_with_tangents(waypoints: Vec<Pose>, tangents: Vec<Vector3<f64>>) -> Self {
        let segment_m = arc_lengths(&waypoints, &tangents);
        let progress = cumulative(&segment_m);
        Self::with_progress(waypoints, progress, tangents, segment_m)
    }

    /// [`Track::slaved`] with the unit tangents given (see [`split_waypoints`]).
    pub fn slaved_with_tangents(
        waypoints: Vec<Pose>,
        tangents: Vec<Vector3<f64>>,
        master_progress_m: &[f64],
    ) -> Self {
        assert_eq!(
            waypoints.len(),
            master_progress_m.len(),
            "slaved track needs one progress value per waypoint"
        );
        let segment_m = arc_lengths(&waypoints, &tangents);
        Self::with_progress(waypoints, master_progress_m.to_vec(), tangents, segment_m)
    }

    fn with_progress(
        waypoints: Vec<Pose>,
        progress_m: Vec<f64>,
        tangents: Vec<Vector3<f64>>,
        segment_m: Vec<f64>,
    ) -> Self {
        let n = waypoints.len();
        let mut velocity = Vec::with_capacity(n);
        let mut omega = Vec::with_capacity(n);
        let mut curvature = Vec::with_capacity(n);
        for i in 0..n {
            let (a, b) = (i.saturating_sub(1), (i + 1).min(n - 1));
            // Own path length and progress between the neighbours: their ratio is the speed per
            // unit progress rate (1 on an own track).
            let own: f64 = segment_m[a..b].iter().sum();
            let ds = progress_m[b] - progress_m[a];
            velocity.push(tangents[i] * (own / ds));
            omega.push(rotation_vector_base(&waypoints[a].rotation, &waypoints[b].rotation) / ds);
            curvature.push(if i == 0 || i == n - 1 {
                0.0
            } else {
                tangents[a].angle(&tangents[b]) / own
            });
        }
        let mut acceleration = vec![Vector3::zeros(); n];
        let mut angular_acceleration = vec![Vector3::zeros(); n];
        for i in 1..n.saturating_sub(1) {
            let ds = progress_m[i + 1] - progress_m[i - 1];
            acceleration[i] = (velocity[i + 1] - velocity[i - 1]) / ds;
            angular_acceleration[i] = (omega[i + 1] - omega[i - 1]) / ds;
        }
        // Next to the ends the neighbours' values are one-sided; use the interior estimate.
        if n >= 4 {
            acceleration[1] = acceleration[2];
            acceleration[n - 2] = acceleration[n - 3];
            angular_acceleration[1] = angular_acceleration[2];
            angular_acceleration[n - 2] = angular_acceleration[n - 3];
        }
        Self {
            waypoints,
            progress_m,
            velocity_per_progress: velocity,
            omega_per_progress: omega,
            acceleration_per_progress_sq: acceleration,
            angular_acceleration_per_progress_sq: angular_acceleration,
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

/// Inserts points inside segments: `splits` holds (segment k, fraction u in (0, 1)) sorted by k
/// then u. A point's position is the cubic Hermite curve through the segment's end points with
/// their tangents (scaled by the segment's arc length: exact on a line, within ~1e-7 of the
/// radius on the arcs we resample), its orientation the slerp at u; its tangent the curve's.
/// The original waypoints keep the tangents they had, so the inserted points change nothing of
/// the path they lie on. Returns the waypoints, their unit tangents and which were inserted.
pub fn split_waypoints(
    waypoints: &[Pose],
    splits: &[(usize, f64)],
) -> (Vec<Pose>, Vec<Vector3<f64>>, Vec<bool>) {
    split_waypoints_with(waypoints, &unit_tangents(waypoints), splits)
}

/// [`split_waypoints`] with the waypoints' unit tangents given.
pub fn split_waypoints_with(
    waypoints: &[Pose],
    tangents: &[Vector3<f64>],
    splits: &[(usize, f64)],
) -> (Vec<Pose>, Vec<Vector3<f64>>, Vec<bool>) {
    let n = waypoints.len() + splits.len();
    let (mut out, mut out_t, mut inserted) = (
        Vec::with_capacity(n),
        Vec::with_capacity(n),
        Vec::with_capacity(n),
    );
    let mut next = splits.iter().peekable();
    for k in 0..waypoints.len() {
        out.push(waypoints[k]);
        out_t.push(tangents[k]);
        inserted.push(false);
        while let Some(&&(seg, u)) = next.peek() {
            if seg != k {
                break;
            }
            next.next();
            let (a, b) = (&waypoints[k], &waypoints[k + 1]);
            let (pa, pb) = (a.translation.vector, b.translation.vector);
            let len = arc_from_chord((pb - pa).norm(), tangents[k].angle(&tangents[k + 1]));
            let (ta, tb) = (tangents[k] * len, tangents[k + 1] * len);
            let (u2, u3) = (u * u, u * u * u);
            let p = pa * (2.0 * u3 - 3.0 * u2 + 1.0)
                + ta * (u3 - 2.0 * u2 + u)
                + pb * (-2.0 * u3 + 3.0 * u2)
                + tb * (u3 - u2);
            let dp = pa * (6.0 * u2 - 6.0 * u)
                + ta * (3.0 * u2 - 4.0 * u + 1.0)
                + pb * (-6.0 * u2 + 6.0 * u)
                + tb * (3.0 * u2 - 2.0 * u);
            let rotation = a.rotation.slerp(&b.rotation, u);
            out.push(Pose::from_parts(p.into(), rotation));
            out_t.push(dp.try_normalize(1e-12).unwrap_or(tangents[k]));
            inserted.push(true);
        }
    }
    (out, out_t, inserted)
}

/// Unit path tangent at each waypoint: the central difference of the neighbours; at the ends the
/// derivative of the parabola through the last three waypoints (exact on a line, second order on
/// a curve, where the end chord's direction is off by half the turn of the end segment).
fn unit_tangents(waypoints: &[Pose]) -> Vec<Vector3<f64>> {
    let n = waypoints.len();
    assert!(n >= 2, "a track needs at least two waypoints");
    let p = |i: usize| waypoints[i].translation.vector;
    let end_tangent = |a: Vector3<f64>, b: Vector3<f64>, c: Vector3<f64>| {
        // Quadratic through a (at 0), b (at h1), c (at h1 + h2), differentiated at 0.
        let (h1, h2) = ((b - a).norm(), (c - b).norm());
        let chord = (b - a).normalize();
        if !(h1 > 1e-12 && h2 > 1e-12) {
            return chord;
        }
        let d = -a * ((2.0 * h1 + h2) / (h1 * (h1 + h2))) + b * ((h1 + h2) / (h1 * h2))
            - c * (h1 / (h2 * (h1 + h2)));
        d.try_normalize(1e-12).unwrap_or(chord)
    };
    (0..n)
        .map(|i| {
            if n >= 3 && i == 0 {
                end_tangent(p(0), p(1), p(2))
            } else if n >= 3 && i == n - 1 {
                -end_tangent(p(n - 1), p(n - 2), p(n - 3))
            } else {
                let (a, b) = (i.saturating_sub(1), (i + 1).min(n - 1));
                (p(b) - p(a)).normalize()
            }
        })
        .collect()
}

/// Path length of each segment (m): the chord lengthened for the turn between the tangents at
/// its ends (exact for a circular arc).
fn arc_lengths(waypoints: &[Pose], tangents: &[Vector3<f64>]) -> Vec<f64> {
    waypoints
        .windows(2)
        .enumerate()
        .map(|(k, w)| {
            arc_from_chord(
                (w[1].translation.vector - w[0].translation.vector).norm(),
                tangents[k].angle(&tangents[k + 1]),
            )
        })
        .collect()
}

/// Length of a circular arc with chord `chord_m` whose end tangents differ by `turn_rad`.
pub fn arc_from_chord(chord_m: f64, turn_rad: f64) -> f64 {
    if turn_rad > 1e-9 {
        chord_m * (0.5 * turn_rad) / (0.5 * turn_rad).sin()
    } else {
        chord_m
    }
}

fn cumulative(lengths: &[f64]) -> Vec<f64> {
    let mut s = Vec::with_capacity(lengths.len() + 1);
    s.push(0.0);
    let mut total = 0.0;
    for l in lengths {
        total += l;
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
            (v.norm() - 1.0).abs() < 1e-12,
            "unit speed per unit of own path length"
        );
        // ω per metre of path = axis / radius
        assert!((t.omega_per_progress[i] - Vector3::x() / 0.3).norm() < 1e-9);
        assert!((t.curvature_per_m[i] - 1.0 / 0.3).abs() < 1e-9);
        // centripetal: towards the centre, 1/R per unit rate squared
        let a = t.acceleration_per_progress_sq[i];
        assert!(
            (a + r / 0.09).norm() < 1e-2 * a.norm(),
            "{a} vs {}",
            -r / 0.09
        );
    }
}
