"""RobotPlant's default integrator (Dormand-Prince 5(4), integration_tolerance 1e-9) on the dual
scan, against a reference solution of the same run: both plants with classical RK4 at a 1e-5 s
substep (100 per communication step; its own error, from RK4's fourth-order law, is ~1e-4 of the
old 1e-4 s default's). Every recorded tool_p_world row of both plants must agree within 1 µm
(the issue's bound) over the whole scan; the run must really use the adaptive integrator (one
internal step per 1 ms step once it has found its step size), and end at the same time.

A second run at the loosest tolerance (1e-2) is held to the same bound: at 1 ms communication
steps one Dormand-Prince step per communication step is already at the reference's rounding
level (~1e-14 m), whatever the tolerance. The check has teeth: with one weight of the tableau
corrupted (b6 = 12/84 instead of 11/84, tried by hand) the deviation is 1.2e-4 m and this test
fails. `pytest -s` prints the deviations.
"""

import os
import subprocess

import numpy as np
import pytest

from conftest import require_fmus
from test_scenarios import EXAMPLES, read_results

UM = 1e-6
PLANTS = ("leader_plant", "follower_plant")


def run_scan(orchestrator, tmp_path, label, settings):
    out = tmp_path / label
    args = [str(orchestrator), "run", str(EXAMPLES / "dual_panda_xray"), "--fmu-dir", str(require_fmus()),
            "--out", str(out), "--no-default-plots", "--quiet"]
    for plant in PLANTS:
        for name, value in settings.items():
            args += ["--set", f"{plant}.{name}={value}"]
    proc = subprocess.run(args, capture_output=True, text=True, cwd=tmp_path)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    print(f"\n{label}: {proc.stdout.strip()}")
    return read_results(out / "results.csv")


def tool_positions(result):
    return np.stack([result[f"{p}.tool_p_world[{i}]"] for p in PLANTS for i in (1, 2, 3)], axis=1)


@pytest.fixture(scope="module")
def reference(orchestrator_exe, tmp_path_factory):
    return run_scan(orchestrator_exe, tmp_path_factory.mktemp("reference"), "rk4_1e-5",
                    {"integrator": "rk4", "integration_step": 1e-5})


@pytest.mark.parametrize("integrator, tolerance", [(None, None), (None, 1e-2), ("dopri5", None), ("dopri5", 1e-2)])
def test_dual_scan_tool_positions_within_1um_of_the_reference(orchestrator_exe, reference, tmp_path, integrator, tolerance):
    """The default (rk43) and dopri5, at the default tolerance and the loosest one."""
    settings = {} if tolerance is None else {"integration_tolerance": tolerance}
    if integrator is not None:
        settings["integrator"] = integrator
    result = run_scan(orchestrator_exe, tmp_path, f"{integrator or 'rk43'}_{tolerance or 'default'}", settings)
    assert np.array_equal(result["time"], reference["time"]), "both runs end at the scan's end"
    deviation = np.max(np.abs(tool_positions(result) - tool_positions(reference)))
    steps = np.concatenate([result[f"{p}.integrator_steps"][1:] for p in PLANTS])
    rejected = np.concatenate([result[f"{p}.integrator_rejected_steps"] for p in PLANTS])
    print(f"{integrator or 'default (rk43)'}, tolerance {tolerance or 'default (1e-9)'}: largest tool_p_world deviation {deviation:.3e} m; "
          f"internal steps per 1 ms step: mean {steps.mean():.3f}, max {steps.max():.0f}; "
          f"rejected {rejected.sum():.0f}")
    assert deviation < 1 * UM
    # The embedded pair really ran: the reference's outputs say 100 substeps, these one step per 1 ms
    # except while the first steps grow from the first trial step (integration_step).
    assert np.all(reference["leader_plant.integrator_steps"][1:] == 100)
    assert np.mean(steps == 1) > 0.99 and steps.max() <= 10


def test_bad_integrator_parameters_are_refused_by_name(orchestrator_exe, tmp_path):
    fmu_dir = require_fmus()
    for name, value, expected in [("integrator", "euler", "integrator"),
                                  ("integration_tolerance", 0.5, "integration_tolerance")]:
        args = [str(orchestrator_exe), "run", str(EXAMPLES / "dual_panda_xray"), "--fmu-dir", str(fmu_dir),
                "--out", str(tmp_path / name), "--no-default-plots", "--quiet", "--stop", "0.01",
                "--set", f"leader_plant.{name}={value}"]
        proc = subprocess.run(args, capture_output=True, text=True, cwd=tmp_path, env=dict(os.environ))
        assert proc.returncode != 0
        assert expected in proc.stdout + proc.stderr, proc.stdout + proc.stderr
