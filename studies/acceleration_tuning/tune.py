"""Acceleration tuning by eq. 5.3 (thesis section 5.2.5), rerun: one command.

    .venv/bin/python studies/acceleration_tuning/tune.py [ORCHESTRATOR] [TARGET_N_M] [JOINT2_TARGET_N_M]

1. `original.toml`: the Panda of examples/single_panda at x = 1 and x = 2, a_max = 10 m/s2,
   limits off. tau4 is joint 4's required torque (the JointController's tau_feedforward, the
   reference's inverse dynamics). From x = 1: T_G,old = tau4(0) (at rest: gravity), T_I,old =
   peak |tau4| - T_G,old, and a_old = the peak acceleration the reference reached (a_max: the
   start-to-end profile reaches it; eq. 5.3 scales the acceleration the torque came from).
   From x = 2: the measured factor f = (peak_2 - 2 T_G,old) / T_I,old (the thesis: 1 + 0.6 (x-1)).
2. eq. 5.3: a_new = (T_new - x T_G,old) / (f T_I,old) a_old with the thesis's f = 1.6 and with the
   measured f, for joint 4's target peak T_new (default 60 N m, the thesis's choice), and with
   f = 1.6 for joint 2 (on this path the joint nearest its limit) at its limit (default 87 N m);
   `tuned.toml` runs the doubled robot at the three and reports the peaks reached.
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


def eq53(one, joint, target, f):
    """Eq. 5.3 from the original robot's run: T_G,old at t = 0, T_I,old = peak - T_G,old."""
    t_g = abs(float(one[f"tau{joint}_gravity"]))
    t_i = float(one[f"tau{joint}_peak"]) - t_g
    return (target - X * t_g) / (f * t_i) * float(one["accel_peak"]), t_g, t_i


def main(argv):
    orchestrator = Path(argv[1]) if len(argv) > 1 else REPO / "target" / "release" / "orchestrator"
    target = float(argv[2]) if len(argv) > 2 else 60.0
    target2 = float(argv[3]) if len(argv) > 3 else 87.0
    rows = {float(r["mass_multiplier"]): r for r in sweep(orchestrator, HERE / "original.toml")}
    one, two = rows[1.0], rows[X]
    f_thesis = 1 + 0.6 * (X - 1)
    _, t_g, t_i = eq53(one, 4, target, 1.0)
    f_measured = (float(two["tau4_peak"]) - X * t_g) / t_i
    rules = {
        f"joint 4 to {target:g} N m, thesis factor": (4, target, eq53(one, 4, target, f_thesis)[0]),
        f"joint 4 to {target:g} N m, measured factor": (4, target, eq53(one, 4, target, f_measured)[0]),
        f"joint 2 to {target2:g} N m, thesis factor": (2, target2, eq53(one, 2, target2, f_thesis)[0]),
    }
    text = (HERE / "tuned.template.toml").read_text()
    text = text.replace("RULES", "[" + ", ".join(f'"{r}"' for r in rules) + "]")
    text = text.replace("A_NEW", "[" + ", ".join(repr(a) for _, _, a in rules.values()) + "]")
    (HERE / "tuned.toml").write_text("# Written by tune.py; do not edit.\n" + text)
    tuned = {r["rule"]: r for r in sweep(orchestrator, HERE / "tuned.toml")}
    print(f"original (x = 1): T_G,old = {t_g:.2f} N m, T_I,old = {t_i:.2f} N m, peak {float(one['tau4_peak']):.2f} N m "
          f"at t = {float(one['tau4_peak_time']):.3f} s, a_old (reached) = {float(one['accel_peak']):.3f} m/s2")
    print(f"doubled (x = 2) at a_max 10: peak {float(two['tau4_peak']):.2f} N m; measured factor {f_measured:.3f} "
          f"(thesis 1 + 0.6 (x - 1) = {f_thesis:.3f})")
    for name, (joint, goal, a) in rules.items():
        r = tuned[name]
        peak = float(r[f"tau{joint}_peak"])
        print(f"{name}: a_new = {a:.3f} m/s2 -> joint {joint} peak {peak:.2f} N m ({100 * (peak / goal - 1):+.1f} %), "
              f"reached acceleration {float(r['accel_peak']):.3f} m/s2, largest share of any limit "
              f"{float(r['ff_share_max']):.3f}, error {float(r['error_max_mm']):.4f} mm")


if __name__ == "__main__":
    main(sys.argv)
