"""Shared fixtures of the pytest suites (append new fixtures with distinct names), and the suite's
rules (docs/testing.md):

- one place decides where the FMUs are (`default_fmu_dir`) and builds the orchestrator
  (`orchestrator_exe`); modules use these, never their own paths or builds;
- REQUIRE_ALL=1 (scripts/test.sh sets it; CI set in the environment does too): a skipped test
  is a failure, unless it is on the allow-list in docs/testing.md with the reason it skipped;
- random tests take their seed from `seed(ENV, default)`: printed, and ENV=<seed> replays it.
"""

import fnmatch
import functools
import json
import os
import pathlib
import shutil
import subprocess
import sys

import pytest

REPO_ROOT = pathlib.Path(__file__).resolve().parents[2]
TESTING_DOC = REPO_ROOT / "docs" / "testing.md"
# The FMUs `cargo xtask fmus` packs, which the example systems use.
EXAMPLE_FMUS = ("MainController", "TrajectoryGenerator", "InverseKinematics", "JointController", "RobotPlant", "Safety")


# ---------------------------------------------------------------------------------------------
# Where things are


@functools.lru_cache(maxsize=None)
def cargo_target_dir() -> pathlib.Path:
    """The cargo target directory, found as xtask finds it (xtask/src/build.rs): CARGO_TARGET_DIR
    (relative to the repository) if set, else what `cargo metadata` reports, else repo/target."""
    target = os.environ.get("CARGO_TARGET_DIR")
    if target:
        path = pathlib.Path(target)
        return path if path.is_absolute() else REPO_ROOT / path
    cargo = os.environ.get("CARGO", "cargo")
    try:
        meta = subprocess.run([cargo, "metadata", "--format-version", "1", "--no-deps"], cwd=REPO_ROOT,
                              check=True, capture_output=True, text=True).stdout
        return pathlib.Path(json.loads(meta)["target_directory"])
    except (OSError, subprocess.CalledProcessError, ValueError, KeyError):
        return REPO_ROOT / "target"


def default_fmu_dir() -> pathlib.Path:
    """The one place that decides where the FMUs are: FMU_DIR if set, else <cargo target dir>/fmus
    (where `cargo xtask fmus` writes them)."""
    if os.environ.get("FMU_DIR"):
        return pathlib.Path(os.environ["FMU_DIR"]).resolve()
    return cargo_target_dir() / "fmus"


def require_fmus(*names: str) -> pathlib.Path:
    """default_fmu_dir(), after skipping the test when one of the FMUs `names` (default: all of
    EXAMPLE_FMUS) is not built there (a failure under REQUIRE_ALL)."""
    fmu_dir = default_fmu_dir()
    missing = [m for m in names or EXAMPLE_FMUS if not (fmu_dir / f"{m}.fmu").is_file()]
    if missing:
        pytest.skip(f"FMUs not built in {fmu_dir}: {', '.join(missing)} (run cargo xtask fmus)")
    return fmu_dir


@pytest.fixture(scope="session")
def repo_root() -> pathlib.Path:
    """The repository root (found relative to this file)."""
    return REPO_ROOT


@pytest.fixture(scope="session")
def fmu_dir() -> pathlib.Path:
    """Directory holding the packed FMUs (default_fmu_dir: env FMU_DIR, default <target>/fmus)."""
    return default_fmu_dir()


@pytest.fixture(scope="session")
def example_fmus() -> pathlib.Path:
    """default_fmu_dir(), once every FMU of EXAMPLE_FMUS is built there (skips otherwise)."""
    return require_fmus(*EXAMPLE_FMUS)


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
    """The orchestrator binary (the only definition of this fixture: modules use it), built here
    if needed (debug, the profile `cargo test` already built; ORCHESTRATOR_PROFILE=release for
    timing), in the cargo target dir."""
    cargo = os.environ.get("CARGO", "cargo")
    profile = os.environ.get("ORCHESTRATOR_PROFILE", "debug")
    flags = ["--release"] if profile == "release" else []
    subprocess.check_call([cargo, "build", "-q", "-p", "orchestrator", "--bin", "orchestrator", *flags], cwd=REPO_ROOT)
    return cargo_target_dir() / profile / "orchestrator"


@pytest.fixture(scope="session")
def packed_ssps(fmu_dir, tmp_path_factory) -> pathlib.Path:
    """Every example packed as <name>.ssp by `cargo xtask ssp` into a temporary directory, with
    the FMUs of `fmu_dir` (skips when they are not built)."""
    require_fmus(*EXAMPLE_FMUS)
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


# ---------------------------------------------------------------------------------------------
# Seeds of random tests


def seed(env: str, default: int) -> int:
    """The seed of a random draw: env `env` if set, else `default` (what CI runs). Printed, so a
    failing test's captured output names the command line that replays it. Call it inside the
    test (or its fixture), not at import, so the print is captured with the test."""
    raw = os.environ.get(env, "").strip()
    value = int(raw) if raw else default
    print(f"seed: {env}={value} (replay: {env}={value} python -m pytest ...)")
    return value


# ---------------------------------------------------------------------------------------------
# REQUIRE_ALL: a skip is a failure unless allow-listed


def _on(value: str) -> bool:
    return value.strip().lower() not in ("", "0", "false", "no", "off")


def require_all() -> bool:
    """REQUIRE_ALL decides if set (scripts/test.sh sets 1; 0 turns it off); else CI does."""
    if "REQUIRE_ALL" in os.environ:
        return _on(os.environ["REQUIRE_ALL"])
    return _on(os.environ.get("CI", ""))


ALLOW_LIST_BEGIN = "<!-- skip-allow-list:begin -->"
ALLOW_LIST_END = "<!-- skip-allow-list:end -->"


@functools.lru_cache(maxsize=None)
def skip_allow_list() -> tuple:
    """(test pattern, skip reason substring) of each row of the table between ALLOW_LIST_BEGIN
    and ALLOW_LIST_END in docs/testing.md: `| `pattern` | `reason` | why |`. Empty (every skip
    fatal) when the file or the markers are missing."""
    try:
        text = TESTING_DOC.read_text()
    except OSError:
        return ()
    if ALLOW_LIST_BEGIN not in text or ALLOW_LIST_END not in text:
        return ()
    block = text.split(ALLOW_LIST_BEGIN, 1)[1].split(ALLOW_LIST_END, 1)[0]
    entries = []
    for line in block.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) >= 3 and cells[0].startswith("`") and cells[1].startswith("`"):
            entries.append((cells[0].strip("`"), cells[1].strip("`")))
    return tuple(entries)


def _test_ids(path, nodeid: str):
    """The ids an allow-list pattern is matched against: path relative to the repository, then
    ::name with and without its parameters (so a pattern holds whatever the rootdir)."""
    try:
        rel = pathlib.Path(path).resolve().relative_to(REPO_ROOT).as_posix()
    except ValueError:
        rel = str(path)
    rest = nodeid.split("::", 1)[1] if "::" in nodeid else ""
    if not rest:
        return [rel]
    return [f"{rel}::{rest}", f"{rel}::{rest.split('[', 1)[0]}"]


def _skip_reason(report) -> str:
    longrepr = report.longrepr
    if isinstance(longrepr, tuple) and len(longrepr) == 3:
        reason = str(longrepr[2])
    else:
        reason = str(longrepr)
    return reason.removeprefix("Skipped: ")


def _allowed(ids, reason: str) -> bool:
    return any(fnmatch.fnmatchcase(i, pattern) and needle in reason
               for pattern, needle in skip_allow_list() for i in ids)


def _fatal(report, ids, reason: str) -> None:
    report.outcome = "failed"
    report.longrepr = (
        f"REQUIRE_ALL: {ids[0]} skipped ({reason}); under REQUIRE_ALL/CI a skip is a failure unless the "
        f"test and this reason are on the allow-list in docs/testing.md. Install the missing prerequisite "
        f"(scripts/test.sh installs what it can), or run with REQUIRE_ALL=0 to let it skip."
    )


_ALLOWED_SKIPS = []


@pytest.hookimpl(wrapper=True)
def pytest_runtest_makereport(item, call):
    report = yield
    if report.skipped and not hasattr(report, "wasxfail") and require_all():
        ids, reason = _test_ids(item.path, item.nodeid), _skip_reason(report)
        if _allowed(ids, reason):
            _ALLOWED_SKIPS.append(ids[0])
        else:
            _fatal(report, ids, reason)
    return report


@pytest.hookimpl(wrapper=True)
def pytest_make_collect_report(collector):
    """A module skipped as a whole at import (pytest.importorskip) is fatal too."""
    report = yield
    if report.skipped and require_all() and getattr(collector, "path", None) is not None:
        ids, reason = _test_ids(collector.path, report.nodeid), _skip_reason(report)
        if not _allowed(ids, reason):
            _fatal(report, ids, reason)
    return report


def pytest_terminal_summary(terminalreporter):
    """Under REQUIRE_ALL, one line even with -q: how many skips the allow-list let through."""
    if require_all():
        terminalreporter.write_line(
            f"REQUIRE_ALL: {len(_ALLOWED_SKIPS)} skip(s) allowed by the allow-list in docs/testing.md"
            + (f": {', '.join(_ALLOWED_SKIPS)}" if _ALLOWED_SKIPS else ""))


def pytest_report_header(config):
    mode = "on: a skip not on the allow-list fails" if require_all() else "off: skips are allowed"
    return [f"REQUIRE_ALL {mode} ({len(skip_allow_list())} allow-list entries in docs/testing.md); "
            f"FMUs from {default_fmu_dir()}"]
