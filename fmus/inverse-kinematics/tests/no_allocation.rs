//! The per-step path allocates nothing: a counting global allocator around evaluate + commit
//! along a moving reference (warm start, both velocity methods, acceleration).

use std::sync::Arc;

use inverse_kinematics::{IkSettings, InverseKinematics, Reference, TargetPose};
use rigid_body::RobotSpec;
use rigid_body::nalgebra::{UnitQuaternion, Vector3, Vector6};
use rigid_body::test_support::{CountingAllocator, allocations_during, repo_robots_dir};

#[global_allocator]
static ALLOCATOR: CountingAllocator = CountingAllocator;

#[test]
fn evaluate_and_commit_do_not_allocate() {
    let model = RobotSpec {
        tool_p_flange_m: [0.0, 0.0, 0.1],
        ..RobotSpec::default()
    }
    .build(Some(&repo_robots_dir()))
    .unwrap();
    let mut ik = InverseKinematics::new(Arc::new(model), IkSettings::panda_defaults()).unwrap();
    let start = ik
        .solver_mut()
        .tool_pose(&IkSettings::panda_defaults().q_seed);
    let (v, omega) = (Vector3::new(0.0, 0.5, 0.0), Vector3::new(0.0, 0.0, 0.3));
    let at = |t: f64| Reference {
        pose: TargetPose {
            position_m: start.position_m + v * t,
            rotation: UnitQuaternion::from_scaled_axis(omega * t) * start.rotation,
        },
        twist: Vector6::new(v.x, v.y, v.z, omega.x, omega.y, omega.z),
        acceleration: Vector6::zeros(),
    };
    // The initial solve and the first steps (history filling up) happen outside the count.
    for n in 0..4 {
        let t = n as f64 * 1e-3;
        let out = ik.evaluate(t, &at(t));
        ik.commit(t, &out);
    }
    let mut worst_residual_m: f64 = 0.0;
    let allocations = allocations_during(|| {
        for n in 4..50 {
            let t = n as f64 * 1e-3;
            let out = ik.evaluate(t, &at(t));
            ik.commit(t, &out);
            worst_residual_m = worst_residual_m.max(out.residual_position_m);
        }
    });
    assert_eq!(allocations, 0);
    assert!(worst_residual_m < 1e-9, "{worst_residual_m}");
}
