//! The crate's distance functions as a line filter, for the reference check against coal
//! (tests/python/test_safety.py): one case per stdin line, one signed separation (m) per stdout
//! line, in the world frame:
//!
//! ```text
//! capsule_capsule  ax ay az bx by bz r   ax ay az bx by bz r
//! capsule_sphere   ax ay az bx by bz r   cx cy cz r
//! capsule_box      ax ay az bx by bz r   cx cy cz  r11 r12 r13 r21 r22 r23 r31 r32 r33  hx hy hz
//! capsule_floor    ax ay az bx by bz r   z
//! ```
//! (box: centre, rotation row-major box-to-world, half edge lengths.)
//! `cargo run -q -p safety --example distances < cases.txt`

use std::io::{BufRead, Write};

use rigid_body::nalgebra::{Matrix3, Vector3};
use safety::geometry::{
    Capsule, FloorBelow, OrientedBox, capsule_box, capsule_capsule, capsule_floor,
};

/// Numbers a case line holds at most (the box case: 7 + 15).
const MAX_FIELDS: usize = 22;

fn capsule(x: &[f64]) -> Capsule {
    Capsule {
        a_m: Vector3::new(x[0], x[1], x[2]),
        b_m: Vector3::new(x[3], x[4], x[5]),
        radius_m: x[6],
    }
}

fn distance(kind: &str, x: &[f64]) -> Result<f64, String> {
    let want = |n: usize| {
        if x.len() == n {
            Ok(())
        } else {
            Err(format!("{kind}: {} numbers, expected {n}", x.len()))
        }
    };
    match kind {
        "capsule_capsule" => {
            want(14)?;
            Ok(capsule_capsule(&capsule(x), &capsule(&x[7..])))
        }
        "capsule_sphere" => {
            want(11)?;
            let sphere = Capsule {
                a_m: Vector3::new(x[7], x[8], x[9]),
                b_m: Vector3::new(x[7], x[8], x[9]),
                radius_m: x[10],
            };
            Ok(capsule_capsule(&capsule(x), &sphere))
        }
        "capsule_box" => {
            want(22)?;
            let obb = OrientedBox {
                center_m: Vector3::new(x[7], x[8], x[9]),
                rotation: Matrix3::from_row_slice(&x[10..19]),
                half_size_m: Vector3::new(x[19], x[20], x[21]),
            };
            Ok(capsule_box(&capsule(x), &obb))
        }
        "capsule_floor" => {
            want(8)?;
            Ok(capsule_floor(&capsule(x), &FloorBelow { z_m: x[7] }))
        }
        other => Err(format!("unknown case kind '{other}'")),
    }
}

fn main() -> Result<(), String> {
    let stdout = std::io::stdout();
    let mut out = std::io::BufWriter::new(stdout.lock());
    for (n, line) in std::io::stdin().lock().lines().enumerate() {
        let line = line.map_err(|e| format!("stdin: {e}"))?;
        let mut words = line.split_whitespace();
        let Some(kind) = words.next() else { continue };
        let mut x = Vec::with_capacity(MAX_FIELDS);
        for w in words {
            if x.len() == MAX_FIELDS {
                return Err(format!("line {}: more than {MAX_FIELDS} numbers", n + 1));
            }
            x.push(
                w.parse::<f64>()
                    .map_err(|e| format!("line {}: '{w}': {e}", n + 1))?,
            );
        }
        let d = distance(kind, &x).map_err(|e| format!("line {}: {e}", n + 1))?;
        writeln!(out, "{d:.17e}").map_err(|e| e.to_string())?;
    }
    Ok(())
}
