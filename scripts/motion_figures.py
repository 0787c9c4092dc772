#!/usr/bin/env python3
"""Phase times and peak reference accelerations of the example runs (issue 19's figures).

Usage (after `cargo xtask run <name>` for each example, or any folder of run outputs):
    python3 scripts/motion_figures.py [RESULTS_DIR]      # default: results

For every example folder with a results.csv: when each phase starts, when the MainController is
done, and the largest |reference acceleration| (m/s², the TrajectoryGenerators' ref_a) of each
robot, beside the scenario's a_max. Standard library only.
"""

import csv
import math
import pathlib
import sys

EXAMPLES = ["dual_panda_xray", "panda_kinova_xray", "panda_ur10_xray", "single_panda", "time_scaling_panda"]
A_MAX_M_S2 = 10.0  # the examples' leader_acceleration / follower_acceleration (thesis)


def number(text: str) -> float:
    try:
        return float(text)
    except ValueError:
        return 1.0 if text == "true" else 0.0


def figures(csv_path: pathlib.Path) -> str:
    starts: dict[int, float] = {}
    done_at = math.nan
    peak = {}
    with open(csv_path, newline="") as f:
        for row in csv.DictReader(f):
            t = float(row["time"])
            phase = int(number(row["main.phase"]))
            starts.setdefault(phase, t)
            if math.isnan(done_at) and number(row["main.done"]) > 0:
                done_at = t
            for robot in ("leader", "follower"):
                if f"{robot}_tg.ref_a[1]" in row:
                    a = math.sqrt(sum(number(row[f"{robot}_tg.ref_a[{i}]"]) ** 2 for i in (1, 2, 3)))
                    peak[robot] = max(peak.get(robot, 0.0), a)
    phases = " / ".join(f"{starts[p]:.3f}" for p in sorted(starts))
    accel = ", ".join(f"{r} {a:.2f}" for r, a in peak.items())
    return f"phases start {phases} s, done {done_at:.3f} s; peak |ref_a| {accel} m/s² (a_max {A_MAX_M_S2:g})"


def main() -> int:
    root = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else "results")
    found = False
    for name in EXAMPLES:
        path = root / name / "results.csv"
        if path.is_file():
            found = True
            print(f"{name}: {figures(path)}")
    if not found:
        print(f"no example results.csv under {root}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
