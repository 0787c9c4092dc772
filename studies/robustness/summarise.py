"""The README's Monte-Carlo table from results/sweep.csv (or another sweep.csv of this study):

    python3 studies/robustness/summarise.py [SWEEP_CSV]
"""

import csv
import math
import re
import sys
from collections import Counter
from pathlib import Path

STOP = {"0": "none", "1": "leader reference deviation", "2": "follower reference deviation",
        "3": "stalled", "4": "safety stop"}


def main(argv):
    path = Path(argv[1]) if len(argv) > 1 else Path(__file__).resolve().parent / "results" / "sweep.csv"
    rows = list(csv.DictReader(open(path, newline="")))
    err = lambda r: float(r["total_error_max_mm"])
    fric = lambda r: float(r["friction_Nms_per_rad"])
    n = len(rows)
    ok = [r for r in rows if r["status"] == "ok"]
    within = [r for r in rows if float(r["within_1mm"]) == 1.0]
    e = sorted(err(r) for r in rows)

    def pct(p):
        k = (len(e) - 1) * p
        lo, hi = math.floor(k), math.ceil(k)
        return e[lo] + (e[hi] - e[lo]) * (k - lo)

    print(f"| runs | {n} |")
    done = [r for r in ok if float(r["finished"]) == 1.0]
    print(f"| exit 0 | {len(ok)}: {len(done)} finished the scan, {len(ok) - len(done)} ran to the stop time |")
    print(f"| largest total scan error <= 1 mm | {len(within)} ({100 * len(within) / n:.0f} %) |")
    stops = Counter(STOP.get(r.get("stop_code", "3").split(".")[0], r.get("stop_code")) for r in rows if r["status"] != "ok")
    print("| stopped (exit 5), by reason | " + (", ".join(f"{k}: {v}" for k, v in stops.items()) or "none") + " |")
    print("| largest total scan error: 10 / 25 / 50 / 90 % / max | "
          + " / ".join(f"{pct(p):.2f}" for p in (0.1, 0.25, 0.5, 0.9)) + f" / {e[-1]:.2f} mm |")
    # The leader tracks its reference within 0.03 mm, so the run summary's largest path deviation
    # of the leader's tool is that of its reference: > 1 mm, the reference left the planned path.
    dev = lambda r: float(re.search(r"path deviation leader ([\d.]+) mm", r["message"]).group(1)) \
        if "path deviation leader" in r["message"] else float("nan")
    off = [r for r in rows if not dev(r) <= 1.0]
    print("| leader off the path (its largest path deviation > 1 mm; nan: no summary) | " + str(len(off)) + ": "
          + ", ".join(f"{r['case']} ({dev(r):.1f} mm, {r['status']})" for r in off) + " |")
    print()
    print("| class (largest total error) | runs | friction (N m s/rad) | finished | end time (s) | follower error (mm) | leader error (mm) | feed-forward share | torque share | saturated |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    on_path = lambda r: dev(r) <= 1.0
    classes = [("<= 1 mm", lambda r: err(r) <= 1.0),
               ("1-10 mm, on the path", lambda r: 1.0 < err(r) <= 10.0 and on_path(r)),
               ("1-10 mm, leader off the path", lambda r: 1.0 < err(r) <= 10.0 and not on_path(r)),
               ("> 10 mm", lambda r: err(r) > 10.0)]
    for name, test in classes:
        c = [r for r in rows if test(r)]
        if not c:
            continue
        rng = lambda key, fmt="{:.2f}": f"{fmt.format(min(float(r[key]) for r in c))}-{fmt.format(max(float(r[key]) for r in c))}"
        sat = sum(float(r["follower_saturated"]) > 0 for r in c)
        print(f"| {name} | {len(c)} | {min(map(fric, c)):.2f}-{max(map(fric, c)):.2f} | "
              f"{sum(float(r['finished']) == 1.0 for r in c)} | {rng('end_time_s', '{:.3f}')} | {rng('follower_error_max_mm')} | "
              f"{rng('leader_error_max_mm', '{:.3f}')} | {rng('follower_feedforward_share')} | {rng('follower_torque_share')} | {sat} |")
    print()
    for lo, hi in ((0.0, 0.5), (0.5, 1.0), (1.0, 2.5), (2.5, 3.5)):
        b = [r for r in rows if lo <= fric(r) < hi]
        w = [r for r in b if float(r["within_1mm"]) == 1.0]
        print(f"friction {lo}-{hi}: {len(b)} runs, {sum(float(r['finished']) == 1.0 for r in b)} finished, {len(w)} within 1 mm, "
              f"largest error {max(map(err, b)):.2f} mm, of those within 1 mm {max(map(err, w), default=float('nan')):.2f} mm")


if __name__ == "__main__":
    main(sys.argv)
