//! Spot values measured with Pinocchio 4.1.0 on the same URDFs (FINDINGS.md).

mod common;

use rigid_body::{ModelOptions, gravity_torques};

#[test]
fn panda_gravity_matches_pinocchio_spot_value() {
    let model = common::shipped("panda", &ModelOptions::default());
    let mut ws = model.workspace();
    let q = [
        0.0,
        -std::f64::consts::FRAC_PI_4,
        0.0,
        -3.0 * std::f64::consts::FRAC_PI_4,
        0.0,
        std::f64::consts::FRAC_PI_2,
        std::f64::consts::FRAC_PI_4,
    ];
    let mut g = [0.0; 7];
    gravity_torques(&model, &mut ws, &q, &mut g);
    let expected = [0.0, -1.77, -0.64, 18.57, 0.63, 1.69, 0.0];
    for (got, want) in g.iter().zip(expected) {
        assert!(
            (got - want).abs() < 0.006,
            "g = {g:?}, expected {expected:?}"
        );
    }
}

#[test]
fn model_is_shareable_between_threads_and_workspace_movable() {
    fn shareable<T: Clone + Send + Sync + 'static>() {}
    fn movable<T: Send + 'static>() {}
    shareable::<rigid_body::RobotModel>();
    movable::<rigid_body::Workspace>();
}

#[test]
fn shipped_robots_have_documented_chains_and_thesis_limits() {
    for robot in rigid_body::SHIPPED_ROBOTS {
        let model = common::shipped(robot.name, &ModelOptions::default());
        assert_eq!(model.effort_limits_n_m(), robot.thesis_effort_limits_n_m);
        assert_eq!(model.dof(), robot.thesis_effort_limits_n_m.len());
        let mut upstream = model.clone();
        upstream
            .set_effort_limits_n_m(robot.upstream_effort_limits_n_m)
            .unwrap();
        assert_eq!(
            upstream.effort_limits_n_m(),
            robot.upstream_effort_limits_n_m
        );
    }
    // The URDF's own values are the upstream ones (Kinova: 39/9 N m, thesis 54/34 N m).
    let kinova = rigid_body::shipped_robot("kinova_gen3").unwrap();
    let from_file = rigid_body::RobotModel::from_urdf_file(
        &common::robots_dir().join(kinova.file_name),
        &kinova.chain(),
        &ModelOptions::default(),
    )
    .unwrap();
    assert_eq!(
        from_file.effort_limits_n_m(),
        kinova.upstream_effort_limits_n_m
    );
    assert_eq!(kinova.thesis_effort_limits_n_m[0], 54.0);
    assert_eq!(kinova.thesis_effort_limits_n_m[6], 34.0);
}
