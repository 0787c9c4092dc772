"""Every committed study table reproduces from its sweep file: a few of its rows (the first, one
in the middle and the last) are run again from the committed sweep file with today's examples
and FMUs (`orchestrator sweep FILE --case N`, which stores nothing) and each metric compared with
the committed value. A change of an example or an FMU that alters a study fails here until the
study is rerun (its README gives the command; the full reruns stay documented commands).

Tolerance: relative to the metric's scale in the committed table (its largest magnitude), so a
metric near zero in one row is not held to digits that carry no meaning; wall times are left out.
"""

import csv
import json
import subprocess
import tomllib
from pathlib import Path

import pytest

from conftest import EXAMPLE_FMUS, require_fmus

REPO = Path(__file__).resolve().parents[2]
STUDIES = REPO / "studies"
# The same build runs the same floating-point operations: only the last bits may differ (the
# order of a sum over threads in a run does not vary, so this is far looser than needed).
REL_TOL = 1e-6
# Columns that are not results of the physics: timings and the run's own text.
NOT_COMPARED = {"wall_time_s", "message", "case", "status", "exit_code"}


def sweep_files():
    """(sweep file, its committed sweep.csv) of every study; templates are not sweeps."""
    out = []
    for f in sorted(STUDIES.glob("*/*.toml")):
        if f.name.endswith(".template.toml"):
            continue
        spec = tomllib.loads(f.read_text())
        if "axis" not in spec:
            continue
        table = (f.parent / spec.get("out", f"{f.stem}.results")) / "sweep.csv"
        out.append((f, table))
    return out


SWEEPS = sweep_files()


def test_every_study_has_a_committed_table():
    assert len(SWEEPS) >= 10, SWEEPS
    missing = [str(t.relative_to(REPO)) for _, t in SWEEPS if not t.is_file()]
    assert not missing, f"sweep files without a committed table: {missing}"


def read_table(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def number(text):
    try:
        return float(text)
    except (TypeError, ValueError):
        return None


@pytest.mark.parametrize("sweep,table", SWEEPS, ids=[f"{s.parent.name}/{s.stem}" for s, _ in SWEEPS])
def test_committed_rows_reproduce_from_the_sweep_file(sweep, table, orchestrator_exe, fmu_dir, tmp_path):
    require_fmus(*EXAMPLE_FMUS)
    rows = read_table(table)
    assert rows, table
    picks = sorted({0, len(rows) // 2, len(rows) - 1})
    scales = {}
    for k in rows[0]:
        values = [abs(v) for v in (number(r[k]) for r in rows) if v is not None]
        scales[k] = max(values, default=0.0)
    problems = []
    for i in picks:
        committed = rows[i]
        case = int(committed["case"])
        proc = subprocess.run(
            [str(orchestrator_exe), "sweep", str(sweep), "--fmu-dir", str(fmu_dir), "--case", str(case),
             "--run-dir", str(tmp_path / f"case{case}")],
            capture_output=True, text=True, cwd=tmp_path, timeout=600,
        )
        assert proc.returncode == 0, f"{sweep.relative_to(REPO)} --case {case}: exit {proc.returncode}\n{proc.stderr[-3000:]}"
        row = json.loads(proc.stdout.strip().splitlines()[-1])
        label = f"{sweep.relative_to(REPO)} case {case}"
        if row["status"] != committed["status"]:
            problems.append(f"{label}: status {row['status']} against the committed {committed['status']}")
        for k, v in row["metrics"].items():
            if k in NOT_COMPARED or k not in committed:
                continue
            want = number(committed[k])
            if v is None or want is None:
                if (v is None) != (want is None) and committed[k] not in ("", "nan", "NaN"):
                    problems.append(f"{label}: {k} = {v} against the committed {committed[k]!r}")
                continue
            scale = max(scales.get(k, 0.0), 1e-12)
            if abs(v - want) > REL_TOL * scale:
                problems.append(f"{label}: {k} = {v!r} against the committed {want!r} (scale {scale:.3g})")
    assert not problems, "the committed table no longer matches what its sweep file gives; rerun the study:\n  " + "\n  ".join(problems)
