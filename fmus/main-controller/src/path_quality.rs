//! Beam and path quality, every communication step: each tool's distance from its intended
//! continuous path (not from the TrajectoryGenerator's reference, which itself leaves the
//! path between waypoints), the beam figures against their plan, and the largest values so far
//! as a one-line summary. All in the world frame.
//!
//! The leader's intended path is the current phase's scenario shape; the follower's is that path
//! carried by the end-effector relation (eq. 4.2), which is how [`crate::phases::PhasePlan`]
//! builds the follower's waypoints in every algorithm. The beam needs an isocentre (the
//! scenario's `[environment] isocentre`) and a follower: a planned source-detector distance
//! |ee_relation_p| of zero is a one-robot scenario whose follower channel is closed by the
//! leader's own pose, and then the beam figures are 0 and `beam_defined` is false.

use crate::beam::{BeamFigures, beam_figures, distance_to_line};
use crate::follower::FollowerRelation;
use crate::intended_path::IntendedPath;
use crate::path::PathShape;
use crate::pose::Pose;
use nalgebra::Vector3;
use std::fmt::Write;
use std::sync::Arc;

/// Planned source-detector distances (m) below this mean no follower (see the module doc).
const MIN_BEAM_DISTANCE_M: f64 = 1e-6;

/// Room reserved for the summary text (bytes): the longest summary is ~150 bytes, so writing it
/// each step never grows the buffer.
const SUMMARY_CAPACITY: usize = 256;

/// What the beam is checked against, world frame.
#[derive(Debug, Clone, Copy, PartialEq)]
struct BeamPlan {
    isocentre_world_m: Vector3<f64>,
    /// Follower tool origin in the leader tool frame (m): |.| is the planned distance.
    relation_p_m: Vector3<f64>,
}

/// The intended paths of one phase, world frame.
#[derive(Debug, Clone, PartialEq)]
struct PhasePaths {
    leader: IntendedPath,
    follower: IntendedPath,
}

/// The figures of one step.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct QualityOutputs {
    /// Distance of the measured leader tool origin from its intended path (m).
    pub leader_path_deviation_m: f64,
    pub follower_path_deviation_m: f64,
    /// The closest points on the intended paths (m, world frame).
    pub leader_path_point_world_m: Vector3<f64>,
    pub follower_path_point_world_m: Vector3<f64>,
    /// Whether the beam figures below are defined (isocentre and follower present).
    pub beam_defined: bool,
    pub beam: BeamFigures,
    /// The isocentre's distance from the intended beam at the leader's closest path point (m):
    /// 0 where the plan aims the beam at the isocentre (the scan), larger while approaching.
    pub beam_isocentre_offset_planned_m: f64,
}

/// The largest values over the run so far (absolute values of the signed figures).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Largest {
    pub leader_path_deviation_m: f64,
    pub follower_path_deviation_m: f64,
    pub beam_distance_error_m: f64,
    pub beam_axis_angle_error_rad: f64,
    /// |isocentre offset − planned isocentre offset| (m).
    pub beam_isocentre_offset_error_m: f64,
}

impl Largest {
    const COUNT: usize = 5;

    fn as_array(&self) -> [f64; Self::COUNT] {
        [
            self.leader_path_deviation_m,
            self.follower_path_deviation_m,
            self.beam_distance_error_m,
            self.beam_axis_angle_error_rad,
            self.beam_isocentre_offset_error_m,
        ]
    }

    fn from_array(x: [f64; Self::COUNT]) -> Self {
        Self {
            leader_path_deviation_m: x[0],
            follower_path_deviation_m: x[1],
            beam_distance_error_m: x[2],
            beam_axis_angle_error_rad: x[3],
            beam_isocentre_offset_error_m: x[4],
        }
    }
}

/// The per-step monitor.
#[derive(Debug)]
pub struct PathQuality {
    /// Per phase, shared by FMU-state snapshots.
    paths: Arc<[PhasePaths]>,
    leader_base_world: Pose,
    follower_base_world: Pose,
    beam: Option<BeamPlan>,
    outputs: QualityOutputs,
    largest: Largest,
    summary: String,
    scratch: String,
    /// Counts the changes of `summary` (the FMU writes the String output only when it changed).
    summary_revision: u64,
    /// False in a one-robot scenario: the follower is not measured or reported.
    follower_present: bool,
}

/// A clone (an FMU-state snapshot) keeps the summary buffers' full capacity, so stepping on from
/// a restored state allocates nothing either.
impl Clone for PathQuality {
    fn clone(&self) -> Self {
        let buffer = |text: &str| {
            let mut b = String::with_capacity(SUMMARY_CAPACITY.max(text.len()));
            b.push_str(text);
            b
        };
        Self {
            paths: Arc::clone(&self.paths),
            leader_base_world: self.leader_base_world,
            follower_base_world: self.follower_base_world,
            beam: self.beam,
            outputs: self.outputs,
            largest: self.largest,
            summary: buffer(&self.summary),
            scratch: buffer(""),
            summary_revision: self.summary_revision,
            follower_present: self.follower_present,
        }
    }
}

impl PathQuality {
    /// `paths`: each phase's leader path (leader base frame); `relation`: the two bases and the
    /// end-effector relation; `leader_base_world`: the leader base in the world;
    /// `isocentre_world_m`: the scenario's isocentre, if it has one.
    pub fn new(
        paths: &[PathShape],
        relation: &FollowerRelation,
        leader_base_world: &Pose,
        isocentre_world_m: Option<[f64; 3]>,
    ) -> Self {
        let ee = relation.follower_ee_in_leader_ee;
        let paths: Vec<PhasePaths> = paths
            .iter()
            .map(|shape| {
                let leader = IntendedPath::from_shape(shape);
                PhasePaths {
                    follower: leader.carried(&ee).transformed(leader_base_world),
                    leader: leader.transformed(leader_base_world),
                }
            })
            .collect();
        let beam = isocentre_world_m
            .filter(|_| ee.translation.vector.norm() >= MIN_BEAM_DISTANCE_M)
            .map(|c| BeamPlan {
                isocentre_world_m: Vector3::from(c),
                relation_p_m: ee.translation.vector,
            });
        // Before the first step nothing is measured yet: the closest points start where the
        // intended paths do (every robot starts on its path, thesis 4.1.4), not at the world
        // origin, so a drawing of the intended path does not begin with a jump from (0, 0, 0).
        let start_of = |path: &IntendedPath| {
            path.pieces()
                .first()
                .map_or_else(Vector3::zeros, |piece| piece.position_m(0.0))
        };
        let outputs = QualityOutputs {
            leader_path_point_world_m: paths
                .first()
                .map_or_else(Vector3::zeros, |p| start_of(&p.leader)),
            follower_path_point_world_m: paths
                .first()
                .map_or_else(Vector3::zeros, |p| start_of(&p.follower)),
            ..QualityOutputs::default()
        };
        Self {
            paths: paths.into(),
            leader_base_world: *leader_base_world,
            follower_base_world: leader_base_world * relation.follower_base_in_leader_base,
            beam,
            outputs,
            largest: Largest::default(),
            summary: String::with_capacity(SUMMARY_CAPACITY),
            scratch: String::with_capacity(SUMMARY_CAPACITY),
            summary_revision: 0,
            follower_present: true,
        }
    }

    /// The same monitor for a one-robot scenario: no follower measured or reported, no beam.
    pub fn without_follower(mut self) -> Self {
        self.follower_present = false;
        self.beam = None;
        self.outputs.follower_path_point_world_m = Vector3::zeros();
        self
    }

    pub fn outputs(&self) -> &QualityOutputs {
        &self.outputs
    }

    pub fn largest(&self) -> &Largest {
        &self.largest
    }

    /// The largest values as one line; empty before the first step.
    pub fn summary(&self) -> &str {
        &self.summary
    }

    pub fn summary_revision(&self) -> u64 {
        self.summary_revision
    }

    /// Whether the beam figures are defined.
    pub fn beam_defined(&self) -> bool {
        self.beam.is_some()
    }

    /// Measures the tools (each in its own base frame) against the intended paths of phase
    /// `phase_index` (0-based; clamped to the last). Allocates nothing.
    pub fn update(
        &mut self,
        phase_index: usize,
        leader_tool_base: &Pose,
        follower_tool_base: &Pose,
    ) {
        let Some(paths) = self
            .paths
            .get(phase_index.min(self.paths.len().saturating_sub(1)))
        else {
            return;
        };
        let leader = self.leader_base_world * leader_tool_base;
        let follower = self.follower_base_world * follower_tool_base;
        let on_leader = paths.leader.closest(&leader.translation.vector);
        let o = &mut self.outputs;
        o.leader_path_deviation_m = on_leader.distance_m;
        o.leader_path_point_world_m = on_leader.point_m;
        if self.follower_present {
            let on_follower = paths.follower.closest(&follower.translation.vector);
            o.follower_path_deviation_m = on_follower.distance_m;
            o.follower_path_point_world_m = on_follower.point_m;
        }
        o.beam_defined = self.beam.is_some();
        if let Some(plan) = &self.beam {
            o.beam = beam_figures(
                &leader,
                &follower,
                plan.relation_p_m.norm(),
                &plan.isocentre_world_m,
            );
            // The intended beam where the leader is: its intended pose there and the detector
            // the relation puts in front of it.
            let intended = paths.leader.pose_at(&on_leader);
            let intended_detector = intended * nalgebra::Point3::from(plan.relation_p_m);
            o.beam_isocentre_offset_planned_m = distance_to_line(
                &plan.isocentre_world_m,
                &intended.translation.vector,
                &intended_detector.coords,
            );
        }
        let before = self.largest;
        let l = &mut self.largest;
        l.leader_path_deviation_m = l.leader_path_deviation_m.max(o.leader_path_deviation_m);
        l.follower_path_deviation_m = l.follower_path_deviation_m.max(o.follower_path_deviation_m);
        if o.beam_defined {
            l.beam_distance_error_m = l.beam_distance_error_m.max(o.beam.distance_error_m.abs());
            l.beam_axis_angle_error_rad = l
                .beam_axis_angle_error_rad
                .max(o.beam.axis_angle_error_rad.abs());
            l.beam_isocentre_offset_error_m = l
                .beam_isocentre_offset_error_m
                .max((o.beam.isocentre_offset_m - o.beam_isocentre_offset_planned_m).abs());
        }
        // The text is a function of the largest values: format it only when one grew (or
        // before the first text), not at every step (float formatting is most of a step's
        // cost otherwise).
        if self.largest != before || self.summary.is_empty() {
            self.refresh_summary();
        }
    }

    /// Rewrites the summary from the largest values (into the spare buffer, swapped in when
    /// the text changed: no allocation once both buffers have their capacity).
    fn refresh_summary(&mut self) {
        let l = self.largest;
        self.scratch.clear();
        // Writing into a String cannot fail.
        let _ = if self.follower_present {
            write!(
                self.scratch,
                "largest path deviation leader {:.3} mm, follower {:.3} mm; ",
                l.leader_path_deviation_m * 1e3,
                l.follower_path_deviation_m * 1e3
            )
        } else {
            write!(
                self.scratch,
                "largest path deviation {:.3} mm (one robot); ",
                l.leader_path_deviation_m * 1e3
            )
        };
        let _ = if self.beam.is_some() {
            write!(
                self.scratch,
                "beam distance error {:.3} mm, axis angle error {:.4} deg, isocentre offset error {:.3} mm",
                l.beam_distance_error_m * 1e3,
                l.beam_axis_angle_error_rad.to_degrees(),
                l.beam_isocentre_offset_error_m * 1e3
            )
        } else {
            write!(
                self.scratch,
                "no beam figures (no [environment] isocentre, or no follower)"
            )
        };
        if self.scratch != self.summary {
            std::mem::swap(&mut self.scratch, &mut self.summary);
            self.summary_revision += 1;
        }
    }

    /// Numbers of the FMU state: the step's figures and the largest values.
    pub const STATE_NUMBERS: usize = 12 + Largest::COUNT;

    pub fn save_state(&self) -> [f64; Self::STATE_NUMBERS] {
        let o = &self.outputs;
        let l = self.largest.as_array();
        let p = &o.leader_path_point_world_m;
        let q = &o.follower_path_point_world_m;
        [
            o.leader_path_deviation_m,
            o.follower_path_deviation_m,
            p.x,
            p.y,
            p.z,
            q.x,
            q.y,
            q.z,
            o.beam.distance_m,
            o.beam.axis_angle_error_rad,
            o.beam.isocentre_offset_m,
            o.beam_isocentre_offset_planned_m,
            l[0],
            l[1],
            l[2],
            l[3],
            l[4],
        ]
    }

    /// Restores [`Self::save_state`]'s numbers (the distance error follows from the distance
    /// and the plan).
    pub fn load_state(&mut self, x: &[f64; Self::STATE_NUMBERS]) {
        let o = &mut self.outputs;
        o.leader_path_deviation_m = x[0];
        o.follower_path_deviation_m = x[1];
        o.leader_path_point_world_m = Vector3::new(x[2], x[3], x[4]);
        o.follower_path_point_world_m = Vector3::new(x[5], x[6], x[7]);
        o.beam_defined = self.beam.is_some();
        if let Some(plan) = &self.beam {
            o.beam = BeamFigures {
                distance_m: x[8],
                distance_error_m: x[8] - plan.relation_p_m.norm(),
                axis_angle_error_rad: x[9],
                isocentre_offset_m: x[10],
            };
            o.beam_isocentre_offset_planned_m = x[11];
        }
        self.largest = Largest::from_array([x[12], x[13], x[14], x[15], x[16]]);
        self.refresh_summary();
        self.summary_revision += 1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pose::pose_from_p_rpy;
    use nalgebra::{Unit, UnitQuaternion};
    use std::f64::consts::PI;

    // The geometry is exact at the 0.1-1 m scale; 1e-12 m covers rounding through the few
    // frame changes between the world and the bases.
    const TOL_M: f64 = 1e-12;
    const ISOCENTRE: [f64; 3] = [0.0, 0.0, 1.05];

    fn leader_base() -> Pose {
        pose_from_p_rpy([0.0, -0.8, 0.75], [0.0, 0.0, PI / 2.0])
    }

    fn relation() -> FollowerRelation {
        FollowerRelation::from_world_bases(
            &leader_base(),
            &pose_from_p_rpy([0.0, 0.8, 0.75], [0.0, 0.0, -PI / 2.0]),
            pose_from_p_rpy([0.0, 0.0, 0.6], [PI, 0.0, 0.0]),
        )
    }

    /// The source 0.3 m from the isocentre looking at it along world +y, `lift` m higher.
    fn source_world(lift: f64) -> Pose {
        pose_from_p_rpy([0.0, -0.3, 1.05 + lift], [-PI / 2.0, 0.0, 0.0])
    }

    /// Towards: 0.15 m straight down to the source pose; around: 0.8 rad about the table axis
    /// (world x) through the isocentre. Shapes in the leader base frame.
    fn shapes() -> Vec<PathShape> {
        let to_base = leader_base().inverse();
        let start = to_base * source_world(0.15);
        let end = to_base * source_world(0.0);
        let axis = Unit::new_normalize(to_base.rotation * Vector3::x());
        let center = to_base * nalgebra::Point3::from(Vector3::from(ISOCENTRE));
        vec![
            PathShape::Line { start, end },
            PathShape::Arc {
                start: end,
                center_m: center.coords,
                axis,
                angle_rad: 0.8,
            },
        ]
    }

    /// Both tools exactly where the plan puts them for a source at `source` (world).
    fn planned_tools(source: &Pose) -> (Pose, Pose) {
        let rel = relation();
        let leader = leader_base().inverse() * source;
        (leader, rel.follower_pose(&leader))
    }

    fn monitor(isocentre: Option<[f64; 3]>) -> PathQuality {
        PathQuality::new(&shapes(), &relation(), &leader_base(), isocentre)
    }

    #[test]
    fn before_the_first_step_the_closest_points_are_the_path_starts() {
        let q = monitor(Some(ISOCENTRE));
        let PathShape::Line { start, .. } = &shapes()[0] else {
            panic!("the first test shape is a line")
        };
        let leader_start = (leader_base() * start).translation.vector;
        let follower_start = (leader_base() * start * relation().follower_ee_in_leader_ee)
            .translation
            .vector;
        let o = q.outputs();
        assert!((o.leader_path_point_world_m - leader_start).norm() < TOL_M);
        assert!((o.follower_path_point_world_m - follower_start).norm() < TOL_M);
        assert!(
            leader_start.norm() > 0.1,
            "the test path must not start at the origin"
        );
    }

    #[test]
    fn tools_on_the_plan_have_no_deviation_and_a_perfect_beam() {
        let mut q = monitor(Some(ISOCENTRE));
        // Halfway along the arc: the source turned by 0.4 rad about world x through the isocentre.
        let turn = pose_from_p_rpy(ISOCENTRE, [0.4, 0.0, 0.0])
            * pose_from_p_rpy([-ISOCENTRE[0], -ISOCENTRE[1], -ISOCENTRE[2]], [0.0; 3]);
        let (l, f) = planned_tools(&(turn * source_world(0.0)));
        q.update(1, &l, &f);
        let o = *q.outputs();
        assert!(o.leader_path_deviation_m < TOL_M && o.follower_path_deviation_m < TOL_M);
        assert!(o.beam_defined);
        assert!((o.beam.distance_m - 0.6).abs() < TOL_M && o.beam.distance_error_m.abs() < TOL_M);
        assert!(o.beam.axis_angle_error_rad.abs() < 1e-12);
        assert!(o.beam.isocentre_offset_m < TOL_M && o.beam_isocentre_offset_planned_m < TOL_M);
        let world_source = (turn * source_world(0.0)).translation.vector;
        assert!((o.leader_path_point_world_m - world_source).norm() < TOL_M);
    }

    #[test]
    fn approaching_the_offset_is_the_plans_and_a_displaced_tool_is_measured() {
        let mut q = monitor(Some(ISOCENTRE));
        // 0.05 m above the scan start on the way down: the beam passes the isocentre 0.05 m off.
        let (l, f) = planned_tools(&source_world(0.05));
        q.update(0, &l, &f);
        let o = *q.outputs();
        assert!(o.leader_path_deviation_m < TOL_M && o.follower_path_deviation_m < TOL_M);
        assert!((o.beam.isocentre_offset_m - 0.05).abs() < TOL_M);
        assert!((o.beam_isocentre_offset_planned_m - 0.05).abs() < TOL_M);
        assert!(q.largest().beam_isocentre_offset_error_m < TOL_M);
        // The source 0.4 mm along world x (across its vertical path): the leader deviates by
        // 0.4 mm, the beam is 0.4 mm longer at right angles... its length grows by
        // sqrt(0.6² + 0.0004²) - 0.6, and the tools still face each other exactly.
        let shifted = pose_from_p_rpy([0.0004, 0.0, 0.0], [0.0; 3]) * source_world(0.05);
        let l2 = leader_base().inverse() * shifted;
        q.update(0, &l2, &f);
        let o = *q.outputs();
        assert!((o.leader_path_deviation_m - 0.0004).abs() < TOL_M);
        assert!(o.follower_path_deviation_m < TOL_M);
        let expected = (0.6f64.powi(2) + 0.0004f64.powi(2)).sqrt() - 0.6;
        assert!((o.beam.distance_error_m - expected).abs() < TOL_M);
        assert!(o.beam.axis_angle_error_rad.abs() < 1e-12);
        assert!((q.largest().leader_path_deviation_m - 0.0004).abs() < TOL_M);
        assert!(
            q.summary().starts_with(
                "largest path deviation leader 0.400 mm, follower 0.000 mm; beam distance error 0.000 mm"
            ),
            "{}",
            q.summary()
        );
        // Back on the plan: the largest values stay.
        q.update(0, &l, &f);
        assert!(q.outputs().leader_path_deviation_m < TOL_M);
        assert!((q.largest().leader_path_deviation_m - 0.0004).abs() < TOL_M);
    }

    #[test]
    fn a_tilted_detector_shows_in_the_axis_angle_and_not_in_the_leader() {
        let mut q = monitor(Some(ISOCENTRE));
        let (l, f) = planned_tools(&source_world(0.0));
        let tilted = Pose::from_parts(
            f.translation,
            // about the follower base z (world z): across the beam (world y)
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 0.002) * f.rotation,
        );
        q.update(1, &l, &tilted);
        let o = *q.outputs();
        assert!((o.beam.axis_angle_error_rad - 0.002).abs() < 1e-12);
        assert!(o.leader_path_deviation_m < TOL_M && o.follower_path_deviation_m < TOL_M);
        assert!(
            q.summary().contains("axis angle error 0.1146 deg"),
            "{}",
            q.summary()
        );
    }

    #[test]
    fn without_an_isocentre_or_a_follower_there_is_no_beam() {
        let mut q = monitor(None);
        let (l, f) = planned_tools(&source_world(0.0));
        q.update(1, &l, &f);
        assert!(!q.outputs().beam_defined && !q.beam_defined());
        assert_eq!(q.outputs().beam, BeamFigures::default());
        assert!(
            q.summary()
                .ends_with("no beam figures (no [environment] isocentre, or no follower)")
        );
        // One robot: the ideal follower has the zero relation.
        let one =
            FollowerRelation::from_world_bases(&leader_base(), &leader_base(), Pose::identity());
        let q = PathQuality::new(&shapes(), &one, &leader_base(), Some(ISOCENTRE));
        assert!(!q.beam_defined());
    }

    #[test]
    fn the_summary_is_rewritten_only_when_its_text_changes() {
        let mut q = monitor(Some(ISOCENTRE));
        assert_eq!(q.summary(), "");
        let (l, f) = planned_tools(&source_world(0.0));
        q.update(1, &l, &f);
        let first = q.summary_revision();
        q.update(1, &l, &f);
        assert_eq!(q.summary_revision(), first);
        let shifted = pose_from_p_rpy([0.002, 0.0, 0.0], [0.0; 3]) * source_world(0.0);
        q.update(1, &(leader_base().inverse() * shifted), &f);
        assert_eq!(q.summary_revision(), first + 1);
    }

    #[test]
    fn state_round_trip_restores_outputs_and_summary() {
        let mut q = monitor(Some(ISOCENTRE));
        let shifted = pose_from_p_rpy([0.0003, 0.0, 0.0002], [0.0; 3]) * source_world(0.02);
        let (_, f) = planned_tools(&source_world(0.02));
        q.update(0, &(leader_base().inverse() * shifted), &f);
        let saved = q.save_state();
        let (outputs, summary) = (*q.outputs(), q.summary().to_string());
        let mut fresh = monitor(Some(ISOCENTRE));
        fresh.load_state(&saved);
        assert_eq!(*fresh.outputs(), outputs);
        assert_eq!(fresh.summary(), summary);
        assert_eq!(fresh.largest(), q.largest());
    }
}
