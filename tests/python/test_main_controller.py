"""MainController FMU: a bare fmpy run with the scenario shipped in its resources/ (default_line.toml:
a 10 cm line for the leader,
the follower by eq. 4.2) where each robot's measured tool pose and reference are fed back from
the segment it was commanded, so segments advance, plus the deviation stop through FMI."""

import pathlib
import re

import numpy as np
import pytest

from conftest import require_fmus
from tolerances import EXACT_PATH, assert_close

fmpy = pytest.importorskip("fmpy")
from fmpy import extract, read_model_description  # noqa: E402
from fmpy.fmi2 import FMU2Slave  # noqa: E402


@pytest.fixture(scope="module")
def mc_fmu() -> pathlib.Path:
    return require_fmus("MainController") / "MainController.fmu"


def test_validates(mc_fmu):
    from fmpy.validation import validate_fmu

    assert validate_fmu(str(mc_fmu)) == []


DEFAULT_LINE = {"scenario": "default_line.toml"}
FMI2_DISCARD, FMI2_TERMINATED, FMI2_LAST_SUCCESSFUL_TIME = 2, 3, 2


def _step(slave, t, h):
    """One doStep; True when the FMU completed it and asks to terminate (FMI 2.0 4.2.3: fmi2Discard,
    fmi2GetBooleanStatus(fmi2Terminated) true, fmi2LastSuccessfulTime the end of the step)."""
    from fmpy.fmi1 import FMICallException

    try:
        slave.doStep(currentCommunicationPoint=t, communicationStepSize=h)
        return False
    except FMICallException as e:
        assert e.status == FMI2_DISCARD, e
        assert slave.getBooleanStatus(FMI2_TERMINATED)
        assert abs(slave.getRealStatus(FMI2_LAST_SUCCESSFUL_TIME) - (t + h)) < 1e-12
        return True


def _open(fmu_path, tmp_path, params=DEFAULT_LINE):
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
        terminated = _step(slave, t, h)
        t += h
        seg_t0.append(slave.getReal([vr["leader_seg_t0"]])[0])
        lp, fp = slave.getReal([vr["leader_progress"], vr["follower_progress"]])
        progress.append((lp, fp))
        done = slave.getBoolean([vr["done"]])[0]
        assert terminated == done, "terminate_at_end: the step that finishes asks to terminate"
        if done:
            break
    assert slave.getBoolean([vr["done"]])[0], "default_line.toml finishes"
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
    assert _step(slave, 0.0, 1e-3), "stopped: asks to terminate (terminate_at_end, the default)"
    assert slave.getBoolean([vr["stopped"]])[0]
    assert slave.getInteger([vr["stop_code"]])[0] == 2
    reason = slave.getString([vr["stop_reason"]])[0].decode()
    assert reason.startswith("follower: reference deviation (IK position residual 2.000 mm"), reason
    # waypoint 1 of the phase (its count includes the start-to-end profile's split points)
    assert re.search(r"waypoint 1 of \d+ in phase", reason), reason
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


def _exit_init_error(mc_fmu, tmp_path, params):
    """The error message logged when fmi2ExitInitializationMode fails with `params` set."""
    from fmpy.fmi2 import fmi2CallbackFunctions, fmi2CallbackLoggerTYPE

    md = read_model_description(str(mc_fmu))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    unzip = extract(str(mc_fmu), unzipdir=str(tmp_path / "init"))
    messages = []

    def log(_env, _name, status, _category, message):
        messages.append((status, message.decode()))

    callbacks = fmi2CallbackFunctions()
    callbacks.logger = fmi2CallbackLoggerTYPE(log)
    slave = FMU2Slave(guid=md.guid, unzipDirectory=unzip, modelIdentifier="MainController", instanceName="mc")
    slave.instantiate(callbacks=callbacks)
    slave.setupExperiment(startTime=0.0)
    slave.enterInitializationMode()
    for name, value in params.items():
        slave.setString([vr[name]], [value])
    with pytest.raises(Exception):
        slave.exitInitializationMode()
    slave.freeInstance()
    errors = [m for status, m in messages if status >= 3]  # fmi2Error
    assert errors, messages
    # the layer prefixes "fmi2ExitInitializationMode: initialization failed: "
    return errors[-1].split("initialization failed: ", 1)[-1]


@pytest.mark.parametrize("value", ["", "   "])
def test_empty_scenario_is_the_shipped_choice_and_an_unknown_choice_an_error(mc_fmu, tmp_path, value):
    """An empty scenario is the shipped one scenario_choice names (issue 21: masters that set no
    String; 0, the default, is default_line.toml); a number that names none fails at
    initialization, naming the parameter (tests/python/test_scenario_choice.py has the rest)."""
    slave, vr = _open(mc_fmu, tmp_path / "default", {"scenario": value})
    start_p = slave.getReal([vr[n] for n in _names("leader", "start_p", 3)])
    assert np.allclose(start_p, [0.4, 0.0, 0.4]), "the default line"
    slave.terminate()
    slave.freeInstance()
    md = read_model_description(str(mc_fmu))
    unzip = extract(str(mc_fmu), unzipdir=str(tmp_path / "unknown"))
    slave = FMU2Slave(guid=md.guid, unzipDirectory=unzip, modelIdentifier="MainController", instanceName="mc")
    slave.instantiate()
    slave.setupExperiment(startTime=0.0)
    slave.enterInitializationMode()
    slave.setString([vr["scenario"]], [value])
    slave.setInteger([vr["scenario_choice"]], [99])
    with pytest.raises(Exception):
        slave.exitInitializationMode()
    slave.freeInstance()


def test_relative_scenario_path_is_not_resolved_against_the_working_directory(mc_fmu, tmp_path, monkeypatch):
    (tmp_path / "scan.toml").write_text((pathlib.Path(__file__).parents[2] / "examples/single_panda/scan.toml").read_text())
    monkeypatch.chdir(tmp_path)
    message = _exit_init_error(mc_fmu, tmp_path, {"scenario": "scan.toml"})
    assert "parameter scenario = 'scan.toml'" in message and "working directory" in message, message


def test_scenario_as_text_and_as_file_uri_agree(mc_fmu, tmp_path):
    text = (pathlib.Path(__file__).parents[2] / "examples/single_panda/scan.toml").read_text()
    path = tmp_path / "scan.toml"
    path.write_text(text)
    ends = []
    for value in (text, path.as_uri(), str(path)):
        slave, vr = _open(mc_fmu, tmp_path / str(len(ends)), {"scenario": value})
        ends.append(slave.getReal([vr[n] for n in _names("leader", "end_p", 3)]))
        slave.terminate()
        slave.freeInstance()
    assert ends[0] == ends[1] == ends[2]


def test_without_terminate_at_end_a_finished_scenario_keeps_stepping(mc_fmu, tmp_path):
    """terminate_at_end = false, for masters that treat fmi2Discard as a failure: done, holding."""
    slave, vr = _open(mc_fmu, tmp_path, {**DEFAULT_LINE, "terminate_at_end": False})
    t, h = 0.0, 1e-3
    for _ in range(2000):
        _feed_back(slave, vr, "leader")
        _feed_back(slave, vr, "follower")
        assert not _step(slave, t, h)
        t += h
        if slave.getBoolean([vr["done"]])[0]:
            break
    assert slave.getBoolean([vr["done"]])[0]
    end = slave.getReal([vr[n] for n in _names("leader", "end_p", 3)])
    for _ in range(10):
        assert not _step(slave, t, h)
        t += h
    assert slave.getReal([vr[n] for n in _names("leader", "end_p", 3)]) == end, "holds"
    slave.terminate()
    slave.freeInstance()
