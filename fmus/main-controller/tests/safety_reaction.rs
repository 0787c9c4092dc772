//! The MainController's reaction to a Safety block: a lowered speed scale slows the scan within
//! the acceleration bound, a stop holds both robots with stop code 4 and the Safety's reason.

mod support;

use main_controller::controller::{
    ControllerConfig, Inputs, MainController, RobotInputs, stop_code,
};
use main_controller::deviation::{DeviationLimits, DeviationPolicy};
use main_controller::errors::Sender;
use main_controller::follower::FollowerRelation;
use main_controller::leader_follower::Algorithm;
use main_controller::path::PathShape;
use main_controller::phases::Phase;
use main_controller::pose::pose_from_p_rpy;
use main_controller::schedule::{MotionLimits, Profile};
use std::f64::consts::PI;
use support::{Sample, evaluate};

const H: f64 = 1e-3;
const A_MAX: f64 = 10.0;

/// One 0.6 m line at the thesis limits, follower 0.4 m across (leaderless: two clocks).
fn controller() -> MainController {
    let rpy = [0.0, PI / 2.0, 0.0];
    let waypoints = PathShape::Line {
        start: pose_from_p_rpy([0.3, -0.3, 0.4], rpy),
        end: pose_from_p_rpy([0.3, 0.3, 0.4], rpy),
    }
    .resample(0.03)
    .unwrap();
    let config = ControllerConfig {
        phases: vec![Phase {
            name: "line".into(),
            algorithm: Algorithm::Leaderless,
            leader_limits: MotionLimits::THESIS,
            follower_limits: MotionLimits::THESIS,
            leader_waypoints: waypoints,
        }],
        relation: FollowerRelation::from_world_bases(
            &pose_from_p_rpy([0.0; 3], [0.0; 3]),
            &pose_from_p_rpy([1.2, 0.0, 0.0], [0.0, 0.0, PI]),
            pose_from_p_rpy([0.0, 0.0, 0.4], [PI, 0.0, 0.0]),
        ),
        tolerance_m: 1e-3,
        stall_timeout_s: 1.0,
        sender: Sender::Leader,
        deviation_policy: DeviationPolicy::Stop,
        deviation_limits: DeviationLimits::default(),
        time_scaling: None,
        profile: Profile::Quintic,
        follower_present: true,
    };
    MainController::new(config, 0.0).unwrap()
}

/// Ideal robots on their references; `scale(t)` is the Safety's speed scale, `stop_at` the time
/// of a Safety stop.
fn run(scale: impl Fn(f64) -> f64, stop_at: Option<f64>) -> (MainController, Vec<Sample>) {
    let mut mc = controller();
    let mut samples = Vec::new();
    for k in 0..5_000 {
        let t = k as f64 * H;
        let o = mc.outputs().clone();
        let (rl, rf) = (
            evaluate(&o.leader.segment, t),
            evaluate(&o.follower.segment, t),
        );
        samples.push(Sample::of(t, &o, rl, rf));
        if o.done || o.stopped {
            break;
        }
        let inputs = Inputs {
            leader: RobotInputs::ideal(rl.pose),
            follower: RobotInputs::ideal(rf.pose),
        };
        mc.set_safety_speed_scale(scale(t)).unwrap();
        if stop_at.is_some_and(|ts| t >= ts) {
            mc.stop_for_safety("t = 0.2 s: follower detector – table at 0.0099 m", &inputs);
        }
        mc.step(t, H, &inputs);
    }
    (mc, samples)
}

fn peak(samples: &[Sample], f: impl Fn(&Sample) -> f64) -> f64 {
    samples.iter().map(f).fold(0.0, f64::max)
}

#[test]
fn a_lowered_scale_slows_the_scan_within_the_acceleration_bound() {
    let (_, full) = run(|_| 1.0, None);
    // The Safety lowers the scale to 0.3 while the robots cruise, then lifts it again.
    let (mc, slowed) = run(|t| if (0.4..0.9).contains(&t) { 0.3 } else { 1.0 }, None);
    assert!(mc.outputs().done);
    let end = |s: &[Sample]| s.last().unwrap().t_s;
    assert!(
        end(&slowed) > end(&full) + 0.2,
        "{} vs {}",
        end(&slowed),
        end(&full)
    );
    // Braking from 0.5 to 0.15 m/s takes a few waypoints; well inside the window the leader
    // runs at the scaled speed (the 2 % is the switch's carried acceleration, as in closed_loop:
    // braking at the whole bound on a straight line, the last braking segment hands on up to
    // 1.2 % of overshoot).
    let inside: Vec<Sample> = slowed
        .iter()
        .filter(|s| (0.7..0.9).contains(&s.t_s))
        .cloned()
        .collect();
    let v = peak(&inside, |s| s.leader.v.norm());
    assert!(
        v <= 0.3 * 0.5 * 1.02,
        "leader speed {v} m/s under scale 0.3"
    );
    for (name, a) in [
        ("leader", peak(&slowed, |s| s.leader.a.norm())),
        ("follower", peak(&slowed, |s| s.follower.a.norm())),
    ] {
        assert!(a <= A_MAX, "{name}: peak reference acceleration {a} m/s2");
    }
}

#[test]
fn a_safety_stop_holds_both_robots_with_code_4_and_the_reason() {
    let (mc, samples) = run(|_| 1.0, Some(0.2));
    let o = mc.outputs();
    assert!(o.stopped && !o.done);
    assert_eq!(o.stop_code, stop_code::SAFETY);
    assert_eq!(
        o.stop_reason,
        "safety: t = 0.2 s: follower detector – table at 0.0099 m"
    );
    // Held at the measured poses (the ideal robots sit on their references): both segments rest
    // where the robots were at the stop, the same pose a second later (rounding of ~1 m values).
    let last = samples.last().unwrap();
    assert!(last.t_s < 0.21);
    for seg in [o.leader.segment, o.follower.segment] {
        assert_eq!(seg.end_speed_m_s(), 0.0);
    }
    let later = evaluate(&o.leader.segment, last.t_s + 1.0);
    assert!((later.pose.translation.vector - last.leader.pose.translation.vector).norm() < 1e-12);
    assert!(later.v.norm() == 0.0);
}

#[test]
fn a_non_finite_scale_is_refused_by_name_and_others_are_capped() {
    let mut mc = controller();
    let e = mc.set_safety_speed_scale(f64::NAN).unwrap_err();
    assert!(e.contains("safety_speed_scale"), "{e}");
    assert!(mc.set_safety_speed_scale(1.5).is_ok());
    assert!(mc.set_safety_speed_scale(-0.2).is_ok());
}
