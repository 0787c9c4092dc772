"""JointController FMU, on its own through fmpy, against Pinocchio.

Expected values come from `jcplant_reference.RobotReference` (Pinocchio on the same URDFs, with
the controller's parameters applied the Pinocchio way). fmpy.simulate_fmu records the outputs
at t_{k+1} before it sets the inputs of t_{k+1}, so for this direct-feedthrough block the row
at t_{k+1} holds the response to the inputs at t_k (the first row: to the inputs at t_0).
`pytest -s` prints the measured deviations.

Tolerances: torques against Pinocchio to 1e-9 N m where the torques are at most ~350 N m, which is
over 1e4 ulps of the largest torque (room for another numpy/Pinocchio build) and far below any
modelling error (a wrong inertia or frame shows at 1e-3 N m and more); relative ones say so.
"""

import math
import zipfile

import fmpy
import pinocchio as pin
import numpy as np
import pytest

from conftest import seed
from tolerances import assert_close
from fmpy import read_model_description

import jcplant_reference as ref_lib
from jcplant_reference import JC_INPUTS, READY, RobotReference, joint_names, padded

MODEL_IDENTIFIER = "JointController"
TAU, TAU_U, SAT = joint_names("tau"), joint_names("tau_unsaturated"), joint_names("saturated")
TAU_FF = joint_names("tau_feedforward")
SHARES = ["feedforward_share", "torque_share"]
REFERENCE_INPUTS = [n for n in JC_INPUTS if n.split("[")[0] in ("q_des", "dq_des", "ddq_des")]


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


def simulate(fmu, reference, rows, step=1e-2, omega_n=100.0, output=TAU + TAU_U + SAT):
    """Runs the FMU over `rows` of inputs; the response to rows[k] is result row k + 1."""
    rows = list(rows) + [rows[-1]]  # one more point, so that the last inputs are answered too
    times = [k * step for k in range(len(rows))]
    start = reference.start_values()
    start["omega_n"] = omega_n
    return fmpy.simulate_fmu(fmu, stop_time=times[-1], step_size=step, output_interval=step,
                             input=signal_table(times, rows), start_values=start,
                             output=output)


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
    """Every output depends on every input within the step, except the feed-forward ones, which
    depend on the reference (q_des, dq_des, ddq_des) alone."""
    md = read_model_description(jc_fmu)
    inputs = {v.name for v in md.modelVariables if v.causality == "input"}
    assert inputs == set(JC_INPUTS)
    outputs = {unknown.variable.name for unknown in md.outputs}
    assert outputs == set(TAU + TAU_U + SAT + TAU_FF + SHARES)
    for unknown in md.outputs:
        name = unknown.variable.name
        expected = set(REFERENCE_INPUTS) if name in TAU_FF + ["feedforward_share"] else inputs
        assert {d.name for d in unknown.dependencies} == expected, name
    units = {v.name: v.unit for v in md.modelVariables}
    assert all(units[n] == "N.m" for n in TAU_FF) and all(units[n] == "1" for n in SHARES)


@pytest.mark.parametrize("mounting", list(MOUNTINGS))
def test_at_the_setpoint_at_rest_it_returns_pinocchio_gravity(jc_fmu, mounting):
    reference = RobotReference("panda", **MOUNTINGS[mounting])
    rng = np.random.default_rng(seed("JC_GRAVITY_SEED", 7))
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


def run_logged(fmu, start_values, rows, step, init_rows=(), stop_time=None, outputs=TAU + SAT):
    """Like `jcplant_reference.run_with_log`, with what a master such as libcosim does before
    stepping: `init_rows` are set and the outputs read in initialization mode (one evaluation
    per row), and an optional stop time for fmi2SetupExperiment. Then per communication point k:
    set rows[k], read `outputs`, doStep unless last. Returns (rows of outputs, the outputs read
    in initialization mode, [(status, category, message)])."""
    import shutil
    from fmpy import extract
    from fmpy.fmi2 import FMU2Slave, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE

    messages = []

    def log(env, instance, status, category, message):
        messages.append((status, category.decode(), message.decode(errors="replace").replace("%%", "%")))

    callbacks = fmi2CallbackFunctions()
    callbacks.logger = fmi2CallbackLoggerTYPE(log)
    unzipped = extract(str(fmu))
    md = read_model_description(unzipped)
    refs = {v.name: v.valueReference for v in md.modelVariables}
    instance = FMU2Slave(guid=md.guid, unzipDirectory=unzipped,
                         modelIdentifier=md.coSimulation.modelIdentifier, instanceName="jc_log")
    instance.instantiate(callbacks=callbacks, loggingOn=False)
    real_out = [n for n in outputs if not n.startswith("saturated")]
    bool_out = [n for n in outputs if n.startswith("saturated")]

    def set_values(values):
        for name, value in values.items():
            if isinstance(value, str):
                instance.setString([refs[name]], [value])
            else:
                instance.setReal([refs[name]], [float(value)])

    def read():
        row = dict(zip(real_out, instance.getReal([refs[n] for n in real_out])))
        row.update(zip(bool_out, instance.getBoolean([refs[n] for n in bool_out])))
        return row

    try:
        instance.setupExperiment(startTime=0.0, stopTime=stop_time)
        set_values(start_values)
        instance.enterInitializationMode()
        init_read = []
        for inputs in init_rows:
            set_values(inputs)
            init_read.append(read())
        instance.exitInitializationMode()
        out = []
        for k, inputs in enumerate(rows):
            set_values(inputs)
            out.append(read())
            if k + 1 < len(rows):
                instance.doStep(currentCommunicationPoint=k * step, communicationStepSize=step)
        instance.terminate()
    finally:
        instance.freeInstance()
        shutil.rmtree(unzipped, ignore_errors=True)
    return out, init_read, messages


def saturation_warnings(messages, joint):
    return [m for status, _, m in messages if status == ref_lib.WARNING and f"(tau[{joint}])" in m]


SATURATING = state_inputs(READY + np.array([0.5, 0, 0, 0, 0, 0, 0]), np.zeros(7), np.zeros(7), READY, np.zeros(7))
CALM = state_inputs(READY, np.zeros(7), np.zeros(7), READY, np.zeros(7))


def test_no_saturation_warning_from_evaluations_in_initialization_mode(jc_fmu):
    """A master's initialization passes read the outputs before its inputs are consistent (here
    q = 0 while q_des is the ready pose: thousands of N m). Those outputs are never held over a
    step, so they must not warn (the FMU used to warn here for every joint, and then never
    again for those joints)."""
    inconsistent = state_inputs(READY, np.zeros(7), np.zeros(7), np.zeros(7), np.zeros(7))
    rows, init_read, messages = run_logged(jc_fmu, RobotReference("panda").start_values(), [CALM] * 50, 1e-3,
                                           init_rows=[inconsistent, inconsistent, CALM])
    assert any(init_read[0][n] for n in SAT), "the initialization evaluation saturates"
    assert not any(r[n] for r in rows for n in SAT)
    assert [m for status, _, m in messages if status == ref_lib.WARNING] == [], messages


def test_each_saturation_start_warns_with_its_time(jc_fmu):
    """Saturated over the steps from 0, 1 and 2 ms and again from 200 ms: two starts of joint 1,
    two warnings with their times (the FMU used to warn once per joint per run, so the second
    saturation went unreported). A read before the first doStep counts: it is what the first
    step holds."""
    seq = [SATURATING] * 3 + [CALM] * 197 + [SATURATING] * 3 + [CALM] * 10
    rows, _, messages = run_logged(jc_fmu, RobotReference("panda").start_values(), seq, 1e-3)
    assert [r["saturated[1]"] for r in rows[:4]] == [True, True, True, False] and rows[200]["saturated[1]"]
    warnings = saturation_warnings(messages, 1)
    assert len(warnings) == 2, messages
    assert "saturation starts at t = 0 s" in warnings[0] and "panda_joint1" in warnings[0]
    assert "saturation starts at t = 0.2 s" in warnings[1], warnings
    assert "limit 87 N m" in warnings[1] and "not reported" not in warnings[1]
    # Every warning is about a start: one per joint per saturated spell at most.
    for i in range(1, 8):
        spells = sum(1 for k in range(len(rows)) if rows[k][f"saturated[{i}]"]
                     and (k == 0 or not rows[k - 1][f"saturated[{i}]"]))
        assert len(saturation_warnings(messages, i)) == spells, (i, messages)


def test_saturation_starts_are_rate_limited_and_counted(jc_fmu):
    """Joint 1 chatters (saturated every other 1 ms step for 0.25 s: 125 starts): at most one
    message per joint per 0.1 s of simulated time, and the starts not reported are counted, in
    the next message or in a summary once 0.1 s has passed."""
    seq = [SATURATING if k % 2 == 0 else CALM for k in range(250)] + [CALM] * 101
    _, _, messages = run_logged(jc_fmu, RobotReference("panda").start_values(), seq, 1e-3)
    warnings = saturation_warnings(messages, 1)
    assert len(warnings) == 4, warnings
    for w, t in zip(warnings[:3], ["0", "0.1", "0.2"]):
        assert f"saturation starts at t = {t} s" in w, warnings
    assert "49 earlier starts between t = 0.002 s and 0.098 s not reported" in warnings[1]
    assert "49 earlier starts between t = 0.102 s and 0.198 s not reported" in warnings[2]
    assert "24 saturation starts between t = 0.202 s and 0.248 s" in warnings[3]
    assert "summary at t = 0.3 s" in warnings[3]
    counted = 3 + sum(int(w.split(" earlier starts")[0].split("; ")[-1]) for w in warnings[1:3]) + 24
    assert counted == 125


def test_pending_count_is_reported_by_the_step_reaching_the_stop_time(jc_fmu):
    """Starts at 0, 10 and 20 ms, stop time 30 ms: the last two fall within 0.1 s of the first
    message, and the step that reaches the stop time reports their count."""
    seq = [SATURATING if k % 10 == 0 else CALM for k in range(31)]
    _, _, messages = run_logged(jc_fmu, RobotReference("panda").start_values(), seq, 1e-3, stop_time=0.03)
    warnings = saturation_warnings(messages, 1)
    assert len(warnings) == 2, warnings
    assert "saturation starts at t = 0 s" in warnings[0]
    assert "2 saturation starts between t = 0.01 s and 0.02 s not reported" in warnings[1]
    # Without a stop time the count waits for the interval to pass (the run ends first).
    _, _, messages = run_logged(jc_fmu, RobotReference("panda").start_values(), seq, 1e-3)
    assert len(saturation_warnings(messages, 1)) == 1


# -- Feed-forward torque and the shares of the limits -------------------------------------------------

def pin_rnea(reference, q, dq, ddq):
    n = reference.n
    return pin.rnea(reference.model, reference.data, *(np.asarray(v[:n], float) for v in (q, dq, ddq))).copy()


@pytest.mark.parametrize("robot,mounting", [("panda", "payload"), ("panda", "tilted_heavy"),
                                            ("kinova_gen3", "upright"), ("ur10", "upside_down")])
def test_feedforward_torque_and_shares_against_pinocchio(jc_fmu, robot, mounting):
    """tau_feedforward = RNEA(q_des, dq_des, ddq_des) of the controller's model (Pinocchio's,
    with its mounting and payload); on the reference (q = q_des, dq = dq_des) it is the full
    law, off it the law differs from it by the feedback terms; the shares are the largest
    |torque| / limit."""
    reference = RobotReference(robot, **MOUNTINGS[mounting])
    n = reference.n
    rng = np.random.default_rng(seed("JC_FEEDFORWARD_SEED", 23))
    rows, on_reference = [], []
    for k in range(24):
        q_des = padded(rng.uniform(-np.pi, np.pi, n))
        dq_des, ddq_des = padded(rng.uniform(-2, 2, n)), padded(rng.uniform(-10, 10, n))
        if k % 2 == 0:
            q, dq = q_des.copy(), dq_des.copy()
        else:
            size = 0.3 if k % 4 == 1 else 0.01  # some saturate
            q, dq = q_des + padded(rng.uniform(-size, size, n)), dq_des + padded(rng.uniform(-size, size, n))
        rows.append(state_inputs(q_des, dq_des, ddq_des, q, dq))
        on_reference.append(k % 2 == 0)
    result = simulate(jc_fmu, reference, rows, output=TAU_U + SAT + TAU_FF + SHARES)
    worst_ff = worst_fb = worst_on = 0.0
    saturating = 0
    for k, inputs in enumerate(rows):
        row = k + 1
        get = lambda base: np.array([inputs[f"{base}[{i}]"] for i in range(1, 8)])
        tau_ff, tau_u = vec(result, TAU_FF, row), vec(result, TAU_U, row)
        expected_ff = pin_rnea(reference, get("q_des"), get("dq_des"), get("ddq_des"))
        scale = 1 + np.max(np.abs(expected_ff))
        worst_ff = max(worst_ff, np.max(np.abs(tau_ff[:n] - expected_ff)) / scale)
        assert np.all(tau_ff[n:] == 0.0)
        if on_reference[k]:
            worst_on = max(worst_on, np.max(np.abs(tau_ff - tau_u)) / scale)
        else:
            _, expected_u, _ = reference.computed_torque(get("q_des"), get("dq_des"), get("ddq_des"),
                                                         get("q"), get("dq"))
            feedback = expected_u - expected_ff
            fb_scale = 1 + np.max(np.abs(expected_u))
            worst_fb = max(worst_fb, np.max(np.abs((tau_u - tau_ff)[:n] - feedback)) / fb_scale)
            assert np.max(np.abs(feedback)) > 1e-3, "off the reference the feedback terms show"
        limits = reference.limits
        ff_share, share = float(result["feedforward_share"][row]), float(result["torque_share"][row])
        assert ff_share == pytest.approx(np.max(np.abs(tau_ff[:n]) / limits), rel=1e-15, abs=0)
        assert share == pytest.approx(np.max(np.abs(tau_u[:n]) / limits), rel=1e-15, abs=0)
        assert ff_share == pytest.approx(np.max(np.abs(expected_ff) / limits), rel=1e-9)
        saturated = any(result[name][row] for name in SAT)
        saturating += saturated
        assert (share > 1) <= saturated and saturated <= (share >= 1), (k, share)
    print(f"\n{robot} {mounting}: tau_feedforward vs Pinocchio RNEA {worst_ff:.1e}, on the reference vs the "
          f"law {worst_on:.1e}, feedback terms vs Pinocchio {worst_fb:.1e} (relative); {saturating} of "
          f"{len(rows)} states saturate")
    assert worst_ff < 1e-9 and worst_fb < 1e-9 and worst_on < 1e-12
    assert saturating > 0


def test_feedforward_ignores_the_measurement_and_the_gains(jc_fmu):
    """The reference alone: a clamped joint's tau_unsaturated grows with the error, its
    tau_feedforward (gravity at the reference here, at rest) and feedforward_share do not."""
    reference = RobotReference("panda", **MOUNTINGS["payload"])
    rows = [state_inputs(READY, np.zeros(7), np.zeros(7), READY + np.array([-e, 0, 0, e, 0, 0, 0]), np.zeros(7))
            for e in (0.0, 0.1, 0.3)]
    outputs = TAU_U + SAT + TAU_FF + SHARES
    result = simulate(jc_fmu, reference, rows, output=outputs)
    slow = simulate(jc_fmu, reference, rows, omega_n=5.0, output=outputs)
    g = reference.gravity(READY)
    for row in (1, 2, 3):
        assert np.max(np.abs(vec(result, TAU_FF, row) - g)) < 1e-9
        assert np.array_equal(vec(result, TAU_FF, row), vec(result, TAU_FF, 1))
        assert np.array_equal(vec(slow, TAU_FF, row), vec(result, TAU_FF, 1))
        assert result["feedforward_share"][row] == result["feedforward_share"][1] < 0.3
    assert result["saturated[1]"][3] and result["torque_share"][3] > 1 > result["torque_share"][1]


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
    # Stored against recomputed (numpy and Pinocchio arithmetic, whose last digits depend on the
    # build and the CPU): each column to 1e-10 of its largest magnitude, at least 1 in its unit.
    for j in range(data.shape[1]):
        assert_close(np.array(rows)[:, j], data[:, j], 1e-10, floor=1.0,
                     what=f"CSV column {header[j]} is stale: rerun jcplant_reference.py")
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


# -- Kinova Gen3 ----------------------------------------------------------------------------------

KINOVA_Q = np.array([0.3, 0.6, -0.2, 1.6, 0.1, -0.9, 0.4])


@pytest.mark.parametrize("mounting", ["upright", "tilted_heavy"])
def test_kinova_gen3_gravity_matches_pinocchio(jc_fmu, mounting):
    reference = RobotReference("kinova_gen3", **MOUNTINGS[mounting])
    rng = np.random.default_rng(seed("JC_KINOVA_SEED", 11))
    poses = [KINOVA_Q] + [KINOVA_Q + rng.uniform(-0.5, 0.5, 7) for _ in range(4)]
    rows = [state_inputs(q, np.zeros(7), np.zeros(7), q, np.zeros(7)) for q in poses]
    result = simulate(jc_fmu, reference, rows)
    worst, saturating = 0.0, 0
    for k, q in enumerate(poses):
        g = reference.gravity(q)
        worst = max(worst, np.max(np.abs(vec(result, TAU_U, k + 1) - g)))
        # Doubled link masses and 3.5 kg at the flange can need more than joint 2's 54 N m.
        tau_u = vec(result, TAU_U, k + 1)
        assert np.array_equal(vec(result, TAU, k + 1), np.clip(tau_u, -reference.limits, reference.limits))
        sat = [bool(result[n][k + 1]) for n in SAT]
        assert sat == list(np.abs(g) > reference.limits)
        saturating += any(sat)
    print(f"\nkinova_gen3 {mounting}: max |tau_unsaturated - g_pinocchio| = {worst:.3e} N m, "
          f"{saturating} of {len(poses)} poses beyond the limits under gravity alone")
    assert worst < 1e-9


def kinova_effort_run(jc_fmu, effort_limits):
    """A setpoint error that asks exactly tau_u = TARGET (M(q) e omega^2 + g = TARGET): 45 N m on
    joint 1 (between the URDF's 39 and the thesis's 54) and 20 N m on joint 5 (between 9 and 34)."""
    reference = RobotReference("kinova_gen3")
    q = KINOVA_Q
    target = reference.gravity(q)
    target[0], target[4] = 45.0, 20.0
    m = pin.crba(reference.model, reference.data, q)
    m = np.triu(m) + np.triu(m, 1).T
    e = np.linalg.solve(m, target - reference.gravity(q)) / 100.0 ** 2
    rows = [state_inputs(q + e, np.zeros(7), np.zeros(7), q, np.zeros(7))]
    start = reference.start_values()
    start["effort_limits"] = effort_limits
    result = fmpy.simulate_fmu(jc_fmu, stop_time=1e-2, step_size=1e-2, output_interval=1e-2,
                               input=signal_table([0.0, 1e-2], rows * 2), start_values=start,
                               output=TAU + TAU_U + SAT)
    return reference, target, vec(result, TAU, 1), vec(result, TAU_U, 1), [bool(result[n][1]) for n in SAT]


def test_kinova_gen3_effort_limits_thesis_54_34_vs_urdf_39_9(jc_fmu):
    urdf_limits = RobotReference("kinova_gen3").model.effortLimit  # Pinocchio reads <limit effort>
    assert list(urdf_limits) == [39, 39, 39, 39, 9, 9, 9]
    _, target, tau, tau_u, sat = kinova_effort_run(jc_fmu, "thesis")
    assert np.max(np.abs(tau_u - target)) < 1e-9
    assert not any(sat) and np.array_equal(tau, tau_u), "45 and 20 N m are within 54 / 34 N m"
    _, _, tau, tau_u, sat = kinova_effort_run(jc_fmu, "urdf")
    assert np.max(np.abs(tau_u - target)) < 1e-9
    assert sat == [True, False, False, False, True, False, False]
    assert tau[0] == 39.0 and tau[4] == 9.0
    assert np.array_equal(np.delete(tau, [0, 4]), np.delete(tau_u, [0, 4]))
    print(f"\nkinova_gen3: tau_u = {tau_u[0]:.1f} / {tau_u[4]:.1f} N m on joints 1 / 5; "
          f"urdf limits clamp them to {tau[0]} / {tau[4]}, thesis limits pass them")


def test_unknown_effort_limit_set_is_an_error_naming_it(jc_fmu):
    start = RobotReference("kinova_gen3").start_values()
    start["effort_limits"] = "max"
    at_rest = state_inputs(KINOVA_Q, np.zeros(7), np.zeros(7), KINOVA_Q, np.zeros(7))
    _, messages, error = ref_lib.run_with_log(jc_fmu, start, [at_rest], 1e-3, TAU)
    assert error is not None
    assert any(status == ref_lib.ERROR and "effort_limits" in m and '"max"' in m
               for status, _, m in messages), messages


# -- A user's URDF (urdf_path, base_link, tip_link) ------------------------------------------------

USER_ARM = """<?xml version="1.0"?>
<robot name="user_arm">
  <link name="world_plate"/>
  <link name="base"><inertial><origin xyz="0 0 0.05"/><mass value="4.0"/>
    <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/></inertial></link>
  <link name="upper"><inertial><origin xyz="0.02 0.01 0.2" rpy="0.1 0 0"/><mass value="2.5"/>
    <inertia ixx="0.03" ixy="0.001" ixz="0" iyy="0.028" iyz="0.002" izz="0.006"/></inertial></link>
  <link name="fore"><inertial><origin xyz="0.15 0 0.01"/><mass value="1.2"/>
    <inertia ixx="0.002" ixy="0" ixz="0.0005" iyy="0.012" iyz="0" izz="0.011"/></inertial></link>
  <link name="hand"><inertial><origin xyz="0 0 0.03"/><mass value="0.4"/>
    <inertia ixx="0.0004" ixy="0" ixz="0" iyy="0.0004" iyz="0" izz="0.0003"/></inertial></link>
  <link name="tool0"/>
  <joint name="plate" type="fixed"><parent link="world_plate"/><child link="base"/>
    <origin xyz="0 0 0.02"/></joint>
  <joint name="shoulder" type="revolute"><parent link="base"/><child link="upper"/>
    <origin xyz="0 0 0.1"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="60" velocity="2"/></joint>
  <joint name="elbow" type="revolute"><parent link="upper"/><child link="fore"/>
    <origin xyz="0 0 0.4" rpy="0 0.2 0"/><axis xyz="0 1 0"/><limit lower="-2.5" upper="2.5" effort="30" velocity="2"/></joint>
  <joint name="wrist" type="revolute"><parent link="fore"/><child link="hand"/>
    <origin xyz="0.3 0 0"/><axis xyz="1 0 0"/><limit lower="-3" upper="3" effort="5" velocity="3"/></joint>
  <joint name="tool" type="fixed"><parent link="hand"/><child link="tool0"/>
    <origin xyz="0 0 0.08"/></joint>
</robot>
"""


def test_user_urdf_chain_gravity_and_its_own_limits(jc_fmu, tmp_path):
    """urdf_path / base_link / tip_link: a 3-joint arm of the user's, chain base -> tool0 (a
    fixed link past the last joint). Gravity against Pinocchio on the same file; the limits are
    the URDF's (60/30/5 N m) whichever effort_limits set; entries 4-7 are 0."""
    path = tmp_path / "user arm.urdf"
    path.write_text(USER_ARM)
    model = pin.buildModelFromUrdf(str(path))
    data = model.createData()
    assert model.nq == 3
    q = np.array([0.4, -0.7, 1.1])
    g = pin.computeGeneralizedGravity(model, data, q)
    start = {"urdf_path": str(path), "base_link": "base", "tip_link": "tool0", "robot": "no_such_robot"}
    at_rest = state_inputs(q, np.zeros(3), np.zeros(3), q, np.zeros(3))
    big_error = state_inputs(q + np.array([0.2, -0.3, 0.5]), np.zeros(3), np.zeros(3), q, np.zeros(3))
    for effort_limits in ("thesis", "urdf"):
        rows, messages, error = ref_lib.run_with_log(jc_fmu, dict(start, effort_limits=effort_limits),
                                                     [at_rest, big_error], 1e-3, TAU + TAU_U + SAT)
        assert error is None, messages
        tau = np.array([rows[0][n] for n in TAU])
        assert np.max(np.abs(tau[:3] - g)) < 1e-9 and np.all(tau[3:] == 0.0)
        saturated = np.array([rows[1][n] for n in TAU])
        assert np.array_equal(np.abs(saturated[:3]), [60.0, 30.0, 5.0]), saturated
        assert all(rows[1][f"saturated[{i}]"] for i in (1, 2, 3))
    print(f"\nuser URDF: g = {np.round(g, 4)} N m, |tau - g_pinocchio| = {np.max(np.abs(tau[:3] - g)):.2e}")


def test_user_urdf_without_tip_link_is_an_error_naming_it(jc_fmu, tmp_path):
    path = tmp_path / "arm.urdf"
    path.write_text(USER_ARM)
    at_rest = state_inputs(np.zeros(3), np.zeros(3), np.zeros(3), np.zeros(3), np.zeros(3))
    _, messages, error = ref_lib.run_with_log(jc_fmu, {"urdf_path": str(path), "base_link": "base"},
                                              [at_rest], 1e-3, TAU)
    assert error is not None
    assert any(status == ref_lib.ERROR and "urdf_path" in m and "tip_link" in m
               for status, _, m in messages), messages
