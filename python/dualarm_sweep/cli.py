"""`python -m dualarm_sweep SWEEP.toml --scheduler tcp://host:8786` (or `--local N` for a
LocalCluster of N worker processes on this machine)."""

import argparse
import sys

from .dask_runner import SweepError, print_progress, run_sweep


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="dualarm-sweep", description=__doc__)
    p.add_argument("sweep_file")
    where = p.add_mutually_exclusive_group(required=True)
    where.add_argument("--scheduler", help="address of a running dask scheduler")
    where.add_argument("--local", type=int, metavar="N", help="start a LocalCluster of N worker processes")
    p.add_argument("--orchestrator", help="the orchestrator binary (also on the workers)")
    p.add_argument("--fmu-dir", action="append", default=[], help="FMU folder, repeatable")
    p.add_argument("--retry-failed", action="store_true")
    a = p.parse_args(argv)
    try:
        if a.local:
            from distributed import Client, LocalCluster
            with LocalCluster(n_workers=a.local, threads_per_worker=1, processes=True) as cluster, \
                    Client(cluster) as client:
                table = run_sweep(a.sweep_file, client=client, orchestrator=a.orchestrator,
                                  fmu_dirs=a.fmu_dir, retry_failed=a.retry_failed, progress=print_progress)
        else:
            table = run_sweep(a.sweep_file, scheduler=a.scheduler, orchestrator=a.orchestrator,
                              fmu_dirs=a.fmu_dir, retry_failed=a.retry_failed, progress=print_progress)
    except SweepError as e:
        print(f"error: {e}", file=sys.stderr)
        return 3
    print(f"wrote {table}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
