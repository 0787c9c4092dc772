//! The importer's logger formats printf-style FMU messages with their arguments: a C FMU
//! (tests/fixtures/logging_block.c, built against the vendored FMI 2.0 headers) logs
//! "%s %d %g %%" and a message longer than the shim's buffer; the exact text must reach the
//! orchestrator's log. Needs gcc: without it a test fails under CI (env CI, or REQUIRE_ALL=1 as
//! scripts/test.sh sets it) and elsewhere skips with a `skipped:` line (docs/testing.md).

use std::fs;
use std::io::Write;
use std::path::Path;
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_orchestrator");
/// The shim's buffer (ORCHESTRATOR_LOG_CAPACITY in csrc/fmi2_logger.h), NUL included.
const LOG_CAPACITY: usize = 4096;
/// The length of the fixture's long argument (LONG_ARGUMENT in logging_block.c).
const LONG_ARGUMENT: usize = 5000;

const MODEL_DESCRIPTION: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Logging" guid="{logging}" variableNamingConvention="structured">
  <CoSimulation modelIdentifier="Logging" canHandleVariableCommunicationStepSize="true"/>
  <ModelVariables>
    <ScalarVariable name="y" valueReference="0" causality="output"><Real/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs><Unknown index="1" dependencies=""/></Outputs>
    <InitialUnknowns><Unknown index="1"/></InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
"#;

const SSD: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"
    xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon" version="1.0" name="logging">
  <ssd:System name="logging">
    <ssd:Elements>
      <ssd:Component name="talker" source="resources/Logging.fmu">
        <ssd:Connectors><ssd:Connector name="y" kind="output"><ssc:Real/></ssd:Connector></ssd:Connectors>
      </ssd:Component>
    </ssd:Elements>
  </ssd:System>
  <ssd:DefaultExperiment startTime="0" stopTime="0.03"/>
</ssd:SystemStructureDescription>
"#;

fn have_gcc() -> bool {
    Command::new("gcc")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success())
}

/// True under CI (env CI) or REQUIRE_ALL (scripts/test.sh sets REQUIRE_ALL=1): a missing
/// prerequisite is then a failure, not a skip. REQUIRE_ALL=0 turns it off even under CI.
fn prerequisites_required() -> bool {
    let on = |v: String| !matches!(v.trim(), "" | "0" | "false" | "no" | "off");
    match std::env::var("REQUIRE_ALL") {
        Ok(v) => on(v),
        Err(_) => std::env::var("CI").is_ok_and(on),
    }
}

/// False when gcc is missing and the test may skip (it then returns); under CI/REQUIRE_ALL the
/// test fails naming gcc. The skip goes to the real stderr, which the test harness does not
/// capture, so it shows in `cargo test` output although the test reports ok.
fn gcc_or_skip() -> bool {
    if have_gcc() {
        return true;
    }
    let test = std::thread::current().name().unwrap_or("?").to_string();
    let what = "gcc (builds tests/fixtures/logging_block.c)";
    if prerequisites_required() {
        panic!(
            "{test}: missing prerequisite: {what} (CI/REQUIRE_ALL=1: a skip is a failure; docs/testing.md)"
        );
    }
    let _ = writeln!(
        std::io::stderr(),
        "skipped: {test}: missing prerequisite: {what} (it did not run; under CI it fails)"
    );
    false
}

fn build_system(dir: &Path) -> std::path::PathBuf {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let so = dir.join("Logging.so");
    let out = Command::new("gcc")
        .args([
            "-std=c99", "-Wall", "-Wextra", "-Werror", "-shared", "-fPIC", "-O1",
        ])
        .arg("-I")
        .arg(root.join("../fmus/fmi2/include"))
        .arg("-o")
        .arg(&so)
        .arg(root.join("tests/fixtures/logging_block.c"))
        .output()
        .expect("gcc runs");
    assert!(
        out.status.success(),
        "gcc failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let system = dir.join("system");
    fs::create_dir_all(system.join("resources")).unwrap();
    let mut zip =
        zip::ZipWriter::new(fs::File::create(system.join("resources/Logging.fmu")).unwrap());
    let options = zip::write::SimpleFileOptions::default();
    zip.start_file("modelDescription.xml", options).unwrap();
    zip.write_all(MODEL_DESCRIPTION.as_bytes()).unwrap();
    zip.start_file("binaries/linux64/Logging.so", options)
        .unwrap();
    zip.write_all(&fs::read(&so).unwrap()).unwrap();
    zip.finish().unwrap();
    fs::write(system.join("SystemStructure.ssd"), SSD).unwrap();
    system
}

#[test]
fn fmu_log_messages_reach_the_log_formatted() {
    if !gcc_or_skip() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let system = build_system(dir.path());
    let out = dir.path().join("out");
    // -v: the fmi2OK message is logged at info level.
    let o = Command::new(BIN)
        .arg("-v")
        .arg("run")
        .arg(&system)
        .arg("--step")
        .arg("0.01")
        .arg("--out")
        .arg(&out)
        .output()
        .expect("binary runs");
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{stderr}");
    let lines: Vec<&str> = stderr.lines().collect();
    // printf arguments formatted, "%%" printed as "%", exactly once.
    let formatted = "warning: [talker] fmi2Warning logStatusWarning: hello -7 0.0025 %";
    assert_eq!(
        lines.iter().filter(|l| **l == formatted).count(),
        1,
        "no line `{formatted}` in:\n{stderr}"
    );
    // The long message: the shim keeps LOG_CAPACITY - 1 bytes of the LONG_ARGUMENT + 1 bytes.
    let truncated = format!(
        "info: [talker] fmi2OK logAll: {} [truncated: {} of {} bytes shown]",
        "x".repeat(LOG_CAPACITY - 1),
        LOG_CAPACITY - 1,
        LONG_ARGUMENT + 1
    );
    assert!(
        lines.iter().any(|l| *l == truncated),
        "no truncated line in:\n{stderr}"
    );
}

#[test]
fn without_verbose_only_the_warning_is_shown() {
    if !gcc_or_skip() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let system = build_system(dir.path());
    let o = Command::new(BIN)
        .arg("run")
        .arg(&system)
        .arg("--step")
        .arg("0.01")
        .arg("--out")
        .arg(dir.path().join("out"))
        .output()
        .expect("binary runs");
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{stderr}");
    assert!(stderr.contains("hello -7 0.0025 %"), "{stderr}");
    assert!(!stderr.contains("xxxx"), "{stderr}");
}
