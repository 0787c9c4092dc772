//! Leader-follower algorithms (thesis §4.2.9) as rules on progress, speed and acceleration.
//!
//! - Conventional: the follower's progress never exceeds the leader's (it may only head for a
//!   waypoint the leader has reached, and it plans to stop at the leader's last reached waypoint,
//!   so it never has to brake harder than its bound); its speed and acceleration limits are at
//!   most the leader's; each robot's error is its own position error. From rest inside a phase
//!   the follower waits until the leader is one waypoint further than its target: it then runs
//!   the leader's schedule one segment behind, and the barrier at the leader's reached waypoint
//!   stays a segment ahead of it, instead of stopping and restarting at every waypoint (which
//!   peaks the follower's acceleration above the leader's actual peak).
//! - Leaderless: no constraint; each robot runs its own schedule with its own limits.
//! - Perfect transformation: equal progress. Both robots run on one clock — the leader's path
//!   length — switch waypoints together when both have reached them and get segments with the
//!   same start time and duration. "Equal velocity" means equal progress rate: the follower's
//!   waypoint velocity is the time derivative of its eq. 4.2 pose for the leader's motion, so
//!   where the two paths differ in length (the follower further from a rotation axis) its speed
//!   is higher in proportion. The clock's limits are the tighter of both robots' (each robot's
//!   speed and acceleration stay within its own bound). The error is the scan error
//!   (sender position + projection, receiver position).

use crate::schedule::MotionLimits;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Algorithm {
    Conventional,
    Leaderless,
    PerfectTransformation,
}

impl Algorithm {
    pub fn parse(name: &str) -> Option<Self> {
        match name
            .trim()
            .to_ascii_lowercase()
            .replace(['-', ' '], "_")
            .as_str()
        {
            "conventional" => Some(Self::Conventional),
            "leaderless" => Some(Self::Leaderless),
            "perfect_transformation" | "perfect" => Some(Self::PerfectTransformation),
            _ => None,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Self::Conventional => "conventional",
            Self::Leaderless => "leaderless",
            Self::PerfectTransformation => "perfect_transformation",
        }
    }

    /// Whether both robots run on one clock.
    pub fn shares_clock(self) -> bool {
        self == Self::PerfectTransformation
    }

    /// Whether the follower may head for waypoint `next` given the leader's reached waypoint,
    /// the phase's last waypoint and whether the follower is moving (arrives with speed).
    pub fn follower_may_target(
        self,
        next: usize,
        leader_reached: usize,
        last: usize,
        moving: bool,
    ) -> bool {
        match self {
            // Starting from rest one waypoint behind would stop it again at `next` (the barrier).
            Self::Conventional => {
                next <= leader_reached
                    && (moving || next < leader_reached || leader_reached >= last)
            }
            _ => true,
        }
    }

    /// The waypoint at which the follower must be able to stop (the end of the phase, or the
    /// leader's last reached waypoint for the conventional algorithm).
    pub fn follower_barrier(self, leader_reached: usize, last: usize) -> usize {
        match self {
            Self::Conventional => leader_reached.min(last),
            _ => last,
        }
    }

    /// The follower's effective limits.
    pub fn follower_limits(self, leader: MotionLimits, follower: MotionLimits) -> MotionLimits {
        match self {
            Self::Conventional => MotionLimits {
                speed_m_s: follower.speed_m_s.min(leader.speed_m_s),
                acceleration_m_s2: follower.acceleration_m_s2.min(leader.acceleration_m_s2),
            },
            _ => follower,
        }
    }

    /// The follower's time-scaling factor given both scalers' (conventional: never above the leader's).
    pub fn follower_scale(self, leader_scale: f64, follower_scale: f64) -> f64 {
        match self {
            Self::Conventional => follower_scale.min(leader_scale),
            _ => follower_scale,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parse_names() {
        assert_eq!(
            Algorithm::parse("Perfect-Transformation"),
            Some(Algorithm::PerfectTransformation)
        );
        assert_eq!(Algorithm::parse("leaderless"), Some(Algorithm::Leaderless));
        assert_eq!(Algorithm::parse("boss"), None);
    }

    #[test]
    fn conventional_constraints() {
        let a = Algorithm::Conventional;
        // moving: up to the leader's reached waypoint
        assert!(a.follower_may_target(3, 3, 10, true) && !a.follower_may_target(4, 3, 10, true));
        // from rest: only with a waypoint of lead beyond the target, or the leader at the end
        assert!(!a.follower_may_target(3, 3, 10, false));
        assert!(a.follower_may_target(2, 3, 10, false));
        assert!(a.follower_may_target(10, 10, 10, false));
        assert_eq!(a.follower_barrier(3, 10), 3);
        let l = a.follower_limits(
            MotionLimits {
                speed_m_s: 0.4,
                acceleration_m_s2: 8.0,
            },
            MotionLimits::THESIS,
        );
        assert_eq!(
            l,
            MotionLimits {
                speed_m_s: 0.4,
                acceleration_m_s2: 8.0
            }
        );
        assert!(Algorithm::Leaderless.follower_may_target(9, 0, 10, false));
    }
}
