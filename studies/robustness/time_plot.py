"""Time plots of one case of this study, drawn like the thesis's figures by the orchestrator's own
plots (a title in words, units on both axes, errors in mm, limits dashed and labelled).

Runs the case again with the values the sweep gave it (read from sweep.toml and the committed
results/sweep.csv) in a copy of its system whose plot annotation is replaced by the plots below,
and writes results/time_<plot>.png. Needs only the standard library (no matplotlib).

    .venv/bin/python studies/robustness/time_plot.py [ORCHESTRATOR] [FMU_DIR]

defaults: target/release/orchestrator (else target/debug), target/fmus.
"""

import csv
import re
import shutil
import subprocess
import sys
import tempfile
import tomllib
from pathlib import Path
from xml.sax.saxutils import quoteattr

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[1]
RESULTS = "results"

# The cases shown: friction 0.36 N m s/rad (within 1 mm, the scan as planned), 2.18 N m s/rad (the
# leader waits for the lagging follower at waypoints of the orbit and restarts without a step:
# 2.36 mm, 42.3 mm before the fixes of 18fdc78/decc1ce) and 1.10 N m s/rad (a restart into the
# orbit's last waypoint before the braking reference is at rest: a 9.3 s crawl that runs 579 mm off
# the path until the follower's IK reports the reference unreachable; see the README).
CASES = {"122": "friction_0.36", "0": "friction_2.18", "162": "friction_1.10"}

# Signals recorded (enough for the plots).
SIGNALS = ["main.*", "*_jc.*share"]

# name, signals, title, vertical axis
PLOTS = [
    ("torque_share",
     "follower_jc.feedforward_share,follower_jc.torque_share,leader_jc.torque_share,limit:1:torque limit",
     "Share of the torque limit: follower required (feed-forward), follower and leader asked",
     "share of the joint's torque limit"),
    ("position_error",
     "main.leader_position_error,main.follower_position_error,main.total_error,limit:0.001:tolerance 1 mm",
     "Tool position errors and the 1 mm tolerance",
     "position error"),
    ("path_deviation",
     "main.leader_path_deviation,main.follower_path_deviation",
     "Distance of each tool from its planned path",
     "path deviation"),
]


def case_settings(case: str):
    """The system folder and the --set arguments of one case of the sweep."""
    sweep = tomllib.loads((HERE / "sweep.toml").read_text())
    with open(HERE / RESULTS / "sweep.csv", newline="") as f:
        row = next(r for r in csv.DictReader(f) if r["case"] == case)
    system = (HERE / sweep["system"]).resolve()
    sets = [f"{k}={v}" for k, v in sweep.get("set", {}).items()]
    for axis in sweep.get("axis", []):
        params = axis.get("parameter", [])
        params = [params] if isinstance(params, str) else params
        name = axis.get("name") or (params[0] if params else axis.get("scenario")) or "system"
        value = row[name]
        if axis.get("system"):
            system = (HERE / value).resolve()
        sets += [f"{p}={value}" for p in params]
    return system, sets


def plot_annotation(robot_plots):
    lines = [f'          <o:Plot name={quoteattr("time_" + n)} signals={quoteattr(s)} '
             f'title={quoteattr(t)} ylabel={quoteattr(y)}/>' for n, s, t, y in robot_plots]
    return "\n".join(lines)


def main(argv):
    orchestrator = Path(argv[1]) if len(argv) > 1 else next(
        p for p in (REPO / "target" / "release" / "orchestrator", REPO / "target" / "debug" / "orchestrator")
        if p.exists())
    fmu_dir = Path(argv[2]) if len(argv) > 2 else REPO / "target" / "fmus"
    for case, label in CASES.items():
        system, sets = case_settings(case)
        with tempfile.TemporaryDirectory() as tmp:
            copy = Path(tmp) / "system"
            shutil.copytree(system, copy)
            ssd = copy / "SystemStructure.ssd"
            text = re.sub(r"[ \t]*<o:Plot [^>]*/>\n", "", ssd.read_text())
            text = text.replace("</o:Orchestrator>", plot_annotation(PLOTS) + "\n        </o:Orchestrator>", 1)
            ssd.write_text(text)
            out = Path(tmp) / "out"
            cmd = [str(orchestrator), "--fmu-dir", str(fmu_dir), "run", str(copy), "--out", str(out),
                   "--quiet", "--no-view", "--signals", *SIGNALS]
            for s in sets:
                cmd += ["--set", s]
            done = subprocess.run(cmd, capture_output=True, text=True)
            print(done.stderr.strip().splitlines()[-1] if done.stderr.strip() else "", file=sys.stderr)
            if done.returncode not in (0, 5):
                sys.exit(f"case {case}: the run failed (exit {done.returncode})")
            for name, *_ in PLOTS:
                target = HERE / RESULTS / f"time_{name}_case{case}_{label}.png"
                shutil.copy(out / f"time_{name}.png", target)
                print(target.relative_to(REPO))


if __name__ == "__main__":
    main(sys.argv)
