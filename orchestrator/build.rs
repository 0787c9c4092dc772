//! Compiles the C shim that receives the variadic `fmi2CallbackLogger` calls of the FMUs and
//! formats them with vsnprintf (csrc/fmi2_logger.c), against the vendored FMI 2.0 headers.

fn main() {
    for path in [
        "csrc/fmi2_logger.c",
        "csrc/fmi2_logger.h",
        "../fmus/fmi2/include",
    ] {
        println!("cargo::rerun-if-changed={path}");
    }
    cc::Build::new()
        .file("csrc/fmi2_logger.c")
        .include("csrc")
        .include("../fmus/fmi2/include")
        .std("c99")
        .warnings(true)
        .extra_warnings(true)
        .warnings_into_errors(true)
        .compile("orchestrator_fmi2_logger");
}
