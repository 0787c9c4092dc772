"""Writes InverseKinematics_ref.csv: reference inputs along a 10 cm line with rotation, and the
expected outputs computed independently of the FMU with Pinocchio: q_des is the integral curve
of q' = J+(q) [v; omega] from the Panda ready pose (whose flange pose is the first reference),
integrated by RK4 with 20 substeps per 1 ms row; dq_des_pinv = J+(q_des) [v; omega].

Run from the repository root: .venv/bin/python tests/python/reference/gen_inverse_kinematics_ref.py
"""
from pathlib import Path

import numpy as np
import pinocchio as pin

ROOT = Path(__file__).resolve().parents[3]
OUT = Path(__file__).resolve().parent / "InverseKinematics_ref.csv"
READY = np.array([0, -np.pi / 4, 0, -3 * np.pi / 4, 0, np.pi / 2, np.pi / 4])
H = 1e-3
STEPS = 200
V = np.array([0.4, 0.2, -0.2])  # m/s, base frame (|v| = 0.49 m/s, 0.1 m in 0.2 s)
OMEGA = np.array([0.1, -0.2, 0.3])  # rad/s, base frame


def main():
    model = pin.buildModelFromUrdf(str(ROOT / "robots" / "panda.urdf"))
    data = model.createData()
    frame = model.getFrameId("panda_link8")

    def pose(q):
        pin.framesForwardKinematics(model, data, q)
        return data.oMf[frame].copy()

    def flow(q):
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        jac = pin.getFrameJacobian(model, data, frame, pin.LOCAL_WORLD_ALIGNED)
        return np.linalg.pinv(jac) @ np.concatenate([V, OMEGA])

    start = pose(READY)
    rows = []
    q = READY.copy()
    sub = 20
    for n in range(STEPS + 1):
        t = n * H
        p = start.translation + V * t
        rot = pin.exp3(OMEGA * t) @ start.rotation
        quat = pin.Quaternion(rot)
        wxyz = np.array([quat.w, quat.x, quat.y, quat.z])
        if wxyz[1] < 0:  # keep the sign continuous with the start value (x > 0)
            wxyz = -wxyz
        rows.append([t, *p, *wxyz, *V, *OMEGA, 0, 0, 0, 0, 0, 0, *q, *flow(q)])
        dt = H / sub
        for _ in range(sub):
            k1 = flow(q)
            k2 = flow(q + dt / 2 * k1)
            k3 = flow(q + dt / 2 * k2)
            k4 = flow(q + dt * k3)
            q = q + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    names = (["time"] + [f"ref_p[{i}]" for i in (1, 2, 3)] + [f"ref_quat[{i}]" for i in (1, 2, 3, 4)]
             + [f"ref_v[{i}]" for i in (1, 2, 3)] + [f"ref_omega[{i}]" for i in (1, 2, 3)]
             + [f"ref_a[{i}]" for i in (1, 2, 3)] + [f"ref_alpha[{i}]" for i in (1, 2, 3)]
             + [f"q_des[{i}]" for i in range(1, 8)] + [f"dq_des_pinv[{i}]" for i in range(1, 8)])
    with OUT.open("w") as f:
        f.write(",".join(f'"{n}"' for n in names) + "\n")
        for r in rows:
            f.write(",".join(repr(float(x)) for x in r) + "\n")
    print(f"wrote {OUT} ({len(rows)} rows)")


if __name__ == "__main__":
    main()
