//! The per-step path allocates nothing: a counting global allocator around `compute`.

use std::sync::Arc;

use joint_controller::controller::{ComputedTorqueController, ControllerInput, ControllerOutput};
use rigid_body::RobotSpec;
use rigid_body::test_support::{CountingAllocator, allocations_during, repo_robots_dir};

#[global_allocator]
static ALLOCATOR: CountingAllocator = CountingAllocator;

#[test]
fn compute_does_not_allocate() {
    let model = RobotSpec {
        payload_mass_kg: 0.7,
        ..RobotSpec::default()
    }
    .build(Some(&repo_robots_dir()))
    .unwrap();
    let mut controller = ComputedTorqueController::new(Arc::new(model), 100.0).unwrap();
    let mut input = ControllerInput {
        q_rad: [0.1, -0.7, 0.2, -2.3, 0.1, 1.5, 0.8],
        dq_rad_s: [0.2; 7],
        ..ControllerInput::default()
    };
    let mut out = ControllerOutput::default();
    let allocations = allocations_during(|| {
        for k in 0..100 {
            input.q_des_rad[0] = 0.01 * k as f64;
            controller.compute(&input, &mut out);
        }
    });
    assert_eq!(allocations, 0);
    assert!(out.tau_n_m.iter().all(|t| t.is_finite()));
}
