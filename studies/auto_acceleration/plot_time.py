"""The time plot and the table plot of this study.

    .venv/bin/python studies/auto_acceleration/plot_time.py

Run find_limit.py first. From the check run at the model's bound for 0.9 of the limits at
0.5 m/s (results/work/check_p3.5_v0.5_f0.9/work/runs/<case>/results.csv):
results/time_torque_error.png, the reference acceleration with the bound, every joint's required
torque |tau_ff,j| / limit_j with the limit and the 0.9 line, and the tool position error in mm
with the 1 mm tolerance. From results/limits.csv: results/table.png, the bound against the
fraction by runs, by the model and by eq. 5.3. matplotlib: requirements-plot.txt.
"""

import csv
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

HERE = Path(__file__).resolve().parent
RESULTS = HERE / "results"
LIMITS = [87, 87, 87, 87, 12, 12, 12]
PAYLOAD, SPEED, FRACTION = 3.5, 0.5, 0.9


def limits():
    with open(RESULTS / "limits.csv", newline="") as f:
        return list(csv.DictReader(f))


def time_plot():
    run = next((RESULTS / "work" / f"check_p{PAYLOAD:g}_v{SPEED:g}_f{FRACTION:g}" / "work" / "runs").glob("*/results.csv"), None)
    if run is None:
        sys.exit("no check run: run find_limit.py first (README)")
    with open(run, newline="") as f:
        rows = list(csv.DictReader(f))
    d = {k: [float(r[k]) for r in rows] for k in rows[0]}
    row = next(r for r in limits() if (float(r["payload_kg"]), float(r["speed"]), float(r["fraction"])) ==
               (PAYLOAD, SPEED, FRACTION))
    a_max = float(row["model"])
    t = d["time"]
    fig, (ax_a, ax_t, ax_e) = plt.subplots(3, 1, figsize=(8.5, 8), sharex=True)
    ax_a.plot(t, [sum(d[f"leader_tg.ref_a[{i}]"][k] ** 2 for i in (1, 2, 3)) ** 0.5 for k in range(len(t))], lw=1.0,
              label="|a_ref|")
    ax_a.axhline(a_max, color="grey", ls=":", label=f"a_max {a_max:.2f} m/s^2")
    ax_a.set_title(f"(a) Reference tool acceleration, a_max = the model's bound for {FRACTION:g} of the limits")
    ax_a.set_ylabel("acceleration [m/s^2]")
    for j in range(1, 8):
        ax_t.plot(t, [abs(x) / LIMITS[j - 1] for x in d[f"leader_jc.tau_feedforward[{j}]"]],
                  lw=1.4 if j == 2 else 0.8, label=f"joint {j}")
    ax_t.axhline(1.0, color="red", ls="--", lw=1.0, label="torque limit")
    ax_t.axhline(FRACTION, color="grey", ls=":", lw=1.0, label=f"{FRACTION:g} x limit")
    ax_t.set_ylim(0, 1.1)
    ax_t.set_title(f"(b) Required joint torques |tau_ff,j| / limit_j (largest {float(row['model_check_share']):.4f})")
    ax_t.set_ylabel("|tau_ff| / limit [-]")
    ax_e.plot(t, [max(1000 * e, 1e-5) for e in d["main.leader_position_error"]], lw=1.0, label="position error")
    ax_e.axhline(1.0, color="red", ls="--", lw=1.0, label="tolerance 1 mm")
    ax_e.set_yscale("log")
    ax_e.set_ylim(1e-5, 2)
    ax_e.set_title("(c) Tool position error |ref - measured| (log scale)")
    ax_e.set_ylabel("error [mm]")
    ax_e.set_xlabel("time [s]")
    for ax in (ax_a, ax_t, ax_e):
        ax.grid(True, alpha=0.3)
        ax.legend(loc="center left", bbox_to_anchor=(1.01, 0.5), fontsize=7)
    fig.suptitle(f"examples/single_panda scan, {PAYLOAD:g} kg end effector, {SPEED:g} m/s, limits off")
    fig.tight_layout()
    out = RESULTS / "time_torque_error.png"
    fig.savefig(out, dpi=72)
    print(f"wrote {out}")


def table_plot():
    rows = [r for r in limits() if float(r["payload_kg"]) == PAYLOAD]
    fig, ax = plt.subplots(figsize=(6.5, 4))
    for speed, marker in ((0.5, "o"), (1.0, "s")):
        sel = sorted((r for r in rows if float(r["speed"]) == speed), key=lambda r: float(r["fraction"]))
        if not sel:
            continue
        f = [float(r["fraction"]) for r in sel]
        lo = [float(r["runs_lo"]) for r in sel]
        hi = [float(r["runs_hi"]) for r in sel]
        dx = 0.004 if speed == 1.0 else -0.004
        ax.errorbar([x + dx for x in f], [(a + b) / 2 for a, b in zip(lo, hi)],
                    yerr=[[(b - a) / 2 for a, b in zip(lo, hi)]] * 2, fmt="none", capsize=4,
                    label=f"by runs (bisection bracket), {speed:g} m/s")
        ax.plot([x + dx for x in f], [float(r["model"]) for r in sel], marker, mfc="none",
                label=f"by the model, {speed:g} m/s")
        ax.plot([x + dx for x in f], [float(r["eq53"]) for r in sel], marker + "--", alpha=0.7,
                label=f"eq. 5.3, {speed:g} m/s")
    ax.set_xlabel("fraction of every joint's limit")
    ax.set_ylabel("largest a_max [m/s^2]")
    ax.set_title(f"The acceleration bound for a {PAYLOAD:g} kg end effector")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    out = RESULTS / "table.png"
    fig.savefig(out, dpi=80)
    print(f"wrote {out}")


if __name__ == "__main__":
    time_plot()
    table_plot()
