"""Scale-out: a deployment study through crlb.sweep on a Dask LocalCluster, 1 worker vs 2.

Run ``python benchmarks/bench_dask.py`` (``--quick``: 8 deployments of 2e4
agents). One run prints the wall time of the same study (20 random deployments
of N = 1e5 agents, 5% anchors, mean degree 10, exact per-agent bounds of each:
:func:`crlb.scaling.deployment_bounds_task`) on a ``LocalCluster`` of one
single-threaded worker process (the baseline) and of two, their ratio, and
checks that both give the same results bit for bit. BLAS threads are pinned to
one per worker so the two workers do not oversubscribe the cores.

Target (issue 16): >= 1.7x with 2 workers on this 2-core machine. The same
study runs on a real cluster with ``scheduler="tcp://host:8786"`` (or
``crlb ... --scheduler tcp://host:8786`` from the command line): start a
scheduler (``dask scheduler``) and workers (``dask worker tcp://host:8786
--nthreads 1``) on the machines, with crlb installed in each worker's environment.
"""

from __future__ import annotations

import argparse
import os
import time

for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS"):
    os.environ[var] = "1"  # inherited by the worker processes

from distributed import Client, LocalCluster  # noqa: E402

from crlb.scaling import deployment_bounds_task  # noqa: E402
from crlb.sweep import run_sweep  # noqa: E402


def study(client: Client, n: int, replicates: int):
    t = time.perf_counter()
    ds = run_sweep(
        deployment_bounds_task,
        {"n_agents": [n]},
        replicates=replicates,
        seed=7,
        scheduler=client,
        chunk_size=1,
        quiet=True,
    )
    return time.perf_counter() - t, ds


def timed_on(workers: int, n: int, replicates: int):
    with (
        LocalCluster(
            n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None
        ) as cluster,
        Client(cluster) as client,
    ):
        study(client, 2000, workers)  # warm-up: imports and compiled-kernel cache in each worker
        return study(client, n, replicates)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="8 deployments of 2e4 agents")
    args = parser.parse_args()
    n, reps = (20_000, 8) if args.quick else (100_000, 20)
    t1, one = timed_on(1, n, reps)
    t2, two = timed_on(2, n, reps)
    same = one.drop_attrs().identical(two.drop_attrs())
    print(
        f"{reps} deployments of N = {n}: 1 worker {t1:.1f} s, 2 workers {t2:.1f} s, "
        f"speed-up {t1 / t2:.2f}x (target >= 1.7x); results identical: {same}"
    )
    print(
        f"mean RMSE bound over deployments: "
        f"{float(one['mean_rmse_localizable'].mean()):.4g} (field units)"
    )


if __name__ == "__main__":
    main()
