"""The Dask side of a sweep: plan on the client, one task per case, table on the client."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path


# `orchestrator sweep`'s exit code when a case failed (orchestrator/README.md, "Sweeps").
EXIT_CASES_FAILED = 6


class SweepError(RuntimeError):
    """The orchestrator refused the sweep (its message is the text), or a case could not run."""


def _orchestrator_path(orchestrator: str | os.PathLike | None) -> str:
    """The orchestrator binary: the argument, else $ORCHESTRATOR, else `orchestrator` on PATH."""
    candidate = orchestrator or os.environ.get("ORCHESTRATOR") or "orchestrator"
    found = shutil.which(str(candidate))
    if found is None:
        raise SweepError(f"orchestrator binary not found: {candidate} (pass orchestrator= or set ORCHESTRATOR)")
    return found


def _fmu_dir_args(fmu_dirs) -> list[str]:
    return [f"--fmu-dir={Path(d)}" for d in fmu_dirs]


def _call(args: list[str], echo_stderr: bool = False) -> str:
    run = subprocess.run(args, capture_output=True, text=True)
    if run.returncode != 0:
        raise SweepError(f"{' '.join(args[:3])} ... exited {run.returncode}: {run.stderr.strip()}")
    if echo_stderr and run.stderr.strip():
        # The plan's summary (how many rows are reused, why the others run) and warnings.
        print(run.stderr.rstrip(), file=sys.stderr)
    return run.stdout


def run_case(orchestrator: str, sweep_file: str, key: str, fmu_dirs: tuple[str, ...] = ()) -> dict:
    """One case, on whatever machine this runs (a Dask worker): the run writes into a temporary
    folder of that machine (no shared file system needed for results), the row comes back."""
    with tempfile.TemporaryDirectory(prefix="sweep-case-") as run_dir:
        out = _call([orchestrator, *_fmu_dir_args(fmu_dirs), "sweep", sweep_file, "--case", key,
                     "--run-dir", run_dir])
    return json.loads(out)


def run_sweep(sweep_file, *, client=None, scheduler: str | None = None, orchestrator=None,
              fmu_dirs=(), out=None, retry_failed: bool = False, progress=None) -> Path:
    """Runs every pending case of `sweep_file` on a Dask cluster and writes the table.

    client: a `distributed.Client` (or give `scheduler`, its address). orchestrator: the binary
    (the same path must work on the workers). fmu_dirs: FMU folders, as `--fmu-dir` (paths as
    the workers see them). out: the output folder, as `orchestrator sweep --out` (default: the
    sweep file's `out`). Returns the path of sweep.csv. Pending are the cases without a stored
    row of the same system, settings and metrics, and every failed one (`orchestrator sweep
    --plan` says why each runs). Rows are stored as they arrive, so an interrupted sweep keeps
    what finished and a re-run reuses it, as the local sweep does. retry_failed has no effect
    (failed cases always run again).
    """
    from distributed import Client, as_completed

    orch = _orchestrator_path(orchestrator)
    sweep_file = str(Path(sweep_file).resolve())
    fmu_dirs = tuple(str(Path(d).resolve()) for d in fmu_dirs)
    dirs = _fmu_dir_args(fmu_dirs)
    out_args = ["--out", str(Path(out).resolve())] if out is not None else []
    plan_args = [orch, *dirs, "sweep", sweep_file, "--plan", *out_args]
    pending = [json.loads(line) for line in _call(plan_args, echo_stderr=True).splitlines() if line.strip()]
    own_client = client is None
    if own_client:
        if scheduler is None:
            raise SweepError("give a distributed.Client (client=) or a scheduler address (scheduler=)")
        client = Client(scheduler)
    rows_file = tempfile.NamedTemporaryFile("w", suffix=".jsonl", prefix="dask-rows-", delete=False)
    try:
        futures = [client.submit(run_case, orch, sweep_file, case["key"], fmu_dirs, pure=False,
                                 key=f"sweep-case-{case['index']}-{os.getpid()}")
                   for case in pending]
        done = 0
        for future in as_completed(futures):
            row = future.result()
            rows_file.write(json.dumps(row) + "\n")
            rows_file.flush()
            done += 1
            if progress:
                progress(done, len(pending), row)
        rows_file.close()
        written = _call([orch, *dirs, "sweep", sweep_file, "--table", "--add-rows", rows_file.name, *out_args],
                        echo_stderr=True)
    finally:
        rows_file.close()
        os.unlink(rows_file.name)
        if own_client:
            client.close()
    for line in written.splitlines():
        if line.startswith("wrote ") and line.endswith("sweep.csv"):
            return Path(line[len("wrote "):])
    raise SweepError(f"the table was not written: {written}")


def print_progress(done: int, total: int, row: dict) -> None:
    print(f"[{done}/{total}] case {row['index']}: {row['status']} {row['message']}".rstrip(),
          file=sys.stderr)
