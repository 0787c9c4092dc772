//! A trajectory as a sequence of phases (thesis §2.1: towards → around → away; §8: each phase with
//! its own leader-follower algorithm), each with its own speeds and accelerations per robot (§6).
//! Every phase ends at rest at its last waypoint, so the algorithm may change between phases.

use crate::follower::FollowerRelation;
use crate::leader_follower::Algorithm;
use crate::pose::Pose;
use crate::schedule::{ClockLimits, MotionLimits, Profile};
use crate::track::{Track, split_waypoints};
use nalgebra::Vector3;

/// A phase as described by the user (leader waypoints already resampled).
#[derive(Debug, Clone)]
pub struct Phase {
    pub name: String,
    pub algorithm: Algorithm,
    pub leader_limits: MotionLimits,
    pub follower_limits: MotionLimits,
    /// Leader end effector in the leader base (≥ 2 waypoints).
    pub leader_waypoints: Vec<Pose>,
}

/// The clocks of a phase.
#[derive(Debug, Clone)]
pub enum Clocks {
    /// One clock per robot (conventional, leaderless).
    Separate {
        leader: ClockLimits,
        follower: ClockLimits,
    },
    /// One clock on the leader's path length for both (perfect transformation).
    Shared(ClockLimits),
}

/// Everything precomputed for running one phase.
#[derive(Debug, Clone)]
pub struct PhasePlan {
    pub name: String,
    pub algorithm: Algorithm,
    pub leader: Track,
    pub follower: Track,
    pub clocks: Clocks,
    /// Per waypoint (both tracks): passed on time, not by a hit. These are the points the
    /// start-to-end profile adds where a speed change ends inside a waypoint segment (§4.2.4),
    /// so every start and stop uses the whole acceleration bound whatever the spacing.
    pub timed: Vec<bool>,
}

impl PhasePlan {
    /// `margin_m`: see [`ClockLimits::new`].
    pub fn new(
        phase: &Phase,
        relation: &FollowerRelation,
        profile: Profile,
        margin_m: f64,
    ) -> Self {
        Self::plan(phase, relation, profile, margin_m, true)
    }

    /// A plan for a one-robot scenario: the start-to-end profile follows the leader's clock
    /// alone (the follower track is kept only so that both tracks have the same waypoints).
    pub fn leader_only(
        phase: &Phase,
        relation: &FollowerRelation,
        profile: Profile,
        margin_m: f64,
    ) -> Self {
        Self::plan(phase, relation, profile, margin_m, false)
    }

    fn plan(
        phase: &Phase,
        relation: &FollowerRelation,
        profile: Profile,
        margin_m: f64,
        with_follower: bool,
    ) -> Self {
        let follower_waypoints = relation.follower_waypoints(&phase.leader_waypoints);
        // A single segment gets a midpoint first, so that its start and its stop can each be
        // split off below (a rest-to-rest move never cruises).
        let (leader_w, follower_w) = if phase.leader_waypoints.len() == 2 {
            (
                split_waypoints(&phase.leader_waypoints, &[(0, 0.5)]),
                split_waypoints(&follower_waypoints, &[(0, 0.5)]),
            )
        } else {
            (
                split_waypoints(&phase.leader_waypoints, &[]),
                split_waypoints(&follower_waypoints, &[]),
            )
        };
        let base = Self::build(phase, profile, margin_m, leader_w, follower_w);
        let splits = base.profile_splits(with_follower);
        if splits.is_empty() {
            return base;
        }
        // Insert the splits into the tracks as they are (waypoints and tangents kept).
        let leader_w = insert_into(&base.leader, &base.timed, &splits);
        let follower_w = insert_into(&base.follower, &base.timed, &splits);
        Self::build(phase, profile, margin_m, leader_w, follower_w)
    }

    fn build(
        phase: &Phase,
        profile: Profile,
        margin_m: f64,
        (leader_w, leader_t, timed): (Vec<Pose>, Vec<Vector3<f64>>, Vec<bool>),
        (follower_w, follower_t, _): (Vec<Pose>, Vec<Vector3<f64>>, Vec<bool>),
    ) -> Self {
        let leader = Track::own_with_tangents(leader_w, leader_t);
        let follower_limits = phase
            .algorithm
            .follower_limits(phase.leader_limits, phase.follower_limits);
        let (follower, clocks) = if phase.algorithm.shares_clock() {
            let follower = Track::slaved_with_tangents(follower_w, follower_t, &leader.progress_m);
            let clock = ClockLimits::new(
                profile,
                &[(&leader, phase.leader_limits), (&follower, follower_limits)],
                margin_m,
                &timed,
            );
            (follower, Clocks::Shared(clock))
        } else {
            let follower = Track::own_with_tangents(follower_w, follower_t);
            let clocks = Clocks::Separate {
                leader: ClockLimits::new(
                    profile,
                    &[(&leader, phase.leader_limits)],
                    margin_m,
                    &timed,
                ),
                follower: ClockLimits::new(
                    profile,
                    &[(&follower, follower_limits)],
                    margin_m,
                    &timed,
                ),
            };
            (follower, clocks)
        };
        Self {
            name: phase.name.clone(),
            algorithm: phase.algorithm,
            leader,
            follower,
            clocks,
            timed,
        }
    }

    /// Where the nominal schedule (scale 1, a stop only at the end) changes speed by less than
    /// a segment allows: the speed change is moved into the part of the segment it needs at the
    /// full bound, the rest cruises. Returns (segment, fraction of its progress) sorted, for
    /// every clock; fractions closer than 2 % to a waypoint or to each other are dropped.
    fn profile_splits(&self, with_follower: bool) -> Vec<(usize, f64)> {
        let clocks: Vec<(&ClockLimits, &Track)> = match &self.clocks {
            Clocks::Shared(c) => vec![(c, &self.leader)],
            Clocks::Separate { leader, follower } if with_follower => {
                vec![(leader, &self.leader), (follower, &self.follower)]
            }
            Clocks::Separate { leader, .. } => vec![(leader, &self.leader)],
        };
        let mut splits = Vec::new();
        for (clock, track) in clocks {
            let w = clock.plan(track, 1.0);
            let c = clock.profile.peak_factor();
            for k in 0..track.last() {
                let d = track.progress_segment_m(k);
                let a = clock.acceleration[k];
                let change = w[k + 1] * w[k + 1] - w[k] * w[k];
                // Length (m of progress) the change needs at the full bound. (On a curve the
                // split segment's arc length and bound are recomputed from the inserted point:
                // its end speed may fall short of the cap by ~1e-4, the next segment adds it.)
                let needed = c * change.abs() / (2.0 * a);
                if !(needed.is_finite() && d > 0.0) || needed >= 0.98 * d || change == 0.0 {
                    continue;
                }
                let u = if change > 0.0 {
                    needed / d
                } else {
                    1.0 - needed / d
                };
                if (0.02..=0.98).contains(&u) {
                    splits.push((k, u));
                }
            }
        }
        splits.sort_by(|x, y| x.0.cmp(&y.0).then(x.1.total_cmp(&y.1)));
        splits.dedup_by(|later, earlier| later.0 == earlier.0 && later.1 - earlier.1 < 0.02);
        splits
    }

    /// Index of the last waypoint (both tracks have the same count).
    pub fn last(&self) -> usize {
        self.leader.last()
    }
}

/// `track`'s waypoints with `splits` inserted (Hermite on its own tangents), and the timed mask.
fn insert_into(
    track: &Track,
    timed: &[bool],
    splits: &[(usize, f64)],
) -> (Vec<Pose>, Vec<Vector3<f64>>, Vec<bool>) {
    let tangents: Vec<Vector3<f64>> = track
        .velocity_per_progress
        .iter()
        .map(|v| v.try_normalize(1e-12).unwrap_or_else(Vector3::zeros))
        .collect();
    let (w, t, inserted) = crate::track::split_waypoints_with(&track.waypoints, &tangents, splits);
    let mut mask = Vec::with_capacity(w.len());
    let mut original = timed.iter();
    for is_new in inserted {
        mask.push(is_new || original.next().copied().unwrap_or(false));
    }
    (w, t, mask)
}

/// Checks that each phase starts where the previous one ended (m).
pub fn check_continuity(phases: &[Phase], tolerance_m: f64) -> Result<(), String> {
    for pair in phases.windows(2) {
        let end = pair[0].leader_waypoints.last().expect("non-empty phase");
        let start = &pair[1].leader_waypoints[0];
        let gap = (end.translation.vector - start.translation.vector).norm();
        let turn = end.rotation.angle_to(&start.rotation);
        if gap > tolerance_m || turn > 1e-6 {
            return Err(format!(
                "phase '{}' starts {gap:.6} m and {turn:.6} rad away from the end of phase '{}'",
                pair[1].name, pair[0].name
            ));
        }
    }
    Ok(())
}
