"""Which modelling choice gives the thesis's 0.6 slope of inertial effect against mass (Table 5.1)?

Records one run of examples/single_panda (mass multiplier 1, limits off), takes the Panda's
motion at the first acceleration bump (the sample of largest |tau4 - tau4(0)| in 0..0.1 s), and
recomputes the thesis's inertial effect (joint-4 inverse-dynamics torque there minus the
gravity torque at t = 0) with Pinocchio for mass multipliers x under four choices of what x
scales. The motion is the same for every x (the controller knows the mass and tracks the same
reference: the sweep's error column shows it), so the ratio to x = 1 is a property of the model.

    .venv/bin/python studies/whole_robot_mass/modelling_choices.py [ORCHESTRATOR] [FMU_DIR]

defaults: target/release/orchestrator (else target/debug), target/fmus.
"""

import csv
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
import pinocchio as pin

REPO = Path(__file__).resolve().parents[2]
MULTIPLIERS = [0.5, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 10.0, 20.0]
PAYLOAD_KG = 0.7  # examples/single_panda: a point mass at the flange (panda_link8)


def record(orchestrator: Path, fmu_dir: Path, out: Path):
    signals = ["leader_plant.q[*]", "leader_plant.dq[*]", "leader_plant.ddq[*]", "leader_jc.tau_unsaturated[4]"]
    subprocess.run([str(orchestrator), "--fmu-dir", str(fmu_dir), "run", str(REPO / "examples" / "single_panda"),
                    "--out", str(out), "--quiet", "--no-default-plots", "--stop", "0.2",
                    "--set", "leader_plant.effort_limits=none", "--set", "leader_jc.effort_limits=none",
                    "--signals", *signals], check=True)
    with open(out / "results.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    col = lambda name: np.array([float(r[name]) for r in rows])
    vec = lambda base: np.column_stack([col(f"{base}[{i}]") for i in range(1, 8)])
    return col("time"), vec("leader_plant.q"), vec("leader_plant.dq"), vec("leader_plant.ddq"), col("leader_jc.tau_unsaturated[4]")


def model(x: float, scale_inertia: bool, scale_payload: bool):
    m = pin.buildModelFromUrdf(str(REPO / "robots" / "panda.urdf"))
    for j in range(1, m.njoints):
        b = m.inertias[j]
        m.inertias[j] = pin.Inertia(b.mass * x, b.lever, b.inertia * (x if scale_inertia else 1.0))
    flange = m.frames[m.getFrameId("panda_link8")]
    payload = pin.Inertia(PAYLOAD_KG * (x if scale_payload else 1.0), np.zeros(3), np.zeros((3, 3)))
    m.inertias[flange.parentJoint] += flange.placement.act(payload)
    return m


def inertial_effect(m, q0, q, dq, ddq):
    d = m.createData()
    gravity0 = pin.computeGeneralizedGravity(m, d, q0)[3]
    return pin.rnea(m, d, q, dq, ddq)[3] - gravity0


def main(argv):
    orchestrator = Path(argv[1]) if len(argv) > 1 else next(
        p for p in (REPO / "target" / "release" / "orchestrator", REPO / "target" / "debug" / "orchestrator") if p.exists())
    fmu_dir = Path(argv[2]) if len(argv) > 2 else REPO / "target" / "fmus"
    with tempfile.TemporaryDirectory() as out:
        t, q, dq, ddq, tau4 = record(orchestrator, fmu_dir, Path(out))
    window = np.flatnonzero(t <= 0.1)
    k = window[np.argmax(np.abs(tau4[window] - tau4[0]))]
    print(f"first bump at t = {t[k]:.3f} s; recorded tau4 - tau4(0) = {tau4[k] - tau4[0]:+.3f} N m")
    choices = {
        "links (mass, inertia) scaled, payload not": (True, False),
        "link masses scaled, inertia tensors not, payload not": (False, False),
        "everything scaled (links and payload)": (True, True),
        "link masses and payload scaled, inertia tensors not": (False, True),
    }
    print(f"{'choice':56s} " + " ".join(f"x={x:<5g}" for x in MULTIPLIERS) + "  slope")
    for name, (scale_inertia, scale_payload) in choices.items():
        effects = np.array([inertial_effect(model(x, scale_inertia, scale_payload), q[0], q[k], dq[k], ddq[k])
                            for x in MULTIPLIERS])
        ratios = effects / effects[MULTIPLIERS.index(1.0)]
        slope = np.polyfit(np.array(MULTIPLIERS) - 1.0, ratios - 1.0, 1)[0]
        print(f"{name:56s} " + " ".join(f"{r:7.3f}" for r in ratios) + f"  {slope:.3f}")
    # With the payload unscaled the ratio is exactly 1 + s (x - 1), s the links' share of the
    # joint-4 inertial torque; s = 0.6 needs the unscaled part to carry 40 %: which payload?
    global PAYLOAD_KG
    share = lambda: (inertial_effect(model(2.0, True, False), q[0], q[k], dq[k], ddq[k])
                     / inertial_effect(model(1.0, True, False), q[0], q[k], dq[k], ddq[k])) - 1.0
    lo, hi = 0.0, 50.0
    for _ in range(60):
        PAYLOAD_KG = 0.5 * (lo + hi)
        lo, hi = (PAYLOAD_KG, hi) if share() > 0.6 else (lo, PAYLOAD_KG)
    print(f"an unscaled end effector of {PAYLOAD_KG:.2f} kg gives the thesis's slope 0.6 on this path")


if __name__ == "__main__":
    main(sys.argv)
