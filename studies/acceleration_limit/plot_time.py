"""The time plot (thesis Figs. 4.9/4.10 style) and the table plot of this study.

    .venv/bin/python studies/acceleration_limit/plot_time.py

Reads the sweep's per-case results.csv (results/work/runs/<case>/, found by its case.json; run
the sweep first) for a_max 10 and 20 m/s2 at the thesis's 0.5 m/s and draws
results/time_accel_torque_error.png: the reference acceleration with a_max, every joint's
required torque |tau_ff,j| / limit_j (the reference's inverse dynamics) with the limit line, the
clamped joint's applied and unsaturated torque, and the tool position error in mm with the 1 mm
tolerance. From results/sweep.csv: results/table.png. matplotlib: requirements-plot.txt.
"""

import csv
import json
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

HERE = Path(__file__).resolve().parent
RESULTS = HERE / "results"
LIMITS = [87, 87, 87, 87, 12, 12, 12]
SPEED = 0.5
CASES = [10.0, 20.0]  # a_max at SPEED


def run_csv(values):
    """The run folder whose case.json key holds exactly these axis values."""
    want = sorted(values.items())
    for case in sorted((RESULTS / "work" / "runs").glob("*/case.json")):
        key = json.loads(json.loads(case.read_text())["key"])
        if sorted((k, v) for k, v in key) == want:
            with open(case.parent / "results.csv", newline="") as f:
                rows = list(csv.DictReader(f))
            return {k: [float(r[k]) for r in rows] for k in rows[0]}
    sys.exit(f"no run for {values} under {RESULTS / 'work' / 'runs'}: run the sweep first (README)")


def norm3(d, name):
    return [sum(d[f"{name}[{i}]"][k] ** 2 for i in (1, 2, 3)) ** 0.5 for k in range(len(d["time"]))]


def time_plot():
    runs = {a: run_csv({"a_max": a, "speed": SPEED}) for a in CASES}
    fig, axes = plt.subplots(4, 1, figsize=(8.5, 10), sharex=True)
    ax_a, *ax_tau, ax_e = axes
    for (a, d), ls in zip(runs.items(), ["-", "--"]):
        line, = ax_a.plot(d["time"], norm3(d, "leader_tg.ref_a"), ls, lw=1.0, label=f"a_max {a:g} m/s^2")
        ax_a.axhline(a, color=line.get_color(), ls=":", lw=1.0)
        ax_e.plot(d["time"], [1000 * e for e in d["main.leader_position_error"]], ls, lw=1.0, label=f"a_max {a:g} m/s^2")
    ax_a.set_title(f"(a) Reference tool acceleration |a_ref| (dotted: a_max), {SPEED} m/s")
    ax_a.set_ylabel("acceleration [m/s^2]")
    for ax, (a, d) in zip(ax_tau, runs.items()):
        for j in range(1, 8):
            ax.plot(d["time"], [abs(x) / LIMITS[j - 1] for x in d[f"leader_jc.tau_feedforward[{j}]"]], lw=0.9,
                    label=f"joint {j} required")
        if any(d["leader_jc.saturated[2]"]):
            ax.plot(d["time"], [abs(x) / 87 for x in d["leader_jc.tau_unsaturated[2]"]], "k:", lw=0.9,
                    label="joint 2 control law (unsaturated)")
            ax.plot(d["time"], [abs(x) / 87 for x in d["leader_jc.tau[2]"]], "k-", lw=1.4, alpha=0.5,
                    label="joint 2 applied (clamped)")
        ax.axhline(1.0, color="red", ls="--", lw=1.0, label="torque limit")
        ax.set_ylim(0, 2.05)
        ax.set_ylabel("|torque| / limit [-]")
    ax_tau[0].set_title(f"(b) Required joint torques |tau_ff,j| / limit_j, a_max {CASES[0]:g} m/s^2")
    ax_tau[1].set_title(f"(c) The same at a_max {CASES[1]:g} m/s^2: joint 2 clamps")
    ax_e.axhline(1.0, color="red", ls="--", lw=1.0, label="tolerance 1 mm")
    ax_e.set_title("(d) Tool position error |ref - measured|")
    ax_e.set_ylabel("error [mm]")
    ax_e.set_xlabel("time [s]")
    for ax in axes:
        ax.grid(True, alpha=0.3)
        ax.legend(loc="center left", bbox_to_anchor=(1.01, 0.5), fontsize=7)
    fig.suptitle("examples/single_panda scan, Panda, 0.7 kg end effector")
    fig.tight_layout()
    out = RESULTS / "time_accel_torque_error.png"
    fig.savefig(out, dpi=72)
    print(f"wrote {out}")


def table_plot():
    with open(RESULTS / "sweep.csv", newline="") as f:
        rows = [r for r in csv.DictReader(f) if r["status"] == "ok"]
    fig, (ax_s, ax_e) = plt.subplots(1, 2, figsize=(9.5, 3.8))
    for speed in sorted({float(r["speed"]) for r in rows}):
        sel = sorted((r for r in rows if float(r["speed"]) == speed), key=lambda r: float(r["a_max"]))
        a = [float(r["a_max"]) for r in sel]
        line, = ax_s.plot(a, [float(r["ff_share_max"]) for r in sel], "o-", label=f"required, {speed:g} m/s")
        ax_s.plot(a, [float(r["unsat_share_max"]) for r in sel], "x:", color=line.get_color(),
                  label=f"control law, {speed:g} m/s")
        ax_e.plot(a, [float(r["error_max_mm"]) for r in sel], "o-", label=f"{speed:g} m/s")
    ax_s.axhline(1.0, color="red", ls="--", lw=1.0, label="torque limit")
    ax_s.set_title("Largest joint torque / limit (joint 2)")
    ax_s.set_ylabel("|torque| / limit [-]")
    ax_e.axhline(1.0, color="red", ls="--", lw=1.0, label="tolerance 1 mm")
    ax_e.set_title("Largest tool position error")
    ax_e.set_ylabel("error [mm]")
    for ax in (ax_s, ax_e):
        ax.set_xlabel("a_max [m/s^2]")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7)
    fig.tight_layout()
    out = RESULTS / "table.png"
    fig.savefig(out, dpi=80)
    print(f"wrote {out}")


if __name__ == "__main__":
    time_plot()
    table_plot()
