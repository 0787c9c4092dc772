//! Runs every algorithm of the library on a batch of states read from stdin and prints the
//! results, so that tests/python/test_rigid_body_pinocchio.py can compare them with Pinocchio.
//!
//! Input, one command per line, numbers separated by blanks:
//! - `model <urdf path> <base link> <tip link>`
//! - `options <base xyz (3)> <base rpy (3)> <gravity in world (3)> <mass multiplier>
//!   <payload mass> <payload com (3)> <payload inertia ixx ixy ixz iyy iyz izz>
//!   <tool offset xyz (3)> <tool offset rpy (3)>` (rebuilds the model)
//! - `state <q (n)> <q̇ (n)> <q̈ (n)> <τ (n)>`
//!
//! Output, one `result` line per state: link poses (n × [R row-major 9, p 3]), flange pose,
//! tool pose (12 each), J BaseAligned, J Local (6 × n row-major each), J̇q̇ BaseAligned, Local
//! (6 each), rnea, gravity, nonlinear effects (n each), M, C (n × n row-major each), aba (n),
//! det(J Jᵀ), √det(J Jᵀ).

use std::io::{BufRead, Write};
use std::path::PathBuf;

use rigid_body::nalgebra::{Isometry3, Matrix3, Translation3, UnitQuaternion, Vector3};
use rigid_body::{
    ChainSpec, JacobianFrame, ModelOptions, Payload, RobotModel, Workspace, aba, coriolis_matrix,
    forward_kinematics, gravity_torques, jacobian_derivative_times_qd, manipulability,
    manipulability_sqrt, mass_matrix, nonlinear_effects, rnea, tool_jacobian,
};

fn pose(xyz: &[f64], rpy: &[f64]) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(xyz[0], xyz[1], xyz[2]),
        UnitQuaternion::from_euler_angles(rpy[0], rpy[1], rpy[2]),
    )
}

fn parse_numbers(tokens: &[&str], line_no: usize) -> Result<Vec<f64>, String> {
    tokens
        .iter()
        .map(|t| {
            t.parse::<f64>()
                .map_err(|_| format!("stdin line {line_no}: \"{t}\" is not a number"))
        })
        .collect()
}

fn push_rotation_position(out: &mut Vec<f64>, r: &Matrix3<f64>, p: &Vector3<f64>) {
    for i in 0..3 {
        for j in 0..3 {
            out.push(r[(i, j)]);
        }
    }
    out.extend_from_slice(p.as_slice());
}

fn push_row_major(out: &mut Vec<f64>, m: &rigid_body::nalgebra::DMatrix<f64>) {
    for i in 0..m.nrows() {
        for j in 0..m.ncols() {
            out.push(m[(i, j)]);
        }
    }
}

fn evaluate(model: &RobotModel, ws: &mut Workspace, numbers: &[f64]) -> Vec<f64> {
    let n = model.dof();
    let (q, rest) = numbers.split_at(n);
    let (qd, rest) = rest.split_at(n);
    let (qdd, tau) = rest.split_at(n);
    let mut out = Vec::new();
    forward_kinematics(model, ws, q);
    for i in 0..n {
        push_rotation_position(
            &mut out,
            ws.link_rotation_in_base(i),
            ws.link_position_in_base_m(i),
        );
    }
    let flange = *ws.flange_pose_in_base();
    push_rotation_position(
        &mut out,
        &flange.rotation.to_rotation_matrix().into_inner(),
        &flange.translation.vector,
    );
    let tool = ws.tool_pose_in_base();
    push_rotation_position(
        &mut out,
        &tool.rotation.to_rotation_matrix().into_inner(),
        &tool.translation.vector,
    );
    let j_local = tool_jacobian(model, ws, q, JacobianFrame::Local).clone();
    let j_base = tool_jacobian(model, ws, q, JacobianFrame::BaseAligned).clone();
    push_row_major(&mut out, &j_base);
    push_row_major(&mut out, &j_local);
    let mut jdqd = [0.0; 6];
    jacobian_derivative_times_qd(model, ws, q, qd, JacobianFrame::BaseAligned, &mut jdqd);
    out.extend_from_slice(&jdqd);
    jacobian_derivative_times_qd(model, ws, q, qd, JacobianFrame::Local, &mut jdqd);
    out.extend_from_slice(&jdqd);
    let mut v = vec![0.0; n];
    rnea(model, ws, q, qd, qdd, &mut v);
    out.extend_from_slice(&v);
    gravity_torques(model, ws, q, &mut v);
    out.extend_from_slice(&v);
    nonlinear_effects(model, ws, q, qd, &mut v);
    out.extend_from_slice(&v);
    let m = mass_matrix(model, ws, q).clone();
    push_row_major(&mut out, &m);
    let c = coriolis_matrix(model, ws, q, qd).clone();
    push_row_major(&mut out, &c);
    aba(model, ws, q, qd, tau, &mut v);
    out.extend_from_slice(&v);
    out.push(manipulability(&j_base));
    out.push(manipulability_sqrt(&j_base));
    out
}

fn run() -> Result<(), String> {
    let stdin = std::io::stdin();
    let stdout = std::io::stdout();
    let mut out = std::io::BufWriter::new(stdout.lock());
    let mut source: Option<(PathBuf, ChainSpec)> = None;
    let mut model: Option<(RobotModel, Workspace)> = None;
    for (k, line) in stdin.lock().lines().enumerate() {
        let line_no = k + 1;
        let line = line.map_err(|e| format!("stdin: {e}"))?;
        let tokens: Vec<&str> = line.split_whitespace().collect();
        match tokens.first().copied() {
            None => continue,
            Some("model") if tokens.len() == 4 => {
                let chain = ChainSpec::new(tokens[2], tokens[3]);
                let path = PathBuf::from(tokens[1]);
                let m = RobotModel::from_urdf_file(&path, &chain, &ModelOptions::default())
                    .map_err(|e| e.to_string())?;
                let ws = m.workspace();
                model = Some((m, ws));
                source = Some((path, chain));
            }
            Some("options") if tokens.len() == 27 => {
                let x = parse_numbers(&tokens[1..], line_no)?;
                let i = &x[14..20];
                let options = ModelOptions {
                    base_pose_in_world: pose(&x[0..3], &x[3..6]),
                    gravity_in_world_m_s2: Vector3::new(x[6], x[7], x[8]),
                    mass_multiplier: x[9],
                    payload: (x[10] > 0.0).then(|| Payload {
                        mass_kg: x[10],
                        com_in_flange_m: Vector3::new(x[11], x[12], x[13]),
                        inertia_about_com_in_flange_kg_m2: Matrix3::new(
                            i[0], i[1], i[2], i[1], i[3], i[4], i[2], i[4], i[5],
                        ),
                    }),
                    tool_offset_in_flange: pose(&x[20..23], &x[23..26]),
                };
                let (path, chain) = source
                    .as_ref()
                    .ok_or(format!("stdin line {line_no}: options before model"))?;
                let m =
                    RobotModel::from_urdf_file(path, chain, &options).map_err(|e| e.to_string())?;
                let ws = m.workspace();
                model = Some((m, ws));
            }
            Some("state") => {
                let (m, ws) = model
                    .as_mut()
                    .ok_or(format!("stdin line {line_no}: state before model"))?;
                let x = parse_numbers(&tokens[1..], line_no)?;
                if x.len() != 4 * m.dof() {
                    return Err(format!(
                        "stdin line {line_no}: state needs {} numbers, got {}",
                        4 * m.dof(),
                        x.len()
                    ));
                }
                let r = evaluate(m, ws, &x);
                let text: Vec<String> = r.iter().map(|v| format!("{v:.17e}")).collect();
                writeln!(out, "result {}", text.join(" ")).map_err(|e| e.to_string())?;
            }
            Some(cmd) => {
                return Err(format!(
                    "stdin line {line_no}: unknown or malformed command \"{cmd}\""
                ));
            }
        }
    }
    out.flush().map_err(|e| e.to_string())
}

fn main() {
    if let Err(e) = run() {
        eprintln!("rigid_body_probe: {e}");
        std::process::exit(1);
    }
}
