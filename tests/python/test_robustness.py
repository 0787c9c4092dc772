"""Robustness of the five FMUs against hostile importers (issue 9).

- Every truncation and every single-byte mutation (XOR 0xFF) of each FMU's serialized state is
  refused with fmi2Error and a log line, or restored into a state that steps without a crash.
- A seeded FMI call-sequence fuzzer: random calls (with wrong ones mixed in) on each FMU; every
  call that is illegal in the instance's state returns fmi2Error with a log line naming the
  function, every fmi2Error is logged, and nothing crashes.
- Defects found by hand: MainController's corrupted state count, InverseKinematics' state saved
  before initialization, NaN/inf parameters, RobotPlant's huge communication step.

Each case runs in its own Python subprocess (this file run as a script), so a crash is counted,
not fatal to the suite. CI budget: ROBUSTNESS_SEQUENCES=12 sequences of 30 calls per FMU. Longer
run: `ROBUSTNESS_SEQUENCES=500 ROBUSTNESS_SEED=7 python -m pytest -q tests/python/test_robustness.py`.
"""

import json
import os
import pathlib
import random
import subprocess
import sys

import pytest

HERE = pathlib.Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from conftest import default_fmu_dir, require_fmus, seed  # noqa: E402

FMUS = ["MainController", "TrajectoryGenerator", "InverseKinematics", "JointController", "RobotPlant", "Safety"]
SEQUENCES = int(os.environ.get("ROBUSTNESS_SEQUENCES", "12"))
FMI2_ERROR = 3


def run_case(kind, fmu, **args):
    """Runs one case in a subprocess; returns (exit code, parsed result or None, stderr)."""
    payload = json.dumps({"kind": kind, "fmu": str(default_fmu_dir() / f"{fmu}.fmu"), **args})
    proc = subprocess.run(
        [sys.executable, __file__, payload], capture_output=True, text=True, timeout=600
    )
    result = None
    for line in proc.stdout.splitlines():
        if line.startswith("RESULT "):
            result = json.loads(line[len("RESULT "):])
    return proc.returncode, result, proc.stderr


def require(fmu):
    require_fmus(fmu)


@pytest.mark.parametrize("fmu", FMUS)
def test_every_truncation_and_byte_mutation_of_a_serialized_state(fmu):
    require(fmu)
    code, result, err = run_case("state", fmu)
    assert code == 0 and result is not None, f"{fmu}: crashed (exit {code}): {err[-2000:]}"
    assert result["problems"] == [], result["problems"][:10]
    # Every case was tried, most refused.
    assert result["cases"] == 2 * result["size"], result
    assert result["refused"] > result["size"], result


@pytest.mark.parametrize("fmu", FMUS)
def test_random_call_sequences(fmu):
    require(fmu)
    base = seed("ROBUSTNESS_SEED", 9)
    crashes, problems, calls = [], [], 0
    for k in range(SEQUENCES):
        case_seed = base * 100_003 + k
        code, result, err = run_case("sequence", fmu, seed=case_seed, length=30)
        if code != 0 or result is None:
            crashes.append((case_seed, code, err[-1000:]))
            continue
        calls += result["calls"]
        problems.extend((case_seed, p) for p in result["problems"])
    assert not crashes, crashes[:3]
    assert not problems, problems[:10]
    assert calls >= 20 * SEQUENCES


def test_main_controller_refuses_a_corrupted_state_count():
    require("MainController")
    code, result, err = run_case("mc_count", "MainController")
    assert code == 0 and result is not None, f"crashed (exit {code}): {err[-2000:]}"
    assert result["status"] == "error", result
    assert any("MainController state numbers" in m or "bytes left" in m for m in result["log"]), result


def test_inverse_kinematics_restores_its_own_state_before_initialization():
    require("InverseKinematics")
    code, result, err = run_case("ik_early", "InverseKinematics")
    assert code == 0 and result is not None, err[-2000:]
    assert result["problems"] == [], result


@pytest.mark.parametrize(
    "fmu,variable",
    [
        ("MainController", "leader_base_p_world[1]"),
        ("MainController", "follower_base_rpy_world[3]"),
        ("MainController", "ee_relation_p[2]"),
        ("MainController", "ee_relation_rpy[1]"),
        ("InverseKinematics", "q_seed[2]"),
        ("InverseKinematics", "tool_p_flange[1]"),
    ],
)
@pytest.mark.parametrize("value", ["nan", "inf"])
def test_non_finite_parameters_are_refused_by_name(fmu, variable, value):
    require(fmu)
    code, result, err = run_case("param", fmu, variable=variable, value=value)
    assert code == 0 and result is not None, err[-2000:]
    assert result["status"] == "error", result
    base = variable.split("[")[0]
    assert any(base in m and "finite" in m for m in result["log"]), result


def test_main_controller_refuses_a_path_needing_too_many_waypoints():
    require("MainController")
    code, result, err = run_case("param", "MainController", variable="waypoint_spacing", value="1e-9")
    assert code == 0 and result is not None, err[-2000:]
    assert result["status"] == "error", result
    assert any("MAX_PATH_SAMPLES" in m for m in result["log"]), result


def test_robot_plant_refuses_a_step_needing_too_many_substeps():
    require("RobotPlant")
    code, result, err = run_case("huge_step", "RobotPlant", step=1e7)
    assert code == 0 and result is not None, err[-2000:]
    assert result["status"] == "error", result
    assert any("MAX_SUBSTEPS_PER_STEP" in m for m in result["log"]), result


# ------------------------------------------------------------------------------------------
# The worker (runs in the subprocess)
# ------------------------------------------------------------------------------------------


def _open(path):
    from fmpy import extract, read_model_description

    from test_fmu_conformance import Instance

    md = read_model_description(path)
    directory = extract(path)
    return directory, md, Instance


def _call(inst, f, *args):
    """(status, new log lines) of one fmpy call: 'ok' or 'error'."""
    from fmpy.fmi1 import FMICallException

    before = len(inst.messages)
    try:
        value = f(*args)
        status = "ok"
    except FMICallException as e:
        value = None
        status = "error" if e.status >= FMI2_ERROR else "warning"
    return status, [m for _, _, m in inst.messages[before:]], value


def _state_case(path):
    directory, md, Instance = _open(path)
    inst = Instance(directory, md, "state-fuzz")
    inst.start()
    h = 1e-3
    t = 0.0
    for _ in range(3):
        inst.fmu.doStep(t, h)
        t += h
    blob = inst.fmu.serializeFMUstate(inst.fmu.getFMUstate())
    problems, refused, cases = [], 0, 0
    variants = [("truncated", n, blob[:n]) for n in range(len(blob))]
    variants += [
        ("byte", i, blob[:i] + bytes([blob[i] ^ 0xFF]) + blob[i + 1:]) for i in range(len(blob))
    ]
    for what, i, b in variants:
        cases += 1
        status, log, state = _call(inst, inst.fmu.deSerializeFMUstate, b)
        if status == "error":
            refused += 1
            if not any("fmi2DeSerializeFMUstate" in m for m in log):
                problems.append(f"{what} {i}: refused without a log line naming the function")
            inst.fmu.reset()
            inst.start()
            continue
        # Restored: it must be usable (an error is fine, a crash is not).
        status, log, _ = _call(inst, inst.fmu.setFMUstate, state)
        inst.fmu.freeFMUstate(state)
        for f in (lambda: inst.fmu.getReal([v.valueReference for v in md.modelVariables if v.type == "Real"]),):
            _call(inst, f)
        _call(inst, inst.fmu.doStep, t, h)
        inst.fmu.reset()
        inst.start()
    return {"size": len(blob), "cases": cases, "refused": refused, "problems": problems}


ILLEGAL = {
    # state -> calls certainly illegal there (FMI 2.0 CS state machine)
    "instantiated": {"doStep", "exitInit", "terminate"},
    "init": {"setup", "enterInit", "doStep", "terminate"},
    "step": {"setup", "enterInit", "exitInit"},
    "terminated": {"setup", "enterInit", "exitInit", "doStep", "terminate"},
}
FUNCTION = {
    "setup": "fmi2SetupExperiment",
    "enterInit": "fmi2EnterInitializationMode",
    "exitInit": "fmi2ExitInitializationMode",
    "doStep": "fmi2DoStep",
    "terminate": "fmi2Terminate",
    "setOutput": "fmi2SetReal",
    "badStep": "fmi2DoStep",
}


def _sequence_case(path, seed, length):
    directory, md, Instance = _open(path)
    rng = random.Random(seed)
    inst = Instance(directory, md, "call-fuzz")
    outputs = [v for v in md.modelVariables if v.causality == "output" and v.type == "Real"]
    reals = [v for v in md.modelVariables if v.type == "Real"]
    inputs = [v for v in md.modelVariables if v.causality == "input" and v.type == "Real"]
    state, t, h = "instantiated", 0.0, 1e-3
    problems, calls = [], 0
    names = ["setup", "enterInit", "exitInit", "doStep", "doStep", "doStep", "terminate", "reset",
             "getReal", "setInput", "setOutput", "badStep", "getState", "serialize"]
    for _ in range(length):
        name = rng.choice(names)
        calls += 1
        fmu = inst.fmu
        if name == "setup":
            r = _call(inst, fmu.setupExperiment, None, 0.0)
        elif name == "enterInit":
            r = _call(inst, fmu.enterInitializationMode)
            if r[0] == "ok":
                inst.set_required()  # so that the MainController can leave initialization
        elif name == "exitInit":
            r = _call(inst, fmu.exitInitializationMode)
        elif name == "doStep":
            r = _call(inst, fmu.doStep, t, h)
        elif name == "badStep":
            # wrong communication point or non-positive step: always illegal
            r = _call(inst, fmu.doStep, t + rng.choice([1.0, -1.0]), rng.choice([h, 0.0, -h]))
        elif name == "terminate":
            r = _call(inst, fmu.terminate)
        elif name == "reset":
            r = _call(inst, fmu.reset)
        elif name == "getReal":
            r = _call(inst, fmu.getReal, [v.valueReference for v in rng.sample(reals, min(3, len(reals)))])
        elif name == "setInput" and inputs:
            v = rng.choice(inputs)
            r = _call(inst, fmu.setReal, [v.valueReference], [rng.choice([0.0, 1e-3, float("nan"), 1e300])])
        elif name == "setOutput" and outputs:
            r = _call(inst, fmu.setReal, [rng.choice(outputs).valueReference], [1.0])
        elif name == "getState":
            r = _call(inst, fmu.getFMUstate)
            if r[0] == "ok":
                s = r[2]
                r2 = _call(inst, fmu.setFMUstate, s)
                fmu.freeFMUstate(s)
                if r2[0] == "error" and state != "error":
                    problems.append(f"{name}: own state refused in {state}: {r2[1]}")
        elif name == "serialize":
            r = _call(inst, fmu.getFMUstate)
            if r[0] == "ok":
                s = r[2]
                blob = fmu.serializeFMUstate(s)
                fmu.freeFMUstate(s)
                r2 = _call(inst, fmu.deSerializeFMUstate, blob)
                if r2[0] == "ok":
                    _call(inst, fmu.setFMUstate, r2[2])
                    fmu.freeFMUstate(r2[2])
                elif state != "error":
                    problems.append(f"{name}: own serialized state refused in {state}: {r2[1]}")
        else:
            continue
        status, log, _ = r
        illegal = name in ("setOutput", "badStep") or (
            state in ILLEGAL and name in ILLEGAL[state]
        )
        if illegal and state != "error":
            if status != "error":
                problems.append(f"{name} in state {state} returned {status}, expected fmi2Error")
            elif not any(FUNCTION[name] in m for m in log):
                problems.append(f"{name} in state {state}: fmi2Error without a log line naming {FUNCTION[name]}")
        if status == "error" and not log:
            problems.append(f"{name} in state {state}: fmi2Error without any log line")
        # The state machine as the standard has it.
        if name == "reset" and status == "ok":
            state, t = "instantiated", 0.0
        elif status == "error":
            state = "error"  # until fmi2Reset
        elif name == "enterInit" and state == "instantiated":
            state = "init"
        elif name == "exitInit" and state == "init":
            state = "step"
        elif name == "doStep" and state == "step":
            t += h
        elif name == "terminate" and state == "step":
            state = "terminated"
    inst.free()
    return {"calls": calls, "problems": problems}


def _mc_count_case(path):
    import struct

    directory, md, Instance = _open(path)
    inst = Instance(directory, md, "mc-count")
    inst.start()
    inst.fmu.doStep(0.0, 1e-3)
    blob = bytearray(inst.fmu.serializeFMUstate(inst.fmu.getFMUstate()))
    # The block state is the last length-prefixed field; its first u32 is the number count.
    block_len = None
    for start in range(len(blob) - 8, 0, -1):
        (n,) = struct.unpack_from("<I", blob, start)
        if n == len(blob) - start - 4:
            block_len = start
            break
    assert block_len is not None
    struct.pack_into("<I", blob, block_len + 4, 0xFFFF_FFFE)
    status, log, _ = _call(inst, inst.fmu.deSerializeFMUstate, bytes(blob))
    return {"status": status, "log": log}


def _ik_early_case(path):
    directory, md, Instance = _open(path)
    problems = []
    for stage in ("instantiated", "init"):
        inst = Instance(directory, md, "ik-early")
        if stage == "init":
            inst.fmu.setupExperiment(startTime=0.0)
            inst.fmu.enterInitializationMode()
        blob = inst.fmu.serializeFMUstate(inst.fmu.getFMUstate())
        status, log, state = _call(inst, inst.fmu.deSerializeFMUstate, blob)
        if status != "ok":
            problems.append(f"{stage}: {log}")
        else:
            inst.fmu.setFMUstate(state)
            inst.fmu.freeFMUstate(state)
            if stage == "instantiated":
                inst.fmu.setupExperiment(startTime=0.0)
                inst.fmu.enterInitializationMode()
            inst.fmu.exitInitializationMode()
            inst.fmu.doStep(0.0, 1e-3)
        inst.free()
    return {"problems": problems}


def _param_case(path, variable, value):
    directory, md, Instance = _open(path)
    inst = Instance(directory, md, "param")
    vr = next(v.valueReference for v in md.modelVariables if v.name == variable)
    inst.fmu.setupExperiment(startTime=0.0)
    inst.fmu.enterInitializationMode()
    inst.set_required()  # the MainController's scenario (its packed default line)
    inst.fmu.setReal([vr], [float(value)])
    status, log, _ = _call(inst, inst.fmu.exitInitializationMode)
    return {"status": status, "log": log}


def _huge_step_case(path, step):
    directory, md, Instance = _open(path)
    inst = Instance(directory, md, "huge-step")
    inst.start()
    status, log, _ = _call(inst, inst.fmu.doStep, 0.0, step)
    return {"status": status, "log": log}


if __name__ == "__main__":
    args = json.loads(sys.argv[1])
    kind = args.pop("kind")
    fmu = args.pop("fmu")
    worker = {
        "state": _state_case,
        "sequence": _sequence_case,
        "mc_count": _mc_count_case,
        "ik_early": _ik_early_case,
        "param": _param_case,
        "huge_step": _huge_step_case,
    }[kind]
    print("RESULT " + json.dumps(worker(fmu, **args)), flush=True)
