"""The time plot (thesis Figs. 5.1/5.2 style) and the table plot of this study.

    .venv/bin/python studies/end_effector_mass/plot_time.py

Reads the sweep's per-case results.csv (results/work/runs/<case>/, found by its case.json; run
the sweep first) and draws results/time_torque_error.png: every joint's required torque
|tau_ff,j| / limit_j (the reference's inverse dynamics) with the limit line and joint 2's applied
(clamped) and unsaturated torque, for 0.7 and 3.5 kg at 10 m/s2 and 7 kg at 10, 5 and 2.75 m/s2,
and the tool position error in mm with the 1 mm tolerance. From results/sweep.csv:
results/table.png. matplotlib: requirements-plot.txt.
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
CASES = [(0.7, 10.0), (3.5, 10.0), (7.0, 10.0), (7.0, 5.0), (7.0, 2.75)]  # (payload kg, a_max m/s2)


def run_csv(values):
    want = sorted(values.items())
    for case in sorted((RESULTS / "work" / "runs").glob("*/case.json")):
        key = json.loads(json.loads(case.read_text())["key"])
        if sorted((k, v) for k, v in key) == want:
            with open(case.parent / "results.csv", newline="") as f:
                rows = list(csv.DictReader(f))
            return {k: [float(r[k]) for r in rows] for k in rows[0]}
    sys.exit(f"no run for {values} under {RESULTS / 'work' / 'runs'}: run the sweep first (README)")


def time_plot():
    fig, axes = plt.subplots(3, 2, figsize=(12.5, 9.5))
    panels = axes.flatten()
    ax_e = panels[5]
    for n, ((payload, a_max), ax) in enumerate(zip(CASES, panels)):
        d = run_csv({"payload_kg": payload, "a_max": a_max})
        t = d["time"]
        for j in range(1, 8):
            ax.plot(t, [abs(x) / LIMITS[j - 1] for x in d[f"leader_jc.tau_feedforward[{j}]"]],
                    lw=1.3 if j == 2 else 0.8, label=f"joint {j} required")
        clamped = [j for j in range(1, 8) if any(d[f"leader_jc.saturated[{j}]"])]
        if clamped:
            ax.plot(t, [abs(x) / 87 for x in d["leader_jc.tau_unsaturated[2]"]], "k:", lw=0.8,
                    label="joint 2 control law (unsaturated)")
            ax.plot(t, [abs(x) / 87 for x in d["leader_jc.tau[2]"]], "k-", lw=1.3, alpha=0.5,
                    label="joint 2 applied (clamped)")
        ax.axhline(1.0, color="red", ls="--", lw=1.0, label="torque limit")
        ax.set_ylim(0, 1.6)
        ax.set_ylabel("|torque| / limit [-]")
        which = "clamped: joint " + ", ".join(map(str, clamped)) if clamped else "no clamp"
        ax.set_title(f"({'abcde'[n]}) {payload:g} kg, a_max {a_max:g} m/s^2: {which}", fontsize=10)
        ax.grid(True, alpha=0.3)
        ax_e.plot(t, [max(1000 * e, 1e-4) for e in d["main.leader_position_error"]], lw=1.0,
                  label=f"({'abcde'[n]}) {payload:g} kg, {a_max:g} m/s^2")
        if n == 0:
            ax.legend(fontsize=7, loc="upper right", ncol=2)
        if n == 2:
            ax.legend(ax.get_legend_handles_labels()[0][-3:], ax.get_legend_handles_labels()[1][-3:],
                      fontsize=7, loc="upper right")
    ax_e.axhline(1.0, color="red", ls="--", lw=1.0, label="tolerance 1 mm")
    ax_e.set_yscale("log")
    ax_e.set_ylim(1e-4, 50)
    ax_e.set_title("(f) Tool position error |ref - measured| (log scale)", fontsize=10)
    ax_e.set_ylabel("error [mm]")
    ax_e.grid(True, alpha=0.3)
    ax_e.legend(fontsize=7, loc="upper right")
    for ax in panels[4:]:
        ax.set_xlabel("time [s]")
    fig.suptitle("Required joint torques |tau_ff,j| / limit_j, examples/single_panda scan, 0.5 m/s")
    fig.tight_layout()
    out = RESULTS / "time_torque_error.png"
    fig.savefig(out, dpi=58, pil_kwargs={"optimize": True})
    print(f"wrote {out}")


def table_plot():
    with open(RESULTS / "sweep.csv", newline="") as f:
        rows = [r for r in csv.DictReader(f) if r["status"] == "ok"]
    fig, (ax_s, ax_e) = plt.subplots(1, 2, figsize=(10, 3.9))
    for payload in sorted({float(r["payload_kg"]) for r in rows}):
        sel = sorted((r for r in rows if float(r["payload_kg"]) == payload), key=lambda r: float(r["a_max"]))
        a = [float(r["a_max"]) for r in sel]
        ax_s.plot(a, [float(r["ff_share_max"]) for r in sel], "o-", label=f"{payload:g} kg")
        ax_e.plot(a, [float(r["error_max_mm"]) for r in sel], "o-", label=f"{payload:g} kg")
    ax_s.axhline(1.0, color="red", ls="--", lw=1.0, label="torque limit")
    ax_s.set_title("Largest required torque / limit (joint 2), max_j |tau_ff,j| / limit_j", fontsize=9)
    ax_s.set_ylabel("|tau_ff| / limit [-]")
    ax_e.axhline(1.0, color="red", ls="--", lw=1.0, label="tolerance 1 mm")
    ax_e.set_yscale("log")
    ax_e.set_title("Largest tool position error", fontsize=9)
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
