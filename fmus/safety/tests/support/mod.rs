//! The dual-Panda X-ray scene the integration tests share: both robots as in
//! examples/dual_panda_xray (bases across the table, the tools' rotation on the flange) and the
//! scenario's table, patient and floor.

use rigid_body::test_support::repo_robots_dir;
use rigid_body::{EffortLimitSet, RobotSpec};
use safety::bodies::{BodySettings, RobotBodies, shipped_link_radii_m};
use safety::monitor::{SafetyMonitor, obstacles_of};

pub const SCENE: &str = r#"
[environment]
floor_z = 0.0
[[environment.box]]
name = "table"
center = [0.0, 0.0, 0.75]
size = [2.0, 0.6, 0.1]
[[environment.capsule]]
name = "patient"
a = [-0.65, 0.0, 0.95]
b = [0.65, 0.0, 0.95]
radius = 0.15
"#;

pub fn panda(role: &str, y_m: f64, yaw_rad: f64) -> RobotBodies {
    let model = RobotSpec {
        base_p_world_m: [0.0, y_m, 0.75],
        base_rpy_world_rad: [0.0, 0.0, yaw_rad],
        tool_rpy_flange_rad: [0.0, -std::f64::consts::FRAC_PI_2, std::f64::consts::PI],
        effort_limits: EffortLimitSet::Unlimited,
        ..RobotSpec::default()
    }
    .build(Some(&repo_robots_dir()))
    .unwrap();
    let settings = BodySettings {
        role: role.into(),
        link_radii_m: shipped_link_radii_m("panda").unwrap().to_vec(),
        collision: Vec::new(),
        tool_radius_m: 0.04,
        device_name: if role == "leader" {
            "source"
        } else {
            "detector"
        }
        .into(),
        device_radius_m: 0.06,
    };
    RobotBodies::new(model, &settings).unwrap()
}

pub fn dual_panda_monitor() -> SafetyMonitor {
    let env = scene::environment_from_scenario(SCENE, "test")
        .unwrap()
        .unwrap();
    SafetyMonitor::new(
        panda("leader", -0.8, std::f64::consts::FRAC_PI_2),
        panda("follower", 0.8, -std::f64::consts::FRAC_PI_2),
        obstacles_of(&env),
    )
}
