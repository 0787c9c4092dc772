//! Value references of every block, generated from its modelDescription as the block's own
//! build does (some blocks keep theirs private), one folder per block under OUT_DIR.
//!
//! The binary links the six block crates, and each exports the same `fmi2*` C names (FMI 2.0
//! wants them unprefixed). It never calls those C functions, only the blocks' Rust types, so
//! any one definition will do: the linker is told to accept the duplicates.

use std::path::PathBuf;

const BLOCKS: [&str; 6] = [
    "TrajectoryGenerator",
    "InverseKinematics",
    "JointController",
    "RobotPlant",
    "MainController",
    "Safety",
];

fn main() {
    let manifest = PathBuf::from(std::env::var_os("CARGO_MANIFEST_DIR").expect("set by cargo"));
    let out = PathBuf::from(std::env::var_os("OUT_DIR").expect("set by cargo"));
    for id in BLOCKS {
        let dir = out.join(id);
        let generated = std::fs::create_dir_all(&dir)
            .map_err(|e| format!("creating {}: {e}", dir.display()))
            .and_then(|()| fmi2_export::codegen::find_model_description(&manifest, id))
            .and_then(|xml| {
                println!("cargo::rerun-if-changed={}", xml.display());
                fmi2_export::codegen::generate_file(&xml, &dir, id)
            });
        if let Err(message) = generated {
            eprintln!("error: {id}: {message}");
            std::process::exit(1);
        }
    }
    println!("cargo::rustc-link-arg-bins=-Wl,--allow-multiple-definition");
}
