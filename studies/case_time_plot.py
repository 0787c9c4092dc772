"""Time plots of chosen cases of a study, drawn like the thesis's figures by the orchestrator's own
plots (a title in words, units on both axes, errors in mm, limits dashed and labelled).

Each study's time_plot.py names its cases, the signals to record and the plots, and calls
`main`. A case is run again with the values the sweep gave it (read from the study's sweep.toml
and its committed results/sweep.csv) in a copy of its system whose plot annotation is replaced by
the study's plots; results/time_<plot>_case<N>_<label>.png are written. Standard library only.
"""

import csv
import re
import shutil
import subprocess
import sys
import tempfile
import tomllib
from pathlib import Path
from xml.sax.saxutils import quoteattr

REPO = Path(__file__).resolve().parents[1]


def case_settings(study: Path, results: str, case: str):
    """The system folder and the --set arguments of one case of the study's sweep."""
    sweep = tomllib.loads((study / "sweep.toml").read_text())
    with open(study / results / "sweep.csv", newline="") as f:
        row = next(r for r in csv.DictReader(f) if r["case"] == case)
    system = (study / sweep["system"]).resolve()
    sets = [f"{k}={v}" for k, v in sweep.get("set", {}).items()]
    for axis in sweep.get("axis", []):
        params = axis.get("parameter", [])
        params = [params] if isinstance(params, str) else params
        name = axis.get("name") or (params[0] if params else axis.get("scenario")) or "system"
        value = row[name]
        if axis.get("system"):
            system = (study / value).resolve()
        sets += [f"{p}={value}" for p in params]
    return system, sets


def plot_annotation(plots):
    lines = [f'          <o:Plot name={quoteattr("time_" + n)} signals={quoteattr(s)} '
             f'title={quoteattr(t)} ylabel={quoteattr(y)}/>' for n, s, t, y in plots]
    return "\n".join(lines)


def main(argv, study: Path, results: str, cases: dict, signals: list, plots: list):
    """argv: [script, ORCHESTRATOR?, FMU_DIR?]; defaults target/release/orchestrator (else
    target/debug) and target/fmus."""
    orchestrator = Path(argv[1]) if len(argv) > 1 else next(
        p for p in (REPO / "target" / "release" / "orchestrator", REPO / "target" / "debug" / "orchestrator")
        if p.exists())
    fmu_dir = Path(argv[2]) if len(argv) > 2 else REPO / "target" / "fmus"
    for case, label in cases.items():
        system, sets = case_settings(study, results, case)
        with tempfile.TemporaryDirectory() as tmp:
            copy = Path(tmp) / "system"
            shutil.copytree(system, copy)
            ssd = copy / "SystemStructure.ssd"
            text = re.sub(r"[ \t]*<o:Plot [^>]*/>\n", "", ssd.read_text())
            text = text.replace("</o:Orchestrator>", plot_annotation(plots) + "\n        </o:Orchestrator>", 1)
            ssd.write_text(text)
            out = Path(tmp) / "out"
            cmd = [str(orchestrator), "--fmu-dir", str(fmu_dir), "run", str(copy), "--out", str(out),
                   "--quiet", "--no-view", "--signals", *signals]
            for s in sets:
                cmd += ["--set", s]
            done = subprocess.run(cmd, capture_output=True, text=True)
            print(done.stderr.strip().splitlines()[-1] if done.stderr.strip() else "", file=sys.stderr)
            if done.returncode not in (0, 5):
                sys.exit(f"case {case}: the run failed (exit {done.returncode})")
            for name, *_ in plots:
                target = study / results / f"time_{name}_case{case}_{label}.png"
                shutil.copy(out / f"time_{name}.png", target)
                print(target.relative_to(REPO))
