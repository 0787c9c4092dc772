"""Shared fixtures of the pytest suites (append new fixtures with distinct names)."""

import os
import pathlib
import shutil
import subprocess
import sys

import pytest

REPO_ROOT = pathlib.Path(__file__).resolve().parents[2]


def default_fmu_dir() -> pathlib.Path:
    """FMU_DIR if set, else <CARGO_TARGET_DIR or repo/target>/fmus (where `cargo xtask fmus` writes)."""
    if os.environ.get("FMU_DIR"):
        return pathlib.Path(os.environ["FMU_DIR"]).resolve()
    target = os.environ.get("CARGO_TARGET_DIR")
    target_dir = pathlib.Path(target) if target else REPO_ROOT / "target"
    if not target_dir.is_absolute():
        target_dir = REPO_ROOT / target_dir
    return target_dir / "fmus"


@pytest.fixture(scope="session")
def repo_root() -> pathlib.Path:
    """The repository root (found relative to this file)."""
    return REPO_ROOT


@pytest.fixture(scope="session")
def fmu_dir() -> pathlib.Path:
    """Directory holding the packed FMUs (env FMU_DIR, default target/fmus)."""
    return default_fmu_dir()


@pytest.fixture(scope="session")
def venv_bin() -> pathlib.Path:
    """The bin directory of the Python environment running the tests (fmutool, fmpy, ...)."""
    return pathlib.Path(sys.executable).parent


@pytest.fixture(scope="session")
def fmutool_exe(venv_bin) -> str:
    """Path of the fmu-manipulation-toolbox CLI `fmutool`."""
    candidate = venv_bin / "fmutool"
    if candidate.exists():
        return str(candidate)
    found = shutil.which("fmutool")
    if found is None:
        pytest.fail("fmutool not found (install tests/python/requirements.txt)")
    return found


@pytest.fixture(scope="session")
def fmi2_test_block_fmu(tmp_path_factory) -> pathlib.Path:
    """The export layer's own test block, built and packed by `cargo xtask test-fmu` into a
    temporary directory (never into target/fmus)."""
    out = tmp_path_factory.mktemp("fmi2-test-block")
    cargo = os.environ.get("CARGO", "cargo")
    result = subprocess.run(
        [cargo, "xtask", "test-fmu", "--out", str(out)],
        cwd=REPO_ROOT,
        capture_output=True,
        text=True,
    )
    if result.returncode != 0:
        pytest.fail(f"cargo xtask test-fmu failed:\n{result.stderr}")
    return out / "Fmi2TestBlock.fmu"


@pytest.fixture(scope="session")
def orchestrator_exe() -> pathlib.Path:
    """The orchestrator binary, built here if needed (debug, the profile `cargo test` already
    built; ORCHESTRATOR_PROFILE=release for timing), in the target dir cargo metadata reports."""
    import json

    cargo = os.environ.get("CARGO", "cargo")
    profile = os.environ.get("ORCHESTRATOR_PROFILE", "debug")
    meta = json.loads(
        subprocess.check_output([cargo, "metadata", "--format-version", "1", "--no-deps"], cwd=REPO_ROOT)
    )
    flags = ["--release"] if profile == "release" else []
    subprocess.check_call([cargo, "build", "-q", "-p", "orchestrator", "--bin", "orchestrator", *flags], cwd=REPO_ROOT)
    return pathlib.Path(meta["target_directory"]) / profile / "orchestrator"


@pytest.fixture(scope="session")
def packed_ssps(fmu_dir, tmp_path_factory) -> pathlib.Path:
    """Every example packed as <name>.ssp by `cargo xtask ssp` into a temporary directory, with
    the FMUs of `fmu_dir` (skips when they are not built)."""
    if not all((fmu_dir / f"{m}.fmu").is_file() for m in
               ["TrajectoryGenerator", "InverseKinematics", "JointController", "RobotPlant", "MainController", "Safety"]):
        pytest.skip(f"FMUs not built in {fmu_dir} (run cargo xtask fmus)")
    out = tmp_path_factory.mktemp("ssp")
    cargo = os.environ.get("CARGO", "cargo")
    result = subprocess.run(
        [cargo, "xtask", "ssp", "--fmu-dir", str(fmu_dir), "--out", str(out)],
        cwd=REPO_ROOT,
        capture_output=True,
        text=True,
    )
    if result.returncode != 0:
        pytest.fail(f"cargo xtask ssp failed:\n{result.stderr}")
    return out
