"""Every example as a self-contained .ssp (`cargo xtask ssp`), run unchanged by other tools.

- The archive holds SystemStructure.ssd, its .ssv files, every file of the example folder and
  each FMU at the path its component's `source` names; every SSD and SSV in it validates against
  the SSP 1.0 XSDs shipped with fmpy.
- `orchestrator run <name>.ssp`, with no --fmu-dir and from a temporary working directory outside
  the repository, records exactly what the example folder records with --fmu-dir.
- libcosim (libcosimpy 0.0.6) runs the extracted archive from another temporary directory; its
  values of every output (Real within 1e-8 of the signal's range, Integer and Boolean equal)
  agree with `orchestrator run --algorithm jacobi`, libcosim's own fixed-step scheme.
- fmpy.ssp (0.3.32) runs the archives it can read: see test_fmpy_ssp_* for which and why.
"""

import csv
import os
import subprocess
import types
import zipfile
from pathlib import Path

import numpy as np
import pytest

fmpy = pytest.importorskip("fmpy")
xmlschema = pytest.importorskip("xmlschema")
lxml_etree = pytest.importorskip("lxml.etree")

REPO = Path(__file__).resolve().parents[2]
EXAMPLES = sorted(p.parent.name for p in (REPO / "examples").glob("*/SystemStructure.ssd"))
SCHEMA_DIR = Path(fmpy.__file__).parent / "ssp" / "schema"
NS = {
    "ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
    "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
}
STEP = 1e-3  # every example's step (the SSD's dual-arm-xray.orchestrator annotation)
# Simulated time per example for the cross-tool runs: long enough to cover the start from the
# IK's initial solution and the first moves of every block, short enough for seconds per test.
CROSS_STOP = {name: 0.3 for name in EXAMPLES}
# Relative tolerance on every Real output against the signal's range (the bound; the
# two masters compute the same Jacobi scheme, so only rounding noise may differ).
REL_TOL = 1e-8


# ---------------------------------------------------------------------------------------------
# helpers


def outside_repo(path):
    path = Path(path).resolve()
    assert REPO not in path.parents and path != REPO, f"{path} is inside the repository"
    return path


def extract(ssp, dest):
    with zipfile.ZipFile(ssp) as z:
        z.extractall(dest)
    return dest


def read_csv(path):
    """{column: float array} of the numeric columns of our results.csv (Booleans as 0/1)."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    columns = {}
    for j, name in enumerate(header):
        values = []
        for row in body:
            v = row[j]
            values.append({"true": 1.0, "false": 0.0}.get(v, None) if v in ("true", "false") else v)
        try:
            columns[name] = np.array(values, dtype=float)
        except ValueError:
            continue  # a String column
    return columns


def run_ours(binary, target, out, cwd, *args):
    proc = subprocess.run(
        [str(binary), "run", str(target), "--out", str(out), "--quiet", "--no-default-plots", *args],
        cwd=cwd,
        capture_output=True,
        text=True,
    )
    return proc


def ssd_components(ssd_path):
    """[(component name, source)] of the SSD."""
    tree = lxml_etree.parse(str(ssd_path))
    return [(c.get("name"), c.get("source")) for c in tree.iterfind(".//ssd:Component", NS)]


def fmu_outputs(folder):
    """{component: {"Real"|"Integer"|"Boolean": [(name, value reference)]}} of every output
    variable of every component's FMU (what our orchestrator records by default)."""
    out = {}
    for name, source in ssd_components(folder / "SystemStructure.ssd"):
        md = fmpy.read_model_description(str(folder / source))
        by_type = {"Real": [], "Integer": [], "Boolean": []}
        for v in md.modelVariables:
            if v.causality == "output" and v.type in by_type:
                by_type[v.type].append((v.name, v.valueReference))
        out[name] = by_type
    return out


def run_libcosim(folder, steps, outputs):
    """Values of `outputs` after each of `steps` libcosim steps of STEP: {"comp.var": array}."""
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver

    log_output_level(CosimLogLevel.ERROR)
    ex = CosimExecution.from_ssp_file(ssp_path=str(folder), step_size=int(round(STEP * 1e9)))
    obs = CosimObserver.create_last_value()
    ex.add_observer(obs)
    readers = {"Real": obs.last_real_values, "Integer": obs.last_integer_values, "Boolean": obs.last_boolean_values}
    plan = []
    series = {}
    for comp, by_type in outputs.items():
        index = ex.slave_index_from_instance_name(comp)
        for ty, variables in by_type.items():
            if variables:
                plan.append((readers[ty], index, [vr for _, vr in variables], [f"{comp}.{n}" for n, _ in variables]))
                for n, _ in variables:
                    series[f"{comp}.{n}"] = np.empty(steps)
    for k in range(steps):
        assert ex.step(1), f"libcosim step {k + 1} failed"
        for read, index, vrs, names in plan:
            for name, v in zip(names, read(index, vrs)):
                series[name][k] = float(v)
    return series


# Lower bounds of a signal's scale, by variable name: the IK converges to its `tolerance`
# (1e-10 in every example), so its residuals are rounding noise of ~1e-15 whose own range is no
# scale at all; their meaningful scale is that tolerance.
SCALE_FLOOR = {"residual_position": 1e-10, "residual_orientation": 1e-10}


def scale_of(name, signal):
    """The scale a difference is measured against: the signal's range, or for a constant
    signal its magnitude (1 for a constant 0), at least SCALE_FLOOR of its variable."""
    span = float(np.ptp(signal))
    if span == 0:
        span = float(np.abs(signal).max()) or 1.0
    return max(span, SCALE_FLOOR.get(name.split(".", 1)[1], 0.0))


def compare(ours, theirs, rows):
    """Largest difference relative to the signal's scale over the common columns: (value, name,
    compared count). `rows` selects our rows matching theirs."""
    worst, worst_name, compared = 0.0, "", 0
    for name, values in theirs.items():
        assert name in ours, f"{name} recorded by the other tool but not by us"
        mine = ours[name][rows]
        compared += 1
        d = float(np.abs(mine - values).max()) / scale_of(name, mine)
        if d > worst:
            worst, worst_name = d, name
    return worst, worst_name, compared


# ---------------------------------------------------------------------------------------------
# the archives


def test_every_example_is_packed_with_its_sources(packed_ssps, fmu_dir):
    assert sorted(p.stem for p in packed_ssps.glob("*.ssp")) == EXAMPLES
    for name in EXAMPLES:
        folder = REPO / "examples" / name
        with zipfile.ZipFile(packed_ssps / f"{name}.ssp") as z:
            entries = set(z.namelist())
            # every file of the example folder, byte for byte
            for f in folder.rglob("*"):
                if f.is_file() and not f.name.startswith("."):
                    rel = f.relative_to(folder).as_posix()
                    assert z.read(rel) == f.read_bytes(), f"{name}.ssp: {rel} differs from the example"
            tree = lxml_etree.parse(str(folder / "SystemStructure.ssd"))
            sources = [e.get("source") for e in tree.iter() if e.get("source") is not None]
            assert sources, name
            for source in sources:
                rel = source.removeprefix("./")
                assert rel in entries, f"{name}.ssp lacks {source}"
            for _, source in ssd_components(folder / "SystemStructure.ssd"):
                rel = source.removeprefix("./")
                assert z.read(rel) == (fmu_dir / Path(rel).name).read_bytes(), f"{name}.ssp: {rel} is not the built FMU"


@pytest.mark.parametrize("name", EXAMPLES)
def test_packed_ssd_and_ssv_validate_against_the_ssp_xsd(packed_ssps, name, tmp_path):
    folder = extract(packed_ssps / f"{name}.ssp", tmp_path / name)
    ssd_schema = xmlschema.XMLSchema(str(SCHEMA_DIR / "SystemStructureDescription.xsd"))
    ssv_schema = xmlschema.XMLSchema(str(SCHEMA_DIR / "SystemStructureParameterValues.xsd"))
    checked = 0
    for path, schema in [(folder / "SystemStructure.ssd", ssd_schema)] + [(p, ssv_schema) for p in folder.rglob("*.ssv")]:
        errors = list(schema.iter_errors(str(path)))
        assert not errors, f"{name}.ssp: {path.relative_to(folder)}: {errors[0]}"
        checked += 1
    assert checked >= 2, f"{name}.ssp: an SSD and at least one SSV"


# ---------------------------------------------------------------------------------------------
# our orchestrator: the .ssp from a foreign working directory


@pytest.mark.parametrize("name", EXAMPLES)
def test_ssp_from_a_foreign_cwd_records_what_the_folder_records(packed_ssps, orchestrator_exe, fmu_dir, name, tmp_path):
    elsewhere = outside_repo(tmp_path / "elsewhere")
    elsewhere.mkdir()
    stop = str(CROSS_STOP[name])
    from_ssp = run_ours(orchestrator_exe, packed_ssps / f"{name}.ssp", "out_ssp", elsewhere, "--stop", stop)
    assert from_ssp.returncode == 0, f"{name}.ssp from {elsewhere}: exit {from_ssp.returncode}\n{from_ssp.stderr}"
    from_folder = run_ours(
        orchestrator_exe, REPO / "examples" / name, "out_folder", elsewhere, "--stop", stop, "--fmu-dir", str(fmu_dir)
    )
    assert from_folder.returncode == 0, f"examples/{name} from {elsewhere}: exit {from_folder.returncode}\n{from_folder.stderr}"
    a = (elsewhere / "out_ssp" / "results.csv").read_text()
    b = (elsewhere / "out_folder" / "results.csv").read_text()
    assert a.count("\n") == int(round(float(stop) / STEP)) + 2, "header + one row per communication point"
    assert a == b, f"{name}: the .ssp and the folder record different values"


# ---------------------------------------------------------------------------------------------
# libcosim


@pytest.mark.parametrize("name", EXAMPLES)
def test_ssp_in_libcosim_matches_orchestrator_jacobi(packed_ssps, orchestrator_exe, name, tmp_path, monkeypatch):
    pytest.importorskip("libcosimpy")
    ssp = packed_ssps / f"{name}.ssp"
    stop = CROSS_STOP[name]
    steps = int(round(stop / STEP))
    proc = run_ours(orchestrator_exe, ssp, tmp_path / "ours", tmp_path, "--algorithm", "jacobi", "--stop", str(stop))
    assert proc.returncode == 0, proc.stderr
    ours = read_csv(tmp_path / "ours" / "results.csv")
    assert len(ours["time"]) == steps + 1

    # libcosim needs a folder holding SystemStructure.ssd: the extracted archive, unchanged, run
    # from a working directory outside the repository.
    folder = extract(ssp, tmp_path / "extracted")
    elsewhere = outside_repo(tmp_path / "libcosim_cwd")
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)
    theirs = run_libcosim(folder, steps, fmu_outputs(folder))
    worst, worst_name, compared = compare(ours, theirs, slice(1, None))
    print(f"{name}: libcosim vs orchestrator --algorithm jacobi, {compared} outputs over {stop} s: "
          f"largest difference {worst:.3g} of the signal's range ({worst_name})")
    assert compared >= 70
    assert worst <= REL_TOL, f"{name}: {worst_name} differs by {worst:.3g} of its range"


# ---------------------------------------------------------------------------------------------
# fmpy.ssp
