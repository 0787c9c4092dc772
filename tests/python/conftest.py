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
