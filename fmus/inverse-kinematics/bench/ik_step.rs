//! Cost of one InverseKinematics step: ns per `evaluate` + `commit` (what the FMU's
//! fmi2Get*/fmi2DoStep run per communication step, without the FMI variable copies), on a
//! Panda tool (the dual scan's leader: its seed and tool orientation) tracking a reference at
//! 0.5 m/s, 1 ms steps: 0.4 s on a straight line, then 1.04 s on a circular arc of radius
//! 0.25 m (centripetal acceleration 1 m/s², the tool turning with the tangent at 2 rad/s),
//! 1442 steps like the scan. The best (minimum) of <repeats> timed replays, each from the same
//! initial solve (not timed), robust against other processes on a shared machine. Also prints
//! the Levenberg–Marquardt iterations per step and the largest residuals. Not a timed test.
//!
//! With `--dump <file>` it also writes every step's outputs (shortest round-trip decimal
//! text, so two dumps compare exactly) for checking that a change keeps the results.
//!
//! Usage: cargo bench -p inverse-kinematics --bench ik_step [-- [--dump <file>] [<repeats (200)>]]

use std::hint::black_box;
use std::io::Write;
use std::sync::Arc;
use std::time::{Duration, Instant};

use inverse_kinematics::{IkOutputs, IkSettings, InverseKinematics, Reference, TargetPose};
use rigid_body::RobotSpec;
use rigid_body::nalgebra::{UnitQuaternion, Vector3, Vector6};
use rigid_body::test_support::repo_robots_dir;

const STEP_S: f64 = 1e-3;
const STEPS: usize = 1442;
const SPEED_M_S: f64 = 0.5;
const LINE_S: f64 = 0.4;
const ARC_RADIUS_M: f64 = 0.25;

/// The reference at `t_s`: line from `p0` along `d`, then an arc turning towards `n` (unit,
/// orthogonal to `d`), the tool rotating about d × n with the tangent on the arc.
fn reference(t_s: f64, p0: Vector3<f64>, r0: UnitQuaternion<f64>) -> Reference {
    let d = Vector3::new(0.0, 1.0, 0.0);
    let n = Vector3::new(-1.0, 0.0, 0.0);
    let p1 = p0 + d * (SPEED_M_S * LINE_S);
    if t_s <= LINE_S {
        return Reference {
            pose: TargetPose {
                position_m: p0 + d * (SPEED_M_S * t_s),
                rotation: r0,
            },
            twist: Vector6::new(d.x, d.y, d.z, 0.0, 0.0, 0.0) * SPEED_M_S,
            acceleration: Vector6::zeros(),
        };
    }
    let rate_rad_s = SPEED_M_S / ARC_RADIUS_M;
    let theta = rate_rad_s * (t_s - LINE_S);
    let (s, c) = theta.sin_cos();
    let centre = p1 + n * ARC_RADIUS_M;
    let position_m = centre + (-n * c + d * s) * ARC_RADIUS_M;
    let v = (n * s + d * c) * (ARC_RADIUS_M * rate_rad_s);
    let a = (n * c - d * s) * (ARC_RADIUS_M * rate_rad_s * rate_rad_s);
    let omega = d.cross(&n) * rate_rad_s;
    Reference {
        pose: TargetPose {
            position_m,
            rotation: UnitQuaternion::from_scaled_axis(omega * (t_s - LINE_S)) * r0,
        },
        twist: Vector6::new(v.x, v.y, v.z, omega.x, omega.y, omega.z),
        acceleration: Vector6::new(a.x, a.y, a.z, 0.0, 0.0, 0.0),
    }
}

/// Steps 1.. of the path from the committed initial solve in `ik`; the outputs of each step.
fn replay(mut ik: InverseKinematics, references: &[Reference], out: &mut Vec<IkOutputs>) {
    out.clear();
    for (k, r) in references.iter().enumerate().skip(1) {
        let t_s = k as f64 * STEP_S;
        let o = ik.evaluate(t_s, black_box(r));
        ik.commit(t_s, &o);
        out.push(o);
    }
}

fn main() {
    let args: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| a != "--bench")
        .collect();
    let (dump, rest) = match args.first().map(String::as_str) {
        Some("--dump") => (Some(args[1].clone()), &args[2..]),
        _ => (None, &args[..]),
    };
    let repeats: usize = rest
        .first()
        .map_or(200, |a| a.parse().expect("repeats: a number"));
    // The dual scan's leader: tool axes turned (rpy 0, -π/2, π) on the flange, its seed.
    let model = RobotSpec {
        tool_rpy_flange_rad: [0.0, -std::f64::consts::FRAC_PI_2, std::f64::consts::PI],
        ..RobotSpec::default()
    }
    .build(Some(&repo_robots_dir()))
    .expect("panda");
    let mut settings = IkSettings::panda_defaults();
    settings
        .q_seed
        .copy_from_slice(&[-0.26, 0.08, 0.27, -1.53, 0.0, 1.17, 0.0]);
    let mut ik = InverseKinematics::new(Arc::new(model), settings).expect("ik");
    let start = ik.solver_mut().tool_pose(&settings.q_seed);
    let references: Vec<Reference> = (0..STEPS)
        .map(|k| reference(k as f64 * STEP_S, start.position_m, start.rotation))
        .collect();
    let initial = ik.evaluate(0.0, &references[0]);
    ik.commit(0.0, &initial);

    let mut outputs = Vec::with_capacity(STEPS);
    let mut best = Duration::MAX;
    for _ in 0..repeats {
        let t0 = Instant::now();
        replay(ik.clone(), &references, &mut outputs);
        best = best.min(t0.elapsed());
    }
    let steps = outputs.len();
    let iterations: usize = outputs.iter().map(|o| o.iterations).sum();
    let max_iterations = outputs.iter().map(|o| o.iterations).max().unwrap_or(0);
    let worst_position_m = outputs
        .iter()
        .map(|o| o.residual_position_m)
        .fold(0.0, f64::max);
    let worst_orientation_rad = outputs
        .iter()
        .map(|o| o.residual_orientation_rad)
        .fold(0.0, f64::max);
    let all_reachable = outputs.iter().all(|o| o.reachable);
    println!(
        "InverseKinematics, Panda at {SPEED_M_S} m/s (line {LINE_S} s, arc r = {ARC_RADIUS_M} m), \
         {steps} steps of {STEP_S} s, best of {repeats}:"
    );
    println!(
        "  {:.0} ns per step (evaluate + commit); LM iterations {:.3} per step (max {max_iterations}); \
         largest residual {worst_position_m:.1e} m / {worst_orientation_rad:.1e} rad; all reachable: {all_reachable}",
        best.as_nanos() as f64 / steps as f64,
        iterations as f64 / steps as f64,
    );
    if let Some(path) = dump {
        let mut file = std::io::BufWriter::new(std::fs::File::create(&path).expect("dump file"));
        writeln!(
            file,
            "step q_des[7] dq_des[7] ddq_des[7] dq_des_derivative[7] dq_des_pinv[7] \
             residual_position residual_orientation manipulability manipulability_sqrt \
             reachable iterations reset"
        )
        .expect("dump");
        for (k, o) in std::iter::once(&initial).chain(&outputs).enumerate() {
            let mut line = format!("{k}");
            for v in [
                o.q_des,
                o.dq_des,
                o.ddq_des,
                o.dq_des_derivative,
                o.dq_des_pinv,
            ] {
                for x in v.iter() {
                    line += &format!(" {x:?}");
                }
            }
            for x in [
                o.residual_position_m,
                o.residual_orientation_rad,
                o.manipulability,
                o.manipulability_sqrt,
            ] {
                line += &format!(" {x:?}");
            }
            line += &format!(" {} {} {}", o.reachable, o.iterations, o.reset);
            writeln!(file, "{line}").expect("dump");
        }
        println!("  outputs of every step: {path}");
    }
}
