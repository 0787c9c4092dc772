//! The Safety never overstates a clearance (issue 25.5): a volume whose numbers are not finite
//! or so large that a distance overflows is refused when the robot's volumes are built, naming
//! the volume and the value; a NaN device radius does not drop the device; joint positions that
//! place a volume at NaN give a clearance of -inf (a stop), not the distance of the volumes
//! that remain.

mod support;

use rigid_body::nalgebra::Vector3;
use rigid_body::test_support::repo_robots_dir;
use rigid_body::{EffortLimitSet, RobotSpec};
use safety::bodies::{BodySettings, RobotBodies, shipped_link_radii_m};
use safety::monitor::Margins;
use safety::urdf_collision::{CollisionCapsule, Frame};

fn settings(collision: Vec<CollisionCapsule>, device_radius_m: f64) -> BodySettings {
    BodySettings {
        role: "follower".into(),
        link_radii_m: shipped_link_radii_m("panda").unwrap().to_vec(),
        collision,
        tool_radius_m: 0.04,
        device_name: "detector".into(),
        device_radius_m,
    }
}

fn panda_model() -> rigid_body::RobotModel {
    RobotSpec {
        effort_limits: EffortLimitSet::Unlimited,
        ..RobotSpec::default()
    }
    .build(Some(&repo_robots_dir()))
    .unwrap()
}

fn capsule(a: [f64; 3], b: [f64; 3], radius_m: f64) -> CollisionCapsule {
    CollisionCapsule {
        name: "link3".into(),
        frame: Frame::Joint(2),
        a_in_frame_m: Vector3::from(a),
        b_in_frame_m: Vector3::from(b),
        radius_m,
    }
}

#[test]
fn volumes_that_cannot_be_measured_are_refused_by_name() {
    for (c, needle) in [
        (
            capsule([f64::NAN, 0.0, 0.0], [0.0, 0.0, 0.1], 0.05),
            "follower link3: end point [NaN, 0.0, 0.0] m",
        ),
        (
            capsule([0.0, 0.0, 0.0], [f64::INFINITY, 0.0, 0.1], 0.05),
            "follower link3: end point [inf, 0.0, 0.1] m",
        ),
        (
            capsule([0.0, 0.0, 0.0], [0.0, 0.0, 0.1], 1e300),
            "follower link3: radius 1e300 m",
        ),
        (
            capsule([1e160, -1e160, 0.0], [0.0, 0.0, 0.1], 0.05),
            "MAX_VOLUME_SIZE_M",
        ),
        (
            capsule([0.0, 0.0, 0.0], [0.0, 0.0, 0.1], f64::NAN),
            "follower link3: radius NaN m",
        ),
    ] {
        let e = RobotBodies::new(panda_model(), &settings(vec![c], 0.06)).unwrap_err();
        assert!(e.contains(needle), "'{needle}' not in: {e}");
    }
    let e = RobotBodies::new(panda_model(), &settings(Vec::new(), f64::NAN)).unwrap_err();
    assert!(e.contains("follower detector: device radius NaN m"), "{e}");
    // Within the bounds: built.
    assert!(
        RobotBodies::new(
            panda_model(),
            &settings(vec![capsule([0.0; 3], [0.0, 0.0, 0.1], 0.05)], 0.06)
        )
        .is_ok()
    );
}

#[test]
fn a_volume_placed_at_nan_is_a_stop_not_a_larger_clearance() {
    let mut monitor = support::dual_panda_monitor();
    let q = [0.0, -0.3, 0.0, -2.2, 0.0, 2.0, 0.8];
    let good = monitor.check(&q, &q).clearance_m();
    assert!(good.is_finite() && good > 0.0, "{good}");
    let mut broken = q;
    broken[3] = f64::NAN;
    let c = monitor.check(&q, &broken);
    assert_eq!(c.clearance_m(), f64::NEG_INFINITY);
    let margins = Margins::new(0.05, 0.03, 0.01).unwrap();
    assert!(margins.stops(c.clearance_m()) && margins.speed_scale(c.clearance_m()) == 0.0);
    assert!(margins.stops(f64::NAN) && margins.warns(f64::NAN));
    assert_eq!(margins.speed_scale(f64::NAN), 0.0);
    // Back to finite joint positions: measured again.
    assert_eq!(monitor.check(&q, &q).clearance_m(), good);
}
