//! Closed-loop behaviour of the MainController with the real TrajectoryGenerator code (thesis
//! §4.2.3-4.2.4): the acceleration bound shapes every start and stop whatever the waypoint
//! spacing, a segment that ends with no successor holds still, and a tool that lags or is
//! pushed off the path never parks beside a waypoint. The robots are Cartesian point masses
//! under a computed-torque-like law (omega_n = 100, the JointController's default) with
//! optional unmodelled viscous friction and pushes, integrated at 0.1 ms inside 1 ms
//! communication steps, as the co-simulation does.

use main_controller::controller::{
    ControllerConfig, Inputs, MainController, RobotInputs, stop_code,
};
use main_controller::deviation::{DeviationLimits, DeviationPolicy};
use main_controller::errors::Sender;
use main_controller::follower::FollowerRelation;
use main_controller::leader_follower::Algorithm;
use main_controller::path::PathShape;
use main_controller::phases::Phase;
use main_controller::pose::{Pose, pose_from_p_rpy};
use main_controller::schedule::{MotionLimits, Profile};
use main_controller::segment::SegmentCommand;
use nalgebra::Vector3;
use std::f64::consts::PI;
use trajectory_law::profile::Profile as TgProfile;
use trajectory_law::segment::{BoundaryPose, Reference, Segment};

const H_S: f64 = 1e-3;
const SUBSTEPS: usize = 10;
const OMEGA_N: f64 = 100.0;

/// A line of `length_m` straight down from (0.4, 0, 0.6), tool pointing down.
fn line_phase(length_m: f64, spacing_m: f64, limits: MotionLimits) -> Phase {
    let a = pose_from_p_rpy([0.4, 0.0, 0.6], [PI, 0.0, 0.0]);
    let b = pose_from_p_rpy([0.4, 0.0, 0.6 - length_m], [PI, 0.0, 0.0]);
    Phase {
        name: "line".into(),
        algorithm: Algorithm::Leaderless,
        leader_limits: limits,
        follower_limits: limits,
        leader_waypoints: PathShape::Line { start: a, end: b }
            .resample(spacing_m)
            .unwrap(),
    }
}

/// Down a line, then an arc about a vertical axis (a curved phase), both leaderless.
fn line_and_arc(limits: MotionLimits) -> Vec<Phase> {
    let line = line_phase(0.2, 0.03, limits);
    let start = *line.leader_waypoints.last().unwrap();
    let arc = Phase {
        name: "arc".into(),
        algorithm: Algorithm::PerfectTransformation,
        leader_limits: limits,
        follower_limits: limits,
        leader_waypoints: PathShape::Arc {
            start,
            center_m: Vector3::new(0.55, 0.0, 0.4),
            axis: Vector3::z_axis(),
            angle_rad: 1.0,
        }
        .resample(0.03)
        .unwrap(),
    };
    vec![line, arc]
}

fn config(phases: Vec<Phase>) -> ControllerConfig {
    ControllerConfig {
        phases,
        relation: FollowerRelation::from_world_bases(
            &pose_from_p_rpy([0.0; 3], [0.0; 3]),
            &pose_from_p_rpy([1.0, 0.0, 0.0], [0.0, 0.0, PI]),
            pose_from_p_rpy([0.0, 0.0, 0.2], [PI, 0.0, 0.0]),
        ),
        tolerance_m: 1e-3,
        stall_timeout_s: 1.0,
        sender: Sender::Leader,
        deviation_policy: DeviationPolicy::Allow,
        deviation_limits: DeviationLimits::default(),
        time_scaling: None,
        profile: Profile::Quintic,
        follower_present: true,
    }
}

/// The TG's reference for a segment command at `t_s` (the TG crate's own code).
fn tg_sample(seg: &SegmentCommand, t_s: f64) -> Reference {
    let boundary = |p: &Pose, v, w, a, al| BoundaryPose {
        position_m: p.translation.vector,
        orientation: p.rotation,
        velocity_m_s: v,
        angular_velocity_rad_s: w,
        acceleration_m_s2: a,
        angular_acceleration_rad_s2: al,
    };
    let start = boundary(
        &seg.start,
        seg.start_v,
        seg.start_omega,
        seg.start_a,
        seg.start_alpha,
    );
    let end = boundary(&seg.end, seg.end_v, seg.end_omega, seg.end_a, seg.end_alpha);
    Segment::plan(TgProfile::Quintic, seg.t0_s, seg.duration_s, &start, &end)
        .unwrap()
        .sample(t_s)
}

/// A point-mass tool tracking its reference: x'' = a_ref + 2 w (v_ref - v) + w² (x_ref - x)
/// - b v + push(t). Orientation follows the reference exactly.
#[derive(Clone, Copy)]
struct Tool {
    p: Vector3<f64>,
    v: Vector3<f64>,
    /// Unmodelled viscous friction per unit mass (1/s).
    friction_per_s: f64,
    /// A push (m/s²) applied between two times (s).
    push: Option<(f64, f64, Vector3<f64>)>,
    ideal: bool,
}

impl Tool {
    fn at(p: Vector3<f64>) -> Self {
        Self {
            p,
            v: Vector3::zeros(),
            friction_per_s: 0.0,
            push: None,
            ideal: true,
        }
    }

    fn tracking(p: Vector3<f64>, friction_per_s: f64) -> Self {
        Self {
            ideal: false,
            friction_per_s,
            ..Self::at(p)
        }
    }

    fn advance(&mut self, r: &Reference, t_s: f64, dt_s: f64) {
        if self.ideal {
            self.p = r.position_m;
            self.v = r.velocity_m_s;
            return;
        }
        let push = match self.push {
            Some((from, to, a)) if (from..to).contains(&t_s) => a,
            _ => Vector3::zeros(),
        };
        let a = r.acceleration_m_s2
            + (r.velocity_m_s - self.v) * (2.0 * OMEGA_N)
            + (r.position_m - self.p) * (OMEGA_N * OMEGA_N)
            - self.v * self.friction_per_s
            + push;
        // Semi-implicit Euler at 0.1 ms: stable and accurate enough for omega_n = 100.
        self.v += a * dt_s;
        self.p += self.v * dt_s;
    }
}

#[derive(Debug, Default)]
struct Run {
    /// Time the MainController reported done (s), if it did.
    done_at_s: Option<f64>,
    stop_code: i32,
    stop_reason: String,
    /// Largest |reference acceleration| of either robot (m/s²) and when.
    peak_accel_m_s2: f64,
    peak_accel_at_s: f64,
    /// Largest reference speed (m/s).
    peak_speed_m_s: f64,
    /// Largest speed commanded while the reference pose stood still (m/s): a park.
    frozen_pose_speed_m_s: f64,
    /// Largest tool distance from the last waypoint after the settle time (m).
    settled_error_m: f64,
    /// Largest reference acceleration in the first 0.1 s (m/s²).
    start_peak_accel_m_s2: f64,
    /// Segments issued that end at rest, per robot (one per phase when nothing goes wrong;
    /// more when a robot brakes through a waypoint or is brought back to it).
    rest_segments: [usize; 2],
    /// Largest follower position error output (m).
    follower_error_m: f64,
    /// Largest step of a reference position between communication points beyond what its
    /// speed explains (m): a jump.
    position_jump_m: f64,
    /// Longest segment issued (s).
    longest_segment_s: f64,
    /// Largest turn of a reference orientation between communication points beyond what its
    /// angular velocity explains (rad): a jump.
    orientation_jump_rad: f64,
}

/// Runs the controller with the two tools until done/stopped (then `settle_s` more), at most
/// `t_max_s`.
fn run(mut mc: MainController, mut tools: [Tool; 2], t_max_s: f64, settle_s: f64) -> Run {
    let mut out = Run::default();
    let mut t = 0.0;
    let mut last_ref = [None::<Vector3<f64>>; 2];
    let mut last_state = [None::<(Vector3<f64>, f64)>; 2];
    let mut last_turn = [None::<(nalgebra::UnitQuaternion<f64>, f64)>; 2];
    let mut end_at: Option<f64> = None;
    while t < t_max_s {
        let o = mc.outputs();
        let segs = [o.leader.segment, o.follower.segment];
        // The TG at this communication point, held over the step (as the co-simulation does).
        let refs = [tg_sample(&segs[0], t), tg_sample(&segs[1], t)];
        for k in 0..2 {
            if let Some((p, v)) = last_state[k] {
                let step: f64 = (refs[k].position_m - p).norm();
                let explained = 0.5 * (v + refs[k].velocity_m_s.norm()) * H_S;
                out.position_jump_m = out.position_jump_m.max(step - explained);
            }
            last_state[k] = Some((refs[k].position_m, refs[k].velocity_m_s.norm()));
            if let Some((q, w)) = last_turn[k] {
                let turn: f64 = refs[k].orientation.angle_to(&q);
                let explained = 0.5 * (w + refs[k].angular_velocity_rad_s.norm()) * H_S;
                out.orientation_jump_rad = out.orientation_jump_rad.max(turn - explained);
            }
            last_turn[k] = Some((refs[k].orientation, refs[k].angular_velocity_rad_s.norm()));
            // Holding is holding: no twist while the reference pose stands still.
            if let Some(prev) = last_ref[k]
                && (refs[k].position_m - prev).norm() < 1e-13
            {
                out.frozen_pose_speed_m_s =
                    out.frozen_pose_speed_m_s.max(refs[k].velocity_m_s.norm());
            }
            last_ref[k] = Some(refs[k].position_m);
        }
        let robot = |k: usize| RobotInputs {
            tool: Pose::from_parts(tools[k].p.into(), refs[k].orientation),
            reference: Pose::from_parts(refs[k].position_m.into(), refs[k].orientation),
            residual_position_m: 0.0,
            residual_orientation_rad: 0.0,
            reachable: true,
            manipulability: 0.1,
        };
        let inputs = Inputs {
            leader: robot(0),
            follower: robot(1),
        };
        mc.step(t, H_S, &inputs);
        let o = mc.outputs();
        out.follower_error_m = out.follower_error_m.max(o.follower.error.position_m);
        for (k, seg) in [o.leader.segment, o.follower.segment].iter().enumerate() {
            if *seg != segs[k] && seg.end_speed_m_s() == 0.0 {
                out.rest_segments[k] += 1;
            }
            out.longest_segment_s = out.longest_segment_s.max(seg.duration_s);
        }
        if end_at.is_none() && (o.done || o.stopped) {
            end_at = Some(t + H_S);
            out.stop_code = o.stop_code;
            out.stop_reason = o.stop_reason.clone();
            if o.done {
                out.done_at_s = Some(t + H_S);
            }
        }
        let dt = H_S / SUBSTEPS as f64;
        for j in 0..SUBSTEPS {
            let ts = t + dt * j as f64;
            for k in 0..2 {
                tools[k].advance(&refs[k], ts, dt);
                // The reference between communication points (finer than the TG is sampled),
                // inside the segment in force: its peak acceleration and speed.
                if ts < segs[k].t0_s {
                    continue;
                }
                let r = tg_sample(&segs[k], ts);
                let a = r.acceleration_m_s2.norm();
                if a > out.peak_accel_m_s2 {
                    out.peak_accel_m_s2 = a;
                    out.peak_accel_at_s = ts;
                }
                if ts < 0.1 {
                    out.start_peak_accel_m_s2 = out.start_peak_accel_m_s2.max(a);
                }
                out.peak_speed_m_s = out.peak_speed_m_s.max(r.velocity_m_s.norm());
            }
        }
        t += H_S;
        if let Some(e) = end_at
            && t >= e + settle_s
        {
            let plan = mc.plans().last().unwrap();
            let goals = [
                plan.leader.waypoints.last().unwrap(),
                plan.follower.waypoints.last().unwrap(),
            ];
            for k in 0..2 {
                out.settled_error_m = out
                    .settled_error_m
                    .max((tools[k].p - goals[k].translation.vector).norm());
            }
            break;
        }
    }
    out
}

fn start_tools(mc: &MainController, friction_per_s: f64) -> [Tool; 2] {
    let plan = &mc.plans()[0];
    let (l, f) = (
        plan.leader.waypoints[0].translation.vector,
        plan.follower.waypoints[0].translation.vector,
    );
    if friction_per_s < 0.0 {
        [Tool::at(l), Tool::at(f)]
    } else {
        [
            Tool::tracking(l, friction_per_s),
            Tool::tracking(f, friction_per_s),
        ]
    }
}

fn line_run(spacing_m: f64, limits: MotionLimits) -> Run {
    let mc = MainController::new(config(vec![line_phase(0.4, spacing_m, limits)]), 0.0).unwrap();
    let tools = start_tools(&mc, -1.0);
    run(mc, tools, 5.0, 0.0)
}

#[test]
fn the_acceleration_bound_shapes_every_start_and_stop_whatever_the_spacing() {
    let limits = MotionLimits::THESIS;
    let mut times = Vec::new();
    for spacing in [0.005, 0.03, 0.1, 0.2, 0.4] {
        let r = line_run(spacing, limits);
        let done = r
            .done_at_s
            .unwrap_or_else(|| panic!("spacing {spacing}: {r:?}"));
        let a = limits.acceleration_m_s2;
        // Bounded, and reached at the start (within 1 %), at every spacing.
        assert!(
            r.peak_accel_m_s2 <= a * (1.0 + 1e-9),
            "spacing {spacing}: peak {} m/s² at {} s",
            r.peak_accel_m_s2,
            r.peak_accel_at_s
        );
        assert!(
            r.start_peak_accel_m_s2 >= 0.99 * a,
            "spacing {spacing}: the start ramp peaks at {} m/s²",
            r.start_peak_accel_m_s2
        );
        // (The split point is passed a step before the ramp ends, carrying ~0.5 m/s² into the
        // cruise: a speed overshoot of a fraction of a percent.)
        assert!(r.peak_speed_m_s <= limits.speed_m_s * 1.005, "{r:?}");
        times.push((spacing, done));
    }
    let (lo, hi) = times
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(lo, hi), &(_, t)| {
            (lo.min(t), hi.max(t))
        });
    // The waypoint count changes the time of the line by at most 5 %.
    assert!(hi <= 1.05 * lo, "line times by spacing: {times:?}");
    // About the ideal ramp/cruise/ramp time: 0.4 / 0.5 + 1.5 * 0.5 / 10 (quintic ramps).
    let ideal = 0.4 / 0.5 + 1.5 * 0.5 / 10.0;
    assert!(
        (lo - ideal).abs() < 0.03 && (hi - ideal).abs() < 0.05,
        "{times:?}"
    );
}

#[test]
fn a_larger_acceleration_bound_makes_the_line_faster() {
    let slow = line_run(0.03, MotionLimits::THESIS);
    let fast = line_run(
        0.03,
        MotionLimits {
            acceleration_m_s2: 20.0,
            ..MotionLimits::THESIS
        },
    );
    let (ts, tf) = (slow.done_at_s.unwrap(), fast.done_at_s.unwrap());
    // Each of the two ramps takes 1.5 v / a: 37.5 ms less at 20 m/s².
    assert!(
        (ts - tf - 0.0375).abs() < 0.004,
        "10 m/s²: {ts} s, 20 m/s²: {tf} s"
    );
    assert!(fast.peak_accel_m_s2 > 19.8 && fast.peak_accel_m_s2 <= 20.0 * (1.0 + 1e-9));
}

#[test]
fn curved_phases_keep_the_bound_and_the_speed() {
    let mc = MainController::new(config(line_and_arc(MotionLimits::THESIS)), 0.0).unwrap();
    let tools = start_tools(&mc, -1.0);
    let r = run(mc, tools, 5.0, 0.0);
    assert!(r.done_at_s.is_some(), "{r:?}");
    assert!(r.peak_accel_m_s2 <= 10.0 * (1.0 + 1e-9), "{r:?}");
    // On the arc the per-axis polynomials between tangent velocities run up to 0.3 % above the
    // cruise speed mid-segment (the chord is shorter than the arc).
    assert!(r.peak_speed_m_s <= 0.5 * 1.005, "{r:?}");
}

#[test]
fn a_tool_that_lags_past_the_tolerance_never_parks_and_settles_on_the_end() {
    // Friction 40 /s lags the tool 2 mm behind at 0.5 m/s (b v / omega_n²): it never enters a
    // waypoint's 1 mm sphere before its reference has passed it.
    // (At 80 /s, a 4 mm lag, a restart on the arc can leave a 1.4 mm segment between different
    // boundary accelerations whose peak is 1.3 % over the bound: a known limit, not asserted.)
    for friction in [0.0, 20.0, 40.0] {
        let mc = MainController::new(config(line_and_arc(MotionLimits::THESIS)), 0.0).unwrap();
        let tools = start_tools(&mc, friction);
        let r = run(mc, tools, 10.0, 0.3);
        assert_eq!(r.stop_code, stop_code::NONE, "friction {friction}: {r:?}");
        assert!(r.done_at_s.is_some(), "friction {friction}: {r:?}");
        // Holding is holding: no twist is commanded while the reference pose stands still.
        assert!(r.frozen_pose_speed_m_s < 1e-9, "friction {friction}: {r:?}");
        // Each tool settles within 0.1 mm of its end pose.
        assert!(r.settled_error_m < 1e-4, "friction {friction}: {r:?}");
        assert!(
            r.peak_accel_m_s2 <= 10.0 * (1.0 + 1e-9),
            "friction {friction}: {r:?}"
        );
    }
}

#[test]
fn a_tool_pushed_off_the_path_is_brought_back_and_the_scan_goes_on() {
    // A 50 m/s² sideways push for 20 ms in the middle of the line: the tool misses a waypoint
    // by millimetres across the path, the reference brakes through and comes back at the bound.
    for (push_at, push_m_s2) in [
        (0.2, 50.0),
        (0.25, 50.0),
        (0.31, 50.0),
        (0.25, 150.0),
        (0.4, 300.0),
    ] {
        let mc = MainController::new(
            config(vec![line_phase(0.4, 0.03, MotionLimits::THESIS)]),
            0.0,
        )
        .unwrap();
        let mut tools = start_tools(&mc, 0.0);
        tools[1].push = Some((push_at, push_at + 0.02, Vector3::new(0.0, push_m_s2, 0.0)));
        let r = run(mc, tools, 10.0, 0.3);
        // The pushed follower passed the waypoint it was pushed off late, within a step of
        // travel, or braked through it (one rest segment more than the phase's end) and passed
        // it on the way; the leader went on undisturbed.
        assert_eq!(
            r.rest_segments[0], 1,
            "push {push_m_s2} at {push_at}: {r:?}"
        );
        assert!(
            r.rest_segments[1] <= 2,
            "push {push_m_s2} at {push_at}: {r:?}"
        );
        assert_eq!(r.stop_code, stop_code::NONE, "push at {push_at}: {r:?}");
        assert!(r.done_at_s.is_some(), "push at {push_at}: {r:?}");
        assert!(r.frozen_pose_speed_m_s < 1e-9, "{r:?}");
        assert!(r.settled_error_m < 1e-4, "{r:?}");
        assert!(r.peak_accel_m_s2 <= 10.0 * (1.0 + 1e-9), "{r:?}");
    }
}

#[test]
fn a_tool_held_off_the_path_is_brought_back_to_the_waypoint_it_missed() {
    // 15 m/s² across the path for 0.3 s holds the follower 1.5 mm off it (F / omega_n²): it
    // misses the next waypoint's sphere and plane, its reference brakes through, stops, and
    // goes back to the waypoint; released, the tool reaches it and the scan goes on.
    let mc = MainController::new(
        config(vec![line_phase(0.4, 0.03, MotionLimits::THESIS)]),
        0.0,
    )
    .unwrap();
    let mut tools = start_tools(&mc, 0.0);
    tools[1].push = Some((0.25, 0.55, Vector3::new(0.0, 15.0, 0.0)));
    let r = run(mc, tools, 10.0, 0.3);
    assert_eq!(r.rest_segments, [1, 3], "{r:?}");
    assert_eq!(r.stop_code, stop_code::NONE, "{r:?}");
    assert!(r.done_at_s.is_some(), "{r:?}");
    assert!(r.frozen_pose_speed_m_s < 1e-9, "{r:?}");
    assert!(r.settled_error_m < 1e-4, "{r:?}");
    assert!(r.peak_accel_m_s2 <= 10.0 * (1.0 + 1e-9), "{r:?}");
    // A restart continues the braking reference's state; its polynomial may overshoot the
    // cruise speed by a fraction of a percent.
    assert!(r.peak_speed_m_s <= 0.5 * 1.005, "{r:?}");
}

#[test]
fn a_one_robot_scenario_plans_times_and_reports_the_leader_alone() {
    // The leader at 1 m/s; the follower's 0.5 m/s would set the pace if it were planned.
    let limits = MotionLimits {
        speed_m_s: 1.0,
        ..MotionLimits::THESIS
    };
    let mut phase = line_phase(0.4, 0.03, limits);
    phase.follower_limits = MotionLimits::THESIS;
    let mut c = config(vec![phase]);
    c.follower_present = false;
    let mc = MainController::new(c, 0.0).unwrap();
    let mut tools = start_tools(&mc, -1.0);
    // Wherever the follower's inputs are, they change nothing.
    tools[1] = Tool::at(Vector3::new(9.0, 9.0, 9.0));
    let r = run(mc, tools, 5.0, 0.0);
    let done = r.done_at_s.expect("done");
    let ideal = 0.4 / 1.0 + 1.5 * 1.0 / 10.0;
    assert!(
        (done - ideal).abs() < 0.03,
        "done at {done} s, ideal {ideal} s"
    );
    // No follower segment was ever issued, no follower error reported. (At 1 m/s a 1 ms step
    // is the whole 1 mm tolerance: some hits come a step after the reference passed, and the
    // leader's segment brakes through for that step, losing 0.01 % of its speed.)
    assert_eq!(r.rest_segments[1], 0, "{r:?}");
    assert_eq!(r.follower_error_m, 0.0, "{r:?}");
    assert!(r.peak_accel_m_s2 <= 10.0 * (1.0 + 1e-9), "{r:?}");
}

#[test]
fn a_leader_waiting_for_a_lagging_follower_restarts_without_a_jump() {
    // The arc phase shares one clock: the follower lags 2 mm (friction 40 /s), the leader has
    // reached each waypoint and waits; both brake through and restart together. The references
    // stay continuous (no step beyond the travel their speed explains), no segment runs for
    // ever from a crawl, and the scan finishes.
    // (The larger lags restart late in the braking, where a restart's orientation from the
    // bump of the hit before it jumped back by most of the braking turn.)
    for friction in [40.0, 55.0, 70.0] {
        let mc = MainController::new(config(line_and_arc(MotionLimits::THESIS)), 0.0).unwrap();
        let mut tools = start_tools(&mc, 0.0);
        tools[1].friction_per_s = friction;
        let r = run(mc, tools, 10.0, 0.3);
        eprintln!("friction {friction}: {r:?}");
        assert!(r.done_at_s.is_some(), "{r:?}");
        assert!(r.position_jump_m < 1e-6, "{r:?}");
        assert!(r.orientation_jump_rad < 1e-4, "{r:?}");
        assert!(r.longest_segment_s < 0.5, "{r:?}");
        assert!(r.frozen_pose_speed_m_s < 1e-9, "{r:?}");
    }
}
