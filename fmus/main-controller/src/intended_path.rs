//! The intended continuous tool paths: what the path-deviation outputs measure against. That is
//! the scenario's line, arc or waypoint polyline itself, not the waypoints resampled from it and
//! not the TrajectoryGenerator's reference interpolated between them.
//!
//! Every piece of a path has one form, so a follower's path (the leader's carried by the
//! end-effector relation, eq. 4.2) and a change of frame are the same kind of piece:
//! position(s) = origin + s·advance + turn(s)·arm and orientation(s) = turn(s)·rotation₀ for
//! s ∈ [0, 1], where turn(s) is the rotation by s·angle about `axis`. A leader line has no arm,
//! an arc no advance; a follower carried along a line whose orientation turns has both.

use crate::path::PathShape;
use crate::pose::Pose;
use nalgebra::{Isometry3, Point3, Translation3, Unit, UnitQuaternion, Vector3};

/// Sweeps (m) below this count as none: a line whose end orientation is its start's has a
/// rotation of ~1e-16 rad from rounding, which must not make its follower's path a curve. The
/// position error of treating such a piece as straight is below this bound, far below the µm
/// figures the outputs report.
const NEGLIGIBLE_SWEEP_M: f64 = 1e-12;

/// Coarse samples of a piece that both advances and turns (a follower carried along a line whose
/// orientation turns: a helix-like curve with no closed-form closest point). The turn of one
/// piece is at most π (slerp takes the short way), so 64 samples are < 3° of turn apart and the
/// distance has one minimum between the neighbours of the best sample.
const CURVE_SAMPLES: usize = 64;

/// Golden-section iterations refining the best coarse sample: the bracket of 2/63 of the piece
/// shrinks by 0.618⁶⁰ ≈ 3e-13, below any distance the outputs resolve.
const CURVE_REFINE_ITERATIONS: usize = 60;

/// One piece of an intended tool path (frame of the caller's choosing: the leader base when
/// built from a scenario shape, the world after [`PathPiece::transformed`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathPiece {
    origin_m: Vector3<f64>,
    advance_m: Vector3<f64>,
    arm_m: Vector3<f64>,
    axis: Unit<Vector3<f64>>,
    angle_rad: f64,
    rotation0: UnitQuaternion<f64>,
}

/// The closest point of a piece (or path) to a point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Closest {
    /// Index of the piece within its path (0 for a lone piece).
    pub piece: usize,
    /// Parameter on the piece, 0..1.
    pub s: f64,
    /// The closest point on the path (m, the path's frame).
    pub point_m: Vector3<f64>,
    /// Its distance from the given point (m).
    pub distance_m: f64,
}

impl PathPiece {
    /// A straight line from `start` to `end`, the orientation interpolated by slerp (as
    /// [`PathShape::Line`] and the waypoint polyline are).
    pub fn line(start: &Pose, end: &Pose) -> Self {
        let turn = end.rotation * start.rotation.inverse();
        let (axis, angle_rad) = turn.axis_angle().unwrap_or((Vector3::z_axis(), 0.0));
        Self {
            origin_m: start.translation.vector,
            advance_m: end.translation.vector - start.translation.vector,
            arm_m: Vector3::zeros(),
            axis,
            angle_rad,
            rotation0: start.rotation,
        }
    }

    /// `start` carried rigidly by `angle_rad` about `axis` through `center_m` ([`PathShape::Arc`]).
    pub fn arc(
        start: &Pose,
        center_m: &Vector3<f64>,
        axis: Unit<Vector3<f64>>,
        angle_rad: f64,
    ) -> Self {
        Self {
            origin_m: *center_m,
            advance_m: Vector3::zeros(),
            arm_m: start.translation.vector - center_m,
            axis,
            angle_rad,
            rotation0: start.rotation,
        }
    }

    /// The path of a frame fixed at `relation` in the moving frame (eq. 4.2: the follower tool
    /// in the leader tool frame).
    pub fn carried(&self, relation: &Pose) -> Self {
        Self {
            arm_m: self.arm_m + self.rotation0 * relation.translation.vector,
            rotation0: self.rotation0 * relation.rotation,
            ..*self
        }
    }

    /// The same piece seen from a frame in which the piece's frame sits at `frame`.
    pub fn transformed(&self, frame: &Pose) -> Self {
        let r = frame.rotation;
        Self {
            origin_m: frame.transform_point(&Point3::from(self.origin_m)).coords,
            advance_m: r * self.advance_m,
            arm_m: r * self.arm_m,
            axis: r * self.axis,
            angle_rad: self.angle_rad,
            rotation0: r * self.rotation0,
        }
    }

    fn turn(&self, s: f64) -> UnitQuaternion<f64> {
        UnitQuaternion::from_axis_angle(&self.axis, s * self.angle_rad)
    }

    /// Position (m) at parameter `s`.
    pub fn position_m(&self, s: f64) -> Vector3<f64> {
        self.origin_m + self.advance_m * s + self.turn(s) * self.arm_m
    }

    /// Pose at parameter `s`.
    pub fn pose_at(&self, s: f64) -> Pose {
        let turn = self.turn(s);
        Isometry3::from_parts(
            Translation3::from(self.origin_m + self.advance_m * s + turn * self.arm_m),
            turn * self.rotation0,
        )
    }

    /// The closest point of the piece to `x_m`: closed form for a straight piece and a
    /// circular arc, a bounded search for a piece that both advances and turns.
    pub fn closest(&self, x_m: &Vector3<f64>) -> Closest {
        let arm_radial = self.arm_m - self.axis.as_ref() * self.axis.dot(&self.arm_m);
        let sweep_m = arm_radial.norm() * self.angle_rad.abs();
        let s = if sweep_m < NEGLIGIBLE_SWEEP_M {
            // Straight: the turn leaves the arm (along the axis, or zero) where it is.
            let a = self.origin_m + self.arm_m;
            let d2 = self.advance_m.norm_squared();
            if d2 > 0.0 {
                ((x_m - a).dot(&self.advance_m) / d2).clamp(0.0, 1.0)
            } else {
                0.0
            }
        } else if self.advance_m.norm() < NEGLIGIBLE_SWEEP_M {
            self.arc_parameter(x_m, &arm_radial)
        } else {
            self.curve_parameter(x_m)
        };
        let point_m = self.position_m(s);
        Closest {
            piece: 0,
            s,
            point_m,
            distance_m: (x_m - point_m).norm(),
        }
    }

    /// Circular arc: the angle of `x_m` about the axis, within the swept angle, or the nearer end.
    fn arc_parameter(&self, x_m: &Vector3<f64>, arm_radial: &Vector3<f64>) -> f64 {
        let axis = self.axis.as_ref();
        let center = self.origin_m + axis * axis.dot(&self.arm_m);
        let u = arm_radial.normalize();
        let w = axis.cross(&u); // direction of a positive turn at s = 0
        let y = x_m - center;
        // Angle of x from the start, measured in the direction the arc turns, in [0, 2π).
        let phi = self.angle_rad.signum() * y.dot(&w).atan2(y.dot(&u));
        let phi = phi.rem_euclid(std::f64::consts::TAU);
        let sweep = self.angle_rad.abs();
        if phi <= sweep {
            phi / sweep
        } else {
            // Beyond the end: the nearer end (ties, e.g. x on the axis, go to the start).
            let to_start = (x_m - self.position_m(0.0)).norm();
            let to_end = (x_m - self.position_m(1.0)).norm();
            if to_end < to_start { 1.0 } else { 0.0 }
        }
    }

    /// A piece that advances and turns: the best of `CURVE_SAMPLES` samples, refined by golden
    /// section between its neighbours.
    fn curve_parameter(&self, x_m: &Vector3<f64>) -> f64 {
        let f = |s: f64| (x_m - self.position_m(s)).norm_squared();
        let last = (CURVE_SAMPLES - 1) as f64;
        let (best_k, _) = (0..CURVE_SAMPLES)
            .map(|k| (k, f(k as f64 / last)))
            .fold((0, f64::INFINITY), |b, c| if c.1 < b.1 { c } else { b });
        let mut lo = (best_k as f64 - 1.0).max(0.0) / last;
        let mut hi = (best_k as f64 + 1.0).min(last) / last;
        let ratio = (5f64.sqrt() - 1.0) / 2.0;
        let mut a = hi - ratio * (hi - lo);
        let mut b = lo + ratio * (hi - lo);
        let (mut fa, mut fb) = (f(a), f(b));
        for _ in 0..CURVE_REFINE_ITERATIONS {
            if fa < fb {
                hi = b;
                b = a;
                fb = fa;
                a = hi - ratio * (hi - lo);
                fa = f(a);
            } else {
                lo = a;
                a = b;
                fa = fb;
                b = lo + ratio * (hi - lo);
                fb = f(b);
            }
        }
        let refined = 0.5 * (lo + hi);
        let sampled = best_k as f64 / last;
        if f(refined) <= f(sampled) {
            refined
        } else {
            sampled
        }
    }
}

/// One phase's intended path of one tool: its pieces in order.
#[derive(Debug, Clone, PartialEq)]
pub struct IntendedPath {
    pieces: Vec<PathPiece>,
}

impl IntendedPath {
    /// The leader's path of a scenario shape (leader base frame). A polyline has one piece per
    /// pair of vertices; its vertex count is bounded by the resampling the phase already passed
    /// (at most `path::MAX_PATH_SAMPLES` waypoints, each piece at least one).
    pub fn from_shape(shape: &PathShape) -> Self {
        let pieces = match shape {
            PathShape::Line { start, end } => vec![PathPiece::line(start, end)],
            PathShape::Arc {
                start,
                center_m,
                axis,
                angle_rad,
            } => vec![PathPiece::arc(start, center_m, *axis, *angle_rad)],
            PathShape::Polyline { vertices } => vertices
                .windows(2)
                .map(|pair| PathPiece::line(&pair[0], &pair[1]))
                .collect(),
        };
        Self { pieces }
    }

    /// The path of a frame fixed at `relation` in the moving tool frame.
    pub fn carried(&self, relation: &Pose) -> Self {
        Self {
            pieces: self.pieces.iter().map(|p| p.carried(relation)).collect(),
        }
    }

    /// The path seen from a frame in which the path's frame sits at `frame`.
    pub fn transformed(&self, frame: &Pose) -> Self {
        Self {
            pieces: self.pieces.iter().map(|p| p.transformed(frame)).collect(),
        }
    }

    pub fn pieces(&self) -> &[PathPiece] {
        &self.pieces
    }

    /// The closest point of the whole path to `x_m` (the first piece wins a tie). Allocates
    /// nothing.
    pub fn closest(&self, x_m: &Vector3<f64>) -> Closest {
        let mut best = Closest {
            piece: 0,
            s: 0.0,
            point_m: *x_m,
            distance_m: f64::INFINITY,
        };
        for (k, piece) in self.pieces.iter().enumerate() {
            let c = piece.closest(x_m);
            if c.distance_m < best.distance_m {
                best = Closest { piece: k, ..c };
            }
        }
        best
    }

    /// The intended pose at a closest point.
    pub fn pose_at(&self, closest: &Closest) -> Pose {
        self.pieces[closest.piece].pose_at(closest.s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pose::pose_from_p_rpy;
    use std::f64::consts::PI;

    // Distances here are built from exact geometry of 0.1-1 m; 1e-12 m allows for rounding in
    // a few rotations and square roots at that scale.
    const TOL_M: f64 = 1e-12;

    /// The closest point by brute force: 200 001 samples of the piece (exact to ~1e-10 of the
    /// piece's length near the minimum, as the distance is flat there).
    fn brute_force(piece: &PathPiece, x: &Vector3<f64>) -> f64 {
        (0..=200_000)
            .map(|k| (x - piece.position_m(k as f64 / 200_000.0)).norm())
            .fold(f64::INFINITY, f64::min)
    }

    #[test]
    fn a_line_projects_inside_and_clamps_to_its_ends() {
        let a = pose_from_p_rpy([0.0, 0.0, 0.0], [0.0; 3]);
        let b = pose_from_p_rpy([1.0, 0.0, 0.0], [0.0; 3]);
        let line = PathPiece::line(&a, &b);
        let c = line.closest(&Vector3::new(0.3, 0.4, 0.0));
        assert!((c.s - 0.3).abs() < TOL_M && (c.distance_m - 0.4).abs() < TOL_M);
        let c = line.closest(&Vector3::new(-0.3, 0.4, 0.0));
        assert!(c.s == 0.0 && (c.distance_m - 0.5).abs() < TOL_M);
        let c = line.closest(&Vector3::new(1.3, 0.0, 0.4));
        assert!(c.s == 1.0 && (c.distance_m - 0.5).abs() < TOL_M);
    }

    #[test]
    fn an_arc_takes_the_angle_about_its_axis_or_the_nearer_end() {
        // Start at (0.3, 0, 0) about z through the origin, a quarter turn to (0, 0.3, 0).
        let start = pose_from_p_rpy([0.3, 0.0, 0.0], [0.0; 3]);
        let arc = PathPiece::arc(&start, &Vector3::zeros(), Vector3::z_axis(), PI / 2.0);
        // At 30° about z, 0.5 m from the axis and 0.1 m above the arc's plane.
        let x = Vector3::new(0.5 * (PI / 6.0).cos(), 0.5 * (PI / 6.0).sin(), 0.1);
        let c = arc.closest(&x);
        assert!((c.s - 1.0 / 3.0).abs() < TOL_M, "{}", c.s);
        assert!((c.distance_m - (0.2f64.powi(2) + 0.1f64.powi(2)).sqrt()).abs() < TOL_M);
        // At -30° (before the start) the start is nearer; at 150° the end is.
        let c = arc.closest(&Vector3::new(
            0.3 * (PI / 6.0).cos(),
            -0.3 * (PI / 6.0).sin(),
            0.0,
        ));
        assert_eq!(c.s, 0.0);
        let c = arc.closest(&Vector3::new(
            -0.3 * (PI / 6.0).cos(),
            0.3 * (PI / 6.0).sin(),
            0.0,
        ));
        assert_eq!(c.s, 1.0);
        // A negative angle turns the other way: -30° is inside a turn of -π/2.
        let back = PathPiece::arc(&start, &Vector3::zeros(), Vector3::z_axis(), -PI / 2.0);
        let c = back.closest(&Vector3::new(
            0.3 * (PI / 6.0).cos(),
            -0.3 * (PI / 6.0).sin(),
            0.0,
        ));
        assert!((c.s - 1.0 / 3.0).abs() < TOL_M && c.distance_m < TOL_M);
        // A full circle has no ends.
        let circle = PathPiece::arc(&start, &Vector3::zeros(), Vector3::z_axis(), 2.0 * PI);
        let c = circle.closest(&Vector3::new(0.0, -0.4, 0.0));
        assert!((c.s - 0.75).abs() < TOL_M && (c.distance_m - 0.1).abs() < TOL_M);
    }

    #[test]
    fn a_tilted_arc_off_centre_matches_brute_force() {
        let start = pose_from_p_rpy([0.5, 0.1, 0.4], [PI, 0.3, 0.0]);
        let axis = Unit::new_normalize(Vector3::new(0.3, -0.2, 1.0));
        let arc = PathPiece::arc(&start, &Vector3::new(0.45, 0.0, 0.3), axis, 1.2);
        for x in [
            Vector3::new(0.2, 0.3, 0.5),
            Vector3::new(0.6, -0.2, 0.1),
            Vector3::new(0.45, 0.0, 0.3),
        ] {
            let c = arc.closest(&x);
            // The brute force's sampling error: 1.2 rad × 0.2 m / 200 000 / 2 ≈ 6e-7 m along
            // the arc, squared over the radius ≈ 1e-12 m in distance.
            assert!(
                (c.distance_m - brute_force(&arc, &x)).abs() < 1e-10,
                "{x:?}"
            );
        }
    }

    #[test]
    fn the_arc_keeps_the_tool_pointing_like_path_shape_arc() {
        let start = pose_from_p_rpy([0.5, 0.0, 0.6], [PI, 0.0, 0.0]);
        let shape = PathShape::Arc {
            start,
            center_m: Vector3::new(0.5, 0.0, 0.3),
            axis: Vector3::x_axis(),
            angle_rad: PI / 2.0,
        };
        let waypoints = shape.resample(0.03).unwrap();
        let path = IntendedPath::from_shape(&shape);
        let n = waypoints.len() - 1;
        for (k, w) in waypoints.iter().enumerate() {
            let p = path.pieces()[0].pose_at(k as f64 / n as f64);
            assert!((p.translation.vector - w.translation.vector).norm() < TOL_M);
            assert!(p.rotation.angle_to(&w.rotation) < 1e-12);
        }
    }

    #[test]
    fn a_follower_carried_along_a_turning_line_is_a_curve_found_exactly() {
        // The leader turns by 0.8 rad about a tilted axis while moving 0.2 m; the follower sits
        // 0.6 m along the leader tool's z: its path bows away from the straight chord.
        let a = pose_from_p_rpy([0.4, 0.0, 0.5], [PI, 0.0, 0.0]);
        let b = pose_from_p_rpy([0.4, 0.2, 0.5], [PI, 0.5, 0.6]);
        let relation = pose_from_p_rpy([0.0, 0.0, 0.6], [PI, 0.0, 0.0]);
        let follower = PathPiece::line(&a, &b).carried(&relation);
        // Its poses are the leader's slerped pose times the relation.
        for s in [0.0, 0.25, 0.5, 1.0] {
            let leader = Isometry3::from_parts(
                Translation3::from(a.translation.vector.lerp(&b.translation.vector, s)),
                a.rotation.slerp(&b.rotation, s),
            );
            let expected = leader * relation;
            let got = follower.pose_at(s);
            assert!((got.translation.vector - expected.translation.vector).norm() < TOL_M);
            assert!(got.rotation.angle_to(&expected.rotation) < 1e-12);
        }
        for x in [
            Vector3::new(0.4, 0.1, 0.0),
            Vector3::new(0.2, -0.1, -0.2),
            Vector3::new(0.7, 0.4, 0.1),
        ] {
            let c = follower.closest(&x);
            // Brute-force sampling error (~0.6 m / 200 000 along the curve) squared over the
            // distance: < 1e-10 m.
            assert!(
                (c.distance_m - brute_force(&follower, &x)).abs() < 1e-10,
                "{x:?}"
            );
        }
    }

    #[test]
    fn a_constant_orientation_line_stays_a_line_when_carried_and_moved() {
        let a = pose_from_p_rpy([0.5, 0.0, 0.6], [PI, 1.1, -PI]);
        let b = pose_from_p_rpy([0.5, 0.0, 0.45], [PI, 1.1, -PI]);
        let relation = pose_from_p_rpy([0.0, 0.0, 0.6], [PI, 0.0, 0.0]);
        let base = pose_from_p_rpy([0.0, -0.8, 0.75], [0.0, 0.0, PI / 2.0]);
        let path = IntendedPath::from_shape(&PathShape::Line { start: a, end: b })
            .carried(&relation)
            .transformed(&base);
        let start = base * a * relation;
        let end = base * b * relation;
        let mid = 0.5 * (start.translation.vector + end.translation.vector);
        let normal = (end.translation.vector - start.translation.vector)
            .cross(&Vector3::x())
            .normalize();
        let c = path.closest(&(mid + normal * 0.002));
        assert!((c.distance_m - 0.002).abs() < TOL_M && (c.s - 0.5).abs() < 1e-9);
        assert!((c.point_m - mid).norm() < TOL_M);
    }

    #[test]
    fn a_polyline_measures_against_its_nearest_piece() {
        let a = pose_from_p_rpy([0.0, 0.0, 0.0], [0.0; 3]);
        let b = pose_from_p_rpy([0.1, 0.0, 0.0], [0.0; 3]);
        let c = pose_from_p_rpy([0.1, 0.1, 0.0], [0.0; 3]);
        let path = IntendedPath::from_shape(&PathShape::Polyline {
            vertices: vec![a, b, c],
        });
        let near_second = path.closest(&Vector3::new(0.103, 0.06, 0.0));
        assert_eq!(near_second.piece, 1);
        assert!((near_second.distance_m - 0.003).abs() < TOL_M);
        // Outside the corner: the corner itself, not the chord a-c the waypoints never take.
        let corner = path.closest(&Vector3::new(0.104, -0.003, 0.0));
        assert!((corner.point_m - b.translation.vector).norm() < TOL_M);
        assert!((corner.distance_m - 0.005).abs() < TOL_M);
    }
}
