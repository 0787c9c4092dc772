"""Acceleration tuning by eq. 5.3 (thesis section 5.2.5), rerun: one command.

    .venv/bin/python studies/acceleration_tuning/tune.py [ORCHESTRATOR] [TARGET_N_M]

1. `original.toml`: the Panda of examples/single_panda at x = 1 and x = 2, a_max = 10 m/s2,
   limits off. From x = 1: T_G,old = tau4(0), T_I,old = peak |tau4| - T_G,old, and a_old = the
   peak acceleration the reference actually reached (on this path the 10 m/s2 bound is not
   active: see studies/acceleration_limit; eq. 5.3 scales the acceleration the torque came from).
   From x = 2: the measured factor f = (peak_2 - 2 T_G,old) / T_I,old (the thesis: 1 + 0.6 (x-1)).
2. eq. 5.3: a_new = (T_new - x T_G,old) / (f T_I,old) a_old with the thesis's f = 1.6 and with the
   measured f, for the target peak T_new (default 60 N m, the thesis's choice); `tuned.toml` runs
   the doubled robot at both and reports the peak reached.
"""

import csv
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[1]
X = 2.0


def sweep(orchestrator, file):
    subprocess.run([str(orchestrator), "sweep", str(file), "--quiet"], check=True)
    out = {"original.toml": "results_original", "tuned.toml": "results_tuned"}[file.name]
    with open(HERE / out / "sweep.csv", newline="") as f:
        return list(csv.DictReader(f))


def main(argv):
    orchestrator = Path(argv[1]) if len(argv) > 1 else REPO / "target" / "release" / "orchestrator"
    target = float(argv[2]) if len(argv) > 2 else 60.0
    rows = {float(r["mass_multiplier"]): r for r in sweep(orchestrator, HERE / "original.toml")}
    one, two = rows[1.0], rows[X]
    t_g = float(one["tau4_gravity"])
    t_i = float(one["tau4_peak"]) - abs(t_g)
    a_old = float(one["accel_peak"])
    f_measured = (float(two["tau4_peak"]) - X * abs(t_g)) / t_i
    f_thesis = 1 + 0.6 * (X - 1)
    a_new = {name: (target - X * abs(t_g)) / (f * t_i) * a_old for name, f in (("thesis", f_thesis), ("measured", f_measured))}
    text = (HERE / "tuned.template.toml").read_text().replace(
        "A_NEW", "[" + ", ".join(repr(a) for a in a_new.values()) + "]")
    (HERE / "tuned.toml").write_text("# Written by tune.py; do not edit.\n" + text)
    tuned = sweep(orchestrator, HERE / "tuned.toml")
    print(f"original (x = 1): T_G,old = {t_g:.2f} N m, T_I,old = {t_i:.2f} N m, peak {float(one['tau4_peak']):.2f} N m "
          f"at t = {float(one['tau4_peak_time']):.3f} s, a_old (reached) = {a_old:.3f} m/s2")
    print(f"doubled (x = 2) at a_max 10: peak {float(two['tau4_peak']):.2f} N m; measured factor {f_measured:.3f} "
          f"(thesis 1 + 0.6 (x - 1) = {f_thesis:.3f})")
    for (name, a), r in zip(a_new.items(), tuned):
        print(f"eq. 5.3 with the {name} factor: a_new = {a:.3f} m/s2 -> peak {float(r['tau4_peak']):.2f} N m "
              f"(target {target:g}), reached acceleration {float(r['accel_peak']):.3f} m/s2, error {float(r['error_max_mm']):.4f} mm")


if __name__ == "__main__":
    main(sys.argv)
