"""Orchestrator sweeps beyond one machine: each case of a sweep file runs as a Dask distributed
task that calls `orchestrator sweep FILE --case KEY` on a worker; the rows come back to the
client, which stores them and writes the same table (sweep.csv, sweep.md, plots) as a local
`orchestrator sweep FILE` does.

    from dualarm_sweep import run_sweep
    table = run_sweep("studies/mass/sweep.toml", scheduler="tcp://scheduler:8786")
"""

from .dask_runner import EXIT_CASES_FAILED, SweepError, run_sweep

__all__ = ["EXIT_CASES_FAILED", "SweepError", "run_sweep"]
