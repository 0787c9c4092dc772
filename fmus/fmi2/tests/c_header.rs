//! Checks every exported function's type against the official FMI 2.0.1 header
//! (`fmus/fmi2/include/fmi2Functions.h`, vendored unchanged with its BSD-2 licence): a C file
//! includes the header and redeclares each function with the C types rendered from
//! `types::C_PROTOTYPES` (the same tokens the export macro's compile-time checks use); gcc refuses
//! any conflicting redeclaration. `FMI2_HEADER_DIR` points the check at another copy.

use std::path::{Path, PathBuf};
use std::process::Command;

use fmi2_export::types::{C_PROTOTYPES, rust_type_to_c};

fn header_dir() -> PathBuf {
    if let Some(dir) = std::env::var_os("FMI2_HEADER_DIR") {
        return PathBuf::from(dir);
    }
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("include");
    assert!(
        dir.join("fmi2Functions.h").is_file(),
        "vendored FMI 2.0 header missing: {}",
        dir.join("fmi2Functions.h").display()
    );
    dir
}

fn c_source(prototypes: &[(String, String, Vec<String>)]) -> String {
    let mut c = String::from("#include \"fmi2Functions.h\"\n");
    for (name, ret, args) in prototypes {
        let args = if args.is_empty() {
            "void".to_owned()
        } else {
            args.join(", ")
        };
        c.push_str(&format!("{ret} {name}({args});\n"));
        // Taking the address with the header's function-pointer type as well.
        c.push_str(&format!("{name}TYPE *const check_{name} = &{name};\n"));
    }
    c
}

fn compiles(source: &str) -> Result<(), String> {
    let dir = tempfile::tempdir().map_err(|e| e.to_string())?;
    let file = dir.path().join("check.c");
    std::fs::write(&file, source).map_err(|e| e.to_string())?;
    let output = Command::new("gcc")
        .args([
            "-std=c99",
            "-Wall",
            "-Werror",
            "-pedantic",
            "-fsyntax-only",
            "-I",
        ])
        .arg(header_dir())
        .arg(&file)
        .output()
        .map_err(|e| format!("running gcc: {e}"))?;
    if output.status.success() {
        Ok(())
    } else {
        Err(String::from_utf8_lossy(&output.stderr).into_owned())
    }
}

fn our_prototypes() -> Vec<(String, String, Vec<String>)> {
    C_PROTOTYPES
        .iter()
        .map(|(name, ret, args)| {
            (
                name.to_string(),
                rust_type_to_c(ret),
                args.iter().map(|a| rust_type_to_c(a)).collect(),
            )
        })
        .collect()
}

#[test]
fn exported_signatures_match_the_fmi2_header() {
    let prototypes = our_prototypes();
    assert_eq!(prototypes.len(), 34);
    compiles(&c_source(&prototypes)).unwrap();
}

#[test]
fn the_check_fails_on_a_wrong_signature() {
    // Control: fmi2DoStep with an Integer communication point must be refused by gcc.
    let mut prototypes = our_prototypes();
    let do_step = prototypes.iter_mut().find(|p| p.0 == "fmi2DoStep").unwrap();
    do_step.2[1] = "fmi2Integer".to_owned();
    let err = compiles(&c_source(&prototypes)).unwrap_err();
    assert!(
        err.contains("conflicting types for") && err.contains("fmi2DoStep"),
        "{err}"
    );
    assert_eq!(
        err.matches("error:").count(),
        2,
        "only fmi2DoStep may conflict: {err}"
    );
}
