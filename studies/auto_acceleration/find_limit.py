"""The largest end-effector acceleration that keeps every required |tau| at or below a fraction
of its limit (issue 10, study h), found two ways, beside eq. 5.3's prediction.

    .venv/bin/python studies/auto_acceleration/find_limit.py [ORCHESTRATOR] [--fraction 0.8 0.9 1.0]
                                                             [--speed 0.5 1.0] [--payload 3.5]
                                                             [--fmu-dir target/fmus]

The case: the Panda of examples/single_panda with a 3.5 kg end effector at the thesis's 0.5 m/s
and at 1.0 m/s, limits off so that the required torque is what is measured. The required torque
is the JointController's tau_feedforward: the inverse dynamics of the reference (q_des, dq_des,
ddq_des) without feedback. Each (speed, fraction) is a row of results/limits.csv (rows of other
cases kept); the runs are under results/work/ (git-ignored).

1. By runs: bisection with `orchestrator sweep` rounds of 4 accelerations in the bracket (2
   workers), the metric the largest |tau_ff,j| / limit_j.
2. By the model, no trial runs of the candidate: one recorded run gives the planned joint path
   q(s) (the IK's q_des, dq_des, ddq_des against the reference's path speed s' and acceleration
   s''). Along the path tau = A(s) s'' + B(s) s'^2 + g(s) with A = M(q) q', B = M(q) q'' + C(q, q') q'
   (Pinocchio's RNEA on the shipped URDF with the payload): affine in the path acceleration. A
   candidate bound a scales s'' (and the speed gained from rest) where the schedule accelerates;
   the largest a keeping every |tau_j| <= f L_j follows from the model (see model_bound).
3. Eq. 5.3 from the same nominal run: a_new = (T_new - T_G) / T_I * a_old on the peak joint.
4. A check run at the model's bound: the share it really gives (results/work/check_v*_f*/).
"""

import argparse
import csv
import subprocess
from pathlib import Path

import numpy as np
import pinocchio as pin

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[1]
FMU_DIR = REPO / "target" / "fmus"  # --fmu-dir
LIMITS = np.array([87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0])  # Panda, Table B.1, N m
PAYLOAD_KG = 3.5
SPEED = 0.5  # m/s
SYSTEM = REPO / "examples" / "single_panda"
SETS = {}


def configure(system, payload, speed):
    """The case: the leader Panda of `system` (component names leader_plant, leader_jc,
    leader_ik, leader_tg, main, as in every example) with its payload and cruise speed."""
    global SYSTEM, PAYLOAD_KG, SPEED
    SYSTEM, PAYLOAD_KG, SPEED = Path(system).resolve(), payload, speed
    SETS.clear()
    SETS.update({
        "leader_plant.payload_mass": PAYLOAD_KG,
        "leader_jc.payload_mass": PAYLOAD_KG,
        "main.leader_speed": SPEED,
        # the required torque is what we bound; the plant must not clamp it away
        "leader_plant.effort_limits": "none",
        "leader_jc.effort_limits": "none",
    })


def sweep_file(path: Path, values, out: Path):
    metrics = "".join(
        f'\n[[metric]]\nname = "s{j}"\nexpr = "|leader_jc.tau_feedforward[{j}]| / {LIMITS[j - 1]:g}"\n'
        for j in range(1, 8)) + (
        '\n[[metric]]\nname = "accel_peak"\nexpr = "norm(leader_tg.ref_a[1], leader_tg.ref_a[2], leader_tg.ref_a[3])"\n'
        '\n[[metric]]\nname = "done"\nexpr = "main.done"\nreduce = "final"\n'
        '\n[[metric]]\nname = "error_max_mm"\nexpr = "1000 * main.leader_position_error"\n')
    share = "max(max(max(s1, s2), max(s3, s4)), max(max(s5, s6), s7))"
    sets = "".join(f'"{k}" = {v!r}\n'.replace("'", '"') for k, v in SETS.items())
    path.write_text(f"""system = "{SYSTEM.as_posix()}"
fmu_dirs = ["{FMU_DIR.as_posix()}"]
out = "{out.as_posix()}"
workers = 2

[set]
{sets}
[[axis]]
name = "a_max"
parameter = "main.leader_acceleration"
values = [{", ".join(repr(float(v)) for v in values)}]
{metrics}
[[derived]]
name = "share"
expr = "{share}"
""")


def bisect(orchestrator, fraction, lo=1.0, hi=30.0, rounds=4, work=None):
    """Largest a with share <= fraction, to (hi - lo) / 5^rounds; each round one sweep."""
    runs = 0
    for k in range(rounds):
        values = np.linspace(lo, hi, 6)[1:-1]
        work.mkdir(parents=True, exist_ok=True)
        file = work / f"round{k}.toml"
        sweep_file(file, values, work / f"round{k}")
        subprocess.run([str(orchestrator), "sweep", str(file), "--quiet"], check=True,
                       stdout=subprocess.DEVNULL)
        with open(work / f"round{k}" / "sweep.csv", newline="") as f:
            rows = sorted(csv.DictReader(f), key=lambda r: float(r["a_max"]))
        runs += len(rows)
        ok = [float(r["a_max"]) for r in rows if r["share"] and float(r["share"]) <= fraction]
        bad = [float(r["a_max"]) for r in rows if not r["share"] or float(r["share"]) > fraction]
        lo = max(ok, default=lo)
        hi = min((b for b in bad if b > lo), default=hi)
    return lo, hi, runs


def record(orchestrator, a, out):
    signals = ["leader_ik.q_des[*]", "leader_ik.dq_des[*]", "leader_ik.ddq_des[*]", "leader_tg.ref_v[*]",
               "leader_tg.ref_a[*]", "leader_jc.tau_feedforward[*]"]
    args = [str(orchestrator), "--fmu-dir", str(FMU_DIR), "run", str(SYSTEM),
            "--out", str(out), "--quiet", "--no-default-plots", "--no-view", "--set", f"main.leader_acceleration={a}"]
    args += [f"--set={k}={v}" for k, v in SETS.items()]
    subprocess.run(args + ["--signals", *signals], check=True, stdout=subprocess.DEVNULL)
    with open(out / "results.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    col = lambda n: np.array([float(r[n]) for r in rows])
    vec = lambda b, k=7: np.column_stack([col(f"{b}[{i}]") for i in range(1, k + 1)])
    return (vec("leader_ik.q_des"), vec("leader_ik.dq_des"), vec("leader_ik.ddq_des"),
            vec("leader_tg.ref_v", 3), vec("leader_tg.ref_a", 3), vec("leader_jc.tau_feedforward"))


def model():
    m = pin.buildModelFromUrdf(str(REPO / "robots" / "panda.urdf"))
    flange = m.frames[m.getFrameId("panda_link8")]
    m.inertias[flange.parentJoint] += flange.placement.act(pin.Inertia(PAYLOAD_KG, np.zeros(3), np.zeros((3, 3))))
    return m


def model_bound(q, dq, ddq, v, a, tau, fraction, a0):
    """The model's bound from one recorded run at a0. Along the path (where the reference moves
    at more than 5 % of the cruise speed; q' = q_dot / s', q'' = (q_ddot - q' s'') / s'^2) the
    required torque is tau = A(s) s'' + B(s) s'^2 + g(s). Changing the bound to a scales the path
    acceleration where the schedule accelerates (s'' -> s'' a / a0) and with it the speed gained
    from rest (s'^2 -> min(s'^2 a / a0, v^2)); cruising samples keep their torque. The largest a on
    a 0.01 m/s2 grid with every |tau_j| <= f L_j is the answer; no run at the candidate a."""
    m = model()
    d = m.createData()
    speed = np.linalg.norm(v, axis=1)
    tangent = v / np.where(speed > 0, speed, 1.0)[:, None]
    s_dd = np.einsum("ij,ij->i", a, tangent)
    moving = np.flatnonzero(speed > 0.05 * SPEED)
    qp_all = dq[moving] / speed[moving, None]
    qpp_all = (ddq[moving] - qp_all * s_dd[moving, None]) / speed[moving, None] ** 2
    A = np.empty((len(moving), 7))
    B = np.empty((len(moving), 7))
    G = np.empty((len(moving), 7))
    for i, k in enumerate(moving):
        G[i] = pin.computeGeneralizedGravity(m, d, q[k])
        A[i] = pin.rnea(m, d, q[k], np.zeros(7), qp_all[i]) - G[i]     # M q'
        B[i] = pin.rnea(m, d, q[k], qp_all[i], qpp_all[i]) - G[i]       # M q'' + C(q, q') q'
    sdd, sd2 = s_dd[moving], speed[moving] ** 2
    accelerating = np.abs(sdd) > 0.01 * np.abs(s_dd).max()
    # The model against the run: Pinocchio's decomposition at a0 against the JointController's
    # feed-forward torque (its own RNEA of the same reference).
    rebuilt = A * sdd[:, None] + B * sd2[:, None] + G
    rel = np.abs(rebuilt - tau[moving]).max() / np.abs(tau[moving]).max()
    best, binding = float("nan"), (-1, 0)  # nan: even the smallest candidate exceeds the fraction
    for cand in np.arange(0.5, 30.0, 0.01):
        r = cand / a0
        acc = np.where(accelerating, sdd * r, sdd)
        sp2 = np.where(accelerating, np.minimum(sd2 * r, SPEED ** 2), sd2)
        share = np.abs(A * acc[:, None] + B * sp2[:, None] + G) / LIMITS
        if share.max() > fraction:
            i, j = np.unravel_index(np.argmax(share), share.shape)
            binding = (int(moving[i]), int(j) + 1)
            break
        best = cand
    return best, binding, rel


def check(orchestrator, a, work):
    """One run at the bound a: its largest share (the run's answer to the model's bound)."""
    file = work / "check.toml"
    work.mkdir(parents=True, exist_ok=True)
    sweep_file(file, [a], work)
    subprocess.run([str(orchestrator), "sweep", str(file), "--quiet"], check=True, stdout=subprocess.DEVNULL)
    with open(work / "sweep.csv", newline="") as f:
        row = next(csv.DictReader(f))
    return float(row["share"]), row


FIELDS = ["payload_kg", "speed", "fraction", "runs_lo", "runs_hi", "bisection_runs", "model", "model_binding_joint",
          "model_binding_time_s", "model_rel_error", "model_check_share", "eq53", "eq53_joint", "nominal_a",
          "nominal_share"]


def store(out, row):
    """results/limits.csv: one row per (payload, speed, fraction), others kept."""
    path = out / "limits.csv"
    rows = []
    if path.exists():
        with open(path, newline="") as f:
            rows = [r for r in csv.DictReader(f)
                    if (float(r["payload_kg"]), float(r["speed"]), float(r["fraction"])) !=
                    (row["payload_kg"], row["speed"], row["fraction"])]
    rows.append(row)
    rows.sort(key=lambda r: (float(r["payload_kg"]), float(r["speed"]), float(r["fraction"])))
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, FIELDS)
        w.writeheader()
        w.writerows(rows)


def solve(orchestrator, fraction, bisection, out):
    work = out / "work"
    tag = f"p{PAYLOAD_KG:g}_v{SPEED:g}"
    lo, hi, runs = (None, None, 0) if not bisection else bisect(
        orchestrator, fraction, work=work / f"bisect_{tag}_f{fraction:g}")
    a0 = 5.0
    q, dq, ddq, v, a, tau = record(orchestrator, a0, work / f"nominal_{tag}")
    bound, (k, joint), rel = model_bound(q, dq, ddq, v, a, tau, fraction, a0)
    checked, _ = check(orchestrator, bound, work / f"check_{tag}_f{fraction:g}")
    # eq. 5.3 on the nominal run: the joint with the largest share, its gravity at t = 0.
    share = np.abs(tau) / LIMITS
    j = int(np.argmax(share.max(axis=0)))
    t_g, peak = abs(tau[0, j]), np.abs(tau[:, j]).max()
    reached = np.linalg.norm(a, axis=1).max()
    eq53 = (fraction * LIMITS[j] - t_g) / (peak - t_g) * reached
    print(f"case: Panda, {PAYLOAD_KG} kg end effector, {SPEED} m/s, every |tau_ff,j| <= {fraction} x its limit")
    if runs:
        print(f"by runs (bisection, {runs} runs in 4 sweeps): largest a_max in [{lo:.3f}, {hi:.3f}] m/s2")
    print(f"by the model (one recorded run at {a0} m/s2, Pinocchio): a_max = {bound:.2f} m/s2 "
          f"(binding at joint {joint}, t = {k * 1e-3:.3f} s; at {a0} m/s2 the model is within {rel:.1e} "
          f"of the JointController's feed-forward torque); a run at it: largest share {checked:.4f}")
    print(f"eq. 5.3 on joint {j + 1} (T_G = {t_g:.2f}, peak {peak:.2f} N m at a reached {reached:.2f} m/s2): "
          f"a_new = {eq53:.3f} m/s2")
    store(out, {"payload_kg": PAYLOAD_KG, "speed": SPEED, "fraction": fraction,
                "runs_lo": "" if lo is None else round(lo, 4), "runs_hi": "" if hi is None else round(hi, 4),
                "bisection_runs": runs, "model": round(bound, 2), "model_binding_joint": joint,
                "model_binding_time_s": round(k * 1e-3, 3), "model_rel_error": f"{rel:.2e}",
                "model_check_share": round(checked, 4), "eq53": round(eq53, 3), "eq53_joint": j + 1,
                "nominal_a": a0, "nominal_share": round(float(share.max()), 4)})


def main():
    global FMU_DIR
    p = argparse.ArgumentParser()
    p.add_argument("orchestrator", nargs="?", default=str(REPO / "target" / "release" / "orchestrator"))
    p.add_argument("--fraction", type=float, nargs="+", default=[0.9], help="share of every joint's limit")
    p.add_argument("--system", default=str(SYSTEM), help="a system whose leader is a Panda")
    p.add_argument("--payload", type=float, default=PAYLOAD_KG, help="end-effector mass (kg)")
    p.add_argument("--speed", type=float, nargs="+", default=[SPEED], help="leader cruise speed (m/s)")
    p.add_argument("--no-bisection", action="store_true", help="the model's answer only (two runs)")
    p.add_argument("--out", default=str(HERE / "results"), help="limits.csv here, the runs in its work/")
    p.add_argument("--fmu-dir", default=str(FMU_DIR), help="the packed FMUs (default: target/fmus)")
    args = p.parse_args()
    FMU_DIR = Path(args.fmu_dir).resolve()
    out = Path(args.out).resolve()
    out.mkdir(parents=True, exist_ok=True)
    for speed in args.speed:
        configure(args.system, args.payload, speed)
        for fraction in args.fraction:
            solve(args.orchestrator, fraction, not args.no_bisection, out)
    print(f"wrote {out / 'limits.csv'}")


if __name__ == "__main__":
    main()
