//! Rust side of scripts/bench-rigid-body.sh: ns per call of each algorithm on the Panda, over a
//! fixed set of random states inside the joint limits: the best (minimum) of <repeats> timed
//! passes over all states, which is robust against other processes on a shared machine. Writes
//! the states to a file so that the Pinocchio C++ program (bench/pinocchio_bench.cpp) times
//! the same ones the same way.
//!
//! Usage: cargo bench -p rigid-body --bench panda -- <robots dir> <states file out> <states> <repeats>

use std::hint::black_box;
use std::io::Write;
use std::path::Path;
use std::time::Instant;

use rigid_body::{
    JacobianFrame, ModelOptions, RobotModel, Workspace, aba, forward_kinematics, gravity_torques,
    mass_matrix, nonlinear_effects, rnea, tool_jacobian,
};

struct State {
    q: Vec<f64>,
    qd: Vec<f64>,
    qdd: Vec<f64>,
    tau: Vec<f64>,
}

/// xorshift64*, so that the states do not depend on a crate version.
struct Rng(u64);

impl Rng {
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let x = self.0.wrapping_mul(0x2545_F491_4F6C_DD1D);
        lo + (hi - lo) * ((x >> 11) as f64 / (1u64 << 53) as f64)
    }
}

fn best_ns_per_call(
    states: &[State],
    repeats: usize,
    ws: &mut Workspace,
    mut call: impl FnMut(&State, &mut Workspace) -> f64,
) -> f64 {
    let mut best = f64::INFINITY;
    for _ in 0..repeats {
        let mut checksum = 0.0;
        let t0 = Instant::now();
        for s in states {
            checksum += call(black_box(s), ws);
        }
        let ns = t0.elapsed().as_nanos() as f64 / states.len() as f64;
        black_box(checksum);
        best = best.min(ns);
    }
    best
}

fn main() {
    let args: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| a != "--bench")
        .collect();
    if args.len() != 4 {
        eprintln!("usage: panda <robots dir> <states file out> <states> <repeats>");
        std::process::exit(2);
    }
    let model = RobotModel::shipped("panda", Path::new(&args[0]), &ModelOptions::default())
        .unwrap_or_else(|e| {
            eprintln!("{e}");
            std::process::exit(1)
        });
    let count: usize = args[2].parse().expect("states: a number");
    let repeats: usize = args[3].parse().expect("repeats: a number");
    let n = model.dof();
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
    let states: Vec<State> = (0..count)
        .map(|_| {
            let lo = model.lower_position_limits_rad();
            let hi = model.upper_position_limits_rad();
            State {
                q: (0..n).map(|i| rng.uniform(lo[i], hi[i])).collect(),
                qd: (0..n).map(|_| rng.uniform(-2.0, 2.0)).collect(),
                qdd: (0..n).map(|_| rng.uniform(-5.0, 5.0)).collect(),
                tau: (0..n)
                    .map(|i| rng.uniform(-1.0, 1.0) * model.effort_limits_n_m()[i])
                    .collect(),
            }
        })
        .collect();
    let mut file = std::io::BufWriter::new(std::fs::File::create(&args[1]).expect("states file"));
    writeln!(file, "{n} {count}").unwrap();
    for s in &states {
        let all: Vec<String> = [&s.q, &s.qd, &s.qdd, &s.tau]
            .iter()
            .flat_map(|v| v.iter().map(|x| format!("{x:.17e}")))
            .collect();
        writeln!(file, "{}", all.join(" ")).unwrap();
    }
    drop(file);

    let mut ws = model.workspace();
    let mut out = vec![0.0; n];
    let m = &model;
    let report = |name: &str, ns: f64| println!("{name} {ns:.1}");
    report(
        "fk",
        best_ns_per_call(&states, repeats, &mut ws, |s, ws| {
            forward_kinematics(m, ws, &s.q);
            ws.link_position_in_base_m(n - 1)[0]
        }),
    );
    report(
        "jacobian",
        best_ns_per_call(&states, repeats, &mut ws, |s, ws| {
            tool_jacobian(m, ws, &s.q, JacobianFrame::BaseAligned)[(0, 0)]
        }),
    );
    report(
        "rnea",
        best_ns_per_call(&states, repeats, &mut ws, |s, ws| {
            rnea(m, ws, &s.q, &s.qd, &s.qdd, &mut out);
            out[0]
        }),
    );
    report(
        "crba",
        best_ns_per_call(&states, repeats, &mut ws, |s, ws| {
            mass_matrix(m, ws, &s.q)[(0, 1)]
        }),
    );
    report(
        "aba",
        best_ns_per_call(&states, repeats, &mut ws, |s, ws| {
            aba(m, ws, &s.q, &s.qd, &s.tau, &mut out);
            out[0]
        }),
    );
    report(
        "gravity",
        best_ns_per_call(&states, repeats, &mut ws, |s, ws| {
            gravity_torques(m, ws, &s.q, &mut out);
            out[0]
        }),
    );
    report(
        "nle",
        best_ns_per_call(&states, repeats, &mut ws, |s, ws| {
            nonlinear_effects(m, ws, &s.q, &s.qd, &mut out);
            out[0]
        }),
    );
}
