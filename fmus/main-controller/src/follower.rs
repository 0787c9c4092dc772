//! Follower waypoints from the leader's (thesis §4.1.3, eq. 4.1-4.2):
//! T₂⁰ = T₁⁰ T₂¹ = T₃⁰ T₂³  ⇒  T₂³ = (T₃⁰)⁻¹ T₁⁰ T₂¹, where
//! T₁⁰ leader end effector in the leader base, T₂¹ follower end effector in the leader end
//! effector, T₃⁰ follower base in the leader base, T₂³ follower end effector in the follower base.

use crate::pose::Pose;

/// The fixed geometry relating the two robots.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FollowerRelation {
    /// T₃⁰: follower base frame in the leader base frame.
    pub follower_base_in_leader_base: Pose,
    /// T₂¹: follower end effector in the leader end-effector frame.
    pub follower_ee_in_leader_ee: Pose,
}

impl FollowerRelation {
    /// From both base poses in the world (the parameters every other block also takes):
    /// T₃⁰ = (T_leaderbase^world)⁻¹ T_followerbase^world.
    pub fn from_world_bases(
        leader_base_world: &Pose,
        follower_base_world: &Pose,
        follower_ee_in_leader_ee: Pose,
    ) -> Self {
        Self {
            follower_base_in_leader_base: leader_base_world.inv_mul(follower_base_world),
            follower_ee_in_leader_ee,
        }
    }

    /// Eq. 4.2: follower end effector in the follower base for a leader end-effector pose.
    pub fn follower_pose(&self, leader_ee_in_leader_base: &Pose) -> Pose {
        self.follower_base_in_leader_base
            .inv_mul(&(leader_ee_in_leader_base * self.follower_ee_in_leader_ee))
    }

    /// Eq. 4.1 solved for T₁⁰: leader end effector that puts the follower at `follower_ee`.
    pub fn leader_pose(&self, follower_ee_in_follower_base: &Pose) -> Pose {
        self.follower_base_in_leader_base
            * follower_ee_in_follower_base
            * self.follower_ee_in_leader_ee.inverse()
    }

    /// A follower-base pose expressed in the leader base.
    pub fn to_leader_base(&self, in_follower_base: &Pose) -> Pose {
        self.follower_base_in_leader_base * in_follower_base
    }

    /// Maps every leader waypoint to its follower waypoint.
    pub fn follower_waypoints(&self, leader: &[Pose]) -> Vec<Pose> {
        leader.iter().map(|p| self.follower_pose(p)).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pose::pose_from_p_rpy;
    use std::f64::consts::PI;

    fn x_ray_relation() -> FollowerRelation {
        // Leader base at the origin, follower base 1.2 m away along x facing back (yaw π);
        // follower tool 0.4 m along the leader tool's z, turned about x by π (z axes opposed).
        FollowerRelation::from_world_bases(
            &pose_from_p_rpy([0.0; 3], [0.0; 3]),
            &pose_from_p_rpy([1.2, 0.1, 0.0], [0.0, 0.0, PI]),
            pose_from_p_rpy([0.0, 0.0, 0.4], [PI, 0.0, 0.0]),
        )
    }

    #[test]
    fn eq_4_2_round_trip_and_closure() {
        let rel = x_ray_relation();
        let leader = pose_from_p_rpy([0.45, -0.1, 0.6], [PI, 0.2, -0.3]);
        let follower = rel.follower_pose(&leader);
        // eq. 4.1: T₃⁰ T₂³ = T₁⁰ T₂¹
        let lhs = rel.follower_base_in_leader_base * follower;
        let rhs = leader * rel.follower_ee_in_leader_ee;
        assert!((lhs.translation.vector - rhs.translation.vector).norm() < 1e-12);
        assert!(lhs.rotation.angle_to(&rhs.rotation) < 1e-12);
        // round trip back to the leader
        let back = rel.leader_pose(&follower);
        assert!((back.translation.vector - leader.translation.vector).norm() < 1e-12);
        assert!(back.rotation.angle_to(&leader.rotation) < 1e-12);
    }

    #[test]
    fn end_effectors_point_at_each_other_at_the_set_distance() {
        let rel = x_ray_relation();
        let leader = pose_from_p_rpy([0.5, 0.0, 0.7], [PI, 0.0, 0.0]);
        let follower_in_leader_base = rel.to_leader_base(&rel.follower_pose(&leader));
        let gap = follower_in_leader_base.translation.vector - leader.translation.vector;
        assert!((gap.norm() - 0.4).abs() < 1e-12);
        let z_leader = leader.rotation * nalgebra::Vector3::z();
        let z_follower = follower_in_leader_base.rotation * nalgebra::Vector3::z();
        assert!(
            (z_leader + z_follower).norm() < 1e-12,
            "tool z axes opposed"
        );
        assert!(
            (gap.normalize() - z_leader).norm() < 1e-12,
            "follower on the leader's beam axis"
        );
    }
}
