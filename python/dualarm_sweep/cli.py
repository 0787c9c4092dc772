"""`python -m dualarm_sweep SWEEP.toml --scheduler tcp://host:8786` (or `--local N` for a
LocalCluster of N worker processes on this machine).

Exit codes as `orchestrator sweep`: 0 every case ran (ok or stopped), 6 at least one case failed
(the table is written, each failure a row with its reason; failed cases run again next time),
3 the orchestrator refused the sweep or a case could not be started."""

import argparse
import csv
import sys

from .dask_runner import EXIT_CASES_FAILED, SweepError, print_progress, run_sweep


def failed_cases(table) -> int:
    """How many rows of a written sweep.csv failed."""
    with open(table, newline="") as f:
        return sum(1 for row in csv.DictReader(f) if row["status"] == "failed")


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="dualarm-sweep", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("sweep_file")
    where = p.add_mutually_exclusive_group(required=True)
    where.add_argument("--scheduler", help="address of a running dask scheduler")
    where.add_argument("--local", type=int, metavar="N", help="start a LocalCluster of N worker processes")
    p.add_argument("--orchestrator", help="the orchestrator binary (also on the workers)")
    p.add_argument("--fmu-dir", action="append", default=[], help="FMU folder, repeatable")
    p.add_argument("--out", help="output folder, as `orchestrator sweep --out` (default: the sweep "
                                 "file's `out`): the table and plots, the stored rows in its work/")
    p.add_argument("--retry-failed", action="store_true",
                   help="no effect, kept for older scripts: failed cases always run again")
    a = p.parse_args(argv)
    options = dict(orchestrator=a.orchestrator, fmu_dirs=a.fmu_dir, out=a.out, progress=print_progress)
    try:
        if a.local:
            from distributed import Client, LocalCluster
            with LocalCluster(n_workers=a.local, threads_per_worker=1, processes=True) as cluster, \
                    Client(cluster) as client:
                table = run_sweep(a.sweep_file, client=client, **options)
        else:
            table = run_sweep(a.sweep_file, scheduler=a.scheduler, **options)
    except SweepError as e:
        print(f"error: {e}", file=sys.stderr)
        return 3
    print(f"wrote {table}")
    failed = failed_cases(table)
    if failed:
        print(f"error: {failed} case{'s' if failed != 1 else ''} failed (status `failed` in {table}, the reason "
              f"in its message column); exit {EXIT_CASES_FAILED}", file=sys.stderr)
        return EXIT_CASES_FAILED
    return 0


if __name__ == "__main__":
    sys.exit(main())
