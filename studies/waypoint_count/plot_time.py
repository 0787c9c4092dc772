"""Time plots in the thesis's style from the per-case results.csv of this study's sweep.

    .venv/bin/python studies/waypoint_count/plot_time.py

Reads results/work/runs/<case>/results.csv (written by the sweep; run it first) and draws
results/time_error_torque.png: the reference speed, the largest torque share of the reference
with its limit line and the tool position error in mm with the 1 mm tolerance; and from
results/sweep.csv the table plot results/table.png (path time and errors against the waypoint
count). matplotlib is pinned in requirements-plot.txt beside this file.
"""

import csv
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

HERE = Path(__file__).resolve().parent
RUNS = HERE / "results" / "work" / "runs"
# (case folder, label): 5 waypoints (the thesis's first case) against 81 (the finest spacing,
# where the start and stop ramps span several segments).
CASES = [("00000", "5 waypoints (0.1 m)"), ("00001", "20 waypoints (0.021 m)"), ("00003", "81 waypoints (0.005 m)")]
OUT = HERE / "results" / "time_error_torque.png"
TABLE = HERE / "results" / "sweep.csv"
TABLE_OUT = HERE / "results" / "table.png"


def load(case):
    path = RUNS / case / "results.csv"
    if not path.exists():
        sys.exit(f"{path} missing: run the sweep first (README)")
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    col = lambda n: [float(r[n]) for r in rows]
    speed = [sum(float(r[f"leader_tg.ref_v[{i}]"]) ** 2 for i in (1, 2, 3)) ** 0.5 for r in rows]
    return col("time"), speed, col("leader_jc.feedforward_share"), col("leader_jc.torque_share"), \
        [1000 * e for e in col("main.leader_position_error")]


def main():
    fig, (ax_v, ax_t, ax_e) = plt.subplots(3, 1, figsize=(8, 7.5), sharex=True)
    styles = ["-", "--", ":"]
    for (case, label), ls in zip(CASES, styles):
        t, v, ff, share, err = load(case)
        ax_v.plot(t, v, ls, lw=1.2, label=label)
        ax_t.plot(t, ff, ls, lw=1.2, label=f"feed-forward, {label}")
        ax_e.plot(t, [max(e, 1e-5) for e in err], ls, lw=1.0, label=label)
    ax_v.set_title("Reference tool speed (0.5 m/s target)")
    ax_v.set_ylabel("speed [m/s]")
    ax_t.axhline(1.0, color="red", ls="--", lw=1.0, label="joint torque limit")
    ax_t.set_title("Largest joint torque share of the reference, max_i |tau_ff,i| / limit_i")
    ax_t.set_ylabel("torque / limit [-]")
    ax_t.set_ylim(0, 1.1)
    ax_e.axhline(1.0, color="red", ls="--", lw=1.0, label="tolerance 1 mm")
    ax_e.set_yscale("log")
    ax_e.set_ylim(1e-5, 2)
    ax_e.set_title("Tool position error |ref - measured| (log scale)")
    ax_e.set_ylabel("error [mm]")
    ax_e.set_xlabel("time [s]")
    for ax in (ax_v, ax_t, ax_e):
        ax.grid(True, alpha=0.3)
        ax.legend(loc="center left", bbox_to_anchor=(1.01, 0.5), fontsize=8)
    fig.suptitle("Straight 0.4 m line, Panda, 0.5 m/s, a_max 10 m/s^2")
    fig.tight_layout()
    fig.savefig(OUT, dpi=80)
    print(f"wrote {OUT}")
    table()


def table():
    with open(TABLE, newline="") as f:
        rows = [r for r in csv.DictReader(f) if r["status"] == "ok"]
    n = [int(r["waypoints"]) for r in rows]
    time = [float(r["path_time_s"]) for r in rows]
    fig, (ax_t, ax_e) = plt.subplots(1, 2, figsize=(9, 3.6))
    ax_t.plot(n, [100 * (t / time[0] - 1) for t in time], "o-", label=f"ours (5 waypoints: {time[0]:.3f} s)")
    ax_t.plot([5, 20], [0, 1.76], "s--", label="thesis (5 waypoints 1.76 % faster than 20)")
    ax_t.set_xlabel("waypoints on the 0.4 m line")
    ax_t.set_ylabel("path time above 5 waypoints' [%]")
    ax_t.set_title("Trajectory time")
    ax_e.plot(n, [float(r["error_max_mm"]) for r in rows], "o-", label="largest")
    ax_e.plot(n, [float(r["error_mean_mm"]) for r in rows], "o-", label="mean while moving")
    ax_e.set_xlabel("waypoints on the 0.4 m line")
    ax_e.set_ylabel("position error [mm]")
    ax_e.set_title("Tool position error (tolerance 1 mm)")
    for ax in (ax_t, ax_e):
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(TABLE_OUT, dpi=80)
    print(f"wrote {TABLE_OUT}")


if __name__ == "__main__":
    main()
