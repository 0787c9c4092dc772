"""JointController FMU, on its own through fmpy, against Pinocchio.

Expected values come from `jcplant_reference.RobotReference` (Pinocchio on the same URDFs, with
the controller's parameters applied the Pinocchio way). fmpy.simulate_fmu records the outputs
at t_{k+1} before it sets the inputs of t_{k+1}, so for this direct-feedthrough block the row
at t_{k+1} holds the response to the inputs at t_k (the first row: to the inputs at t_0).
`pytest -s` prints the measured deviations.
"""

import math
import zipfile

import fmpy
import numpy as np
import pytest
from fmpy import read_model_description

import jcplant_reference as ref_lib
from jcplant_reference import JC_INPUTS, READY, RobotReference, joint_names, padded

MODEL_IDENTIFIER = "JointController"
TAU, TAU_U, SAT = joint_names("tau"), joint_names("tau_unsaturated"), joint_names("saturated")


@pytest.fixture(scope="module")
def jc_fmu(fmu_dir):
    return str(ref_lib.fmu_path(fmu_dir, MODEL_IDENTIFIER))


def signal_table(times, rows):
    """fmpy input table: `rows[k]` is a dict of input values at `times[k]`."""
    names = ["time"] + JC_INPUTS
    return np.array([tuple([t] + [float(r.get(n, 0.0)) for n in JC_INPUTS]) for t, r in zip(times, rows)],
                    dtype=[(n, float) for n in names])


def state_inputs(q_des, dq_des, ddq_des, q, dq):
    values = {}
    for base, vec in [("q_des", q_des), ("dq_des", dq_des), ("ddq_des", ddq_des), ("q", q), ("dq", dq)]:
        values.update(zip(joint_names(base), padded(vec)))
    return values


def simulate(fmu, reference, rows, step=1e-2, omega_n=100.0):
    """Runs the FMU over `rows` of inputs; the response to rows[k] is result row k + 1."""
    rows = list(rows) + [rows[-1]]  # one more point, so that the last inputs are answered too
    times = [k * step for k in range(len(rows))]
    start = reference.start_values()
    start["omega_n"] = omega_n
    return fmpy.simulate_fmu(fmu, stop_time=times[-1], step_size=step, output_interval=step,
                             input=signal_table(times, rows), start_values=start,
                             output=TAU + TAU_U + SAT)


def vec(result, names, row):
    return np.array([float(result[n][row]) for n in names])


MOUNTINGS = {
    "upright": dict(),
    "upside_down": dict(base_p=(0, 0, 2.0), base_rpy=(math.pi, 0, 0)),
    "payload": dict(payload_mass=0.7, payload_com=(0.01, -0.02, 0.05),
                    payload_inertia=(2e-3, 3e-3, 1.5e-3, 1e-4, -2e-4, 3e-4)),
    "tilted_heavy": dict(base_p=(0.5, 0.2, 1.1), base_rpy=(0.4, -0.3, 0.7), payload_mass=3.5,
                         payload_com=(0, 0, 0.08), mass_multiplier=2.0),
}


def test_validates_and_ships_the_repo_urdfs(jc_fmu, repo_root):
    from fmpy.validation import validate_fmu
    assert validate_fmu(jc_fmu) == []
    with zipfile.ZipFile(jc_fmu) as z:
        for robot, (file_name, *_rest) in ref_lib.ROBOTS.items():
            assert z.read(f"resources/robots/{file_name}") == (repo_root / "robots" / file_name).read_bytes()


def test_model_structure_declares_full_feedthrough(jc_fmu):
    md = read_model_description(jc_fmu)
    inputs = {v.name for v in md.modelVariables if v.causality == "input"}
    assert inputs == set(JC_INPUTS)
    for unknown in md.outputs:
        assert {d.name for d in unknown.dependencies} == inputs, unknown.variable.name


@pytest.mark.parametrize("mounting", list(MOUNTINGS))
def test_at_the_setpoint_at_rest_it_returns_pinocchio_gravity(jc_fmu, mounting):
    reference = RobotReference("panda", **MOUNTINGS[mounting])
    rng = np.random.default_rng(7)
    poses = [READY] + [READY + rng.uniform(-0.5, 0.5, 7) for _ in range(4)]
    rows = [state_inputs(q, np.zeros(7), np.zeros(7), q, np.zeros(7)) for q in poses]
    result = simulate(jc_fmu, reference, rows)
    worst = 0.0
    for k, q in enumerate(poses):
        row = k + 1  # see the module docstring
        g = reference.gravity(q)
        tau = vec(result, TAU, row)
        worst = max(worst, np.max(np.abs(tau[:7] - g)))
        assert not any(result[n][row] for n in SAT)
        assert np.array_equal(tau, vec(result, TAU_U, row))
    print(f"\n{mounting}: max |tau - g_pinocchio| = {worst:.3e} N m")
    assert worst < 1e-9


def test_upside_down_gravity_is_the_upright_one_reversed(jc_fmu):
    at_rest = [state_inputs(READY, np.zeros(7), np.zeros(7), READY, np.zeros(7))]
    up = simulate(jc_fmu, RobotReference("panda"), at_rest)
    down = simulate(jc_fmu, RobotReference("panda", **MOUNTINGS["upside_down"]), at_rest)
    tau_up, tau_down = vec(up, TAU, 0), vec(down, TAU, 0)
    assert np.max(np.abs(tau_up + tau_down)) < 1e-9
    # FINDINGS.md: Panda at the ready pose, upright, g = [0, -1.77, -0.64, 18.57, 0.63, 1.69, 0] N m
    assert np.allclose(tau_up, [0, -1.77, -0.64, 18.57, 0.63, 1.69, 0], atol=0.01)


def test_ur10_gravity_and_unused_entry_7(jc_fmu):
    reference = RobotReference("ur10")
    q = np.array([0.1, -1.2, 1.0, -0.5, 0.4, 0.2, 5.0])
    rows = [state_inputs(q, np.zeros(7), np.zeros(7), q, np.zeros(7))]
    result = simulate(jc_fmu, reference, rows)
    tau = vec(result, TAU, 1)
    assert np.max(np.abs(tau[:6] - reference.gravity(q))) < 1e-9
    assert tau[6] == 0.0 and not result["saturated[7]"][1]


def test_saturates_at_the_limits_with_flags(jc_fmu):
    reference = RobotReference("panda")
    q = READY.copy()
    q_des = READY + np.array([0.5, 0.0, 0.0, -0.5, 0.0, -0.5, 0.0])
    rows = [state_inputs(q_des, np.zeros(7), np.zeros(7), q, np.zeros(7))]
    result = simulate(jc_fmu, reference, rows)
    tau, tau_u, sat = reference.computed_torque(q_des, np.zeros(7), np.zeros(7), q, np.zeros(7))
    assert list(sat) == [bool(result[n][1]) for n in SAT]
    assert sat[0] and sat[3] and sat[5] and not all(sat)
    got = vec(result, TAU, 1)
    assert np.max(np.abs(got - tau)) < 1e-9 * (1 + np.max(np.abs(tau)))
    assert np.max(np.abs(vec(result, TAU_U, 1) - tau_u)) < 1e-9 * (1 + np.max(np.abs(tau_u)))
    assert got[0] == 87.0 and abs(got[3]) == 87.0 and abs(got[5]) == 12.0
    assert np.all(np.abs(got) <= reference.limits)
    assert np.all(np.abs(tau_u[sat]) > reference.limits[sat])


def test_saturation_warns_once_per_joint(jc_fmu):
    reference = RobotReference("panda")
    q_des = READY + np.array([0.5, 0, 0, 0, 0, 0, 0])
    saturating = state_inputs(q_des, np.zeros(7), np.zeros(7), READY, np.zeros(7))
    calm = state_inputs(READY, np.zeros(7), np.zeros(7), READY, np.zeros(7))
    rows, messages, error = ref_lib.run_with_log(
        jc_fmu, reference.start_values(), [saturating, saturating, calm, saturating] * 3, 1e-3, TAU + SAT)
    assert error is None, messages
    assert [r["saturated[1]"] for r in rows[:4]] == [True, True, False, True]
    ever = [i for i in range(1, 8) if any(r[f"saturated[{i}]"] for r in rows)]
    warnings = [m for status, _, m in messages if status == ref_lib.WARNING]
    # One warning per joint that saturated (joint 1's error couples into others through M(q)),
    # at its first saturation only, though it saturates again after a calm step.
    assert len(warnings) == len(ever) >= 1, messages
    for i in ever:
        assert sum(f"(tau[{i}])" in w for w in warnings) == 1, messages
    assert any("panda_joint1" in w and "t = 0 s" in w for w in warnings), messages


def test_non_finite_input_is_an_error_naming_it(jc_fmu):
    bad = state_inputs(READY, np.zeros(7), np.zeros(7), READY, np.zeros(7))
    bad["dq[3]"] = float("nan")
    _, messages, error = ref_lib.run_with_log(jc_fmu, RobotReference("panda").start_values(), [bad], 1e-3, TAU)
    assert error is not None
    assert any(status == ref_lib.ERROR and "dq[3]" in m for status, _, m in messages), messages


def test_reference_csv_matches_pinocchio_and_the_fmu(jc_fmu):
    header, data = ref_lib.read_csv(ref_lib.JC_REF)
    reference, rows = ref_lib.jc_reference_rows()
    assert header == ["time", *JC_INPUTS, *TAU, *TAU_U, *SAT]
    assert np.max(np.abs(np.array(rows) - data)) < 1e-9, "CSV is stale: rerun jcplant_reference.py"
    inputs = [dict(zip(JC_INPUTS, r[1:1 + len(JC_INPUTS)])) for r in data]
    result = simulate(jc_fmu, reference, inputs)
    expected = data[:, 1 + len(JC_INPUTS):]
    worst = 0.0
    assert len(result) == len(data) + 1
    for k in range(len(data)):
        row = k + 1
        got = np.concatenate([vec(result, TAU + TAU_U, row), vec(result, SAT, row)])
        scale = 1 + np.abs(expected[k])
        worst = max(worst, np.max(np.abs(got - expected[k]) / scale))
    assert data[:, -7:].sum() > 0, "the reference exercises saturation"
    print(f"\nJointController_ref.csv: max relative deviation {worst:.3e}")
    assert worst < 1e-9
