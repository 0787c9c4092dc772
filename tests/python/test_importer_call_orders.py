"""The FMUs driven the way other FMI 2.0 masters drive them (issue 21, items 2-5), through fmpy's
FMU2Slave and a small master of this module that reads an example's SSD and .ssv files:

- **End of the run.** OMSimulator ends the run on the MainController's fmi2Discard (the scan is
  done), then transfers the connections once more, setting the MainController's inputs, and
  then calls fmi2Terminate and fmi2FreeInstance. Every call must succeed: the sets after the
  termination request are accepted and ignored with one warning (a documented tolerance), the
  outputs stay those of the last successful time.
- **Call order.** Whether a master reads the RobotPlant's outputs before it sets q_init (our
  orchestrator's sorted order: the plant has no feedthrough in step mode), after it (an order
  by the InitialUnknowns, as OMSimulator's), or not at all before the first step, the outputs,
  quaternion signs included, are the same on every row.
- **Time.** A master that sums its time (t += h, OMSimulator: 1.441999999999952 for 1.442) and
  one that computes t0 + n h (ours, libcosim) get the same run of time_scaling_panda: the same
  decisions at the same communication points, the same end.
- **Log messages.** Every FMU escapes a literal '#' as '##' (FMI 2.0 reserves '#' for variable
  references such as #r12#), as it doubles '%'.
"""

import math
import pathlib
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from conftest import REPO_ROOT, require_fmus

fmpy = pytest.importorskip("fmpy")
from fmpy import extract, read_model_description  # noqa: E402
from fmpy.fmi1 import FMICallException  # noqa: E402
from fmpy.fmi2 import FMU2Slave, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE  # noqa: E402

FMI2_OK, FMI2_WARNING, FMI2_DISCARD, FMI2_ERROR = 0, 1, 2, 3
NS = {
    "ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
    "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
}
STEP = 1e-3  # every example's step
MC_EXAMPLES = ("dual_panda_xray", "panda_kinova_xray", "panda_ur10_xray", "single_panda", "time_scaling_panda")


# ---------------------------------------------------------------------------------------------
# One FMU instance with a recording logger


class Unpacked:
    """FMUs extracted once per test module: {model identifier: (directory, model description)}."""

    def __init__(self, fmu_dir, tmp_dir):
        self.fmu_dir = pathlib.Path(fmu_dir)
        self.tmp_dir = pathlib.Path(tmp_dir)
        self.cache = {}

    def __call__(self, identifier):
        if identifier not in self.cache:
            fmu = self.fmu_dir / f"{identifier}.fmu"
            directory = extract(str(fmu), unzipdir=str(self.tmp_dir / identifier))
            self.cache[identifier] = (pathlib.Path(directory), read_model_description(str(fmu)))
        return self.cache[identifier]


@pytest.fixture(scope="module")
def unpacked(tmp_path_factory):
    return Unpacked(require_fmus(), tmp_path_factory.mktemp("call-orders"))


class Instance:
    """One FMU instance; its logger records (status, category, message) as the FMU sent them
    (the message is the printf-style format, unexpanded)."""

    def __init__(self, unpacked, identifier, name):
        directory, md = unpacked(identifier)
        self.md = md
        self.name = name
        self.vars = {v.name: v for v in md.modelVariables}
        self.messages = []

        def log(_env, _instance, status, category, message):
            self.messages.append((status, category.decode(), message.decode()))

        self.callbacks = fmi2CallbackFunctions()
        self.callbacks.logger = fmi2CallbackLoggerTYPE(log)
        self.fmu = FMU2Slave(guid=md.guid, unzipDirectory=str(directory),
                             modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
        self.fmu.instantiate(callbacks=self.callbacks)

    def vr(self, name):
        return self.vars[name].valueReference

    def set(self, values):
        """Sets {name: value}, grouped by type: one fmi2Set* call per type."""
        by_type = {}
        for name, value in values.items():
            v = self.vars[name]
            by_type.setdefault(v.type, ([], []))
            by_type[v.type][0].append(v.valueReference)
            by_type[v.type][1].append(value)
        for ty, (vrs, xs) in by_type.items():
            if ty == "Real":
                self.fmu.setReal(vrs, [float(x) for x in xs])
            elif ty in ("Integer", "Enumeration"):
                self.fmu.setInteger(vrs, [int(x) for x in xs])
            elif ty == "Boolean":
                self.fmu.setBoolean(vrs, [bool(x) for x in xs])
            else:
                self.fmu.setString(vrs, [str(x) for x in xs])

    def get(self, names):
        """{name: value} of the Real, Integer and Boolean variables `names` (one call per type)."""
        out = {}
        for ty, getter in (("Real", self.fmu.getReal), ("Integer", self.fmu.getInteger),
                           ("Boolean", self.fmu.getBoolean)):
            chosen = [n for n in names if self.vars[n].type == ty]
            if chosen:
                out.update(zip(chosen, getter([self.vr(n) for n in chosen])))
        return out

    def outputs(self):
        return [v.name for v in self.md.modelVariables
                if v.causality == "output" and v.type in ("Real", "Integer", "Boolean")]

    def warnings(self):
        return [m for s, _, m in self.messages if s == FMI2_WARNING]

    def errors(self):
        return [m for s, _, m in self.messages if s >= FMI2_ERROR]


# ---------------------------------------------------------------------------------------------
# A small SSP master


def read_ssv(path):
    """{name: value} of an .ssv file, typed (Real float, Integer int, Boolean bool, String)."""
    values = {}
    for p in ET.parse(path).getroot().iter(f"{{{NS['ssv']}}}Parameter"):
        (typed,) = list(p)
        kind = typed.tag.split("}")[1]
        raw = typed.get("value")
        values[p.get("name")] = {"Real": float, "Integer": int, "Enumeration": int,
                                 "Boolean": lambda s: s.strip() in ("true", "1")}.get(kind, str)(raw)
    return values


class System:
    """An example's SSD run by a fixed-step master of the sorted kind, with switches for what
    other masters do differently:

    - `time`: "multiplied" (t0 + n h: ours, libcosim) or "summed" (t += h: OMSimulator);
    - `init_order`, the initialization-mode pass: "step" (in the step-mode sorted order, ours),
      "outputs_first" (every output read before any input is set, then the sorted pass: the
      first pass of a Jacobi master, libcosim's or ours with --algorithm jacobi, which reads the
      plants' poses before q_init is set), "initial_unknowns" (sorted by the InitialUnknowns
      dependencies, as OMSimulator: the plants read after the IKs set q_init), or "no_reads"
      (no get before fmi2ExitInitializationMode);
    - `after_end`: "ours" (the step that ends the run is finished by every component, the
      outputs are read, the requesting component's inputs are left alone) or "omsimulator" (the
      connections are transferred once more, the requesting component's inputs set too).

    Per communication point: in sorted order, each component's connected inputs are set from the
    current outputs and its outputs read; the row is recorded; every component steps."""

    def __init__(self, unpacked, example, time="multiplied", init_order="step", after_end="ours"):
        self.folder = REPO_ROOT / "examples" / example
        self.time_mode, self.init_order, self.after_end = time, init_order, after_end
        root = ET.parse(self.folder / "SystemStructure.ssd").getroot()
        self.components = {}
        self.parameters = {}
        for c in root.iter(f"{{{NS['ssd']}}}Component"):
            name = c.get("name")
            identifier = pathlib.Path(c.get("source")).stem
            self.components[name] = Instance(unpacked, identifier, name)
            params = {}
            for b in c.iter(f"{{{NS['ssd']}}}ParameterBinding"):
                params.update(read_ssv(self.folder / b.get("source")))
            self.parameters[name] = params
        # System-level parameters (system.ssv) reach the components they are connected to.
        system = root.find("ssd:System", NS)
        system_values = {}
        for b in system.findall("ssd:ParameterBindings/ssd:ParameterBinding", NS):
            system_values.update(read_ssv(self.folder / b.get("source")))
        self.connections = []
        for e in root.iter(f"{{{NS['ssd']}}}Connection"):
            src, out, dst, inp = (e.get("startElement"), e.get("startConnector"), e.get("endElement"),
                                  e.get("endConnector"))
            if src is None:
                if out in system_values:
                    self.parameters[dst][inp] = system_values[out]
            else:
                self.connections.append((src, out, dst, inp))
        experiment = root.find("ssd:DefaultExperiment", NS)
        self.stop_time = float(experiment.get("stopTime"))
        self.inputs = {name: [] for name in self.components}  # (input, source component, output)
        for src, out, dst, inp in self.connections:
            self.inputs[dst].append((inp, src, out))
        self.step_order = self._schedule("outputs")
        all_outputs = [("get", name, inst.outputs()) for name, inst in self.components.items()]
        self.init_pass_order = {"step": self.step_order,
                                "outputs_first": all_outputs + self.step_order,
                                "initial_unknowns": self._schedule("initialUnknowns"),
                                "no_reads": None}[init_order]
        self.values = {}  # (component, output) -> value
        self.rows = []  # (time, {(component, output): value})
        self.ended_by = None

    def _schedule(self, structure):
        """The evaluation order of a communication point as our orchestrator builds it
        (orchestrator/src/master/graph.rs): a topological order over ports, an edge from each
        connection's source output to its input and, inside a component, from an input to each
        output that depends on it by `structure` ("outputs": ModelStructure/Outputs, or
        "initialUnknowns"); ready nodes are taken a component at a time, its inputs (one set)
        before its outputs (one get). Returns [("set" | "get", component, [variables])]."""
        depends = {}
        for name, inst in self.components.items():
            inputs = {v.name for v in inst.md.modelVariables if v.causality == "input"}
            for unknown in getattr(inst.md, structure):
                out = unknown.variable.name
                depends[(name, out)] = {d.name for d in (unknown.dependencies or []) if d.name in inputs}
        nodes = [("get", name, out) for name, inst in self.components.items() for out in inst.outputs()]
        nodes += [("set", dst, inp) for src, out, dst, inp in self.connections]
        successors = {n: [] for n in nodes}
        for src, out, dst, inp in self.connections:
            successors[("get", src, out)].append(("set", dst, inp))
            for o in self.components[dst].outputs():
                if inp in depends.get((dst, o), ()):
                    successors[("set", dst, inp)].append(("get", dst, o))
        indegree = {n: 0 for n in nodes}
        for n in nodes:
            for m in successors[n]:
                indegree[m] += 1
        ready = [n for n in nodes if indegree[n] == 0]
        rank = {name: i for i, name in enumerate(self.components)}
        ops, current = [], None
        while ready:
            if current is None or not any(n[1] == current for n in ready):
                current = min((n[1] for n in ready), key=rank.get)
            batch = [n for n in ready if n[1] == current and n[0] == "set"]
            batch = batch or [n for n in ready if n[1] == current]
            ops.append((batch[0][0], current, [n[2] for n in batch]))
            for n in batch:
                ready.remove(n)
                for m in successors[n]:
                    indegree[m] -= 1
                    if indegree[m] == 0:
                        ready.append(m)
        assert all(d == 0 for d in indegree.values()), "algebraic loop"
        return ops

    @staticmethod
    def position(ops, kind, component, variable):
        return next(i for i, (k, c, names) in enumerate(ops) if k == kind and c == component and variable in names)

    def _pass(self, ops, skip_inputs=()):
        sources = {(dst, inp): (src, out) for src, out, dst, inp in self.connections}
        for kind, name, names in ops:
            inst = self.components[name]
            if kind == "set":
                if name not in skip_inputs:
                    inst.set({inp: self.values[sources[(name, inp)]] for inp in names
                              if sources[(name, inp)] in self.values})
            else:
                for out, value in inst.get(names).items():
                    self.values[(name, out)] = value

    def _record(self, t):
        self.rows.append((t, dict(self.values)))

    def run(self):
        for name, inst in self.components.items():
            inst.set(self.parameters[name])
        for inst in self.components.values():
            inst.fmu.setupExperiment(startTime=0.0)
            inst.fmu.enterInitializationMode()
        if self.init_pass_order is not None:
            self._pass(self.init_pass_order)
        for inst in self.components.values():
            inst.fmu.exitInitializationMode()
        t, n = 0.0, 0
        self._pass(self.step_order)
        self._record(t)
        steps = round(self.stop_time / STEP)
        while n < steps and self.ended_by is None:
            for name in self.components:
                try:
                    self.components[name].fmu.doStep(currentCommunicationPoint=t, communicationStepSize=STEP)
                except FMICallException as e:
                    assert e.status == FMI2_DISCARD, f"{name}: {e}"
                    assert self.components[name].fmu.getBooleanStatus(3) == 1, "fmi2Terminated"
                    self.ended_by = name
            n += 1
            t = t + STEP if self.time_mode == "summed" else n * STEP
            if self.ended_by is not None and self.after_end == "ours":
                self._pass(self.step_order, skip_inputs=(self.ended_by,))
            else:
                self._pass(self.step_order)
            self._record(t)
        return self

    def terminate(self):
        """fmi2Terminate and fmi2FreeInstance on every component (fmpy raises on a failure)."""
        for inst in self.components.values():
            inst.fmu.terminate()
        for inst in self.components.values():
            inst.fmu.freeInstance()

    def column(self, key):
        return np.array([row[key] for _, row in self.rows], dtype=float)


# A Real signal whose largest magnitude is below this is rounding noise (the IK's residuals,
# ~1e-15 m and rad at a solved pose): compared absolutely, to NOISE_ABS.
NOISE_PEAK = 1e-9
NOISE_ABS = 1e-10


def assert_same_rows(a, b, what, rel=0.0):
    """Every recorded value of two runs the same: Integer and Boolean equal, Real equal (`rel`
    0) or within `rel` of its signal's range (a vector's components share the largest range
    among them; noise signals, all components below NOISE_PEAK, within NOISE_ABS)."""
    assert len(a.rows) == len(b.rows), f"{what}: {len(a.rows)} rows against {len(b.rows)}"
    keys = sorted(a.rows[-1][1])
    columns = {key: (a.column(key), b.column(key)) for key in keys}
    group = {key: (key[0], key[1].split("[", 1)[0]) for key in keys}
    span, peak = {}, {}
    for key, (x, _) in columns.items():
        finite = x[np.isfinite(x)]
        p = float(np.abs(finite).max()) if finite.size else 0.0
        s = (float(np.ptp(finite)) or p) if finite.size else 0.0
        span[group[key]] = max(span.get(group[key], 0.0), s or 1.0)
        peak[group[key]] = max(peak.get(group[key], 0.0), p)
    worst = (0.0, None)
    for key, (x, y) in columns.items():
        differ = ~((x == y) | (np.isnan(x) & np.isnan(y)))
        real = a.components[key[0]].vars[key[1]].type == "Real"
        if rel == 0.0 or not real:
            k = int(np.argmax(differ)) if np.any(differ) else None
            assert k is None, (f"{what}: {key[0]}.{key[1]} first differs at t = {a.rows[k][0]} s: "
                               f"{x[k]!r} against {y[k]!r}")
            continue
        assert np.array_equal(np.isnan(x), np.isnan(y)), f"{what}: {key[0]}.{key[1]}: NaN rows differ"
        finite = np.isfinite(x)
        d = float(np.max(np.abs(x[finite] - y[finite]), initial=0.0))
        if peak[group[key]] < NOISE_PEAK:
            assert d <= NOISE_ABS, f"{what}: {key[0]}.{key[1]} (noise) differs by {d:.3e}"
            continue
        d /= span[group[key]]
        if d > worst[0]:
            worst = (d, key)
        assert d <= rel, f"{what}: {key[0]}.{key[1]} differs by {d:.3e} of its signal's range"
    print(f"{what}: {len(a.rows)} rows, {len(keys)} outputs; largest difference {worst[0]:.3e} of "
          f"the signal's range ({worst[1]})")


# ---------------------------------------------------------------------------------------------
# Item 2: the end of a run in a master that keeps calling after the fmi2Discard


@pytest.mark.parametrize("example", MC_EXAMPLES)
def test_inputs_set_after_the_terminate_request_are_ignored_and_the_run_ends_cleanly(unpacked, example):
    system = System(unpacked, example, after_end="omsimulator").run()
    assert system.ended_by == "main", "the MainController ends the run"
    main = system.components["main"]
    t_end, last = system.rows[-1]
    assert last[("main", "done")] == 1 and last[("main", "stopped")] == 0, f"{example} finished"
    # The sets of the last transfer were answered fmi2OK (fmpy raises otherwise), ignored, and
    # warned about once; no error anywhere.
    tolerance_warnings = [m for m in main.warnings() if "asked to end the simulation" in m]
    assert len(tolerance_warnings) == 1, main.messages
    assert "ignored" in tolerance_warnings[0] and "deliberate tolerance" in tolerance_warnings[0]
    for inst in system.components.values():
        assert inst.errors() == [], (inst.name, inst.errors())
    # More sets (another transfer) are still accepted, silently; the outputs stay those of the
    # last successful time.
    frozen = main.get(main.outputs())
    for _, src, out in system.inputs["main"]:
        assert (src, out) in system.values
    for _ in range(2):
        main.set({inp: system.values[(src, out)] + (0.5 if main.vars[inp].type == "Real" else 0)
                  for inp, src, out in system.inputs["main"]})
    after = main.get(main.outputs())
    assert np.array_equal([after[n] for n in frozen], list(frozen.values()), equal_nan=True)
    assert len([m for m in main.warnings() if "asked to end the simulation" in m]) == 1
    assert main.fmu.getRealStatus(2) == pytest.approx(t_end, abs=1e-9)  # fmi2LastSuccessfulTime
    system.terminate()
    print(f"{example}: ended at t = {t_end:.3f} s after {len(system.rows) - 1} steps; "
          f"warning: {tolerance_warnings[0]}")


def test_the_end_is_the_same_whether_the_master_sets_the_inputs_again_or_not(unpacked):
    ours = System(unpacked, "single_panda").run()
    theirs = System(unpacked, "single_panda", after_end="omsimulator").run()
    # The last transfer sets the MainController's inputs, which it ignores: its outputs, and
    # every other value, are the same on every row.
    assert_same_rows(ours, theirs, "single_panda, inputs set after the request or not")
    ours.terminate()
    theirs.terminate()


# ---------------------------------------------------------------------------------------------
# Item 4: outputs independent of the importer's call order


def plant_run(unpacked, q_init, order, steps=20):
    """A RobotPlant with q_init_from_input, q_init `q_init` and no torque (it falls under
    gravity), read in one of the orders masters use: "before" (outputs read in initialization
    mode before q_init is set, then after), "after" (q_init set first, outputs read after),
    "exit" (first read after fmi2ExitInitializationMode). Returns the outputs at each
    communication point."""
    inst = Instance(unpacked, "RobotPlant", f"plant-{order}")
    outputs = inst.outputs()
    q_init_names = [f"q_init[{i}]" for i in range(1, 8)]
    inst.set({"q_init_from_input": True, "tool_rpy_flange[2]": -math.pi / 2})
    inst.fmu.setupExperiment(startTime=0.0)
    inst.fmu.enterInitializationMode()
    if order == "before":
        inst.get(outputs)
    inst.set(dict(zip(q_init_names, q_init)))
    if order in ("before", "after"):
        inst.get(outputs)
    inst.fmu.exitInitializationMode()
    rows = [inst.get(outputs)]
    t = 0.0
    for n in range(1, steps + 1):
        inst.set(dict(zip(q_init_names, q_init)))  # a master keeps setting the connection
        inst.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=STEP)
        t = n * STEP
        rows.append(inst.get(outputs))
    inst.fmu.terminate()
    inst.fmu.freeInstance()
    return rows


# The Panda ready pose (q0's default), and start configurations whose flange orientation is more
# than a half turn (in quaternion space) from it: the continuation of the ready pose's sign and
# the canonical w >= 0 disagree there, which is what made the sign depend on the call order.
READY = [0.0, -math.pi / 4, 0.0, -3 * math.pi / 4, 0.0, math.pi / 2, math.pi / 4]
Q_INITS = {
    "ready": READY,
    "base_turned": [2.8, -math.pi / 4, 0.0, -3 * math.pi / 4, 0.0, math.pi / 2, math.pi / 4],
    "flange_turned": [0.0, -math.pi / 4, 0.0, -3 * math.pi / 4, 0.0, math.pi / 2, -2.8],
    "arbitrary": [1.2, 0.3, -0.4, -1.9, 0.2, 2.2, -1.0],
}


@pytest.mark.parametrize("case", sorted(Q_INITS))
def test_plant_outputs_do_not_depend_on_when_they_are_read(unpacked, case):
    q_init = Q_INITS[case]
    runs = {order: plant_run(unpacked, q_init, order) for order in ("before", "after", "exit")}
    for order in ("after", "exit"):
        for k, (a, b) in enumerate(zip(runs["before"], runs[order])):
            diff = {n: (a[n], b[n]) for n in a if a[n] != b[n]}
            assert not diff, f"{case}: read {order} against before, row {k}: {diff}"
    first = runs["exit"][0]
    for frame in ("flange_quat", "flange_quat_world", "tool_quat", "tool_quat_world"):
        assert first[f"{frame}[1]"] >= 0, f"{case}: {frame} canonical (w >= 0) at the start"
        quats = np.array([[row[f"{frame}[{i}]"] for i in range(1, 5)] for row in runs["exit"]])
        assert np.all(np.sum(quats[1:] * quats[:-1], axis=1) > 0.5), f"{case}: {frame} continuous"


@pytest.mark.parametrize("init_order", ["outputs_first", "initial_unknowns", "no_reads"])
def test_a_scan_does_not_depend_on_the_initialization_read_order(unpacked, init_order):
    """dual_panda_xray's first 0.1 s with the plants' outputs read in initialization mode before
    the IKs set their q_init (a Jacobi master's first pass), after it (by the InitialUnknowns,
    as OMSimulator), or never before the first step, against our sorted order: every output of
    every component, quaternion signs included, the same on every row."""
    ours = System(unpacked, "dual_panda_xray")
    theirs = System(unpacked, "dual_panda_xray", init_order=init_order)
    read, q_init = ("get", "leader_plant", "flange_quat[1]"), ("set", "leader_plant", "q_init[1]")
    if init_order != "no_reads":
        order = theirs.init_pass_order
        before = System.position(order, *read) < System.position(order, *q_init)
        assert before == (init_order == "outputs_first"), "the pose read before / after q_init"
    for s in (ours, theirs):
        s.stop_time = 0.1
        s.run()
    assert_same_rows(ours, theirs, f"dual_panda_xray, initialization reads {init_order} against ours")
    for name in ("leader_plant", "follower_plant"):
        for frame in ("flange_quat", "tool_quat_world"):
            assert ours.rows[0][1][(name, f"{frame}[1]")] >= 0, f"{name}.{frame}: w >= 0 at the start"
    ours.terminate()
    theirs.terminate()


def test_stateless_and_state_blocks_give_the_same_outputs_read_early_or_late(unpacked):
    """TrajectoryGenerator (stateless), InverseKinematics (its initial solve) and JointController:
    outputs read in initialization mode before the inputs are set, or only after, are the same
    after the inputs are set and over the following steps."""
    cases = {
        "TrajectoryGenerator": {"seg_t0": 0.0, "seg_duration": 0.5, "start_p[1]": 0.4, "start_p[3]": 0.5,
                                "start_quat[1]": 0.0, "start_quat[2]": 1.0, "end_p[1]": 0.5, "end_p[3]": 0.4,
                                "end_quat[1]": 0.0, "end_quat[2]": -1.0},
        "InverseKinematics": {"ref_p[1]": 0.45, "ref_p[3]": 0.45, "ref_quat[1]": 0.0, "ref_quat[2]": 1.0,
                              "ref_v[1]": 0.1},
        "JointController": {f"q_des[{i}]": v for i, v in enumerate(READY, 1)},
    }
    for identifier, inputs in cases.items():
        runs = []
        for early in (True, False):
            inst = Instance(unpacked, identifier, f"{identifier}-{early}")
            outputs = inst.outputs()
            inst.fmu.setupExperiment(startTime=0.0)
            inst.fmu.enterInitializationMode()
            if early:
                inst.get(outputs)
            inst.set(inputs)
            inst.fmu.exitInitializationMode()
            rows = [inst.get(outputs)]
            for n in range(5):
                inst.fmu.doStep(currentCommunicationPoint=n * STEP, communicationStepSize=STEP)
                rows.append(inst.get(outputs))
            inst.fmu.terminate()
            inst.fmu.freeInstance()
            runs.append(rows)
        assert runs[0] == runs[1], identifier


# ---------------------------------------------------------------------------------------------
# Item 5: time summed or multiplied


def test_time_scaling_is_the_same_with_summed_and_multiplied_time(unpacked):
    multiplied = System(unpacked, "time_scaling_panda", time="multiplied").run()
    summed = System(unpacked, "time_scaling_panda", time="summed").run()
    t_mult, t_sum = multiplied.rows[-1][0], summed.rows[-1][0]
    print(f"end: t = {t_mult!r} (n h) against {t_sum!r} (summed)")
    assert multiplied.ended_by == summed.ended_by == "main"
    assert len(multiplied.rows) == len(summed.rows), "the run ends at the same communication point"
    assert t_mult != t_sum and abs(t_mult - t_sum) < 1e-12, "the two masters' times differ by rounding"
    targets = multiplied.column(("main", "leader_speed_target"))
    assert targets.max() > 1.5 * targets[0], "time scaling raised the speed target"
    # The time scaling's decisions at the same communication points, to the same speeds: the
    # speed target and the segment progress agree (before the window's tolerance they parted at
    # 0.343 s, the progress by 0.99 of its range); every signal within rounding noise of its
    # range (the TrajectoryGenerator samples its polynomial at times that differ by ~1e-13 s,
    # measured 3.4e-11), Integer and Boolean signals equal (the plant's integrator counts too).
    for key in (("main", "leader_speed_target"), ("leader_tg", "seg_progress")):
        x, y = multiplied.column(key), summed.column(key)
        assert np.max(np.abs(x - y)) <= 1e-9 * np.ptp(x), key
    assert_same_rows(multiplied, summed, "time_scaling_panda, t0 + n h against t += h", rel=1e-9)
    multiplied.terminate()
    summed.terminate()


# ---------------------------------------------------------------------------------------------
# Item 3: '#' in log messages


def well_formed(message):
    """No single '#': every literal one doubled (the FMUs write no variable references)."""
    return "#" not in message.replace("##", "")


# A String parameter of each FMU whose bad value the initialization error names.
BAD_STRINGS = {
    "MainController": ("scenario", "no#such%scenario.toml"),
    "RobotPlant": ("robot", "pan#da"),
    "InverseKinematics": ("robot", "pan#da"),
    "JointController": ("robot", "pan#da"),
    "Safety": ("leader_robot", "pan#da"),
}


@pytest.mark.parametrize("identifier", sorted(BAD_STRINGS))
def test_a_hash_in_a_log_message_is_escaped(unpacked, identifier):
    name, value = BAD_STRINGS[identifier]
    inst = Instance(unpacked, identifier, f"hash-{identifier}")
    assert name in inst.vars, f"{identifier} has a String parameter {name}"
    inst.set({name: value})
    inst.fmu.setupExperiment(startTime=0.0)
    inst.fmu.enterInitializationMode()
    with pytest.raises(FMICallException):
        inst.fmu.exitInitializationMode()
    escaped = value.replace("%", "%%").replace("#", "##")
    assert any(escaped in m for m in inst.errors()), inst.messages
    for _, _, message in inst.messages:
        assert well_formed(message), message
    inst.fmu.freeInstance()


def test_the_export_layer_escapes_hash_for_every_block(fmi2_test_block_fmu, tmp_path):
    """The test block's resource error names the file; its '#' and '%' come escaped."""
    directory = extract(str(fmi2_test_block_fmu), unzipdir=str(tmp_path / "tb"))
    md = read_model_description(str(fmi2_test_block_fmu))
    unpack = Unpacked(tmp_path, tmp_path)
    unpack.cache["Fmi2TestBlock"] = (pathlib.Path(directory), md)
    inst = Instance(unpack, "Fmi2TestBlock", "hash")
    inst.set({"resource_file": "probe#1 100%.txt", "require_resource": True})
    inst.fmu.setupExperiment(startTime=0.0)
    inst.fmu.enterInitializationMode()
    with pytest.raises(FMICallException):
        inst.fmu.exitInitializationMode()
    assert any("probe##1 100%%.txt" in m for m in inst.errors()), inst.messages
    assert all(well_formed(m) for _, _, m in inst.messages), inst.messages
    inst.fmu.freeInstance()


def test_main_controller_messages_of_a_whole_scan_are_well_formed(unpacked):
    """Every message the FMUs of a scan send (with debug logging, every category) is well
    formed, the MainController's scenario help included."""
    system = System(unpacked, "single_panda")
    for inst in system.components.values():
        inst.fmu.setDebugLogging(True, [])
    system.run()
    main = system.components["main"]
    assert len(main.messages) > 3
    for inst in system.components.values():
        for _, _, message in inst.messages:
            assert well_formed(message), (inst.name, message)
    system.terminate()
    # The scenario help (the text of every scenario error) has no '#' to escape.
    inst = Instance(unpacked, "MainController", "flat-scenario")
    # (an empty scenario is the shipped default line since issue 21 item 1; TOML text that lost
    # its line breaks is refused with the same help)
    inst.set({"scenario": "[[phase]] shape = 'line'"})
    inst.fmu.setupExperiment(startTime=0.0)
    inst.fmu.enterInitializationMode()
    with pytest.raises(FMICallException):
        inst.fmu.exitInitializationMode()
    (error,) = [m for m in inst.errors() if "without line breaks" in m]
    assert "#" not in error and "character references of code 10" in error, error
    inst.fmu.freeInstance()


def test_a_refused_string_set_sets_none_of_its_values_and_states_stay_restorable(unpacked):
    """fmi2SetString of several values with one refused (not UTF-8): none of the call's values
    is set (issue 25.11), so the state serialized before it restores."""
    import ctypes

    from fmpy.fmi2 import fmi2String, fmi2ValueReference

    inst = Instance(unpacked, "InverseKinematics", "atomic-strings")
    robot, urdf = inst.vr("robot"), inst.vr("urdf_path")
    inst.fmu.setupExperiment(startTime=0.0)
    inst.fmu.enterInitializationMode()  # where parameters can be read back
    state = inst.fmu.getFMUstate()
    vrs = (fmi2ValueReference * 2)(robot, urdf)
    values = (fmi2String * 2)(b"kinova_gen3", b"\xff\xfe")
    with pytest.raises(FMICallException):
        inst.fmu.fmi2SetString(inst.fmu.component, vrs, 2, values)
    assert any("no value of this call was set" in m for m in inst.errors()), inst.messages
    assert inst.fmu.getString([robot])[0].decode() == "panda", "the first value was not written"
    inst.fmu.setFMUstate(state)
    inst.fmu.freeFMUstate(state)
    assert inst.fmu.getString([robot])[0].decode() == "panda"
    inst.fmu.freeInstance()
