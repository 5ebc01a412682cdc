"""One engine for every Monte Carlo study: a task, a grid, replicates, a root seed.

:func:`run_sweep` runs ``task(params, rng) -> dict`` over a parameter grid with
deterministic per-unit seeds (:func:`unit_seed`), resumable on-disk stores
(:class:`Store`) and local or Dask executors; :func:`summarize` reduces the
replicates. :func:`task` gives a task the stable name its stores record;
:func:`add_sweep_arguments` and :func:`sweep_options` carry the execution
options through a command line; :func:`usable_cpus` and
:data:`WORKERS_PER_CPU` give the cap on local worker processes.
"""

from crlb.errors import SweepError, SweepWorkersWarning

from ._engine import run_sweep
from ._grid import unit_seed
from ._options import add_sweep_arguments, sweep_options
from ._store import FORMAT, Chunk, Store, SweepStoreWarning, canonical_json
from ._summary import summarize
from ._task import gaussian_mean_task, task
from ._workers import WORKERS_PER_CPU, usable_cpus

__all__ = [
    "FORMAT",
    "WORKERS_PER_CPU",
    "Chunk",
    "Store",
    "SweepError",
    "SweepStoreWarning",
    "SweepWorkersWarning",
    "add_sweep_arguments",
    "canonical_json",
    "gaussian_mean_task",
    "run_sweep",
    "summarize",
    "sweep_options",
    "task",
    "unit_seed",
    "usable_cpus",
]
