//! The per-step path allocates nothing: a counting global allocator around stepping,
//! forward dynamics and the poses.

use std::sync::Arc;

use rigid_body::RobotSpec;
use rigid_body::test_support::{CountingAllocator, allocations_during, repo_robots_dir};
use robot_plant::integrator::{IntegratorKind, IntegratorSettings};
use robot_plant::plant::{JointState, PlantDynamics};

#[global_allocator]
static ALLOCATOR: CountingAllocator = CountingAllocator;

#[test]
fn stepping_and_outputs_do_not_allocate() {
    let model = RobotSpec {
        tool_p_flange_m: [0.0, 0.0, 0.1],
        ..RobotSpec::default()
    }
    .build(Some(&repo_robots_dir()))
    .unwrap();
    let model = Arc::new(model);
    for settings in [
        IntegratorSettings::rk4(1e-4),
        IntegratorSettings::dopri5(IntegratorSettings::DEFAULT_TOLERANCE),
        IntegratorSettings::rk43(IntegratorSettings::DEFAULT_TOLERANCE),
    ] {
        let mut plant = PlantDynamics::new(model.clone(), [0.1; 7], settings).unwrap();
        let mut state = JointState {
            q_rad: [0.0, -0.78, 0.0, -2.36, 0.0, 1.57, 0.78],
            dq_rad_s: [0.0; 7],
        };
        let allocations = allocations_during(|| {
            for k in 0..20 {
                let tau = plant.applied_torque(&[1.0, 2.0, 0.5, 20.0, 0.3, 1.0, 0.1]);
                plant.step(&mut state, &tau, k as f64 * 1e-3, 1e-3).unwrap();
                let ddq = plant.acceleration(&state, &tau);
                let poses = plant.frame_poses(&state);
                assert!(ddq[0].is_finite() && poses.tool_in_world.translation.x.is_finite());
            }
        });
        assert_eq!(allocations, 0, "{:?}", settings.kind);
        if settings.kind != IntegratorKind::Rk4 {
            assert_eq!(plant.integrator_memory().accepted_steps, 1);
        }
    }
}
