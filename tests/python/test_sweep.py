"""`orchestrator sweep` on the single_panda_move system, locally and on Dask.

Local: a grid of zipped payloads (plant and controller together) and mass multipliers, with a
failing case in it, and metrics of several kinds; the table, the failure row, the exit code 6,
resuming (the failures run again), the plot. Dask: the same sweep file on a LocalCluster of 2
worker processes (started and stopped here) gives the same table as the local run, wall times
aside, also into another output folder (--out).
"""

import csv
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
# `orchestrator sweep` exits with this when a case failed (orchestrator/README.md, "Sweeps").
EXIT_CASES_FAILED = 6
sys.path.insert(0, str(REPO / "python"))


def sweep_file(folder: Path, fmu_dir: Path, workers: int = 2) -> Path:
    # Short runs (0.3 s of the 1.5 s segment: the acceleration phase, where torques peak).
    text = f"""
system = "{(REPO / 'examples' / 'single_panda_move').as_posix()}"
stop = 0.3
workers = {workers}
fmu_dirs = ["{fmu_dir.as_posix()}"]

[set]
"plant.integration_step" = 1e-4

[[axis]]
name = "payload"
parameter = ["plant.payload_mass", "controller.payload_mass"]
values = [0.7, 7.0, -1.0]

[[axis]]
name = "mass"
parameter = ["plant.mass_multiplier", "controller.mass_multiplier"]
values = [1.0, 2.0]

[[metric]]
name = "peak_tau4"
expr = "|plant.tau_applied[4]|"

[[metric]]
name = "peak_ratio"
expr = "|plant.tau_applied[*]| / 87"

[[metric]]
name = "tau4_at_0"
expr = "plant.tau_applied[4]"
reduce = "at"
at = 0.0

[[metric]]
name = "late_speed"
expr = "norm(plant.dq[*])"
lanes = "max"
window = [0.2, 0.3]
reduce = "mean"

[[derived]]
name = "bump"
expr = "peak_tau4 - |tau4_at_0|"

[[derived]]
name = "bump_per_kg"
expr = "bump / payload"

[[plot]]
x = "payload"
y = ["peak_tau4"]
"""
    path = folder / "payload.toml"
    path.write_text(text)
    return path


def read_table(path: Path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def run(orchestrator, *args, cwd=None):
    return subprocess.run([str(orchestrator), *map(str, args)], capture_output=True, text=True, cwd=cwd)


def test_local_sweep_table_failures_resume_and_plot(orchestrator_exe, fmu_dir, tmp_path):
    file = sweep_file(tmp_path, fmu_dir)
    # From a foreign working directory: nothing depends on it.
    proc = run(orchestrator_exe, "sweep", file, "--quiet", cwd=tmp_path)
    assert proc.returncode == EXIT_CASES_FAILED, proc.stderr
    assert "6 runs: 0 reused, 6 ran now (6 new): 4 ok, 0 stopped, 2 failed" in proc.stdout, proc.stdout
    assert "2 of 6 cases failed" in proc.stderr, proc.stderr
    rows = read_table(tmp_path / "payload.results" / "sweep.csv")
    assert [r["case"] for r in rows] == [str(i) for i in range(6)]
    assert [(r["payload"], r["mass"]) for r in rows] == [
        ("0.7", "1.0"), ("0.7", "2.0"), ("7.0", "1.0"), ("7.0", "2.0"), ("-1.0", "1.0"), ("-1.0", "2.0")]
    ok = [r for r in rows if r["status"] == "ok"]
    failed = [r for r in rows if r["status"] == "failed"]
    assert len(ok) == 4 and len(failed) == 2
    for r in failed:
        # the plant's own refusal, naming the parameter, and no metric
        assert "payload_mass" in r["message"], r["message"]
        assert r["peak_tau4"] == "" and r["exit_code"] != "0"
    peak = {(r["payload"], r["mass"]): float(r["peak_tau4"]) for r in ok}
    # a heavier payload and a heavier robot both need more joint-4 torque
    assert peak[("7.0", "1.0")] > peak[("0.7", "1.0")] * 1.5
    assert peak[("0.7", "2.0")] > peak[("0.7", "1.0")] * 1.5
    for r in ok:
        # |tau4| / 87 is one lane of the pattern, so the largest ratio is at least it
        assert float(r["peak_ratio"]) >= float(r["peak_tau4"]) / 87 * (1 - 1e-12)
        # at t = 0 the robot is at rest: joint-4 torque is gravity's, below its peak
        assert abs(float(r["tau4_at_0"])) <= float(r["peak_tau4"])
        assert float(r["late_speed"]) > 0.0
        # derived numbers from the metrics and the axis values, in order
        assert float(r["bump"]) == pytest.approx(float(r["peak_tau4"]) - abs(float(r["tau4_at_0"])), rel=1e-12)
        assert float(r["bump_per_kg"]) == pytest.approx(float(r["bump"]) / float(r["payload"]), rel=1e-12)
    # The recorded CSV of a case holds only the signals the metrics read (plus time).
    # (in the sweep's working folder, apart from the table and git-ignored)
    work = tmp_path / "payload.results" / "work"
    assert (work / ".gitignore").read_text().splitlines()[-1] == "*"
    header = (work / "runs" / "00000" / "results.csv").read_text().splitlines()[0]
    assert header.split(",")[0] == "time"
    assert all(h.startswith(("plant.tau_applied[", "plant.dq[")) for h in header.split(",")[1:]), header
    assert (tmp_path / "payload.results" / "peak_tau4_vs_payload.png").stat().st_size > 1000
    md = (tmp_path / "payload.results" / "sweep.md").read_text()
    assert md.count("\n") == 8 and "| failed |" in md
    # Re-running reuses the four good rows and runs the two failures again (always).
    again = run(orchestrator_exe, "sweep", file, "--quiet")
    assert again.returncode == EXIT_CASES_FAILED, again.stderr
    assert "4 reused, 2 ran now (2 re-run: failed before)" in again.stdout, again.stdout
    assert read_table(tmp_path / "payload.results" / "sweep.csv")[:4] == rows[:4]
    # Another stop time is another run for every case.
    file.write_text(file.read_text().replace("stop = 0.3", "stop = 0.25"))
    changed = run(orchestrator_exe, "sweep", file, "--quiet")
    assert "0 reused, 6 ran now (6 re-run: run settings changed)" in changed.stdout, changed.stdout


def test_sweep_file_errors_name_the_file_and_the_key(orchestrator_exe, fmu_dir, tmp_path):
    file = sweep_file(tmp_path, fmu_dir)
    file.write_text(file.read_text().replace("reduce = \"mean\"", "reduce = \"average\""))
    proc = run(orchestrator_exe, "sweep", file)
    assert proc.returncode == 3
    assert "payload.toml" in proc.stderr and "reduce = \"average\" is none of" in proc.stderr, proc.stderr
    file = sweep_file(tmp_path, fmu_dir)
    file.write_text(file.read_text().replace("[[axis]]\nname = \"mass\"", "[[axis]]\nnmae = \"mass\""))
    proc = run(orchestrator_exe, "sweep", file)
    assert proc.returncode == 3 and "unknown field `nmae`" in proc.stderr, proc.stderr
    # a misspelled parameter is refused before any case runs, naming the key (issue 25.4)
    file = sweep_file(tmp_path, fmu_dir)
    file.write_text(file.read_text().replace('"plant.integration_step"', '"plant.integration_stpe"'))
    proc = run(orchestrator_exe, "sweep", file, "--quiet")
    assert proc.returncode == 3, proc.stdout + proc.stderr
    assert "[set]: 'plant.integration_stpe' is neither a system parameter nor component.variable" in proc.stderr, proc.stderr
    assert not (tmp_path / "payload.results" / "sweep.csv").exists(), "nothing ran"
    # The typo fixed: every case runs and the table holds no trace of it.
    file = sweep_file(tmp_path, fmu_dir)
    proc = run(orchestrator_exe, "sweep", file, "--quiet")
    assert "0 reused, 6 ran now (6 new): 4 ok" in proc.stdout, proc.stdout
    rows = read_table(tmp_path / "payload.results" / "sweep.csv")
    assert not any("integration_stpe" in r["message"] for r in rows)


def test_run_set_overrides_a_binding(orchestrator_exe, fmu_dir, tmp_path):
    system = REPO / "examples" / "single_panda_move"
    base = run(orchestrator_exe, "--fmu-dir", fmu_dir, "run", system, "--out", tmp_path / "a", "--quiet",
               "--stop", "0.2", "--no-default-plots", "--signals", "plant.tau_applied[4]")
    heavy = run(orchestrator_exe, "--fmu-dir", fmu_dir, "run", system, "--out", tmp_path / "b", "--quiet",
                "--stop", "0.2", "--no-default-plots", "--signals", "plant.tau_applied[4]",
                "--set", "plant.payload_mass=7", "--set", "controller.payload_mass=7")
    assert base.returncode == 0 and heavy.returncode == 0, base.stderr + heavy.stderr
    last = lambda p: float((p / "results.csv").read_text().splitlines()[-1].split(",")[1])
    assert abs(last(tmp_path / "b")) > abs(last(tmp_path / "a")) * 1.5
    bad = run(orchestrator_exe, "--fmu-dir", fmu_dir, "run", system, "--out", tmp_path / "c", "--quiet",
              "--set", "plant.payload_mass=heavy")
    assert bad.returncode == 3 and "--set plant.payload_mass: 'heavy' is not a Real" in bad.stderr, bad.stderr
    bad = run(orchestrator_exe, "--fmu-dir", fmu_dir, "run", system, "--out", tmp_path / "c", "--quiet",
              "--set", "plnt.payload_mass=1")
    assert bad.returncode == 3 and "no component of that name" in bad.stderr, bad.stderr


def test_dask_local_cluster_gives_the_local_table(orchestrator_exe, fmu_dir, tmp_path):
    distributed = pytest.importorskip("distributed")
    from dualarm_sweep import run_sweep

    local_dir, dask_dir = tmp_path / "local", tmp_path / "dask"
    local_dir.mkdir()
    dask_dir.mkdir()
    local = run(orchestrator_exe, "sweep", sweep_file(local_dir, fmu_dir), "--quiet")
    assert local.returncode == EXIT_CASES_FAILED, local.stderr
    from dualarm_sweep.cli import main as cli_main
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, distributed.Client(cluster) as client:
        assert len(client.scheduler_info()["workers"]) == 2
        table = run_sweep(sweep_file(dask_dir, fmu_dir), client=client, orchestrator=orchestrator_exe)
        # The command line takes --out as the local one does, and exits 6 for the failures.
        code = cli_main([str(sweep_file(dask_dir, fmu_dir)), "--scheduler", cluster.scheduler_address,
                         "--orchestrator", str(orchestrator_exe), "--out", str(tmp_path / "elsewhere")])
    assert table == dask_dir / "payload.results" / "sweep.csv"
    strip = lambda rows: [{k: v for k, v in r.items() if k != "wall_time_s"} for r in rows]
    assert strip(read_table(table)) == strip(read_table(local_dir / "payload.results" / "sweep.csv"))
    assert code == EXIT_CASES_FAILED
    assert strip(read_table(tmp_path / "elsewhere" / "sweep.csv")) == strip(read_table(table))
    # resuming through Dask: only the two failures are left to run, and the plan says why
    plan = run(orchestrator_exe, "sweep", sweep_file(dask_dir, fmu_dir), "--plan")
    pending = [json.loads(line) for line in plan.stdout.splitlines()]
    assert [(p["index"], p["reason"]) for p in pending] == [(4, "re-run: failed before"), (5, "re-run: failed before")]
    assert "6 runs: 4 reused, 2 to run (2 re-run: failed before)" in plan.stderr, plan.stderr


def test_sigint_stops_a_sweep_soon_and_the_same_command_runs_the_rest(orchestrator_exe, fmu_dir, tmp_path):
    """SIGINT to the sweep alone (as `kill -INT` sends it; a terminal's Ctrl-C reaches the runs
    too): no new run starts, the running ones get the signal and stop, what finished is stored
    and tabled, the sweep exits 130; the same command then runs only the rest."""
    import signal
    import time

    folder = tmp_path / "s"
    folder.mkdir()
    cases = 40
    (folder / "sweep.toml").write_text(f"""
system = "{(REPO / 'examples' / 'single_panda_move').as_posix()}"
workers = 1
fmu_dirs = ["{fmu_dir.as_posix()}"]
out = "out"
[[axis]]
parameter = "plant.payload_mass"
values = [{", ".join(str(0.5 + 0.01 * i) for i in range(cases))}]
[[metric]]
name = "peak_tau4"
expr = "|plant.tau_applied[4]|"
""")
    proc = subprocess.Popen([str(orchestrator_exe), "sweep", str(folder / "sweep.toml"), "--quiet"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    rows = folder / "out" / "work" / "rows.jsonl"
    deadline = time.monotonic() + 300
    while (not rows.is_file() or len(rows.read_text().splitlines()) < 2) and time.monotonic() < deadline:
        assert proc.poll() is None, proc.communicate()
        time.sleep(0.05)
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, out + err
    assert "SIGINT:" in err and "not started" in err, err
    stored = len(rows.read_text().splitlines())
    assert 2 <= stored < cases, f"{stored} rows stored of {cases}: the sweep did not stop early"
    with open(folder / "out" / "sweep.csv", newline="") as f:
        table = list(csv.DictReader(f))
    assert len(table) == stored and all(r["status"] == "ok" for r in table)
    again = subprocess.run([str(orchestrator_exe), "sweep", str(folder / "sweep.toml"), "--quiet"],
                           capture_output=True, text=True, timeout=600)
    assert again.returncode == 0, again.stderr
    assert f"{stored} reused" in again.stdout, again.stdout
    with open(folder / "out" / "sweep.csv", newline="") as f:
        assert len(list(csv.DictReader(f))) == cases
