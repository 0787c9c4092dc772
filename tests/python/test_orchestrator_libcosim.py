"""Cross-tool proof for the orchestrator.

- `orchestrator run --algorithm jacobi` reproduces libcosim's fixed-step algorithm (libcosimpy
  0.0.6, `CosimExecution.from_ssp_file`) to 1e-9 on every recorded signal, for small C-built FMUs
  (always, when gcc exists). The examples, packed as .ssp, are cross-run in test_ssp_portable.py.
- fmpy.ssp.simulation.simulate_ssp runs the same systems. Its documented differences are accounted
  for: a row labelled t_k holds the values after the step from t_k (our row k+1), it ignores SSD
  parameter bindings (we pass them as its parameter_set) and it starts every connector at 0.0
  (we give the connectors the values our initialization computed).
- The sorted (default) algorithm gives the feedthrough chain this step's values, the example tracks
  its reference within 1 mm with torques within the limits, and its plots are written.
- Every example SSD, and the SSDs written here, validate against the SSP 1.0 XSD shipped in fmpy.
"""

import shutil
import subprocess
import types
import zipfile
from pathlib import Path

import numpy as np
import pytest

from conftest import require_fmus
from tolerances import EXACT_PATH, assert_close

fmpy = pytest.importorskip("fmpy")
xmlschema = pytest.importorskip("xmlschema")
lxml_etree = pytest.importorskip("lxml.etree")

REPO = Path(__file__).resolve().parents[2]
EXAMPLE = REPO / "examples" / "single_panda_move"
EXAMPLE_FMUS = ["TrajectoryGenerator", "InverseKinematics", "JointController", "RobotPlant"]
BLOCK_C = REPO / "orchestrator" / "tests" / "fixtures" / "block.c"
SSP_XSD = Path(fmpy.__file__).parent / "ssp" / "schema" / "SystemStructureDescription.xsd"
NS = {
    "ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
    "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
}


# ---------------------------------------------------------------------------------------------
# helpers


def run_orchestrator(binary, folder, out, *args):
    proc = subprocess.run(
        [str(binary), "run", str(folder), "--out", str(out), "--quiet", *args],
        capture_output=True,
        text=True,
    )
    assert proc.returncode == 0, proc.stderr
    return proc.stdout, np.genfromtxt(out / "results.csv", delimiter=",", names=True, deletechars="")


def block_model_description(model):
    y_deps = "1" if model == "Gain" else ""
    p = {"Gain": "k", "Integrator": "x0", "Clock": "k"}[model]
    return f"""<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="{model}" guid="{{{model}}}" variableNamingConvention="structured">
  <CoSimulation modelIdentifier="{model}" canHandleVariableCommunicationStepSize="true"/>
  <ModelVariables>
    <ScalarVariable name="u" valueReference="0" causality="input"><Real start="0"/></ScalarVariable>
    <ScalarVariable name="y" valueReference="1" causality="output"><Real/></ScalarVariable>
    <ScalarVariable name="{p}" valueReference="2" causality="parameter" variability="fixed"><Real start="1"/></ScalarVariable>
    <ScalarVariable name="steps" valueReference="3" causality="output" variability="discrete"><Integer/></ScalarVariable>
    <ScalarVariable name="positive" valueReference="4" causality="output" variability="discrete"><Boolean/></ScalarVariable>
    <ScalarVariable name="fail_time" valueReference="5" causality="parameter" variability="fixed"><Real start="0"/></ScalarVariable>
    <ScalarVariable name="label" valueReference="6" causality="parameter" variability="fixed"><String start=""/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="2" dependencies="{y_deps}"/>
      <Unknown index="4" dependencies=""/>
      <Unknown index="5" dependencies="{y_deps}"/>
    </Outputs>
    <InitialUnknowns><Unknown index="2"/><Unknown index="4"/><Unknown index="5"/></InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
"""


@pytest.fixture(scope="module")
def block_fmus(tmp_path_factory):
    """Clock, Gain and Integrator FMUs compiled from the orchestrator's C test block."""
    if shutil.which("gcc") is None:
        pytest.skip("gcc not found: cannot build the C test FMUs")
    d = tmp_path_factory.mktemp("blocks")
    for model in ["Clock", "Gain", "Integrator"]:
        so = d / f"{model}.so"
        subprocess.check_call(["gcc", "-shared", "-fPIC", "-O1", f"-DMODEL_{model.upper()}", "-o", str(so), str(BLOCK_C)])
        with zipfile.ZipFile(d / f"{model}.fmu", "w") as z:
            z.writestr("modelDescription.xml", block_model_description(model))
            z.write(so, f"binaries/linux64/{model}.so")
    return d


def block_ssd(components, connections, stop, step):
    """components: (name, model, {param: value}); connections: (a, out, b, in)."""
    parts = []
    for name, model, params in components:
        bindings = ""
        if params:
            ps = "".join(f'<ssv:Parameter name="{k}"><ssv:Real value="{v}"/></ssv:Parameter>' for k, v in params.items())
            bindings = (
                "<ssd:ParameterBindings><ssd:ParameterBinding><ssd:ParameterValues>"
                f'<ssv:ParameterSet version="1.0" name="{name}"><ssv:Parameters>{ps}</ssv:Parameters></ssv:ParameterSet>'
                "</ssd:ParameterValues></ssd:ParameterBinding></ssd:ParameterBindings>"
            )
        parts.append(
            f'<ssd:Component name="{name}" type="application/x-fmu-sharedlibrary" source="resources/{model}.fmu">'
            "<ssd:Connectors>"
            '<ssd:Connector name="u" kind="input"><ssc:Real/></ssd:Connector>'
            '<ssd:Connector name="y" kind="output"><ssc:Real/></ssd:Connector>'
            f"</ssd:Connectors>{bindings}</ssd:Component>"
        )
    conns = "".join(
        f'<ssd:Connection startElement="{a}" startConnector="{o}" endElement="{b}" endConnector="{i}"/>'
        for a, o, b, i in connections
    )
    return f"""<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription xmlns:ssd="{NS['ssd']}"
    xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon" xmlns:ssv="{NS['ssv']}" version="1.0" name="blocks">
  <ssd:System name="blocks"><ssd:Elements>{''.join(parts)}</ssd:Elements><ssd:Connections>{conns}</ssd:Connections></ssd:System>
  <ssd:DefaultExperiment startTime="0" stopTime="{stop}"><ssd:Annotations><ssc:Annotation type="dual-arm-xray.orchestrator"><o:Orchestrator xmlns:o="urn:dual-arm-xray:orchestrator" stepSize="{step}"/></ssc:Annotation></ssd:Annotations></ssd:DefaultExperiment>
</ssd:SystemStructureDescription>
"""


def make_block_system(folder, fmus, components, connections, stop=1.0, step=1e-3):
    (folder / "resources").mkdir(parents=True)
    for model in {m for _, m, _ in components}:
        shutil.copy(fmus / f"{model}.fmu", folder / "resources")
    (folder / "SystemStructure.ssd").write_text(block_ssd(components, connections, stop, step))
    return folder


def validate_ssd(path):
    schema = xmlschema.XMLSchema(str(SSP_XSD))
    errors = list(schema.iter_errors(str(path)))
    assert not errors, f"{path}: {errors[0]}"


def component_outputs(ssd_path, fmu_for):
    """{component: [(variable, value reference), ...]} of every Real output connector."""
    tree = lxml_etree.parse(str(ssd_path))
    out = {}
    for comp in tree.iterfind(".//ssd:Component", NS):
        md = fmpy.read_model_description(str(fmu_for(comp.get("source"))))
        vrs = {v.name: v for v in md.modelVariables}
        names = [c.get("name") for c in comp.iterfind("ssd:Connectors/ssd:Connector", NS) if c.get("kind") == "output"]
        out[comp.get("name")] = [(n, vrs[n].valueReference) for n in names if vrs[n].type == "Real"]
    return out


def run_libcosim(folder, step, steps, outputs):
    """Values of `outputs` after each of `steps` libcosim steps: {"comp.var": array}."""
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver

    log_output_level(CosimLogLevel.ERROR)
    ex = CosimExecution.from_ssp_file(ssp_path=str(folder), step_size=int(round(step * 1e9)))
    obs = CosimObserver.create_last_value()
    ex.add_observer(obs)
    index = {c: ex.slave_index_from_instance_name(c) for c in outputs}
    series = {f"{c}.{n}": np.empty(steps) for c, vs in outputs.items() for n, _ in vs}
    for k in range(steps):
        assert ex.step(1), f"libcosim step {k} failed"
        for c, vs in outputs.items():
            values = obs.last_real_values(index[c], [vr for _, vr in vs])
            for (n, _), v in zip(vs, values):
                series[f"{c}.{n}"][k] = v
    return series


def ssd_parameters(ssd_path):
    """The SSD's component-level bindings (inline and .ssv) as fmpy parameter_set entries.
    fmpy.ssp cannot set Strings, so String bindings are left out: the example's (robot = panda,
    effort_limits = thesis) equal the FMUs' start values."""
    tree = lxml_etree.parse(str(ssd_path))
    params = []

    def collect(comp_name, parameter_set):
        for p in parameter_set.iterfind("ssv:Parameters/ssv:Parameter", NS):
            typed = next(iter(p))
            raw = typed.get("value")
            kind = lxml_etree.QName(typed).localname
            value = {"Real": float, "Integer": int, "Boolean": lambda s: s in ("true", "1"), "String": str}[kind](raw)
            if kind != "String":
                params.append(types.SimpleNamespace(name=f"{comp_name}.{p.get('name')}", value=value))

    for comp in tree.iterfind(".//ssd:Component", NS):
        for binding in comp.iterfind("ssd:ParameterBindings/ssd:ParameterBinding", NS):
            if binding.get("source"):
                collect(comp.get("name"), lxml_etree.parse(str(ssd_path.parent / binding.get("source"))).getroot())
            for ps in binding.iterfind("ssd:ParameterValues/ssv:ParameterSet", NS):
                collect(comp.get("name"), ps)
    return types.SimpleNamespace(parameters=params)


def run_fmpy(folder, stop, step, initial_connector_values):
    """simulate_ssp on a zip of `folder`, connectors starting at `initial_connector_values`
    ({"comp.connector": value}) instead of fmpy's 0.0."""
    import fmpy.ssp.simulation as sim

    # fmpy 0.3.32 cannot read an input connector without a connection (UnboundLocalError in
    # fmpy.ssp.ssd): drop those (their values come from parameter_set) in a copy for fmpy.
    copy = folder.parent / f"{folder.name}_for_fmpy"
    shutil.copytree(folder, copy)
    ssd_file = copy / "SystemStructure.ssd"
    tree = lxml_etree.parse(str(ssd_file))
    ends = {(c.get("endElement"), c.get("endConnector")) for c in tree.iterfind(".//ssd:Connection", NS)}
    for comp in tree.iterfind(".//ssd:Component", NS):
        for c in list(comp.iterfind("ssd:Connectors/ssd:Connector", NS)):
            if c.get("kind") == "input" and (comp.get("name"), c.get("name")) not in ends:
                c.getparent().remove(c)
    tree.write(str(ssd_file), xml_declaration=True, encoding="UTF-8")
    folder = copy

    ssp = folder.parent / f"{folder.name}.ssp"
    with zipfile.ZipFile(ssp, "w") as z:
        for f in folder.rglob("*"):
            if f.is_file():
                z.write(f, f.relative_to(folder).as_posix())

    original = sim.find_connectors

    def find_connectors(system):
        connectors = original(system)
        for c in connectors:
            key = f"{c.parent.name}.{c.name}"
            if key in initial_connector_values:
                c.__class__ = type("InitialisedConnector", (c.__class__,), {
                    "value": property(
                        lambda self: self.__dict__.get("_v", 0.0),
                        lambda self, v, init=initial_connector_values[key]: self.__dict__.__setitem__(
                            "_v", init if "_v" not in self.__dict__ else v
                        ),
                    )
                })
        return connectors

    sim.find_connectors = find_connectors
    try:
        return sim.simulate_ssp(str(ssp), stop_time=stop, step_size=step, parameter_set=ssd_parameters(folder / "SystemStructure.ssd"))
    finally:
        sim.find_connectors = original


# ---------------------------------------------------------------------------------------------
# C blocks: always available with gcc


def test_block_ssds_validate_and_jacobi_matches_libcosim(block_fmus, orchestrator_exe, tmp_path):
    components = [
        ("clock", "Clock", {"k": 0.5}),
        ("gain", "Gain", {"k": -2.0}),
        ("plant", "Integrator", {"x0": 1.5}),
        ("ctrl", "Gain", {"k": -3.0}),
    ]
    connections = [("clock", "y", "gain", "u"), ("plant", "y", "ctrl", "u"), ("ctrl", "y", "plant", "u")]
    folder = make_block_system(tmp_path / "sys", block_fmus, components, connections, stop=1.0, step=1e-3)
    ssd = folder / "SystemStructure.ssd"
    # libcosim applies ssc:LinearTransformation as we do (after unit conversion, none here)
    ssd.write_text(ssd.read_text().replace(
        'endElement="gain" endConnector="u"/>',
        'endElement="gain" endConnector="u"><ssc:LinearTransformation factor="4" offset="-0.25"/></ssd:Connection>',
    ))
    validate_ssd(ssd)
    _, ours = run_orchestrator(orchestrator_exe, folder, tmp_path / "out", "--algorithm", "jacobi", "--signals", "*.y")
    # C blocks and a linear transformation: a few roundings, EXACT_PATH of the signal's scale
    assert_close(ours["gain.y"][1:], -2.0 * (4.0 * ours["clock.y"][:-1] - 0.25), EXACT_PATH, what="gain.y")
    outputs = component_outputs(folder / "SystemStructure.ssd", lambda s: folder / s)
    theirs = run_libcosim(folder, 1e-3, 1000, outputs)
    worst = max(np.abs(ours[name][1:] - theirs[name]).max() for name in theirs)
    print(f"largest difference orchestrator (jacobi) vs libcosim, C blocks: {worst:.3g}")
    assert worst <= 1e-9
    # the Jacobi delay is visible: ctrl.y(t_k) = -3 plant.y(t_{k-1})
    assert_close(ours["ctrl.y"][1:], -3.0 * ours["plant.y"][:-1], EXACT_PATH, what="ctrl.y")


def test_libcosim_ignores_the_unit_conversion_we_apply(block_fmus, orchestrator_exe, tmp_path):
    """A finding, kept as a test: libcosimpy 0.0.6 leaves out SSP unit conversion between
    connector units (mm -> m here), which SSP 1.0 asks for and we apply. Our examples therefore use
    the FMUs' units on both ends of every connection, so both tools agree on them."""
    components = [("clock", "Clock", {"k": 1.0}), ("g", "Gain", {"k": 1.0})]
    folder = make_block_system(tmp_path / "sys", block_fmus, components, [("clock", "y", "g", "u")], stop=0.05, step=1e-2)
    ssd = folder / "SystemStructure.ssd"
    text = ssd.read_text()
    text = text.replace('<ssd:Connector name="y" kind="output"><ssc:Real/>', '<ssd:Connector name="y" kind="output"><ssc:Real unit="mm"/>', 1)
    text = text.replace('<ssd:Connector name="u" kind="input"><ssc:Real/>', '<ssd:Connector name="u" kind="input"><ssc:Real unit="m"/>')
    text = text.replace(
        "<ssd:DefaultExperiment",
        '<ssd:Units><ssc:Unit name="mm"><ssc:BaseUnit m="1" factor="0.001"/></ssc:Unit>'
        '<ssc:Unit name="m"><ssc:BaseUnit m="1"/></ssc:Unit></ssd:Units><ssd:DefaultExperiment',
    )
    ssd.write_text(text)
    validate_ssd(ssd)
    _, ours = run_orchestrator(orchestrator_exe, folder, tmp_path / "out", "--algorithm", "jacobi", "--signals", "*.y")
    theirs = run_libcosim(folder, 1e-2, 5, component_outputs(ssd, lambda s: folder / s))
    # one product each: EXACT_PATH of the signal's scale
    assert_close(ours["g.y"][1:], 1e-3 * ours["clock.y"][:-1], EXACT_PATH, what="we convert mm to m")
    assert_close(theirs["g.y"], ours["clock.y"][:-1], EXACT_PATH, what="libcosim passes the number on")


def test_jacobi_matches_fmpy_after_its_one_step_labelling(block_fmus, orchestrator_exe, tmp_path):
    components = [("clock", "Clock", {"k": 1.0}), ("gain", "Gain", {"k": 2.0}), ("integ", "Integrator", {"x0": 0.0})]
    connections = [("clock", "y", "gain", "u"), ("gain", "y", "integ", "u")]
    folder = make_block_system(tmp_path / "sys", block_fmus, components, connections, stop=0.5, step=1e-2)
    _, ours = run_orchestrator(orchestrator_exe, folder, tmp_path / "out", "--algorithm", "jacobi", "--signals", "*.y", "*.u")
    initial = {name: ours[name][0] for name in ours.dtype.names if name.endswith(".u")}
    theirs = run_fmpy(folder, 0.5, 1e-2, initial)
    n = len(ours) - 1
    for name in ["clock.y", "gain.y", "integ.y"]:
        column = next(c for c in theirs.dtype.names if c.endswith(name))
        diff = np.abs(theirs[column][:n] - ours[name][1:]).max()
        assert diff <= 1e-9, f"{name}: {diff}"


def test_sorted_chain_sees_this_steps_values(block_fmus, orchestrator_exe, tmp_path):
    components = [("clock", "Clock", {"k": 1.0}), ("g1", "Gain", {"k": 2.0}), ("g2", "Gain", {"k": 3.0})]
    connections = [("clock", "y", "g1", "u"), ("g1", "y", "g2", "u")]
    folder = make_block_system(tmp_path / "sys", block_fmus, components, connections, stop=0.1, step=1e-2)
    _, ours = run_orchestrator(orchestrator_exe, folder, tmp_path / "out", "--signals", "*.y")
    assert_close(ours["g2.y"], 6.0 * ours["time"], EXACT_PATH, what="g2.y")
    _, jac = run_orchestrator(orchestrator_exe, folder, tmp_path / "outj", "--algorithm", "jacobi", "--signals", "*.y")
    assert not np.allclose(jac["g2.y"], 6.0 * jac["time"], atol=1e-6), "Jacobi lags two steps behind"


# ---------------------------------------------------------------------------------------------
# examples


def example_ssds():
    return sorted((REPO / "examples").glob("*/SystemStructure.ssd"))


@pytest.mark.parametrize("ssd", example_ssds(), ids=lambda p: p.parent.name)
def test_example_ssd_validates_against_the_ssp_xsd(ssd):
    validate_ssd(ssd)


@pytest.fixture
def example_copy(tmp_path):
    """The example with its FMUs in resources/, as libcosim and fmpy need them."""
    fmu_dir = require_fmus(*EXAMPLE_FMUS)
    folder = tmp_path / "single_panda_move"
    shutil.copytree(EXAMPLE, folder)
    (folder / "resources").mkdir(exist_ok=True)
    for m in EXAMPLE_FMUS:
        shutil.copy(fmu_dir / f"{m}.fmu", folder / "resources")
    return folder


def test_example_tracks_within_1mm_with_torques_within_limits(example_copy, orchestrator_exe, tmp_path):
    out = tmp_path / "out"
    # the plots come from the SSD's dual-arm-xray.orchestrator annotation
    stdout, r = run_orchestrator(orchestrator_exe, example_copy, out)
    print(stdout.strip())
    err = np.sqrt(sum((r[f"plant.tool_p[{i}]"] - r[f"generator.ref_p[{i}]"]) ** 2 for i in (1, 2, 3)))
    print(f"single_panda_move: max position error {err.max() * 1e3:.4f} mm")
    assert err.max() < 1e-3
    # Panda limits of the thesis (Table B.1), N m
    limits = [87, 87, 87, 87, 12, 12, 12]
    for i, limit in enumerate(limits, start=1):
        assert np.abs(r[f"controller.tau[{i}]"]).max() <= limit + 1e-9
    assert r["ik.residual_position"].max() < 1e-6
    for name in ["position_error", "joint_torques", "ik_residual"]:
        for ext in ["png", "svg"]:
            assert (out / f"{name}.{ext}").stat().st_size > 1000
