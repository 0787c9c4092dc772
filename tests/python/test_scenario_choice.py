"""The scenario without a String (issue 21, item 1): the MainController and the Safety ship every
example's scenario in resources/scenarios/<name>.toml and the Integer parameter `scenario_choice`
selects one while the String `scenario` is empty, so a tool that sets no String (fmuCheck,
OMSimulator, fmpy.ssp) runs the examples unchanged.

- No drift: the shipped copy, the example's scan.toml and the String system parameter `scenario`
  in its system.ssv are the same text, byte for byte; system.ssv gives the example's number,
  connected to every block that reads the scenario; the numbers are the one list of
  scene::SHIPPED_SCENARIOS (fmus/scene/src/lib.rs), copied in examples/scenarios.py and in both
  modelDescriptions.
- The choice works: a MainController with the String empty and the example's number plans the
  same first segment as with the String; a Safety sees the same obstacles; a non-empty String
  wins; 0 is the default line (MainController) and no scene (Safety); an unknown number is an
  error naming the parameter.
"""

import importlib.util
import re
import sys
import xml.etree.ElementTree as ET
import zipfile

import pytest

from conftest import REPO_ROOT, require_fmus

fmpy = pytest.importorskip("fmpy")
from fmpy.fmi1 import FMICallException  # noqa: E402

from test_importer_call_orders import FMI2_ERROR, Instance, Unpacked  # noqa: E402

NS_SSV = "{http://ssp-standard.org/SSP1/SystemStructureParameterValues}"
NS_SSD = "{http://ssp-standard.org/SSP1/SystemStructureDescription}"
EXAMPLES = REPO_ROOT / "examples"


def shipped_in_rust():
    text = (REPO_ROOT / "fmus" / "scene" / "src" / "lib.rs").read_text()
    body = re.search(r"pub const SHIPPED_SCENARIOS: &\[&str\] = &\[(.*?)\];", text, re.S).group(1)
    return re.findall(r'"([^"]+)"', body)


def scenarios_module():
    spec = importlib.util.spec_from_file_location("example_scenarios", EXAMPLES / "scenarios.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # its dataclasses look their module up
    spec.loader.exec_module(module)
    return module


SHIPPED = shipped_in_rust()


def system_values(name):
    values = {}
    for p in ET.parse(EXAMPLES / name / "system.ssv").getroot().iter(f"{NS_SSV}Parameter"):
        (typed,) = list(p)
        values[p.get("name")] = (typed.tag.split("}")[1], typed.get("value"))
    return values


def system_targets(name, parameter):
    root = ET.parse(EXAMPLES / name / "SystemStructure.ssd").getroot()
    return sorted(f"{c.get('endElement')}.{c.get('endConnector')}" for c in root.iter(f"{NS_SSD}Connection")
                  if c.get("startElement") is None and c.get("startConnector") == parameter)


def test_the_numbers_are_one_list_everywhere():
    assert SHIPPED == ["dual_panda_xray", "panda_kinova_xray", "panda_ur10_xray", "single_panda", "time_scaling_panda"]
    assert list(scenarios_module().SHIPPED_SCENARIOS) == SHIPPED
    assert sorted(p.parent.name for p in EXAMPLES.glob("*/scan.toml")) == sorted(SHIPPED)
    for md in ("MainController", "Safety"):
        root = ET.parse(REPO_ROOT / "modelDescriptions" / f"{md}.xml").getroot()
        var = next(v for v in root.iter("ScalarVariable") if v.get("name") == "scenario_choice")
        assert var.find("Integer").get("start") == "0", md
        listed = re.findall(r"(\d) ([a-z]+_[a-z0-9_]+)", var.get("description"))
        assert listed == [(str(i + 1), n) for i, n in enumerate(SHIPPED)], (md, listed)


@pytest.mark.parametrize("name", SHIPPED)
def test_the_shipped_copy_scan_toml_and_the_system_string_are_the_same_text(name):
    fmu_dir = require_fmus("MainController", "Safety")
    scan = (EXAMPLES / name / "scan.toml").read_bytes()
    values = system_values(name)
    assert values["scenario"][0] == "String"
    assert values["scenario"][1].encode() == scan, f"{name}: system.ssv's scenario is not scan.toml"
    assert values["scenario_choice"] == ("Integer", str(SHIPPED.index(name) + 1))
    readers = system_targets(name, "scenario")
    assert readers, name
    assert system_targets(name, "scenario_choice") == [r + "_choice" for r in readers]
    for md in ("MainController", "Safety"):
        with zipfile.ZipFile(fmu_dir / f"{md}.fmu") as z:
            assert z.read(f"resources/scenarios/{name}.toml") == scan, f"{md}.fmu ships another {name}"


def test_the_drift_check_can_fail(tmp_path):
    """The comparison above sees a one-byte change (so it is not vacuous)."""
    scan = (EXAMPLES / SHIPPED[0] / "scan.toml").read_bytes()
    assert scan.replace(b"0.03", b"0.04", 1) != scan


@pytest.fixture(scope="module")
def unpacked(tmp_path_factory):
    return Unpacked(require_fmus("MainController", "Safety"), tmp_path_factory.mktemp("choice"))


def example_parameters(name, component):
    """The component's parameters in the example (its .ssv and the system parameters it is
    connected to), typed."""
    from test_importer_call_orders import read_ssv

    params = dict(read_ssv(EXAMPLES / name / f"{component}.ssv"))
    values = read_ssv(EXAMPLES / name / "system.ssv")
    root = ET.parse(EXAMPLES / name / "SystemStructure.ssd").getroot()
    for c in root.iter(f"{NS_SSD}Connection"):
        if c.get("startElement") is None and c.get("endElement") == component:
            params[c.get("endConnector")] = values[c.get("startConnector")]
    return params


def logging(inst):
    """The instance with every log category on (its initialization events)."""
    inst.fmu.setDebugLogging(True, [])
    return inst


def initialized(unpacked, identifier, params):
    inst = logging(Instance(unpacked, identifier, identifier.lower()))
    inst.fmu.setupExperiment(startTime=0.0)
    inst.fmu.enterInitializationMode()
    inst.set(params)
    inst.fmu.exitInitializationMode()
    return inst


SEGMENT = [f"leader_{f}[{i}]" for f, n in (("start_p", 3), ("start_quat", 4), ("end_p", 3), ("end_quat", 4)) for i in range(1, n + 1)]


@pytest.mark.parametrize("name", SHIPPED)
def test_the_main_controller_plans_the_same_from_the_choice_as_from_the_string(unpacked, name):
    params = example_parameters(name, "main")
    with_string = initialized(unpacked, "MainController", params)
    strings = {k for k, v in params.items() if isinstance(v, str)}
    assert strings == {"scenario", "deviation_policy"}, strings
    without = initialized(unpacked, "MainController", {k: v for k, v in params.items() if k not in strings})
    names = SEGMENT + ["leader_seg_duration", "follower_seg_duration", "phase"]
    assert with_string.get(names) == without.get(names)
    events = [m for _, _, m in without.messages]
    assert any(f"scenario_choice = {SHIPPED.index(name) + 1}, resources/scenarios/{name}.toml" in m for m in events), events
    assert any("the String parameter scenario" in m and "is not used" in m for _, _, m in with_string.messages)
    for inst in (with_string, without):
        inst.fmu.terminate()
        inst.fmu.freeInstance()


def test_a_string_wins_over_the_choice_and_zero_is_the_default_line(unpacked):
    line = (REPO_ROOT / "fmus" / "main-controller" / "resources" / "default_line.toml").read_text()
    by_string = initialized(unpacked, "MainController", {"scenario": line, "scenario_choice": 1})
    by_default = initialized(unpacked, "MainController", {})
    dual = initialized(unpacked, "MainController", {"scenario_choice": 1})
    assert by_string.get(SEGMENT) == by_default.get(SEGMENT)
    assert by_default.get(SEGMENT) != dual.get(SEGMENT)
    assert by_default.get(["leader_start_p[1]", "leader_start_p[3]"]) == {"leader_start_p[1]": 0.4, "leader_start_p[3]": 0.4}


@pytest.mark.parametrize("identifier", ["MainController", "Safety"])
@pytest.mark.parametrize("choice", [-1, len(SHIPPED) + 1])
def test_an_unknown_choice_is_an_error_naming_the_parameter(unpacked, identifier, choice):
    inst = logging(Instance(unpacked, identifier, "bad"))
    inst.fmu.setupExperiment(startTime=0.0)
    inst.fmu.enterInitializationMode()
    inst.set({"scenario_choice": choice})
    with pytest.raises(FMICallException):
        inst.fmu.exitInitializationMode()
    errors = [m for s, _, m in inst.messages if s >= FMI2_ERROR]
    assert any(f"parameter scenario_choice = {choice}" in m and "1 (dual_panda_xray)" in m for m in errors), inst.messages


def safety_obstacles(inst):
    line = next(m for _, _, m in inst.messages if "obstacles [" in m)
    return line.split("obstacles [", 1)[1].split("]", 1)[0]


@pytest.mark.parametrize("name", [n for n in SHIPPED if (EXAMPLES / n / "safety.ssv").is_file()])
def test_the_safety_sees_the_same_scene_from_the_choice_as_from_the_string(unpacked, name):
    params = example_parameters(name, "safety")
    with_string = initialized(unpacked, "Safety", params)
    without = initialized(unpacked, "Safety", {k: v for k, v in params.items() if k != "scenario"})
    assert safety_obstacles(with_string) == safety_obstacles(without) == "table, patient, floor"
    assert any(f"resources/scenarios/{name}.toml" in m for _, _, m in without.messages)
    q = {f"{r}_q[{i}]": 0.1 * i for r in ("leader", "follower") for i in range(1, 8)}
    outs = ["min_distance_robot_robot", "min_distance_robot_environment", "clearance"]
    with_string.set(q)
    without.set(q)
    assert with_string.get(outs) == without.get(outs)
    # 0, the default: no scene, as an empty scenario always was
    bare = initialized(unpacked, "Safety", {k: v for k, v in params.items() if k not in ("scenario", "scenario_choice")})
    assert safety_obstacles(bare) == ""


def test_orchestrator_check_compares_the_shipped_scenes(orchestrator_exe):
    """With both Strings empty, `orchestrator check` reads each block's shipped scenario from its
    FMU archive: the same number, or another with the same [environment] (the three X-ray
    scans), passes; single_panda's (no [environment]) for the Safety is refused, exit 3."""
    import subprocess

    fmu_dir = require_fmus("MainController", "Safety")

    def check(*sets):
        args = [a for s in sets for a in ("--set", s)]
        return subprocess.run([str(orchestrator_exe), "check", str(EXAMPLES / "dual_panda_xray"), "--fmu-dir",
                               str(fmu_dir), *args], capture_output=True, text=True)

    assert check("scenario=").returncode == 0
    assert check("scenario=", f"safety.scenario_choice={SHIPPED.index('panda_kinova_xray') + 1}").returncode == 0
    refused = check("scenario=", f"safety.scenario_choice={SHIPPED.index('single_panda') + 1}")
    assert refused.returncode == 3, refused.stderr
    assert "safety and main read different scenes: safety has no [environment]" in refused.stderr
