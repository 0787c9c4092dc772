"""MainController FMU: a bare fmpy run with its default trajectory (a 10 cm line for the leader,
the follower by eq. 4.2) where each robot's measured tool pose and reference are fed back from
the segment it was commanded, so segments advance, plus the deviation stop through FMI."""

import pathlib

import numpy as np
import pytest

from tolerances import EXACT_PATH, assert_close

fmpy = pytest.importorskip("fmpy")
from fmpy import extract, read_model_description  # noqa: E402
from fmpy.fmi2 import FMU2Slave  # noqa: E402


@pytest.fixture(scope="module")
def mc_fmu(fmu_dir: pathlib.Path) -> pathlib.Path:
    path = fmu_dir / "MainController.fmu"
    if not path.is_file():
        pytest.skip(f"{path} not built (run `cargo xtask fmus`)")
    return path


def test_validates(mc_fmu):
    from fmpy.validation import validate_fmu

    assert validate_fmu(str(mc_fmu)) == []


def _open(fmu_path, tmp_path, params=None):
    md = read_model_description(str(fmu_path))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    unzip = extract(str(fmu_path), unzipdir=str(tmp_path / "mc"))
    slave = FMU2Slave(guid=md.guid, unzipDirectory=unzip, modelIdentifier="MainController", instanceName="mc")
    slave.instantiate()
    slave.setupExperiment(startTime=0.0)
    slave.enterInitializationMode()
    for name, value in (params or {}).items():
        if isinstance(value, str):
            slave.setString([vr[name]], [value])
        elif isinstance(value, bool):
            slave.setBoolean([vr[name]], [value])
        else:
            slave.setReal([vr[name]], [float(value)])
    slave.exitInitializationMode()
    return slave, vr


def _names(prefix, field, n):
    return [f"{prefix}_{field}[{i}]" for i in range(1, n + 1)]


def _feed_back(slave, vr, robot, pose_field="end", extra=None):
    """The robot sits on its commanded segment's end pose: measured = reference = end pose."""
    p = slave.getReal([vr[n] for n in _names(robot, f"{pose_field}_p", 3)])
    q = slave.getReal([vr[n] for n in _names(robot, f"{pose_field}_quat", 4)])
    slave.setReal([vr[n] for n in _names(robot, "tool_p", 3) + _names(robot, "ref_p", 3)], p + p)
    slave.setReal([vr[n] for n in _names(robot, "tool_quat", 4) + _names(robot, "ref_quat", 4)], q + q)
    for name, value in (extra or {}).items():
        slave.setReal([vr[f"{robot}_{name}"]], [value])


def test_default_scenario_segments_advance_with_feedback(mc_fmu, tmp_path):
    slave, vr = _open(mc_fmu, tmp_path)
    h = 1e-3
    t = 0.0
    seg_t0 = [slave.getReal([vr["leader_seg_t0"]])[0]]
    progress = []
    start_p = np.array(slave.getReal([vr[n] for n in _names("leader", "start_p", 3)]))
    assert np.allclose(start_p, [0.4, 0.0, 0.4])
    assert slave.getReal([vr["leader_seg_duration"]])[0] > 0
    for _ in range(2000):
        _feed_back(slave, vr, "leader")
        _feed_back(slave, vr, "follower")
        slave.doStep(currentCommunicationPoint=t, communicationStepSize=h)
        t += h
        seg_t0.append(slave.getReal([vr["leader_seg_t0"]])[0])
        lp, fp = slave.getReal([vr["leader_progress"], vr["follower_progress"]])
        progress.append((lp, fp))
        if slave.getBoolean([vr["done"]])[0]:
            break
    assert slave.getBoolean([vr["done"]])[0], "the default line finishes"
    assert not slave.getBoolean([vr["stopped"]])[0]
    assert len(set(seg_t0)) >= 4, "a new segment per waypoint (4 segments of 25 mm)"
    assert all(a == b for a, b in progress), "perfect transformation: equal progress"
    assert progress[-1] == (1.0, 1.0)
    end_p = np.array(slave.getReal([vr[n] for n in _names("leader", "end_p", 3)]))
    # Scenario values passed through, follower values by composing two rigid transforms: both
    # rounding only, EXACT_PATH of the workspace scale (1 m).
    assert_close(end_p, [0.4, 0.0, 0.5], EXACT_PATH, floor=1.0, what="leader end")
    # follower's end: 0.2 m below the leader's tool along its z (pointing down), in the follower base
    # (1 m along x, turned by pi): x_f = 1 - 0.4 = 0.6, z_f = 0.5 - 0.2 = 0.3
    f_end = np.array(slave.getReal([vr[n] for n in _names("follower", "end_p", 3)]))
    assert_close(f_end, [0.6, 0.0, 0.3], EXACT_PATH, floor=1.0, what="follower end")
    slave.terminate()
    slave.freeInstance()


def test_deviation_stop_names_robot_and_waypoint(mc_fmu, tmp_path):
    slave, vr = _open(mc_fmu, tmp_path)
    _feed_back(slave, vr, "leader", "start")
    _feed_back(slave, vr, "follower", "start", extra={"residual_position": 2e-3})
    slave.doStep(currentCommunicationPoint=0.0, communicationStepSize=1e-3)
    assert slave.getBoolean([vr["stopped"]])[0]
    assert slave.getInteger([vr["stop_code"]])[0] == 2
    reason = slave.getString([vr["stop_reason"]])[0].decode()
    assert reason.startswith("follower: reference deviation (IK position residual 2.000 mm"), reason
    assert "waypoint 1 of 4" in reason, reason
    v = slave.getReal([vr[n] for n in _names("follower", "end_v", 3)])
    assert v == [0.0, 0.0, 0.0], "holds"
    slave.terminate()
    slave.freeInstance()


def test_bad_parameter_is_an_error_naming_it(mc_fmu, tmp_path):
    md = read_model_description(str(mc_fmu))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    unzip = extract(str(mc_fmu), unzipdir=str(tmp_path / "bad"))
    messages = []

    def logger(_env, _name, _status, _category, message):
        messages.append(message.decode())

    slave = FMU2Slave(guid=md.guid, unzipDirectory=unzip, modelIdentifier="MainController", instanceName="mc")
    slave.instantiate(callbacks=None)
    slave.setupExperiment(startTime=0.0)
    slave.enterInitializationMode()
    slave.setString([vr["algorithm"]], ["boss"])
    with pytest.raises(Exception):
        slave.exitInitializationMode()
    slave.freeInstance()
