//! The MainController in closed loop with a model of the quintic TrajectoryGenerator and ideal
//! (or synthetic) robots: switching, schedule, leader-follower constraints, time scaling and the
//! deviation stop, measured on the reference the TrajectoryGenerator would output.

mod support;

use main_controller::controller::{ControllerConfig, MainController};
use main_controller::deviation::{DeviationLimits, DeviationPolicy};
use main_controller::errors::Sender;
use main_controller::follower::FollowerRelation;
use main_controller::leader_follower::Algorithm;
use main_controller::path::PathShape;
use main_controller::phases::Phase;
use main_controller::pose::{Pose, pose_from_p_rpy};
use main_controller::schedule::{MotionLimits, Profile};
use main_controller::time_scaling::TimeScalingConfig;
use nalgebra::{Isometry3, Translation3, Vector3};
use std::f64::consts::PI;
use support::{Reference, Sample, evaluate, ideal, peak_acceleration, run};

const H: f64 = 1e-3;
const V_EE: f64 = 0.5;
const A_MAX: f64 = 10.0;
/// The switch carries the running segment's acceleration into the next one (C² reference), which
/// lifts the speed just after a ramp by a0·T·4/27: under 1 % at the thesis settings (a ramp's
/// split point, passed a step before the ramp ends, hands on no along-path acceleration).
const SPEED_SLACK: f64 = 1.01;

fn relation() -> FollowerRelation {
    // Follower base 1.2 m from the leader's, facing it; follower tool 0.4 m along the leader
    // tool's z, turned by π about x so that the tools point at each other.
    FollowerRelation::from_world_bases(
        &pose_from_p_rpy([0.0; 3], [0.0; 3]),
        &pose_from_p_rpy([1.2, 0.0, 0.0], [0.0, 0.0, PI]),
        pose_from_p_rpy([0.0, 0.0, 0.4], [PI, 0.0, 0.0]),
    )
}

fn phase(
    name: &str,
    algorithm: Algorithm,
    waypoints: Vec<Pose>,
    leader: MotionLimits,
    follower: MotionLimits,
) -> Phase {
    Phase {
        name: name.into(),
        algorithm,
        leader_limits: leader,
        follower_limits: follower,
        leader_waypoints: waypoints,
    }
}

fn line(a: [f64; 3], b: [f64; 3], rpy: [f64; 3]) -> Vec<Pose> {
    PathShape::Line {
        start: pose_from_p_rpy(a, rpy),
        end: pose_from_p_rpy(b, rpy),
    }
    .resample(0.03)
    .unwrap()
}

fn config(phases: Vec<Phase>) -> ControllerConfig {
    ControllerConfig {
        phases,
        relation: relation(),
        tolerance_m: 1e-3,
        stall_timeout_s: 1.0,
        sender: Sender::Leader,
        deviation_policy: DeviationPolicy::Stop,
        deviation_limits: DeviationLimits::default(),
        time_scaling: None,
        profile: Profile::Quintic,
        follower_present: true,
    }
}

/// X-ray scan: tool pointing along +x at a goal 0.2 m ahead, the follower's tool 0.2 m beyond.
/// towards: 0.15 m line along x; around: 90° about the vertical axis through the goal; away: back.
fn xray_phases(scan: Algorithm) -> Vec<Phase> {
    let rpy = [0.0, PI / 2.0, 0.0]; // tool z along base +x
    let towards = line([0.25, 0.0, 0.5], [0.40, 0.0, 0.5], rpy);
    let start = *towards.last().unwrap();
    let around = PathShape::Arc {
        start,
        center_m: Vector3::new(0.6, 0.0, 0.5),
        axis: Vector3::z_axis(),
        angle_rad: PI / 2.0,
    }
    .resample(0.03)
    .unwrap();
    let end = *around.last().unwrap();
    let away_end = end.translation.vector
        + (end.translation.vector - Vector3::new(0.6, 0.0, 0.5)).normalize() * 0.15;
    let away = PathShape::Line {
        start: end,
        end: Isometry3::from_parts(Translation3::from(away_end), end.rotation),
    }
    .resample(0.03)
    .unwrap();
    let l = MotionLimits::THESIS;
    vec![
        phase("towards", Algorithm::Leaderless, towards, l, l),
        phase("around", scan, around, l, l),
        phase("away", Algorithm::Leaderless, away, l, l),
    ]
}

/// Largest distance of the follower's reference from where eq. 4.2 puts it for the leader's
/// reference, over the samples of the given phase (m).
fn relation_error(samples: &[Sample], phase: i32) -> f64 {
    let rel = relation();
    samples
        .iter()
        .filter(|s| s.phase == phase)
        .map(|s| {
            (rel.follower_pose(&s.leader.pose).translation.vector
                - s.follower.pose.translation.vector)
                .norm()
        })
        .fold(0.0, f64::max)
}

fn check_start_and_end_at_rest(samples: &[Sample]) {
    let (first, last) = (samples.first().unwrap(), samples.last().unwrap());
    assert!(first.leader.v.norm() < 1e-12 && first.follower.v.norm() < 1e-12);
    assert!(
        last.leader.v.norm() < 1e-9 && last.follower.v.norm() < 1e-9,
        "ends at rest: {} {}",
        last.leader.v.norm(),
        last.follower.v.norm()
    );
}

/// Largest change of the reference acceleration between two samples (m/s²): small when the
/// acceleration is continuous (jerk × step).
fn largest_acceleration_jump(samples: &[Sample], leader: bool) -> f64 {
    samples
        .windows(2)
        .map(|w| {
            if leader {
                (w[1].leader.a - w[0].leader.a).norm()
            } else {
                (w[1].follower.a - w[0].follower.a).norm()
            }
        })
        .fold(0.0, f64::max)
}

/// Largest change of the reference acceleration between 1 ms samples a continuous profile
/// makes (m/s²): the start and stop bells of the thesis settings reach a_max in 1.5 v / (2 a_max)
/// with a peak jerk of 6 v / T² = 8 a_max² / (3 v) = 533 m/s³, i.e. 0.53 m/s² per sample; a
/// discontinuity adds to it. The ramp's split point, passed a step before the ramp ends, drops
/// the ramp's last-step tail (the same 0.53 m/s²): twice that is the largest step allowed.
const CONTINUOUS_ACCELERATION_STEP: f64 = 2.0 * 8.0 * A_MAX * A_MAX / (3.0 * V_EE) * H * 1.02;

/// Largest jump of the reference position between samples beyond what its speed explains (m).
fn largest_position_jump(samples: &[Sample]) -> f64 {
    samples
        .windows(2)
        .map(|w| {
            let d =
                (w[1].leader.pose.translation.vector - w[0].leader.pose.translation.vector).norm();
            d - 0.5 * (w[0].leader.v.norm() + w[1].leader.v.norm()) * H
        })
        .fold(0.0, f64::max)
}

#[test]
fn perfect_transformation_line_keeps_equal_progress_and_the_schedule_bounds() {
    let mut mc = MainController::new(
        config(vec![phase(
            "line",
            Algorithm::PerfectTransformation,
            line([0.4, 0.0, 0.4], [0.4, 0.0, 0.5], [PI, 0.0, 0.0]),
            MotionLimits::THESIS,
            MotionLimits::THESIS,
        )]),
        0.0,
    )
    .unwrap();
    let s = run(&mut mc, H, 5.0, &mut *ideal(), &mut *ideal());
    assert!(mc.outputs().done, "finished");
    assert!(
        s.iter().all(|x| x.leader_progress == x.follower_progress),
        "equal progress"
    );
    assert!(s.iter().all(|x| x.leader_seg.t0_s == x.follower_seg.t0_s
        && x.leader_seg.duration_s == x.follower_seg.duration_s));
    check_start_and_end_at_rest(&s);
    let peak_v = s.iter().map(|x| x.leader.v.norm()).fold(0.0, f64::max);
    assert!(
        peak_v <= V_EE * SPEED_SLACK && peak_v > 0.45,
        "peak speed {peak_v}"
    );
    let peak_a = peak_acceleration(&s, true);
    assert!(peak_a <= A_MAX, "peak acceleration {peak_a}");
    assert!(
        largest_acceleration_jump(&s, true) < CONTINUOUS_ACCELERATION_STEP,
        "continuous acceleration: {}",
        largest_acceleration_jump(&s, true)
    );
    assert!(
        largest_position_jump(&s) < 2e-6,
        "no flat step or bump at waypoint hits: {}",
        largest_position_jump(&s)
    );
    assert!(
        relation_error(&s, 1) < 1e-6,
        "rigid relation on a straight line"
    );
    // Thesis: 10 cm at 0.5 m/s with a 10 m/s² bound takes a bit over 0.2 s.
    let duration = s.last().unwrap().t_s;
    assert!(duration > 0.2 && duration < 0.6, "duration {duration}");
}

#[test]
fn xray_scan_phases_run_in_order_with_equal_progress_around_the_goal() {
    let mut mc =
        MainController::new(config(xray_phases(Algorithm::PerfectTransformation)), 0.0).unwrap();
    let s = run(&mut mc, H, 10.0, &mut *ideal(), &mut *ideal());
    assert!(mc.outputs().done);
    let phases: Vec<i32> = s.iter().map(|x| x.phase).collect();
    assert!(
        phases.windows(2).all(|w| w[1] >= w[0])
            && phases.contains(&2)
            && *phases.last().unwrap() == 3
    );
    assert!(
        s.iter()
            .filter(|x| x.phase == 2)
            .all(|x| x.leader_progress == x.follower_progress)
    );
    check_start_and_end_at_rest(&s);
    for leader in [true, false] {
        let a = peak_acceleration(&s, leader);
        assert!(a <= A_MAX, "peak acceleration {a} (leader: {leader})");
        assert!(largest_acceleration_jump(&s, leader) < CONTINUOUS_ACCELERATION_STEP);
    }
    let peak_vf = s.iter().map(|x| x.follower.v.norm()).fold(0.0, f64::max);
    assert!(
        peak_vf <= V_EE * SPEED_SLACK,
        "follower speed within its own bound: {peak_vf}"
    );
    let rel = relation_error(&s, 2);
    assert!(
        rel < 0.3e-3,
        "end-effector relation kept well within 1 mm around the goal: {rel}"
    );
    eprintln!(
        "x-ray scan: {:.3} s, relation error around the goal {:.1} µm",
        s.last().unwrap().t_s,
        rel * 1e6
    );
}

#[test]
fn conventional_follower_never_ahead_and_never_faster_than_the_leader_limit() {
    let fast = MotionLimits {
        speed_m_s: 0.8,
        acceleration_m_s2: 15.0,
    };
    let mut phases = xray_phases(Algorithm::Conventional);
    for p in &mut phases {
        p.algorithm = Algorithm::Conventional;
        p.follower_limits = fast; // asks for more than the leader has: clipped to the leader's
    }
    let mut mc = MainController::new(config(phases), 0.0).unwrap();
    let s = run(&mut mc, H, 20.0, &mut *ideal(), &mut *ideal());
    assert!(mc.outputs().done);
    assert!(
        s.iter().all(|x| x.follower_progress <= x.leader_progress),
        "follower progress ≤ leader progress"
    );
    assert!(s.iter().any(|x| x.follower_progress < x.leader_progress));
    let vf = s.iter().map(|x| x.follower.v.norm()).fold(0.0, f64::max);
    let af = peak_acceleration(&s, false);
    assert!(
        vf <= V_EE * SPEED_SLACK,
        "follower speed {vf} ≤ leader's V_EE"
    );
    assert!(af <= A_MAX, "follower acceleration {af} ≤ leader's bound");
}

/// Issue 5, conventional rule on the actual reference signals (not only the limits): a follower
/// allowed more than the leader follows the leader's schedule one segment behind, so its peak
/// speed and acceleration stay within the leader's actual peaks (stop-and-go at every waypoint
/// the leader had reached peaked it at the full bound, above the leader's peak).
#[test]
fn conventional_follower_speed_and_acceleration_never_above_the_leaders_actual_peaks() {
    let fast = MotionLimits {
        speed_m_s: 0.8,
        acceleration_m_s2: 15.0,
    };
    let mut phases = xray_phases(Algorithm::Conventional);
    for p in &mut phases {
        p.algorithm = Algorithm::Conventional;
        p.follower_limits = fast;
    }
    let mut mc = MainController::new(config(phases), 0.0).unwrap();
    let s = run(&mut mc, H, 20.0, &mut *ideal(), &mut *ideal());
    assert!(mc.outputs().done);
    assert!(s.iter().all(|x| x.follower_progress <= x.leader_progress));
    let peak_speed = |leader: bool| {
        s.iter()
            .map(|x| {
                if leader {
                    x.leader.v.norm()
                } else {
                    x.follower.v.norm()
                }
            })
            .fold(0.0, f64::max)
    };
    let (vl, vf) = (peak_speed(true), peak_speed(false));
    let (al, af) = (peak_acceleration(&s, true), peak_acceleration(&s, false));
    // 1 %: the samples (1 ms) catch each robot's peak at a different phase of its segment.
    let sampling = 1.01;
    assert!(
        vf <= vl * sampling,
        "follower peak speed {vf} ≤ leader's {vl} m/s"
    );
    assert!(
        af <= al * sampling,
        "follower peak acceleration {af} ≤ leader's {al} m/s²"
    );
}

#[test]
fn leaderless_robots_follow_their_own_schedules() {
    let slow = MotionLimits {
        speed_m_s: 0.25,
        acceleration_m_s2: 5.0,
    };
    let w = line([0.4, 0.0, 0.3], [0.4, 0.0, 0.6], [PI, 0.0, 0.0]);
    let mut mc = MainController::new(
        config(vec![phase(
            "line",
            Algorithm::Leaderless,
            w,
            MotionLimits::THESIS,
            slow,
        )]),
        0.0,
    )
    .unwrap();
    let s = run(&mut mc, H, 10.0, &mut *ideal(), &mut *ideal());
    assert!(mc.outputs().done);
    let t_leader = s.iter().find(|x| x.leader_progress >= 1.0).unwrap().t_s;
    let t_follower = s.iter().find(|x| x.follower_progress >= 1.0).unwrap().t_s;
    assert!(
        t_leader < 0.75 * t_follower,
        "leader done at {t_leader} s, follower at {t_follower} s"
    );
    let vl = s.iter().map(|x| x.leader.v.norm()).fold(0.0, f64::max);
    let vf = s.iter().map(|x| x.follower.v.norm()).fold(0.0, f64::max);
    assert!(
        vl > 0.45 && vl <= 0.5 * SPEED_SLACK,
        "leader at its V_EE: {vl}"
    );
    assert!(
        vf > 0.22 && vf <= 0.25 * SPEED_SLACK,
        "follower at its V_EE: {vf}"
    );
    assert!(peak_acceleration(&s, false) <= 5.0);
}

/// A robot whose error grows with speed: e = k·|v| perpendicular to the path.
fn lagging_robot(k_s: f64) -> Box<dyn FnMut(&Reference) -> Pose> {
    Box::new(move |r: &Reference| {
        let offset = Vector3::new(0.0, 1.0, 0.0) * k_s * r.v.norm();
        Isometry3::from_parts(
            Translation3::from(r.pose.translation.vector + offset),
            r.pose.rotation,
        )
    })
}

#[test]
fn time_scaling_settles_within_ten_percent_of_the_desired_error_within_the_acceleration_bound() {
    // e = k v with k = 0.8 ms: 0.4 mm at 0.5 m/s, the desired 0.8 mm at 1 m/s.
    let k = 0.8e-3;
    let w = line([0.0, 0.0, 0.0], [1.5, 0.0, 0.0], [0.0; 3]);
    let mut c = config(vec![phase(
        "long line",
        Algorithm::Leaderless,
        w,
        MotionLimits::THESIS,
        MotionLimits::THESIS,
    )]);
    c.time_scaling = Some(TimeScalingConfig::thesis(4.0));
    let mut mc = MainController::new(c, 0.0).unwrap();
    let s = run(&mut mc, H, 10.0, &mut *lagging_robot(k), &mut *ideal());
    assert!(mc.outputs().done);
    let peak_v = s.iter().map(|x| x.leader.v.norm()).fold(0.0, f64::max);
    assert!(peak_v > 0.9, "speed raised toward 1 m/s: {peak_v}");
    // the cruise after the change: samples at the peak speed
    let cruise: Vec<&Sample> = s
        .iter()
        .filter(|x| x.leader.v.norm() > 0.98 * peak_v)
        .collect();
    assert!(
        cruise.len() > 100,
        "cruises at the scaled speed for {} ms",
        cruise.len()
    );
    for x in &cruise {
        let e = x.leader_position_error_m;
        assert!(
            (e - 0.8e-3).abs() <= 0.1 * 0.8e-3,
            "error {e} at {} s",
            x.t_s
        );
    }
    let a = peak_acceleration(&s, true);
    assert!(a <= A_MAX, "acceleration bound holds while scaling: {a}");
    check_start_and_end_at_rest(&s);
}

#[test]
fn look_ahead_slowdown_stops_at_the_end_within_the_bound_from_a_high_speed() {
    // Error model that pushes the time scaler to its 2 m/s ceiling (scale 4); the line must be
    // long enough to need the look-ahead (stopping from 2 m/s takes ≥ 0.2 m at 10 m/s²).
    let w = line([0.0, 0.0, 0.0], [1.2, 0.0, 0.0], [0.0; 3]);
    let mut c = config(vec![phase(
        "fast",
        Algorithm::Leaderless,
        w,
        MotionLimits::THESIS,
        MotionLimits::THESIS,
    )]);
    c.time_scaling = Some(TimeScalingConfig::thesis(4.0));
    let mut mc = MainController::new(c, 0.0).unwrap();
    let s = run(&mut mc, H, 10.0, &mut *lagging_robot(0.1e-3), &mut *ideal());
    assert!(mc.outputs().done);
    let peak_v = s.iter().map(|x| x.leader.v.norm()).fold(0.0, f64::max);
    assert!(peak_v > 1.5, "reached a high speed: {peak_v}");
    let a = peak_acceleration(&s, true);
    assert!(a <= A_MAX, "deceleration within the bound: {a}");
    check_start_and_end_at_rest(&s);
    let last = s.last().unwrap();
    assert!((last.leader.pose.translation.vector - Vector3::new(1.2, 0.0, 0.0)).norm() < 1e-9);
}

#[test]
fn a_path_leaving_the_workspace_stops_naming_the_robot_and_the_waypoint() {
    // Leader line straight up past a 0.85 m reach; the IK residual is the distance beyond it.
    let w = line([0.3, 0.0, 0.5], [0.3, 0.0, 1.1], [PI, 0.0, 0.0]);
    let mut mc = MainController::new(
        config(vec![phase(
            "up",
            Algorithm::PerfectTransformation,
            w,
            MotionLimits::THESIS,
            MotionLimits::THESIS,
        )]),
        0.0,
    )
    .unwrap();
    let reach = 0.85;
    let mut t = 0.0;
    let mut stopped_at = None;
    for k in 0..5000 {
        let o = mc.outputs().clone();
        if o.stopped {
            stopped_at = Some((t, o.clone()));
            break;
        }
        let rl = evaluate(&o.leader.segment, t);
        let rf = evaluate(&o.follower.segment, t);
        let mut li = main_controller::controller::RobotInputs::ideal(rl.pose);
        li.residual_position_m = (rl.pose.translation.vector.norm() - reach).max(0.0);
        let fi = main_controller::controller::RobotInputs::ideal(rf.pose);
        mc.step(
            t,
            H,
            &main_controller::controller::Inputs {
                leader: li,
                follower: fi,
            },
        );
        t = (k + 1) as f64 * H;
    }
    let (t_stop, o) = stopped_at.expect("the run stops");
    assert_eq!(
        o.stop_code,
        main_controller::controller::stop_code::LEADER_DEVIATION
    );
    assert!(
        o.stop_reason
            .starts_with("leader: reference deviation (IK position residual"),
        "{}",
        o.stop_reason
    );
    assert!(
        o.stop_reason.contains("waypoint") && o.stop_reason.contains("phase 'up'"),
        "{}",
        o.stop_reason
    );
    assert_eq!(o.leader.segment.end_v.norm(), 0.0, "holds");
    // the hold pose stays put
    let later = mc.outputs().leader.segment;
    assert_eq!(
        evaluate(&later, t_stop + 1.0).pose,
        evaluate(&later, t_stop).pose
    );
    eprintln!("stopped at {t_stop:.3} s: {}", o.stop_reason);
}
