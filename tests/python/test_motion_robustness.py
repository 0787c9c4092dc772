"""Motion under model error and disturbances (issue 19): on the dual-arm X-ray scan with the real
FMUs, random draws of the follower's unmodelled joint friction (0-2 N m s/rad on every joint),
the follower controller's believed payload (-50 % .. +50 % of the plant's 0.7 kg) and its
whole-robot mass multiplier (0.9-1.1). No run may stall at an equilibrium (the park of a robot
fed its end twist after its segment ended: stop_code 3); every run finishes, or stops with a
named reason.

The seed is printed (and can be set with MOTION_SEED) so that a failing draw can be replayed.
"""

import csv
import random
import subprocess

import pytest

from conftest import seed

SAMPLES = 8
STALLED = 3


def draws(base: int, n: int):
    rng = random.Random(base)
    for _ in range(n):
        yield {
            "friction_Nms_per_rad": rng.uniform(0.0, 2.0),
            "jc_payload_kg": rng.uniform(0.35, 1.05),
            "jc_mass_multiplier": rng.uniform(0.9, 1.1),
        }


def last_row(csv_path):
    with open(csv_path, newline="") as f:
        rows = csv.DictReader(f)
        last = None
        largest = 0.0
        for row in rows:
            last = row
            largest = max(largest, float(row["main.follower_position_error"]))
    return last, largest


@pytest.mark.parametrize("k", range(SAMPLES))
def test_no_draw_stalls_and_every_run_ends_with_a_reason(k, orchestrator_exe, fmu_dir, repo_root, tmp_path):
    draw = list(draws(seed("MOTION_SEED", 19), SAMPLES))[k]
    print(f"sample {k}: {draw}")
    args = [
        str(orchestrator_exe), "run", str(repo_root / "examples" / "dual_panda_xray"),
        "--fmu-dir", str(fmu_dir), "--out", str(tmp_path / "out"), "--no-default-plots", "--quiet",
        "--set", f"follower_jc.payload_mass={draw['jc_payload_kg']}",
        "--set", f"follower_jc.mass_multiplier={draw['jc_mass_multiplier']}",
    ]
    for j in range(1, 8):
        args += ["--set", f"follower_plant.joint_damping[{j}]={draw['friction_Nms_per_rad']}"]
    proc = subprocess.run(args, capture_output=True, text=True, cwd=tmp_path)
    # 0: done; 5: the MainController stopped the scan (a named reason).
    assert proc.returncode in (0, 5), proc.stdout + proc.stderr
    last, largest = last_row(tmp_path / "out" / "results.csv")
    code = int(float(last["main.stop_code"]))
    assert code != STALLED, f"stalled: {last.get('main.stop_reason')}"
    if proc.returncode == 0:
        assert last["main.done"] in ("1", "true"), last["main.done"]
    else:
        assert code != 0 and last["main.stop_reason"], last
    print(f"  exit {proc.returncode}, stop_code {code}, largest follower error {largest * 1e3:.3f} mm")


def test_a_leader_waiting_for_a_lagging_follower_restarts_without_turning_back(orchestrator_exe, fmu_dir, repo_root, tmp_path):
    """studies/robustness case 0 (friction 2.18 N m s/rad, payload 0.632 kg, mass x1.076): in the
    orbit the follower lags, both brake through, the follower passes its waypoint late in the
    braking and both restart. The leader's restart orientation used to be the bump of its hit
    before the braking at the then-low rate: its reference turned back by most of the braking
    turn in one step (leader projection error 39 mm, joint 2 asked 132 N m against 87)."""
    args = [
        str(orchestrator_exe), "run", str(repo_root / "examples" / "dual_panda_xray"),
        "--fmu-dir", str(fmu_dir), "--out", str(tmp_path / "out"), "--no-default-plots", "--quiet",
        "--set", "follower_jc.payload_mass=0.6317399645653936",
        "--set", "follower_jc.mass_multiplier=1.0762681458701153",
    ]
    for j in range(1, 8):
        args += ["--set", f"follower_plant.joint_damping[{j}]=2.180386123801402"]
    proc = subprocess.run(args, capture_output=True, text=True, cwd=tmp_path)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "saturation starts" not in proc.stdout + proc.stderr
    with open(tmp_path / "out" / "results.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    orbit = [r for r in rows if float(r["main.phase"]) == 2]
    leader_projection = max(float(r["main.leader_projection_error"]) for r in orbit)
    total = max(float(r["main.total_error"]) for r in orbit)
    print(f"orbit: leader projection error {leader_projection * 1e3:.3f} mm, total {total * 1e3:.3f} mm")
    # The leader tracks its own reference; the follower's lag (about 2.3 mm) is the model error.
    assert leader_projection < 0.1e-3
    assert total < 3e-3
