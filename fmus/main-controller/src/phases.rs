//! A trajectory as a sequence of phases (thesis §2.1: towards → around → away; §8: each phase with
//! its own leader-follower algorithm), each with its own speeds and accelerations per robot (§6).
//! Every phase ends at rest at its last waypoint, so the algorithm may change between phases.

use crate::follower::FollowerRelation;
use crate::leader_follower::Algorithm;
use crate::pose::Pose;
use crate::schedule::{ClockLimits, MotionLimits, Profile};
use crate::track::Track;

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
}

impl PhasePlan {
    /// `margin_m`: see [`ClockLimits::new`].
    pub fn new(
        phase: &Phase,
        relation: &FollowerRelation,
        profile: Profile,
        margin_m: f64,
    ) -> Self {
        let leader = Track::own(phase.leader_waypoints.clone());
        let follower_waypoints = relation.follower_waypoints(&phase.leader_waypoints);
        let follower_limits = phase
            .algorithm
            .follower_limits(phase.leader_limits, phase.follower_limits);
        let (follower, clocks) = if phase.algorithm.shares_clock() {
            let follower = Track::slaved(follower_waypoints, &leader.progress_m);
            let clock = ClockLimits::new(
                profile,
                &[(&leader, phase.leader_limits), (&follower, follower_limits)],
                margin_m,
            );
            (follower, Clocks::Shared(clock))
        } else {
            let follower = Track::own(follower_waypoints);
            let clocks = Clocks::Separate {
                leader: ClockLimits::new(profile, &[(&leader, phase.leader_limits)], margin_m),
                follower: ClockLimits::new(profile, &[(&follower, follower_limits)], margin_m),
            };
            (follower, clocks)
        };
        Self {
            name: phase.name.clone(),
            algorithm: phase.algorithm,
            leader,
            follower,
            clocks,
        }
    }

    /// Index of the last waypoint (both tracks have the same count).
    pub fn last(&self) -> usize {
        self.leader.last()
    }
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
