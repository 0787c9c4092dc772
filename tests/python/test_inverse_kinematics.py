"""InverseKinematics FMU: behaviour through fmpy, checked against Pinocchio.

Two masters are used. fmpy.simulate_fmu samples outputs right after doStep(t, h) at t + h,
before it sets the inputs of t + h: its rows therefore show the solution for the previous
row's reference (checked as such below). The velocity checks need the outputs of the inputs of
the same instant, as a direct-feedthrough master (our orchestrator, Simulink's sorted order)
delivers them: `run_feedthrough` drives the FMU with fmpy's FMU2Slave in that order (set inputs
at t, get outputs at t, doStep(t, h)).

Tolerances: joint angles (rad) and tool positions (m) of an arm with ~1 m reach, so an absolute
bound in rad or m is relative to that scale: 1e-9 is over 1e6 ulps of it (room for another
Pinocchio or numpy build) and far below the solver's 1 µm contract; the residual at an exactly
reachable start pose to 1e-12 m (the Newton iteration converges to rounding, ~1e-16 m).
"""
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi2 import FMU2Slave
from fmpy.validation import validate_fmu

from conftest import default_fmu_dir

ROOT = Path(__file__).resolve().parents[2]
FMU = default_fmu_dir() / "InverseKinematics.fmu"
REF_CSV = Path(__file__).resolve().parent / "reference" / "InverseKinematics_ref.csv"
READY = np.array([0, -np.pi / 4, 0, -3 * np.pi / 4, 0, np.pi / 2, np.pi / 4])
H = 1e-3
INPUTS = ([f"ref_p[{i}]" for i in (1, 2, 3)] + [f"ref_quat[{i}]" for i in (1, 2, 3, 4)]
          + [f"ref_v[{i}]" for i in (1, 2, 3)] + [f"ref_omega[{i}]" for i in (1, 2, 3)]
          + [f"ref_a[{i}]" for i in (1, 2, 3)] + [f"ref_alpha[{i}]" for i in (1, 2, 3)])
J7 = range(1, 8)
OUTPUTS = ([f"q_des[{i}]" for i in J7] + [f"dq_des[{i}]" for i in J7] + [f"ddq_des[{i}]" for i in J7]
           + [f"dq_des_derivative[{i}]" for i in J7] + [f"dq_des_pinv[{i}]" for i in J7]
           + ["residual_position", "residual_orientation", "manipulability", "manipulability_sqrt"])

pytestmark = pytest.mark.skipif(not FMU.is_file(), reason=f"{FMU} not built (cargo xtask fmus)")


@pytest.fixture(scope="module")
def ik_panda():
    model = pin.buildModelFromUrdf(str(ROOT / "robots" / "panda.urdf"))
    return model, model.createData(), model.getFrameId("panda_link8")


def flange_pose(panda, q):
    model, data, frame = panda
    pin.framesForwardKinematics(model, data, np.asarray(q, dtype=float))
    return data.oMf[frame].copy()


def wxyz(rot):
    quat = pin.Quaternion(rot)
    return np.array([quat.w, quat.x, quat.y, quat.z])


def line_inputs(panda, velocity, omega, duration, q_start=READY):
    """Reference rows (time + INPUTS) of a constant-velocity line with constant angular velocity
    from the flange pose at q_start."""
    start = flange_pose(panda, q_start)
    times = np.arange(int(round(duration / H)) + 1) * H
    rows = []
    for t in times:
        p = start.translation + velocity * t
        quat = wxyz(pin.exp3(np.asarray(omega) * t) @ start.rotation)
        if quat[1] < 0:
            quat = -quat
        rows.append([t, *p, *quat, *velocity, *omega, 0, 0, 0, 0, 0, 0])
    return np.array(rows)


def run_feedthrough(rows, start_values=None):
    """Direct-feedthrough master: per row set inputs, read outputs, then doStep."""
    md = read_model_description(str(FMU))
    vrs = {v.name: v for v in md.modelVariables}
    unzip = extract(str(FMU))
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzip,
                    modelIdentifier=md.coSimulation.modelIdentifier, instanceName="ik")
    try:
        fmu.instantiate()
        fmu.setupExperiment(startTime=rows[0, 0])
        fmu.enterInitializationMode()
        for name, value in (start_values or {}).items():
            var = vrs[name]
            if var.type == "String":
                fmu.setString([var.valueReference], [value])
            elif var.type == "Boolean":
                fmu.setBoolean([var.valueReference], [value])
            elif var.type == "Integer":
                fmu.setInteger([var.valueReference], [value])
            else:
                fmu.setReal([var.valueReference], [value])
        in_vr = [vrs[n].valueReference for n in INPUTS]
        out_vr = [vrs[n].valueReference for n in OUTPUTS]
        reach_vr = vrs["reachable"].valueReference
        out = []
        for k, row in enumerate(rows):
            fmu.setReal(in_vr, list(row[1:]))
            if k == 0:
                fmu.exitInitializationMode()
            out.append(list(fmu.getReal(out_vr)) + [float(fmu.getBoolean([reach_vr])[0])])
            if k + 1 < len(rows):
                fmu.doStep(currentCommunicationPoint=row[0], communicationStepSize=rows[k + 1, 0] - row[0])
        fmu.terminate()
    finally:
        fmu.freeInstance()
        shutil.rmtree(unzip, ignore_errors=True)
    names = OUTPUTS + ["reachable"]
    arr = np.array(out)
    return {n: arr[:, i] for i, n in enumerate(names)}


def joints(result, name):
    return np.column_stack([result[f"{name}[{i}]"] for i in J7])


def test_inverse_kinematics_model_description_is_valid():
    assert validate_fmu(str(FMU)) == []
    if shutil.which("fmutool"):
        check = subprocess.run(["fmutool", "-input", str(FMU), "-check"], capture_output=True, text=True)
        assert check.returncode == 0, check.stdout + check.stderr


def test_inverse_kinematics_bare_run_holds_still():
    res = simulate_fmu(str(FMU), stop_time=0.05, step_size=H,
                       output=[f"q_des[{i}]" for i in J7] + ["residual_position", "reachable"]
                       + [f"dq_des[{i}]" for i in J7])
    q = np.column_stack([res[f"q_des[{i}]"] for i in J7])
    assert np.abs(q - READY).max() < 1e-9
    assert res["residual_position"].max() < 1e-12
    assert res["reachable"].all()
    assert np.abs(np.column_stack([res[f"dq_des[{i}]"] for i in J7])).max() < 1e-9


# Rows before this one: the backward difference is still of order 1 to 3, or reaches the
# start-up samples (Euler and Adams-Bashforth 2 warm starts).
SETTLED = 5
# 10 cm at 0.5 m/s, 1 ms steps: forward turning about z, and sideways-down turning about y and z
# (where a second-order difference alone is 1.2e-6 rad/s off).
LINES = {
    "forward": (np.array([0.5, 0, 0]), np.array([0, 0, 0.2])),
    "sideways": (0.5 * np.array([0, 1, -0.5]) / np.linalg.norm([0, 1, -0.5]), np.array([0, 0.3, 0.4])),
}


@pytest.mark.parametrize("line", list(LINES))
def test_inverse_kinematics_line_in_workspace(ik_panda, line):
    velocity, omega = LINES[line]
    rows = line_inputs(ik_panda, velocity, omega, 0.2)
    for method in ("pinv", "derivative"):
        res = run_feedthrough(rows, {"velocity_method": method})
        q = joints(res, "q_des")
        assert res["residual_position"].max() < 1e-6
        assert res["reachable"].all()
        gaps = np.abs(joints(res, "dq_des_derivative") - joints(res, "dq_des_pinv")).max(axis=1)
        gap = gaps[SETTLED:].max()
        print(f"{line}, velocity_method {method}: max residual {res['residual_position'].max():.3e} m, "
              f"max |dq_derivative - dq_pinv| from row {SETTLED} {gap:.3e} rad/s "
              f"(rows 1-4: {', '.join(f'{g:.1e}' for g in gaps[1:SETTLED])})")
        assert gap < 1e-6
        chosen = joints(res, "dq_des")
        expected = joints(res, "dq_des_pinv" if method == "pinv" else "dq_des_derivative")
        assert np.array_equal(chosen, expected)
        # Pinocchio FK of q_des equals the reference.
        for k in range(0, len(rows), 10):
            pose = flange_pose(ik_panda, q[k])
            assert np.abs(pose.translation - rows[k, 1:4]).max() < 1e-9
            rel = pose.rotation.T @ pin.Quaternion(*rows[k, 4:8]).toRotationMatrix()
            assert np.linalg.norm(pin.log3(rel)) < 1e-9


def test_inverse_kinematics_derivative_is_fourth_order(ik_panda):
    """On the sideways line, dq_des_derivative is the fourth-order backward difference of the
    FMU's own q_des, (25q - 48q1 + 36q2 - 16q3 + 3q4)/12h; the second-order one would differ
    from J+xdot by its truncation error h^2/3 d3q/dt3, more than 1e-6 rad/s here."""
    velocity, omega = LINES["sideways"]
    rows = line_inputs(ik_panda, velocity, omega, 0.2)
    res = run_feedthrough(rows)
    q, pinv_dq = joints(res, "q_des"), joints(res, "dq_des_pinv")
    bdf4 = (25 * q[4:] - 48 * q[3:-1] + 36 * q[2:-2] - 16 * q[1:-3] + 3 * q[:-4]) / (12 * H)
    bdf2 = (3 * q[2:] - 4 * q[1:-1] + q[:-2]) / (2 * H)
    derivative = joints(res, "dq_des_derivative")
    fourth = np.abs(derivative[4:] - bdf4).max()
    bdf2_gap = np.abs(bdf2 - pinv_dq[2:])[2 * SETTLED:].max()
    print(f"dq_des_derivative vs 4th-order difference of q_des: {fourth:.3e} rad/s; "
          f"2nd-order difference vs J+xdot: {bdf2_gap:.3e} rad/s")
    assert fourth < 1e-8
    assert bdf2_gap > 1e-6


def test_inverse_kinematics_simulate_fmu_rows_show_previous_reference(ik_panda):
    """fmpy.simulate_fmu with input signals: every row's q_des solves the previous row's
    reference (fmpy samples before it sets the new inputs), to 1e-9 m by Pinocchio FK."""
    rows = line_inputs(ik_panda, np.array([0.0, 0.4, -0.3]), np.array([0.0, 0.0, 0.0]), 0.2)
    signals = np.array([tuple(r) for r in rows], dtype=[("time", float)] + [(n, float) for n in INPUTS])
    res = simulate_fmu(str(FMU), stop_time=0.2, step_size=H, input=signals,
                       output=[f"q_des[{i}]" for i in J7] + ["residual_position", "reachable"])
    q = np.column_stack([res[f"q_des[{i}]"] for i in J7])
    assert res["residual_position"].max() < 1e-6 and res["reachable"].all()
    for k in range(1, len(rows)):
        pose = flange_pose(ik_panda, q[k])
        assert np.abs(pose.translation - rows[k - 1, 1:4]).max() < 1e-9


def test_inverse_kinematics_out_of_reach(ik_panda):
    # Straight up from the ready pose at 0.5 m/s for 1.2 s: past the arm's full reach.
    rows = line_inputs(ik_panda, np.array([0, 0, 0.5]), np.zeros(3), 1.2)
    res = run_feedthrough(rows)
    reachable = res["reachable"].astype(bool)
    assert reachable[0] and not reachable[-1]
    first_false = int(np.argmin(reachable))
    assert not reachable[first_false:].any(), "reachable comes back on a path going further out"
    manip = res["manipulability"]
    print(f"out of reach from t = {rows[first_false, 0]:.3f} s; manipulability {manip[0]:.3e} -> "
          f"{manip[first_false]:.3e} (at loss) -> {manip[-1]:.3e}; final residual "
          f"{res['residual_position'][-1]:.3e} m")
    assert manip[first_false] < 0.05 * manip[0]
    assert res["residual_position"][-1] > 1e-3
    # Joint limits hold throughout.
    md = read_model_description(str(FMU))
    q = joints(res, "q_des")
    lower = np.array([-2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973])
    upper = np.array([2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973])
    assert (q >= lower - 1e-12).all() and (q <= upper + 1e-12).all(), md.modelName


def test_inverse_kinematics_reference_csv():
    data = np.genfromtxt(REF_CSV, delimiter=",", names=True, deletechars="")
    names = data.dtype.names
    rows = np.column_stack([data[n] for n in ["time"] + INPUTS])
    res = run_feedthrough(rows)
    q_gap = np.abs(joints(res, "q_des") - np.column_stack([data[f"q_des[{i}]"] for i in J7])).max()
    dq_gap = np.abs(joints(res, "dq_des_pinv")
                    - np.column_stack([data[f"dq_des_pinv[{i}]"] for i in J7])).max()
    print(f"reference CSV ({len(rows)} rows, {len(names)} columns): max |q_des - ref| {q_gap:.3e} rad, "
          f"max |dq_des_pinv - ref| {dq_gap:.3e} rad/s")
    assert q_gap < 1e-7
    assert dq_gap < 1e-7


def pinocchio_frame(robot_file, flange, tool_p=(0, 0, 0), tool_rpy=(0, 0, 0)):
    """(model, data, frame id) of a repo robot with a frame at flange * tool offset, for FK."""
    model = pin.buildModelFromUrdf(str(ROOT / "robots" / robot_file))
    parent = model.frames[model.getFrameId(flange)]
    offset = pin.SE3(pin.rpy.rpyToMatrix(*tool_rpy), np.array(tool_p, float))
    frame = model.addFrame(pin.Frame("test_tool", parent.parentJoint, model.getFrameId(flange),
                                     parent.placement * offset, pin.FrameType.OP_FRAME))
    return model, model.createData(), frame


def assert_tracks(res, rows, chain, what):
    """q_des solves every row's pose (Pinocchio FK of `chain`, 1e-9) with residual < 1 um,
    reachable throughout, and the velocity methods agree from row SETTLED on."""
    n = chain[0].nq
    q = joints(res, "q_des")
    assert res["residual_position"].max() < 1e-6, what
    assert res["reachable"].all(), what
    for k in range(0, len(rows), 10):
        pose = flange_pose(chain, q[k, :n])
        assert np.abs(pose.translation - rows[k, 1:4]).max() < 1e-9, (what, k)
        rel = pose.rotation.T @ pin.Quaternion(*rows[k, 4:8]).toRotationMatrix()
        assert np.linalg.norm(pin.log3(rel)) < 1e-9, (what, k)
    gap = np.abs(joints(res, "dq_des_derivative") - joints(res, "dq_des_pinv"))[SETTLED:].max()
    return q, gap


UR10_START = np.array([0.1, -1.2, 1.0, -0.5, 0.4, 0.2])


def padded6(q):
    """A 6-joint vector as the 7 entries of a port (entry 7 unused)."""
    return np.concatenate([q, np.zeros(7 - len(q))])


@pytest.mark.parametrize("method", ["pinv", "derivative"])
def test_inverse_kinematics_ur10_line(method):
    """6-DOF UR10 (no redundancy: J is square) on a 10 cm line at 0.5 m/s turning at 0.3 rad/s:
    residual below 1 um, entry 7 of every joint output is 0, both velocity methods agree."""
    chain = pinocchio_frame("ur10.urdf", "flange")
    rows = line_inputs(chain, np.array([0.3, -0.3, 0.2]) / np.linalg.norm([0.3, -0.3, 0.2]) * 0.5,
                       np.array([0.1, 0.0, 0.3]), 0.2, q_start=UR10_START)
    start = {"robot": "ur10", "velocity_method": method}
    start.update({f"q_seed[{i + 1}]": float(v) for i, v in enumerate(padded6(UR10_START))})
    res = run_feedthrough(rows, start)
    q, gap = assert_tracks(res, rows, chain, "ur10")
    assert np.abs(q[0, :6] - UR10_START).max() < 1e-9, "the initial solve from the seed"
    for name in ("q_des", "dq_des", "ddq_des", "dq_des_derivative", "dq_des_pinv"):
        assert np.all(res[f"{name}[7]"] == 0.0), name
    print(f"ur10, {method}: max residual {res['residual_position'].max():.3e} m, joint motion "
          f"{np.abs(q[:, :6] - UR10_START).max():.3f} rad, max |dq_derivative - dq_pinv| "
          f"from row {SETTLED} {gap:.3e} rad/s")
    assert gap < 1e-6


def test_inverse_kinematics_with_a_tool_offset():
    """The reference is the tool pose (flange * offset): q_des puts the tool frame, by Pinocchio
    FK, on it, and the velocities are those of the tool point."""
    tool_p, tool_rpy = (0.05, -0.02, 0.12), (0.0, 0.3, -np.pi / 4)
    chain = pinocchio_frame("panda.urdf", "panda_link8", tool_p, tool_rpy)
    rows = line_inputs(chain, np.array([0.0, 0.4, -0.3]), np.array([0.2, 0.0, -0.3]), 0.2)
    start = {f"tool_p_flange[{i + 1}]": v for i, v in enumerate(tool_p)}
    start.update({f"tool_rpy_flange[{i + 1}]": v for i, v in enumerate(tool_rpy)})
    res = run_feedthrough(rows, start)
    q, gap = assert_tracks(res, rows, chain, "tool offset")
    # The seed's own tool pose is the first reference: the initial solve stays at the seed.
    assert np.abs(q[0] - READY).max() < 1e-9
    # Without the offset the flange, not the tool, would sit on the reference.
    flange = flange_pose(pinocchio_frame("panda.urdf", "panda_link8"), q[-1])
    assert np.linalg.norm(flange.translation - rows[-1, 1:4]) > 0.1
    print(f"tool offset: max residual {res['residual_position'].max():.3e} m, "
          f"max |dq_derivative - dq_pinv| from row {SETTLED} {gap:.3e} rad/s")
    assert gap < 1e-6
