"""A run's outputs say whether it finished, and a failed or killed run never destroys the last
finished one (orchestrator/src/run_folder.rs): the dual scan into a folder, then a run of the
same command with a scenario typo (exit 4) and one killed with SIGKILL mid-run, then a good run.
"""

import json
import signal
import subprocess
import time
from pathlib import Path

from conftest import EXAMPLE_FMUS, require_fmus

REPO = Path(__file__).resolve().parents[2]
EXAMPLE = REPO / "examples" / "dual_panda_xray"


def run(orchestrator, fmu_dir, out, *args, **kw):
    return subprocess.run([str(orchestrator), "run", str(EXAMPLE), "--fmu-dir", str(fmu_dir), "--out", str(out),
                           "--quiet", *args], capture_output=True, text=True, timeout=600, **kw)


def record(folder):
    return json.loads((folder / "run.json").read_text())


def test_failed_and_killed_runs_keep_the_last_finished_one(orchestrator_exe, fmu_dir, tmp_path):
    require_fmus(*EXAMPLE_FMUS)
    out = tmp_path / "results"
    good = run(orchestrator_exe, fmu_dir, out)
    assert good.returncode == 0, good.stderr
    csv = (out / "results.csv").read_bytes()
    plots = sorted(p.name for p in out.glob("*.png"))
    assert record(out)["status"] == "finished" and len(plots) > 5 and (out / "view.html").is_file()

    # A scenario typo: the MainController refuses it in initialization (exit 4).
    typo = run(orchestrator_exe, fmu_dir, out, "--set", "scenario=[[phase]]\nnmae = 1\n[environment]\nfloor_z = 0.0\n")
    assert typo.returncode == 4, typo.stderr
    assert (out / "results.csv").read_bytes() == csv, "the finished run's results are intact"
    assert sorted(p.name for p in out.glob("*.png")) == plots
    failed = tmp_path / "results.failed"
    assert record(failed)["status"] == "failed" and record(failed)["exit_code"] == 4
    assert str(failed) in typo.stderr and "keeps the last finished run" in typo.stderr, typo.stderr

    # SIGKILL mid-run: nothing of it reaches results/; the next run publishes its rows beside.
    proc = subprocess.Popen([str(orchestrator_exe), "run", str(EXAMPLE), "--fmu-dir", str(fmu_dir), "--out", str(out),
                             "--quiet", "--no-view", "--no-default-plots", "--set", "main.terminate_at_end=false",
                             "--stop", "1000"], stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    staged = tmp_path / f".results.running-{proc.pid}" / "results.csv"
    deadline = time.monotonic() + 300
    while not staged.is_file() and time.monotonic() < deadline:
        assert proc.poll() is None, proc.communicate()
        time.sleep(0.05)
    time.sleep(0.5)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert (out / "results.csv").read_bytes() == csv and record(out)["status"] == "finished"

    again = run(orchestrator_exe, fmu_dir, out, "--no-view")
    assert again.returncode == 0, again.stderr
    assert record(out)["status"] == "finished"
    assert not list(tmp_path.glob(".results.*")), list(tmp_path.iterdir())
    killed = record(failed)
    assert killed["status"] == "killed", killed
    assert (failed / "results.csv").stat().st_size > 1000
    # The new run replaced the folder whole: no view of the earlier run beside its results.
    assert not (out / "view.html").exists()
