"""One engine for every Monte Carlo study: a task, a grid, replicates, a root seed.

:func:`run_sweep` runs ``task(params, rng) -> dict`` over a parameter grid with
deterministic per-unit seeds, resumable on-disk stores (:class:`Store`) and
local or Dask executors; :func:`summarize` reduces the replicates.
"""

from ._engine import (
    SweepError,
    add_sweep_arguments,
    gaussian_mean_task,
    run_sweep,
    summarize,
    sweep_options,
    unit_seed,
)
from ._store import FORMAT, Chunk, Store, SweepStoreWarning, canonical_json

__all__ = [
    "FORMAT",
    "Chunk",
    "Store",
    "SweepError",
    "SweepStoreWarning",
    "add_sweep_arguments",
    "canonical_json",
    "gaussian_mean_task",
    "run_sweep",
    "summarize",
    "sweep_options",
    "unit_seed",
]
