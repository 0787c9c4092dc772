"""The time plot (thesis Fig. 5.6 style) and the table plot of this study.

    .venv/bin/python studies/acceleration_tuning/plot_time.py

Run tune.py first. From the sweeps' per-case results.csv (results_*/work/runs/<case>/, found by
case.json): results_tuned/time_torque_error.png, every joint's required torque
|tau_ff,j| / limit_j (Table B.1; the limits are off in the runs, so the line marks where they
would act) for the original robot at a_max 10 m/s2 and the doubled one at eq. 5.3's a_new, with
joint 4's 60 N m target, and the tool position error in mm with the 1 mm tolerance. From the two
sweep.csv: results_tuned/table.png, the doubled robot's peak against a_max beside eq. 5.2's
line. matplotlib: requirements-plot.txt.
"""

import csv
import json
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

HERE = Path(__file__).resolve().parent
LIMITS = [87, 87, 87, 87, 12, 12, 12]
TARGET4 = 60.0
X = 2.0


def run_csv(results, values):
    want = sorted(values.items())
    for case in sorted((HERE / results / "work" / "runs").glob("*/case.json")):
        key = json.loads(json.loads(case.read_text())["key"])
        if sorted((k, v) for k, v in key) == want:
            with open(case.parent / "results.csv", newline="") as f:
                rows = list(csv.DictReader(f))
            return {k: [float(r[k]) for r in rows] for k in rows[0]}
    sys.exit(f"no run for {values} in {results}: run tune.py first (README)")


def table(results):
    with open(HERE / results / "sweep.csv", newline="") as f:
        return list(csv.DictReader(f))


def time_plot():
    tuned = table("results_tuned")[0]  # joint 4, thesis factor
    cases = [
        ("results_original", {"mass_multiplier": 1.0}, "(a) original robot (x = 1), a_max 10 m/s^2"),
        ("results_tuned", {"rule": tuned["rule"], "a_new": float(tuned["a_new"])},
         f"(b) doubled robot (x = 2), a_max {float(tuned['a_new']):.2f} m/s^2 (eq. 5.3 for joint 4 at 60 N m)"),
    ]
    fig, axes = plt.subplots(3, 1, figsize=(8.5, 8.5), sharex=True)
    for ax, (results, values, title) in zip(axes, cases):
        d = run_csv(results, values)
        for j in range(1, 8):
            ax.plot(d["time"], [abs(x) / LIMITS[j - 1] for x in d[f"leader_jc.tau_feedforward[{j}]"]],
                    lw=1.4 if j in (2, 4) else 0.8, label=f"joint {j}")
        ax.axhline(1.0, color="red", ls="--", lw=1.0, label="torque limit")
        ax.axhline(TARGET4 / 87, color="grey", ls=":", lw=1.0, label="joint 4 target 60 N m")
        ax.set_title(title)
        ax.set_ylabel("|tau_ff| / limit [-]")
        ax.set_ylim(0, 1.65)
        axes[2].plot(d["time"], [max(1000 * e, 1e-5) for e in d["main.leader_position_error"]], lw=1.0,
                     label=title.split(")")[0] + ")")
    axes[2].axhline(1.0, color="red", ls="--", lw=1.0, label="tolerance 1 mm")
    axes[2].set_yscale("log")
    axes[2].set_ylim(1e-5, 2)
    axes[2].set_title("(c) Tool position error |ref - measured| (log scale)")
    axes[2].set_ylabel("error [mm]")
    axes[2].set_xlabel("time [s]")
    for ax in axes:
        ax.grid(True, alpha=0.3)
        ax.legend(loc="center left", bbox_to_anchor=(1.01, 0.5), fontsize=7)
    fig.suptitle("Required joint torques, examples/single_panda scan, limits off")
    fig.tight_layout()
    out = HERE / "results_tuned" / "time_torque_error.png"
    fig.savefig(out, dpi=72)
    print(f"wrote {out}")


def table_plot():
    orig = {float(r["mass_multiplier"]): r for r in table("results_original")}
    tuned = table("results_tuned")
    one, two = orig[1.0], orig[X]
    fig, axes = plt.subplots(1, 2, figsize=(9.5, 3.8))
    for ax, joint, goal in ((axes[0], 4, TARGET4), (axes[1], 2, 87.0)):
        t_g = abs(float(one[f"tau{joint}_gravity"]))
        t_i = float(one[f"tau{joint}_peak"]) - t_g
        a_old = float(one["accel_peak"])
        pts = sorted([(10.0, float(two[f"tau{joint}_peak"]))] +
                     [(float(r["a_new"]), float(r[f"tau{joint}_peak"])) for r in tuned])
        ax.plot([a for a, _ in pts], [t for _, t in pts], "o-", label="measured peak, x = 2")
        grid = [2 + 0.1 * k for k in range(91)]
        ax.plot(grid, [X * t_g + a / a_old * 1.6 * t_i for a in grid], "--",
                label="eq. 5.2, thesis factor 1.6")
        ax.axhline(goal, color="grey", ls=":", label=f"target {goal:g} N m")
        if joint == 2:
            ax.axhline(87, color="red", ls="--", lw=1.0, label="limit 87 N m")
        for r in tuned:
            if r["rule"].startswith(f"joint {joint}"):
                ax.axvline(float(r["a_new"]), color="green", lw=0.6, alpha=0.6)
        ax.set_title(f"Joint {joint}: peak |tau_ff| of the doubled robot (green: eq. 5.3's a_new)")
        ax.title.set_fontsize(9)
        ax.set_xlabel("a_max [m/s^2]")
        ax.set_ylabel("peak torque [N m]")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7)
    fig.tight_layout()
    out = HERE / "results_tuned" / "table.png"
    fig.savefig(out, dpi=80)
    print(f"wrote {out}")


if __name__ == "__main__":
    time_plot()
    table_plot()
