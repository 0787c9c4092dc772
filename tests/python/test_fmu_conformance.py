"""Generic FMI 2.0 Co-Simulation conformance checks, run on every FMU in FMU_DIR and on the
export layer's own test block (built into a temporary directory by `cargo xtask test-fmu`).

What is checked for each FMU: the modelDescription passes fmpy's validation and `fmutool
-check`; two instances in one process stay independent; an illegal call sequence returns
fmi2Error with a message through the logger callback and the process (and a reset instance)
lives on; FMU state get/set and serialise/deserialise round-trip; fmi2Reset returns to the
start values; resource URIs in the file:/, file:/// and file://localhost/ forms with
percent-encoding work; a currentCommunicationPoint mismatch and h <= 0 are errors; unknown log
categories and a wrong GUID are refused. The last section checks layer behaviours that need a
block with known equations (the test block).
"""

import ctypes
import pathlib
import shutil
import subprocess
import threading
import urllib.parse

import pytest

from tolerances import EPS
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE
from fmpy.validation import validate_fmu

from conftest import default_fmu_dir

TEST_BLOCK = "Fmi2TestBlock"
FMI2_OK, FMI2_WARNING, FMI2_DISCARD, FMI2_ERROR = 0, 1, 2, 3
STEPS = 5
# Parameters an FMU requires by design (its start value is refused at initialization), with a
# value that works: the MainController has no default scenario (empty is an fmi2Error naming
# the parameter), so the generic checks run the scenario shipped in its resources/; with these
# checks' arbitrary inputs it stops at once, so it is told not to end the run (terminate_at_end).
REQUIRED_PARAMETERS = {"MainController": {"scenario": "default_line.toml", "terminate_at_end": False}}


def required_parameters(md):
    return REQUIRED_PARAMETERS.get(md.coSimulation.modelIdentifier, {})


def fmu_ids():
    """The test block plus every .fmu found in FMU_DIR at collection time."""
    return [TEST_BLOCK] + sorted(p.stem for p in default_fmu_dir().glob("*.fmu"))


@pytest.fixture(scope="module", params=fmu_ids())
def fmu_path(request) -> pathlib.Path:
    if request.param == TEST_BLOCK:
        return request.getfixturevalue("fmi2_test_block_fmu")
    return default_fmu_dir() / f"{request.param}.fmu"


@pytest.fixture(scope="module")
def unpacked(fmu_path, tmp_path_factory):
    """(unzip directory, model description) of the FMU, shared by the tests of one FMU."""
    directory = extract(str(fmu_path), unzipdir=str(tmp_path_factory.mktemp("fmu")))
    return pathlib.Path(directory), read_model_description(str(fmu_path))


class Instance:
    """One FMU instance whose logger records every message as (status, category, text)."""

    def __init__(
        self, unzipdir, md, name, resource_uri=None, guid=None, logging_on=False, fmu_type=1
    ):
        self.md = md
        self.name = name
        self.messages = []

        def log(_env, _instance, status, category, message):
            self.messages.append((status, category.decode(), message.decode()))

        self.callbacks = fmi2CallbackFunctions()
        self.callbacks.logger = fmi2CallbackLoggerTYPE(log)
        self.fmu = FMU2Slave(
            guid=md.guid,
            unzipDirectory=str(unzipdir),
            modelIdentifier=md.coSimulation.modelIdentifier,
            instanceName=name,
        )
        if resource_uri is None and guid is None and fmu_type == 1:
            self.fmu.instantiate(callbacks=self.callbacks, loggingOn=logging_on)
        else:
            uri = resource_uri or pathlib.Path(unzipdir, "resources").as_uri()
            self.fmu.callbacks = self.callbacks
            self.fmu.component = self.fmu.fmi2Instantiate(
                name.encode(),
                fmu_type,  # 1 = fmi2CoSimulation
                (guid or md.guid).encode(),
                uri.encode(),
                ctypes.byref(self.callbacks),
                0,
                1 if logging_on else 0,
            )

    @property
    def ok(self):
        return self.fmu.component is not None

    def errors(self):
        return [text for status, _, text in self.messages if status >= FMI2_ERROR]

    def set_required(self):
        """Sets the FMU's required parameters (REQUIRED_PARAMETERS)."""
        for name, value in required_parameters(self.md).items():
            vr = next(v.valueReference for v in self.md.modelVariables if v.name == name)
            if isinstance(value, bool):
                self.fmu.setBoolean([vr], [value])
            else:
                self.fmu.setString([vr], [value])

    def start(self, t0=0.0):
        self.fmu.setupExperiment(startTime=t0)
        self.fmu.enterInitializationMode()
        self.set_required()
        self.fmu.exitInitializationMode()

    def free(self):
        if self.fmu.component is not None:
            self.fmu.freeInstance()
            self.fmu.component = None


def variables(md, causality, types=("Real", "Integer", "Boolean", "String")):
    return [v for v in md.modelVariables if v.causality == causality and v.type in types]


def read(inst, vs):
    """Values of the variables `vs`, in order (strings decoded)."""
    out = {}
    for kind, getter in (
        ("Real", inst.fmu.getReal),
        ("Integer", inst.fmu.getInteger),
        ("Boolean", inst.fmu.getBoolean),
        ("String", inst.fmu.getString),
        ("Enumeration", inst.fmu.getInteger),
    ):
        subset = [v for v in vs if v.type == kind]
        if subset:
            for v, x in zip(subset, getter([v.valueReference for v in subset])):
                out[v.name] = x.decode() if isinstance(x, bytes) else x
    return [out[v.name] for v in vs]


def outputs(inst):
    return read(inst, variables(inst.md, "output"))


def step_size(md):
    de = md.defaultExperiment
    return float(de.stepSize) if de is not None and de.stepSize else 1e-3


def run_steps(inst, t0, n, h):
    t = t0
    for _ in range(n):
        inst.fmu.doStep(t, h)
        t += h
    return t


def perturbed_inputs(md):
    """(vrs, values) for every Real input, each moved 1e-3 from its start value."""
    ins = variables(md, "input", ("Real",))
    return [v.valueReference for v in ins], [float(v.start or 0.0) + 1e-3 for v in ins]


def delete_on_exit(*instances):
    for inst in instances:
        inst.free()


# ---------------------------------------------------------------------------------------------
# Static checks of the archive
# ---------------------------------------------------------------------------------------------


def test_fmpy_validation_reports_no_problem(fmu_path):
    assert validate_fmu(str(fmu_path)) == []


def test_fmutool_check_passes(fmu_path, fmutool_exe):
    result = subprocess.run(
        [fmutool_exe, "-input", str(fmu_path), "-check"], capture_output=True, text=True
    )
    report = result.stdout + result.stderr
    assert result.returncode == 0, report
    assert "No semantic error" in report, report


def test_archive_layout(fmu_path, unpacked):
    directory, md = unpacked
    model_id = md.coSimulation.modelIdentifier
    assert fmu_path.stem == model_id
    assert (directory / "binaries" / "linux64" / f"{model_id}.so").is_file()
    assert (directory / "resources").is_dir()
    html = (directory / "documentation" / "index.html").read_text()
    for v in variables(md, "output") + variables(md, "input"):
        assert f"<td>{v.name}</td>" in html
    if model_id != TEST_BLOCK:
        # The packed description is the repo's single source of truth (no stale FMU).
        source = pathlib.Path(__file__).resolve().parents[2] / "modelDescriptions" / f"{model_id}.xml"
        assert (directory / "modelDescription.xml").read_bytes() == source.read_bytes(), (
            f"{fmu_path.name} holds another modelDescription than {source}: rerun cargo xtask fmus"
        )
    caps = md.coSimulation
    assert caps.canHandleVariableCommunicationStepSize and caps.canGetAndSetFMUstate
    assert caps.canSerializeFMUstate and not caps.canBeInstantiatedOnlyOncePerProcess
    assert not caps.needsExecutionTool and not caps.providesDirectionalDerivative


# ---------------------------------------------------------------------------------------------
# Behaviour through the binary
# ---------------------------------------------------------------------------------------------


def test_library_reports_fmi_version_and_platform(unpacked):
    directory, md = unpacked
    library = ctypes.CDLL(str(directory / "binaries" / "linux64" / f"{md.coSimulation.modelIdentifier}.so"))
    library.fmi2GetVersion.restype = ctypes.c_char_p
    library.fmi2GetTypesPlatform.restype = ctypes.c_char_p
    assert library.fmi2GetVersion() == b"2.0"
    assert library.fmi2GetTypesPlatform() == b"default"


def test_simulates_with_its_defaults_in_fmpy(fmu_path, unpacked):
    _, md = unpacked
    h = step_size(md)
    start = float(md.defaultExperiment.startTime or 0.0) if md.defaultExperiment else 0.0
    result = simulate_fmu(
        str(fmu_path),
        start_time=start,
        stop_time=start + 20 * h,
        step_size=h,
        output_interval=h,
        start_values=required_parameters(md),
    )
    assert len(result) == 21
    names = [v.name for v in variables(md, "output", ("Real",))]
    for name in names:
        assert all(abs(x) < float("inf") for x in result[name]), name


def test_instances_in_parallel_threads_stay_independent(unpacked):
    """No global state: two instances stepped concurrently (ctypes releases the GIL) give the
    results each gives alone."""
    directory, md = unpacked
    h = step_size(md)
    vrs, values = perturbed_inputs(md)
    steps = 50

    def run(inst, perturb, results, key):
        try:
            if perturb and vrs:
                inst.fmu.setReal(vrs, values)
            inst.start()
            run_steps(inst, 0.0, steps, h)
            results[key] = outputs(inst)
        except Exception as e:  # reported by the assertion below
            results[key] = e

    alone = {}
    for key, perturb in (("a", False), ("b", True)):
        inst = Instance(directory, md, f"alone-{key}")
        run(inst, perturb, alone, key)
        inst.free()
    a, b = Instance(directory, md, "thread-a"), Instance(directory, md, "thread-b")
    together = {}
    try:
        threads = [
            threading.Thread(target=run, args=(a, False, together, "a")),
            threading.Thread(target=run, args=(b, True, together, "b")),
        ]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        assert together == alone
    finally:
        delete_on_exit(a, b)


def test_two_instances_in_one_process_stay_independent(unpacked):
    directory, md = unpacked
    h = step_size(md)
    vrs, values = perturbed_inputs(md)
    if not vrs:
        pytest.skip("no Real input to perturb")

    def solo(perturb):
        inst = Instance(directory, md, "solo")
        if perturb:
            inst.fmu.setReal(vrs, values)
        inst.start()
        run_steps(inst, 0.0, STEPS, h)
        result = outputs(inst)
        inst.free()
        return result

    expected_a, expected_b = solo(False), solo(True)
    assert expected_a != expected_b, "perturbing the inputs changed no output"

    a = Instance(directory, md, "a")
    b = Instance(directory, md, "b")
    try:
        b.fmu.setReal(vrs, values)
        a.start()
        b.start()
        t = 0.0
        for _ in range(STEPS):  # interleaved steps
            a.fmu.doStep(t, h)
            b.fmu.doStep(t, h)
            t += h
        assert outputs(a) == expected_a
        assert outputs(b) == expected_b
        assert not a.errors() and not b.errors()
    finally:
        delete_on_exit(a, b)


def test_declared_output_dependencies_cover_the_observed_feedthrough(unpacked):
    """An output that changes when an input changes at the same communication point must list
    that input in ModelStructure/Outputs (masters order the blocks by these dependencies)."""
    directory, md = unpacked
    h = step_size(md)
    out_vars = variables(md, "output")
    declared = {}
    for unknown in md.outputs:
        deps = unknown.dependencies
        declared[unknown.variable.name] = None if deps is None else {d.name for d in deps}
    inst = Instance(directory, md, "deps")
    try:
        inst.start()
        run_steps(inst, 0.0, 2, h)
        baseline = outputs(inst)
        for v in variables(md, "input", ("Real", "Boolean")):
            original = read(inst, [v])[0]
            if v.type == "Real":
                inst.fmu.setReal([v.valueReference], [original + 1e-3])
            else:
                inst.fmu.setBoolean([v.valueReference], [not original])
            perturbed = outputs(inst)
            for out, before, after in zip(out_vars, baseline, perturbed):
                deps = declared[out.name]
                if before != after and deps is not None:
                    assert v.name in deps, (
                        f"output {out.name} changed ({before} -> {after}) when input {v.name} "
                        f"changed, but its dependencies are {sorted(deps)}"
                    )
            if v.type == "Real":
                inst.fmu.setReal([v.valueReference], [original])
            else:
                inst.fmu.setBoolean([v.valueReference], [original])
            assert outputs(inst) == baseline, f"outputs did not come back after restoring {v.name}"
    finally:
        inst.free()


def test_outputs_are_readable_in_initialization_mode(unpacked):
    directory, md = unpacked
    inst = Instance(directory, md, "init-mode")
    try:
        inst.fmu.setupExperiment(startTime=0.0)
        inst.fmu.enterInitializationMode()
        inst.set_required()
        during = outputs(inst)
        inst.fmu.exitInitializationMode()
        assert outputs(inst) == during
    finally:
        inst.free()


def test_illegal_call_sequence_is_an_error_and_the_process_lives_on(unpacked):
    directory, md = unpacked
    h = step_size(md)
    inst = Instance(directory, md, "illegal")
    try:
        with pytest.raises(FMICallException) as info:
            inst.fmu.doStep(0.0, h)  # before initialization
        assert info.value.status == FMI2_ERROR
        assert any("fmi2DoStep: illegal call sequence" in m for m in inst.errors()), inst.messages

        # Setting an output is refused with a message naming it.
        out = variables(md, "output", ("Real",))
        inst.fmu.reset()
        inst.start()
        if out:
            inst.messages.clear()
            with pytest.raises(FMICallException):
                inst.fmu.setReal([out[0].valueReference], [1.0])
            assert any(out[0].name in m and "cannot be set" in m for m in inst.errors())

        # The instance recovers through fmi2Reset and simulates normally.
        inst.fmu.reset()
        inst.messages.clear()
        inst.start()
        run_steps(inst, 0.0, 2, h)
        assert not inst.errors()
    finally:
        inst.free()


def test_fmu_state_get_set_and_serialization_round_trip(unpacked):
    directory, md = unpacked
    h = step_size(md)
    vrs, values = perturbed_inputs(md)
    inst = Instance(directory, md, "state")
    other = Instance(directory, md, "other")
    try:
        if vrs:
            inst.fmu.setReal(vrs, values)
        inst.start()
        t = run_steps(inst, 0.0, 3, h)
        state = inst.fmu.getFMUstate()
        saved = outputs(inst)
        t_end = run_steps(inst, t, 3, h)
        later = outputs(inst)

        inst.fmu.setFMUstate(state)
        assert outputs(inst) == saved
        assert run_steps(inst, t, 3, h) == t_end
        assert outputs(inst) == later  # the restored state continues identically

        blob = inst.fmu.serializeFMUstate(state)
        inst.fmu.freeFMUstate(state)
        restored = inst.fmu.deSerializeFMUstate(blob)
        inst.fmu.setFMUstate(restored)
        assert outputs(inst) == saved
        run_steps(inst, t, 3, h)
        assert outputs(inst) == later
        inst.fmu.freeFMUstate(restored)

        # A serialised state moves to another instance of the same FMU.
        moved = other.fmu.deSerializeFMUstate(blob)
        other.fmu.setFMUstate(moved)
        assert outputs(other) == saved
        run_steps(other, t, 3, h)
        assert outputs(other) == later
        other.fmu.freeFMUstate(moved)

        # A corrupted state is refused with a message.
        with pytest.raises(FMICallException):
            other.fmu.deSerializeFMUstate(b"garbage" + blob[7:])
        assert any("fmi2DeSerializeFMUstate" in m for m in other.errors())
    finally:
        delete_on_exit(inst, other)


def test_reset_returns_to_the_start_values(unpacked):
    directory, md = unpacked
    h = step_size(md)
    vrs, values = perturbed_inputs(md)
    knowns = [v for v in md.modelVariables if v.causality in ("parameter", "input")]
    inst = Instance(directory, md, "reset")
    try:
        inst.start()
        initial = outputs(inst)
        inst.fmu.reset()
        if vrs:
            inst.fmu.setReal(vrs, values)
        inst.start()
        run_steps(inst, 0.0, STEPS, h)
        inst.fmu.reset()
        inst.fmu.setupExperiment(startTime=0.0)
        inst.fmu.enterInitializationMode()
        # Reading initializes the FMU: required parameters are set first and not compared.
        inst.set_required()
        knowns = [v for v in knowns if v.name not in required_parameters(md)]
        for v, x in zip(knowns, read(inst, knowns)):
            start = v.start
            if v.type == "Real":
                assert x == float(start), v.name
            elif v.type in ("Integer", "Enumeration"):
                assert x == int(start), v.name
            elif v.type == "Boolean":
                assert bool(x) == (start in (True, "true", "1", 1)), v.name
            else:
                assert x == start, v.name
        inst.fmu.exitInitializationMode()
        assert outputs(inst) == initial
    finally:
        inst.free()


@pytest.mark.parametrize("form", ["file:/", "file:///", "file://localhost/"])
def test_resource_uri_forms_with_percent_encoding(unpacked, tmp_path, form):
    directory, md = unpacked
    copy = tmp_path / "dir with space" / "fmu"
    shutil.copytree(directory, copy)
    uri = form + urllib.parse.quote(str(copy / "resources").lstrip("/"))
    assert "%20" in uri
    inst = Instance(copy, md, "uri", resource_uri=uri)
    try:
        assert inst.ok, inst.messages
        if md.coSimulation.modelIdentifier == TEST_BLOCK:
            # Initialization fails unless the decoded directory holds probe.txt.
            require = next(v for v in md.modelVariables if v.name == "require_resource")
            inst.fmu.setBoolean([require.valueReference], [True])
        inst.start()
        run_steps(inst, 0.0, 1, step_size(md))
        assert not inst.errors(), inst.messages
    finally:
        inst.free()


def test_bad_resource_uri_wrong_guid_and_model_exchange_are_refused(unpacked):
    directory, md = unpacked
    bad = Instance(directory, md, "bad", resource_uri="http://example.org/resources")
    assert not bad.ok and any("resource location" in m for m in bad.errors()), bad.messages
    wrong = Instance(directory, md, "guid", guid="{00000000-0000-0000-0000-000000000000}")
    assert not wrong.ok and any("GUID" in m for m in wrong.errors()), wrong.messages
    me = Instance(directory, md, "me", fmu_type=0)
    assert not me.ok and any("Co-Simulation only" in m for m in me.errors()), me.messages


def test_communication_point_mismatch_and_nonpositive_step_are_errors(unpacked):
    directory, md = unpacked
    h = step_size(md)
    for t, step, expected in [(0.5 * h, h, "currentCommunicationPoint"), (0.0, 0.0, "not > 0")]:
        inst = Instance(directory, md, "time")
        try:
            inst.start()
            with pytest.raises(FMICallException) as info:
                inst.fmu.doStep(t, step)
            assert info.value.status == FMI2_ERROR
            assert any(expected in m for m in inst.errors()), inst.messages
        finally:
            inst.free()


def test_variable_step_sizes_are_accepted(unpacked):
    directory, md = unpacked
    h = step_size(md)
    inst = Instance(directory, md, "variable")
    try:
        inst.start()
        t = 0.0
        for step in (h, 0.5 * h, 2 * h, 0.25 * h):
            inst.fmu.doStep(t, step)
            t += step
        assert inst.fmu.getRealStatus(2) == pytest.approx(t)  # fmi2LastSuccessfulTime
        assert not inst.errors()
    finally:
        inst.free()


def test_debug_logging_categories(unpacked):
    directory, md = unpacked
    inst = Instance(directory, md, "log")
    try:
        inst.fmu.setDebugLogging(True, [c.name for c in md.logCategories])
        with pytest.raises(FMICallException):
            inst.fmu.setDebugLogging(True, ["logNoSuchCategory"])
        assert any("unknown log category 'logNoSuchCategory'" in m for m in inst.errors())
    finally:
        inst.free()


def test_unsupported_functions_return_errors_with_messages(unpacked):
    directory, md = unpacked
    inst = Instance(directory, md, "unsupported")
    try:
        inst.start()
        out = variables(md, "output", ("Real",))
        if not out:
            pytest.skip("no Real output")
        vr = (ctypes.c_uint * 1)(out[0].valueReference)
        order = (ctypes.c_int * 1)(1)
        value = (ctypes.c_double * 1)()
        with pytest.raises(FMICallException):
            inst.fmu.fmi2GetRealOutputDerivatives(inst.fmu.component, vr, 1, order, value)
        with pytest.raises(FMICallException):
            inst.fmu.fmi2GetDirectionalDerivative(inst.fmu.component, vr, 1, vr, 1, value, value)
        assert any("not supported" in m for m in inst.errors())
    finally:
        inst.free()


# ---------------------------------------------------------------------------------------------
# Layer behaviours that need known equations: the test block only
# ---------------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def test_block(fmi2_test_block_fmu, tmp_path_factory):
    directory = extract(str(fmi2_test_block_fmu), unzipdir=str(tmp_path_factory.mktemp("tb")))
    md = read_model_description(str(fmi2_test_block_fmu))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    return pathlib.Path(directory), md, vr


def test_outputs_follow_inputs_at_the_same_communication_point(test_block):
    directory, md, vr = test_block
    inst = Instance(directory, md, "feedthrough")
    try:
        inst.start()
        h = 0.1
        t = 0.0
        for k in range(1, 4):
            inst.fmu.setReal([vr["u[1]"], vr["u[2]"]], [float(k), -2.0 * k])
            # gain 2, offset 0: y = 2 u, visible before the step (direct feedthrough)
            assert inst.fmu.getReal([vr["y[1]"], vr["y[2]"]]) == [2.0 * k, -4.0 * k]
            inst.fmu.doStep(t, h)
            t += h
        # x = ∫u[1] dt with u[1] = 1, 2, 3 held over 0.1 s each
        # three rounded products and sums of order 1: 64 ulps of the value
        assert inst.fmu.getReal([vr["x"]])[0] == pytest.approx(0.6, rel=64 * EPS)
        assert inst.fmu.getInteger([vr["steps"]]) == [3]
        assert inst.fmu.getBoolean([vr["resource_found"]]) == [1]
    finally:
        inst.free()


def test_parameter_rules(test_block):
    directory, md, vr = test_block
    inst = Instance(directory, md, "params")
    try:
        inst.fmu.setReal([vr["gain"]], [3.0])  # fixed: allowed before initialization
        inst.start()
        inst.fmu.setReal([vr["u[1]"]], [1.0])
        assert inst.fmu.getReal([vr["y[1]"]]) == [3.0]
        inst.fmu.setReal([vr["offset"]], [0.5])  # tunable: allowed after initialization
        assert inst.fmu.getReal([vr["y[1]"]]) == [3.5]
        with pytest.raises(FMICallException):
            inst.fmu.setReal([vr["gain"]], [4.0])  # fixed: refused after initialization
        assert any("'gain'" in m and "cannot be set" in m for m in inst.errors()), inst.messages
    finally:
        inst.free()


def test_block_failure_and_panic_become_errors_with_messages(test_block):
    directory, md, vr = test_block
    for parameter, expected in [("fail_at_step", "injected failure"), ("panic_at_step", "panic")]:
        inst = Instance(directory, md, parameter)
        try:
            inst.fmu.setInteger([vr[parameter]], [2])
            inst.start()
            inst.fmu.doStep(0.0, 0.1)
            with pytest.raises(FMICallException) as info:
                inst.fmu.doStep(0.1, 0.1)
            assert info.value.status == FMI2_ERROR
            assert any(expected in m for m in inst.errors()), inst.messages
            # Error state: only reset & co. are legal; reset recovers the instance.
            with pytest.raises(FMICallException):
                inst.fmu.doStep(0.2, 0.1)
            inst.fmu.reset()
            inst.start()
            inst.fmu.doStep(0.0, 0.1)
        finally:
            inst.free()


def test_serialized_state_holds_the_block_internal_state(test_block):
    directory, md, vr = test_block
    inst = Instance(directory, md, "internal")
    try:
        inst.start()
        inst.fmu.setReal([vr["u[1]"]], [1.0])
        run_steps(inst, 0.0, 4, 0.25)
        blob = inst.fmu.serializeFMUstate(inst.fmu.getFMUstate())
        inst.fmu.reset()
        inst.start()
        assert inst.fmu.getReal([vr["x"]]) == [0.0]
        inst.fmu.setFMUstate(inst.fmu.deSerializeFMUstate(blob))
        assert inst.fmu.getReal([vr["x"]]) == [1.0]
        assert inst.fmu.getInteger([vr["steps"]]) == [4]
        assert inst.fmu.getRealStatus(2) == 1.0
    finally:
        inst.free()


def test_debug_messages_only_when_logging_is_on(test_block):
    directory, md, _ = test_block
    quiet = Instance(directory, md, "quiet")
    loud = Instance(directory, md, "loud", logging_on=True)
    try:
        quiet.start()
        loud.start()
        assert quiet.messages == []
        assert any(cat == "logEvents" and "initialized" in text for _, cat, text in loud.messages)
        loud.messages.clear()
        loud.fmu.setDebugLogging(True, ["logStatusError"])
        loud.fmu.reset()
        assert loud.messages == []  # logEvents is off now
    finally:
        delete_on_exit(quiet, loud)
