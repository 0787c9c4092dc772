"""RobotPlant FMU, on its own through fmpy, against Pinocchio's ABA integrated the same way.

`jcplant_reference.RobotReference.simulate_plant` is the contract written independently in
numpy: the torque sampled at each communication point, clamped to the thesis limits and held;
n = ceil(h / integration_step) equal classical RK4 substeps of q̈ = pin.aba(q, q̇, τ − D q̇).
The FMU runs that contract with integrator = "rk4" wherever the dynamics are compared; its
error-controlled pairs (the default rk43, and dopri5) are checked against the same reference at a
fine substep, to a bound from their tolerance.
fmpy.simulate_fmu sets the inputs of t_k before doStep(t_k, h), so the row at t_{k+1} holds the
state after the step driven by τ(t_k); its ddq and tau_applied still answer τ(t_k).
`pytest -s` prints the measured deviations.

Tolerances: q (rad), q̇ (rad/s), q̈ (rad/s²) and poses (m) to 1e-9 in their unit, where the
signals stay below ~100 in it: over 1e4 ulps of the largest value (room for another numpy or
Pinocchio build, and for the growth of rounding differences over the integration) and far
below a modelling or integration error (1e-6 and more); relative ones say so.
"""

import math
import zipfile

import fmpy
import numpy as np
import pytest

from tolerances import assert_close
from fmpy import read_model_description

import jcplant_reference as ref_lib
from jcplant_reference import READY, RobotReference, comm_times, joint_names, padded

MODEL_IDENTIFIER = "RobotPlant"
Q, DQ, DDQ, TAU_APPLIED = joint_names("q"), joint_names("dq"), joint_names("ddq"), joint_names("tau_applied")
INTEGRATOR_STATISTICS = ["integrator_steps", "integrator_rejected_steps"]
POSE_OUTPUTS = [f"{frame}_{kind}{suffix}[{i}]" for frame in ("flange", "tool") for suffix in ("", "_world")
                for kind, n in (("p", 3), ("quat", 4)) for i in range(1, n + 1)]


@pytest.fixture(scope="module")
def rp_fmu(fmu_dir):
    return str(ref_lib.fmu_path(fmu_dir, MODEL_IDENTIFIER))


def torque_table(times, taus):
    names = ["time"] + joint_names("tau")
    return np.array([tuple([t, *padded(tau)]) for t, tau in zip(times, taus)], dtype=[(n, float) for n in names])


def simulate(fmu, reference, times, taus, step, extra=None, outputs=None):
    start = reference.start_values()
    start.update(reference.tool_start_values())
    start.update(extra or {})
    return fmpy.simulate_fmu(fmu, stop_time=times[-1], step_size=step, output_interval=step,
                             input=torque_table(times, taus), start_values=start,
                             output=outputs or (Q + DQ + DDQ + TAU_APPLIED + POSE_OUTPUTS))


def matrix(result, names):
    return np.stack([np.asarray(result[n], float) for n in names], axis=1)


def test_validates_and_ships_the_repo_urdfs(rp_fmu, repo_root):
    from fmpy.validation import validate_fmu
    assert validate_fmu(rp_fmu) == []
    with zipfile.ZipFile(rp_fmu) as z:
        for file_name, *_rest in ref_lib.ROBOTS.values():
            assert z.read(f"resources/robots/{file_name}") == (repo_root / "robots" / file_name).read_bytes()


def test_model_structure_feedthrough_only_for_ddq_and_tau_applied(rp_fmu):
    md = read_model_description(rp_fmu)
    taus = joint_names("tau")
    inputs = {v.name for v in md.modelVariables if v.causality == "input"}
    assert inputs == set(taus) | set(joint_names("q_init")), "q_init only matters before the first step"
    deps = {u.variable.name: [d.name for d in u.dependencies] for u in md.outputs}
    assert set(deps) == set(Q + DQ + DDQ + TAU_APPLIED + POSE_OUTPUTS + INTEGRATOR_STATISTICS)
    for name, d in deps.items():
        if name.startswith("ddq"):
            assert d == taus, name
        elif name.startswith("tau_applied"):
            assert d == [name.replace("tau_applied", "tau")], name
        else:
            assert d == [], name


HOLD_CASES = {
    "upright": dict(),
    "upside_down_payload_heavy": dict(base_p=(0, 0, 2.0), base_rpy=(math.pi, 0, 0), payload_mass=0.7,
                                      payload_com=(0, 0, 0.05), mass_multiplier=1.5),
    "ur10_tilted": dict(robot="ur10", base_rpy=(0.3, 0.2, 0.0)),
}


@pytest.mark.parametrize("case", list(HOLD_CASES))
def test_holds_still_fed_pinocchio_gravity(rp_fmu, case):
    reference = RobotReference(**HOLD_CASES[case])
    n = reference.n
    q0 = READY if n == 7 else np.array([0.1, -1.2, 1.0, -0.5, 0.4, 0.2])
    g = reference.gravity(q0)
    times = comm_times(1.0, 1e-3)
    extra = {f"q0[{i + 1}]": float(v) for i, v in enumerate(q0)}
    result = simulate(rp_fmu, reference, times, [g] * len(times), 1e-3, extra, outputs=Q + DQ)
    drift = np.max(np.abs(matrix(result, Q)[:, :n] - q0))
    print(f"\n{case}: drift over 1 s fed g(q0): {drift:.3e} rad, max |dq| {np.max(np.abs(matrix(result, DQ))):.3e} rad/s")
    assert drift < 1e-9
    if n == 6:
        assert np.all(matrix(result, Q)[:, 6] == 0.0)


PROFILE_CASES = {
    # communication step a multiple of the internal step: 10 substeps
    "h1ms_10_substeps": dict(step=1e-3, integration_step=1e-4, damping=None),
    # not a multiple: ceil(2.5e-4 / 1e-4) = 3 substeps of 8.33e-5 s, with damping
    "h0.25ms_3_substeps_damped": dict(step=2.5e-4, integration_step=1e-4,
                                      damping=[0.5, 0.5, 0.3, 0.3, 0.05, 0.05, 0.01]),
}


@pytest.mark.parametrize("case", list(PROFILE_CASES))
def test_trajectory_matches_pinocchio_aba_with_the_same_rk4(rp_fmu, case):
    c = PROFILE_CASES[case]
    reference = RobotReference(**ref_lib.RP_PLANT)
    times = comm_times(0.5, c["step"])
    taus = ref_lib.rp_torque_profile(reference, times)
    extra = {"integrator": "rk4", "integration_step": c["integration_step"]}
    if c["damping"]:
        extra.update({f"joint_damping[{i + 1}]": d for i, d in enumerate(c["damping"])})
    result = simulate(rp_fmu, reference, times, taus, c["step"], extra)
    assert np.array_equal(result["time"], times)
    q_ref, dq_ref = reference.simulate_plant(times, taus, READY, integration_step=c["integration_step"],
                                             damping=c["damping"])
    q, dq = matrix(result, Q), matrix(result, DQ)
    dev_q, dev_dq = np.max(np.abs(q - q_ref)), np.max(np.abs(dq - dq_ref))
    # Row k+1 answers tau(t_k): clamped torque and forward dynamics at the new state.
    clamped = np.clip(taus[:-1], -reference.limits, reference.limits)
    assert np.array_equal(matrix(result, TAU_APPLIED)[1:], clamped)
    assert np.any(np.abs(taus[:, 0]) > 87.0) and np.max(np.abs(matrix(result, TAU_APPLIED))) == 87.0
    d = np.zeros(7) if c["damping"] is None else np.array(c["damping"])
    ddq = matrix(result, DDQ)
    ddq_ref = np.array([reference.aba(q_ref[k + 1], dq_ref[k + 1], clamped[k] - d * dq_ref[k + 1])
                        for k in range(0, len(times) - 1, 25)])
    dev_ddq = np.max(np.abs(ddq[1::25] - ddq_ref) / (1 + np.abs(ddq_ref)))
    # Poses at sampled rows, against Pinocchio's frame placements at the FMU's own q.
    dev_pose = 0.0
    for k in range(0, len(times), 50):
        for name, (p, quat) in reference.poses(q[k]).items():
            got_p = [result[f"{name.replace('_world', '')}_p{'_world' if 'world' in name else ''}[{i}]"][k] for i in (1, 2, 3)]
            got_quat = [result[f"{name.replace('_world', '')}_quat{'_world' if 'world' in name else ''}[{i}]"][k] for i in (1, 2, 3, 4)]
            # q and -q are one rotation: the FMU keeps its outputs' hemisphere, the reference w >= 0.
            dev_quat = min(np.max(np.abs(np.subtract(got_quat, quat))), np.max(np.abs(np.add(got_quat, quat))))
            dev_pose = max(dev_pose, np.max(np.abs(got_p - p)), dev_quat)
    print(f"\n{case}: motion {np.max(np.abs(q - READY)):.2f} rad; max deviation q {dev_q:.3e} rad, "
          f"dq {dev_dq:.3e} rad/s, ddq {dev_ddq:.3e} (relative), poses {dev_pose:.3e}")
    assert dev_q < 1e-9 and dev_dq < 1e-9 and dev_ddq < 1e-9 and dev_pose < 1e-9


@pytest.mark.parametrize("integrator", ["rk43", "dopri5"])
@pytest.mark.parametrize("tolerance", [1e-9, 1e-6])
def test_embedded_pairs_match_pinocchio_aba_within_their_tolerance(rp_fmu, tolerance, integrator):
    """The profile above (torques saturating, 0.5 s) with the default integrator (rk43) and dopri5, against the
    numpy/Pinocchio RK4 at a 1e-5 s substep, whose own error (~1e-13 rad: 1e-4 of the RK4
    error at 1e-4 s, itself below 1e-9) is negligible. Each pair bounds its local error
    per step by tolerance (1 + |x|) (|x| < 10 here); over the ~500 steps they add up to at
    most ~5000 tolerance, and the measured deviation stays far below that bound."""
    reference = RobotReference(**ref_lib.RP_PLANT)
    times = comm_times(0.5, 1e-3)
    taus = ref_lib.rp_torque_profile(reference, times)
    extra = {"integration_tolerance": tolerance, "integrator": integrator}
    result = simulate(rp_fmu, reference, times, taus, 1e-3, extra, outputs=Q + DQ + INTEGRATOR_STATISTICS)
    q_ref, dq_ref = reference.simulate_plant(times, taus, READY, integration_step=1e-5)
    dev = max(np.max(np.abs(matrix(result, Q) - q_ref)), np.max(np.abs(matrix(result, DQ) - dq_ref)))
    steps = np.asarray(result["integrator_steps"][1:])
    print(f"\n{integrator} at {tolerance:g}: max deviation {dev:.3e} (rad, rad/s); internal steps per 1 ms: "
          f"mean {steps.mean():.2f}, max {steps.max()}; rejected {np.sum(result['integrator_rejected_steps'])}")
    assert dev < 100 * tolerance
    assert steps.min() >= 1


def test_reference_csv_matches_pinocchio_and_the_fmu(rp_fmu):
    header, data = ref_lib.read_csv(ref_lib.RP_REF)
    reference, rows = ref_lib.rp_reference_rows()
    assert header == ["time", *joint_names("tau"), *ref_lib.RP_OUTPUTS]
    # Stored against recomputed (numpy and Pinocchio arithmetic, whose last digits depend on the
    # build and the CPU): each column to 1e-10 of its largest magnitude, at least 1 in its unit.
    for j in range(data.shape[1]):
        assert_close(np.array(rows)[:, j], data[:, j], 1e-10, floor=1.0,
                     what=f"CSV column {header[j]} is stale: rerun jcplant_reference.py")
    times, taus = data[:, 0], data[:, 1:8]
    result = simulate(rp_fmu, reference, times, taus, ref_lib.RP_STEP, extra={"integrator": "rk4"},
                      outputs=ref_lib.RP_OUTPUTS)
    got = matrix(result, ref_lib.RP_OUTPUTS)
    want = data[:, 8:]
    # Quaternion columns up to sign (q and -q are one rotation): the CSV has w >= 0, the FMU keeps
    # the hemisphere of its previous output.
    for k, name in enumerate(ref_lib.RP_OUTPUTS):
        if "quat" in name and name.endswith("[1]"):
            cols = slice(k, k + 4)
            flip = np.sum(got[:, cols] * want[:, cols], axis=1) < 0
            got[flip, cols] *= -1
    worst = np.max(np.abs(got - want))
    print(f"\nRobotPlant_ref.csv: max deviation {worst:.3e}")
    assert worst < 1e-9


def test_leaving_a_position_limit_warns_once_and_is_not_clamped(rp_fmu):
    reference = RobotReference("panda")
    tau = reference.gravity(READY)
    tau[0] = 87.0  # joint 1 spins up past its 2.8973 rad limit
    rows, messages, error = ref_lib.run_with_log(
        rp_fmu, reference.start_values(), [dict(zip(joint_names("tau"), tau))] * 600, 1e-3, Q)
    assert error is None, messages
    q1 = np.array([r["q[1]"] for r in rows])
    assert q1.max() > 2.8973 + 0.1, "not clamped"
    warnings = [m for status, _, m in messages if status == ref_lib.WARNING]
    assert len([w for w in warnings if "panda_joint1" in w]) == 1, messages


def test_non_finite_state_is_an_error_naming_joint_and_time(rp_fmu):
    reference = RobotReference("panda")
    start = reference.start_values()
    start["dq0[3]"] = 1e200
    rows, messages, error = ref_lib.run_with_log(
        rp_fmu, start, [dict(zip(joint_names("tau"), reference.gravity(READY)))] * 3, 1e-3, Q)
    assert error is not None
    errors = [m for status, _, m in messages if status == ref_lib.ERROR]
    assert any("non-finite state of joint panda_joint" in m and "at t = " in m for m in errors), messages


def test_non_finite_torque_is_an_error_naming_it(rp_fmu):
    bad = dict(zip(joint_names("tau"), padded(RobotReference("panda").gravity(READY))))
    bad["tau[5]"] = float("inf")
    _, messages, error = ref_lib.run_with_log(rp_fmu, {}, [bad, bad], 1e-3, Q + DDQ)
    assert error is not None
    assert any(status == ref_lib.ERROR and "tau[5]" in m for status, _, m in messages), messages


# -- Kinova Gen3 ----------------------------------------------------------------------------------

KINOVA_Q0 = np.array([0.3, 0.6, -0.2, 1.6, 0.1, -0.9, 0.4])


def test_kinova_gen3_holds_still_fed_pinocchio_gravity(rp_fmu):
    reference = RobotReference("kinova_gen3", base_rpy=(0.2, -0.3, 0.4), payload_mass=0.7,
                               payload_com=(0, 0, 0.05))
    g = reference.gravity(KINOVA_Q0)
    assert np.all(np.abs(g) < reference.limits)
    times = comm_times(1.0, 1e-3)
    extra = {f"q0[{i + 1}]": float(v) for i, v in enumerate(KINOVA_Q0)}
    result = simulate(rp_fmu, reference, times, [g] * len(times), 1e-3, extra, outputs=Q + DQ)
    drift = np.max(np.abs(matrix(result, Q) - KINOVA_Q0))
    print(f"\nkinova_gen3: drift over 1 s fed g(q0): {drift:.3e} rad")
    assert drift < 1e-9


def test_kinova_gen3_trajectory_matches_pinocchio_aba(rp_fmu):
    reference = RobotReference("kinova_gen3", base_p=(0.1, 0.0, 0.5), base_rpy=(0.0, 0.0, 0.6),
                               mass_multiplier=1.3, tool_p=(0, 0, 0.15))
    times = comm_times(0.3, 1e-3)
    g0 = reference.gravity(KINOVA_Q0)
    taus = np.array([g0 + np.array([2.0, 3.0, 1.0, 2.0, 0.3, 0.3, 0.05]) * np.sin(2 * np.pi * 3 * t)
                     for t in times])
    # The reference's own integration (RK4 at 1e-4 s): what is compared is the Kinova's dynamics.
    extra = {f"q0[{i + 1}]": float(v) for i, v in enumerate(KINOVA_Q0)}
    extra.update({"integrator": "rk4", "integration_step": 1e-4})
    result = simulate(rp_fmu, reference, times, taus, 1e-3, extra)
    q_ref, dq_ref = reference.simulate_plant(times, taus, KINOVA_Q0, integration_step=1e-4)
    dev_q = np.max(np.abs(matrix(result, Q) - q_ref))
    dev_dq = np.max(np.abs(matrix(result, DQ) - dq_ref))
    p, _ = reference.poses(q_ref[-1])["tool_world"]
    dev_tool = np.max(np.abs([result[f"tool_p_world[{i}]"][-1] - p[i - 1] for i in (1, 2, 3)]))
    print(f"\nkinova_gen3: motion {np.max(np.abs(q_ref - KINOVA_Q0)):.3f} rad; max deviation q "
          f"{dev_q:.3e} rad, dq {dev_dq:.3e} rad/s, tool_p_world {dev_tool:.3e} m")
    assert np.max(np.abs(q_ref - KINOVA_Q0)) > 1e-3, "the torques move the arm"
    assert dev_q < 1e-9 and dev_dq < 1e-9 and dev_tool < 1e-9


@pytest.mark.parametrize("effort_limits, limits", [("thesis", [54] * 4 + [34] * 3),
                                                   ("urdf", [39] * 4 + [9] * 3)])
def test_kinova_gen3_clamps_at_the_chosen_effort_limits(rp_fmu, effort_limits, limits):
    """Torques of 45 and 20 N m (between the URDF's 39 / 9 and the thesis's 54 / 34) and of
    ±100 N m: tau_applied is the input clamped to the chosen set."""
    reference = RobotReference("kinova_gen3")
    if effort_limits == "urdf":
        assert list(reference.model.effortLimit) == limits  # Pinocchio reads <limit effort>
    tau = np.array([45.0, -100.0, 20.0, -45.0, 20.0, -20.0, 100.0])
    times = comm_times(2e-3, 1e-3)
    extra = {"effort_limits": effort_limits, **{f"q0[{i + 1}]": float(v) for i, v in enumerate(KINOVA_Q0)}}
    result = simulate(rp_fmu, reference, times, [tau] * len(times), 1e-3, extra, outputs=TAU_APPLIED + DDQ)
    applied = matrix(result, TAU_APPLIED)[1]
    assert np.array_equal(applied, np.clip(tau, -np.array(limits, float), limits)), applied
    # q̈ answers the clamped torque: Pinocchio ABA at q0, at rest.
    ddq = reference.aba(KINOVA_Q0, np.zeros(7), applied)
    assert np.max(np.abs(matrix(result, DDQ)[0] - ddq) / (1 + np.abs(ddq))) < 1e-9
    print(f"\nkinova_gen3 {effort_limits}: tau_applied {applied}")


def _plant_slave(rp_fmu, tmp_path, params):
    from fmpy import extract
    from fmpy.fmi2 import FMU2Slave

    md = read_model_description(rp_fmu)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    slave = FMU2Slave(guid=md.guid, unzipDirectory=extract(rp_fmu, unzipdir=str(tmp_path / "rp")),
                      modelIdentifier=MODEL_IDENTIFIER, instanceName="plant")
    slave.instantiate()
    slave.setupExperiment(startTime=0.0)
    slave.enterInitializationMode()
    for name, value in params.items():
        if isinstance(value, bool):
            slave.setBoolean([vr[name]], [value])
        else:
            slave.setReal([vr[name]], [value])
    return slave, vr


def test_q_init_from_input_is_the_initial_state_until_the_first_step(rp_fmu, tmp_path):
    """The initial configuration without a connection to a parameter: q_init (an input, set by
    any FMI 2.0 master in initialization mode and before each step) is the joint state until the
    first doStep, which starts from it; later values are ignored."""
    wanted = np.array([0.1, -0.5, 0.2, -2.0, 0.3, 1.8, 0.4])
    slave, vr = _plant_slave(rp_fmu, tmp_path, {"q_init_from_input": True})
    q_vr, q_init_vr = [vr[n] for n in Q], [vr[n] for n in joint_names("q_init")]
    slave.setReal(q_init_vr, list(wanted - 0.1))
    assert np.allclose(slave.getReal(q_vr), wanted - 0.1, atol=0, rtol=0), "followed in initialization mode"
    slave.setReal(q_init_vr, list(wanted))
    slave.exitInitializationMode()
    assert slave.getReal(q_vr) == list(wanted), "the value set last in initialization mode"
    slave.doStep(currentCommunicationPoint=0.0, communicationStepSize=1e-3)
    q1 = np.array(slave.getReal(q_vr))
    # One 1 ms step under gravity from rest moves a joint by at most g/M h^2/2 ~ 1e-4 rad.
    assert np.max(np.abs(q1 - wanted)) < 1e-3, "the first step starts from q_init"
    slave.setReal(q_init_vr, [0.0] * 7)
    slave.doStep(currentCommunicationPoint=1e-3, communicationStepSize=1e-3)
    assert np.max(np.abs(np.array(slave.getReal(q_vr)) - q1)) < 1e-3, "q_init ignored after the first step"
    slave.terminate()
    slave.freeInstance()


def test_without_q_init_from_input_q0_is_the_initial_state(rp_fmu, tmp_path):
    slave, vr = _plant_slave(rp_fmu, tmp_path, {"q0[1]": 0.25})
    slave.setReal([vr["q_init[1]"]], [1.0])
    slave.exitInitializationMode()
    assert slave.getReal([vr["q[1]"]]) == [0.25]
    slave.terminate()
    slave.freeInstance()


def test_output_quaternions_are_continuous_in_time(rp_fmu):
    """Flange down (the ready pose): every orientation is a half turn about a horizontal axis, so
    w is rounding noise (~1e-16) while the base and flange joints turn. A sign convention on w
    flips the whole quaternion with that noise; the outputs must instead stay in the previous
    output's hemisphere (q and -q are the same rotation), starting with w >= 0."""
    reference = RobotReference()
    g = reference.gravity(READY)
    times = comm_times(0.5, 1e-3)
    tau = g + np.array([2.0, 0, 0, 0, 0, 0, 0.5])  # turn joints 1 and 7 from rest
    names = [f"{frame}[{i}]" for frame in ("flange_quat", "flange_quat_world", "tool_quat", "tool_quat_world")
             for i in range(1, 5)]
    extra = {f"q0[{i + 1}]": float(v) for i, v in enumerate(READY)}
    extra.update({"tool_rpy_flange[2]": math.pi / 2})  # an L-bracket tool, as in the examples
    result = simulate(rp_fmu, reference, times, [tau] * len(times), 1e-3, extra, outputs=names + Q)
    assert np.ptp(result["q[1]"]) > 0.05 and np.ptp(result["q[7]"]) > 0.05, "the joints turned"
    for frame in ("flange_quat", "flange_quat_world", "tool_quat", "tool_quat_world"):
        quats = matrix(result, [f"{frame}[{i}]" for i in range(1, 5)])
        # Consecutive 1 ms samples of a smooth motion: nearly the same unit quaternion, dot ~ 1
        # (a sign flip gives ~ -1).
        dots = np.sum(quats[1:] * quats[:-1], axis=1)
        flips = int(np.sum(dots < 0.5))
        print(f"{frame}: smallest consecutive dot {dots.min():.6f}, {flips} flips, |w| max {np.abs(quats[:, 0]).max():.1e}")
        assert flips == 0, frame
        assert quats[0, 0] >= 0, "the first output has w >= 0"


def test_damping_and_tau_applied_descriptions_say_what_the_code_does(rp_fmu):
    """One truth: the damping torque acts on the joint but is not part of the output tau_applied
    (the clamped command). The descriptions say so, and the output shows it while dq != 0."""
    md = read_model_description(rp_fmu)
    desc = {v.name: v.description for v in md.modelVariables}
    for i in range(1, 8):
        assert "not part of the output tau_applied" in desc[f"joint_damping[{i}]"], desc[f"joint_damping[{i}]"]
        assert "adds to" not in desc[f"joint_damping[{i}]"]
        assert "joint_damping torque not included" in desc[f"tau_applied[{i}]"], desc[f"tau_applied[{i}]"]
    reference = RobotReference()
    times = comm_times(0.05, 1e-3)
    tau = reference.gravity(READY) + np.array([5.0, 0, 0, 0, 0, 0, 0])
    extra = {f"q0[{i + 1}]": float(v) for i, v in enumerate(READY)}
    extra.update({f"joint_damping[{i}]": 3.0 for i in range(1, 8)})
    result = simulate(rp_fmu, reference, times, [tau] * len(times), 1e-3, extra, outputs=DQ + TAU_APPLIED)
    assert np.max(np.abs(result["dq[1]"])) > 0.01, "joint 1 moves, so damping acts"
    # tau_applied is the (unclamped: well inside the limits) command, to rounding.
    assert np.max(np.abs(matrix(result, TAU_APPLIED)[:, :7] - tau)) < 1e-12 * np.max(np.abs(tau))


def test_effort_limits_none_lifts_the_clamp_of_effort_zero_with_a_warning(rp_fmu, repo_root, tmp_path):
    """A URDF with effort="0" (a placeholder) clamps every torque to 0 unless effort_limits = none,
    which applies the torque as commanded and says so in a warning."""
    from fmpy import extract
    from fmpy.fmi2 import FMU2Slave, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE

    text = (repo_root / "robots" / "ur10.urdf").read_text()
    for effort in ("330.0", "150.0", "56.0"):
        text = text.replace(f'effort="{effort}"', 'effort="0"')
    urdf = tmp_path / "ur10_effort0.urdf"
    urdf.write_text(text)
    md = read_model_description(rp_fmu)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    unzip = extract(rp_fmu, unzipdir=str(tmp_path / "rp"))
    applied = {}
    for effort_limits in ("urdf", "none"):
        messages = []
        callbacks = fmi2CallbackFunctions()
        callbacks.logger = fmi2CallbackLoggerTYPE(lambda _e, _n, status, _c, m: messages.append((status, m.decode())))
        slave = FMU2Slave(guid=md.guid, unzipDirectory=unzip, modelIdentifier=MODEL_IDENTIFIER, instanceName=effort_limits)
        slave.instantiate(callbacks=callbacks)
        slave.setupExperiment(startTime=0.0)
        slave.enterInitializationMode()
        slave.setString([vr["urdf_path"], vr["base_link"], vr["tip_link"], vr["effort_limits"]],
                        [str(urdf), "base_link", "flange", effort_limits])
        slave.exitInitializationMode()
        slave.setReal([vr[f"tau[{i}]"] for i in range(1, 7)], [10.0, -20.0, 5.0, 1.0, -1.0, 0.5])
        applied[effort_limits] = slave.getReal([vr[f"tau_applied[{i}]"] for i in range(1, 7)])
        warnings = [m for status, m in messages if status == 1]
        slave.terminate()
        slave.freeInstance()
        if effort_limits == "urdf":
            assert any("effort limit 0 N m" in m and 'effort_limits = "none"' in m for m in warnings), messages
        else:
            assert any('effort_limits = "none"' in m and "not clamped" in m for m in warnings), messages
    assert applied["urdf"] == [0.0] * 6, "effort=0 as written clamps everything"
    assert applied["none"] == [10.0, -20.0, 5.0, 1.0, -1.0, 0.5]
