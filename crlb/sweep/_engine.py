"""Deterministic, resumable, parallel parameter sweeps (Monte Carlo studies).

A *study* is a function ``task(params, rng) -> {name: value}`` evaluated at
every point of a parameter grid, ``replicates`` times per point, each time with
its own random generator. :func:`run_sweep` runs it serially, on local worker
processes or on a Dask cluster, and returns an :class:`xarray.Dataset` with
one dimension per grid parameter, a ``replicate`` dimension, and one data
variable per name the task returns; :func:`summarize` reduces it to the mean
and the standard error of the mean per grid point.

>>> from crlb.sweep import gaussian_mean_task, run_sweep, summarize
>>> ds = run_sweep(gaussian_mean_task, {"n": [4, 16], "sigma": [0.5, 2.0]},
...                replicates=400, seed=1, workers=1, quiet=True)
>>> ds.sq_error.dims
('n', 'sigma', 'replicate')
>>> s = summarize(ds)
>>> # the sample mean attains the CRLB sigma^2 / n: the Monte Carlo mean of its
>>> # squared error lies within 4 standard errors of it (z ~ N(0, 1) per point)
>>> z = (s.sq_error_mean - s.sigma**2 / s.n) / s.sq_error_sem
>>> bool((abs(z) < 4).all())
True

Seeds. Unit ``(point, replicate)`` draws from
``np.random.default_rng(unit_seed(point, replicate, seed=seed))``, a
:class:`numpy.random.SeedSequence` with the root ``seed`` as entropy and a
spawn key made of a hash of the point's parameter values and the replicate
index. A result therefore depends on nothing but the root seed, the parameter
values and the replicate index: not on the number of workers, the chunking,
the order of completion, the other points of the grid or its order, nor on how
many replicates were run before (adding replicates extends a study without
changing the ones already computed). ``1`` and ``1.0`` are the same point.
With ``common_random_numbers=True`` the spawn key is the replicate index
alone: every point of the grid sees the same random draws, which reduces the
variance of differences between points (for curves and for bisection).

Storage. With ``store=DIR`` every completed chunk of units is written to
``DIR/units/`` as it arrives (atomically: a kill loses at most the units in
flight) and the final dataset to ``DIR/result.nc``. Running a sweep again with
the same store computes only the units it does not hold yet, from any grid
that shares points with earlier runs. ``DIR/study.json`` records the task's
name (its :func:`~crlb.sweep.task` name, else ``module:qualname``), the root
seed, the user's ``version`` string and the seeding scheme; a store of another
study is refused (``overwrite=True`` discards it). Change ``version`` when the
task's code changes in a way that changes results; give a long-lived task a
stable name with :func:`~crlb.sweep.task` so that moving it keeps its stores.
After a kill (even ``kill -9``) a run with the same store computes only the
missing units, and the result is bit-identical to an uninterrupted run. An
unreadable chunk file is set aside and its units computed again; two chunk
files with different values for one unit are refused (:class:`SweepError`
naming both); a store that cannot be written is read, and what is computed is
returned but not saved (a :class:`SweepStoreWarning` says so). A store is
trusted input: a chunk file forged with valid checksums is not detected.

Parallelism. The task must be a top-level function of an importable module
(it is pickled by reference for worker processes; Dask pickles functions
defined in ``__main__`` by value but imports everything else on the workers,
so the task's package must be installed there). ``workers=None`` uses every
usable local core; ``workers=1`` runs in-process (for debugging); no more
processes start than units still to compute, nor more than
:data:`~crlb.sweep.WORKERS_PER_CPU` per usable CPU (a larger request is
reduced, with a :class:`~crlb.errors.SweepWorkersWarning`), and they exit when
the process that started them dies, even by ``kill -9``. ``scheduler=`` runs
on Dask (``pip install 'crlb[dask]'``). Worker processes use the BLAS threads
numpy starts; for tasks dominated by large dense linear algebra set
``OMP_NUM_THREADS=1`` before starting Python (Dask's workers do so already).

Errors. A task that raises stops the sweep with a :class:`SweepError` naming
the grid point, the replicate and the seed; the units completed before it stay
in the store. Grids and arguments are checked before anything runs
(:class:`~crlb.errors.InvalidParameterError`); a task may declare the
parameter names it accepts in an attribute ``sweep_parameters``.
"""

from __future__ import annotations

import concurrent.futures as cf
import math
import os
import pickle
import warnings
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from crlb._lib.progress import progress_bar
from crlb._lib.validate import integer
from crlb.errors import CrlbError, InvalidParameterError, SweepError, SweepWorkersWarning

from ._assemble import Results, dataset, load
from ._executors import Dask, Params, Processes, Serial, Task, run_chunk, spawn_key
from ._grid import Grid, make_grid
from ._store import FORMAT, Store, SweepStoreWarning
from ._task import check_parameters, task_name
from ._workers import usable_cpus, worker_count

if TYPE_CHECKING:
    import xarray as xr

__all__ = ["run_sweep"]

_CHUNK_SECONDS = 0.25  # target compute time of an automatic chunk: <2% overhead, small losses


# ---------------------------------------------------------------------- run_sweep


def run_sweep(
    task: Task,
    grid: Mapping[str, Sequence[Any]] | Sequence[Mapping[str, Any]],
    *,
    replicates: int = 1,
    seed: int | None = 0,
    store: str | os.PathLike[str] | None = None,
    workers: int | None = None,
    scheduler: Any = None,
    chunk_size: int | None = None,
    quiet: bool = False,
    version: str = "",
    dims: Mapping[str, Sequence[str]] | None = None,
    common_random_numbers: bool = False,
    overwrite: bool = False,
) -> xr.Dataset:
    """Run ``task`` at every grid point ``replicates`` times; results as an xarray Dataset.

    Parameters
    ----------
    task : callable
        ``task(params, rng) -> {name: value}``: ``params`` a dict of one grid
        point, ``rng`` a :class:`numpy.random.Generator` (the task's only
        source of randomness); values are real numbers, booleans or real
        arrays of a fixed shape. A top-level function of an importable module
        for ``workers > 1`` and Dask. If it has an attribute
        ``sweep_parameters`` (the names it accepts), other grid names raise.
        Stores and results record its :func:`~crlb.sweep.task` name, else
        its ``module:qualname``.
    grid : dict or list of dict
        ``{name: [values]}`` (the Cartesian product, one dimension per name)
        or ``[{name: value}, ...]`` (explicit points along a ``point``
        dimension). Values are numbers, booleans or strings.
    replicates : int
        Units per grid point (>= 1).
    seed : int or None
        Root seed (>= 0); None draws fresh entropy (recorded in the result's
        ``sweep_seed`` attribute) and cannot be used with ``store``.
    store : path, optional
        Directory of resumable results (see the module docstring).
    workers : int, optional
        Local worker processes; None: every usable core; 1: in-process. Never
        more processes start than units (or chunks of ``chunk_size``) still to
        compute, nor more than :data:`WORKERS_PER_CPU` (4) per usable CPU
        (beyond that, with a :class:`~crlb.errors.SweepWorkersWarning`).
    scheduler : str or distributed.Client, optional
        Run on Dask: a scheduler address (``"tcp://host:port"``, connected
        and closed here) or a Client (left open). Excludes ``workers``.
    chunk_size : int, optional
        Units per submission. None: adaptive (about 0.25 s of work per chunk,
        smaller near the end). Results do not depend on it.
    quiet : bool
        No progress bar (one is shown on a terminal for sweeps over a second).
    version : str
        Your version of the task, recorded in the store's fingerprint.
    dims : dict, optional
        Dimension names of array outputs, ``{name: ("agent",)}``; default
        ``("<name>_dim0", ...)``.
    common_random_numbers : bool
        Give every grid point the same seeds (seed depends on the replicate only).
    overwrite : bool
        Discard what ``store`` holds instead of refusing a different study.

    Returns
    -------
    xarray.Dataset
        Dimensions ``(*grid parameters or "point", "replicate", *output
        dims)``, one data variable per output, coordinates for the parameters
        and ``replicate``, attributes ``sweep_task``, ``sweep_seed``,
        ``sweep_version``, ``sweep_common_random_numbers``, ``sweep_format``.

    Raises
    ------
    InvalidParameterError
        Bad grid (empty, not lists, unknown or reserved names, duplicate
        points, unsupported values), bad arguments (``workers`` not an
        integer >= 1, ...), a store of another study, or a store path that is
        a file or cannot be created. All checked before any unit runs.
    SweepError
        The task raised or returned an invalid result (the message names the
        point, the replicate and the seed), or the backend failed. Completed
        units are already in ``store``. Also when two chunk files of the
        store hold different values for one unit (the message names them).

    Warns
    -----
    SweepWorkersWarning
        ``workers`` above :data:`~crlb.sweep.WORKERS_PER_CPU` per usable CPU
        (fewer processes are started).
    SweepStoreWarning
        A chunk file is unreadable (its units are computed again), or the
        store cannot be written (what is computed is returned, not saved).
    ImportError
        xarray (or, with ``scheduler``, distributed) is not installed.

    Notes
    -----
    Unit ``(params, r)`` receives
    ``np.random.default_rng(unit_seed(params, r, seed=seed))``: see
    :func:`unit_seed`. Results are identical for any ``workers``,
    ``scheduler``, ``chunk_size``, grid order or number of earlier replicates.

    Examples
    --------
    >>> from crlb.sweep import gaussian_mean_task, run_sweep
    >>> ds = run_sweep(gaussian_mean_task, [{"n": 2, "sigma": 1.0}, {"n": 8, "sigma": 0.5}],
    ...                replicates=3, workers=1, quiet=True)
    >>> dict(ds.sizes)
    {'point': 2, 'replicate': 3}
    """
    plan = _plan(
        task,
        grid,
        replicates=replicates,
        seed=seed,
        store=store,
        workers=workers,
        scheduler=scheduler,
        chunk_size=chunk_size,
        version=version,
        common_random_numbers=common_random_numbers,
    )
    st = Store(store, plan.study, overwrite=overwrite) if store is not None else None
    results = Results(len(plan.grid.points), plan.replicates)
    if st is not None:
        load(st, plan.grid, results)
    todo = np.argwhere(~results.done)  # (point, replicate) pairs, point-major
    if st is not None and not st.writable and len(todo):
        st.read_only_warning(len(todo), "is read-only", stacklevel=2)
    if len(todo):
        _compute(task, plan, todo, results, st, scheduler, quiet)
    if not results.done.all():  # pragma: no cover - a bug, not a user error
        raise CrlbError("internal error: run_sweep finished with missing units")
    ds = dataset(plan.grid, results, dict(dims or {}), plan.attrs)
    if st is not None and st.writable:
        _write_result(st, ds)
    return ds


@dataclass(frozen=True, eq=False)
class _Plan:
    """A sweep's checked arguments: what is run, with which seeds, on how many workers."""

    name: str  # the task's name in the store's fingerprint
    grid: Grid
    replicates: int
    entropy: int  # the root seed
    common_random_numbers: bool
    version: str
    workers: int
    chunk_size: int | None  # None: adaptive

    @property
    def study(self) -> dict[str, Any]:
        """The fingerprint of the study in a store's ``study.json``."""
        return {
            "format": FORMAT,
            "task": self.name,
            "seed": str(self.entropy),
            "version": self.version,
            "common_random_numbers": self.common_random_numbers,
        }

    @property
    def attrs(self) -> dict[str, Any]:
        """The attributes of the result dataset."""
        return {
            "sweep_task": self.name,
            "sweep_seed": str(self.entropy),
            "sweep_version": self.version,
            "sweep_common_random_numbers": int(self.common_random_numbers),
            "sweep_format": FORMAT,
        }


def _plan(
    task: Task,
    grid: Any,
    *,
    replicates: int,
    seed: int | None,
    store: Any,
    workers: int | None,
    scheduler: Any,
    chunk_size: int | None,
    version: str,
    common_random_numbers: bool,
) -> _Plan:
    """Check every argument of :func:`run_sweep` before anything runs."""
    if not callable(task):
        raise InvalidParameterError(f"task must be callable, got {task!r}")
    g = make_grid(grid)
    check_parameters(task, g.names)
    n_rep = integer("replicates", replicates, minimum=1)
    if seed is None:
        if store is not None:
            raise InvalidParameterError("a store needs a fixed seed: pass seed=<int>, not None")
        entropy = int(np.random.SeedSequence().entropy)  # type: ignore[arg-type]
    else:
        entropy = integer("seed", seed, minimum=0)
    if scheduler is not None and workers is not None:
        raise InvalidParameterError(
            "give workers= (local processes) or scheduler= (Dask), not both"
        )
    n_workers = usable_cpus() if workers is None else integer("workers", workers, minimum=1)
    fixed_chunk = None if chunk_size is None else integer("chunk_size", chunk_size, minimum=1)
    if not isinstance(version, str):
        raise InvalidParameterError(f"version must be a string, got {version!r}")
    crn = bool(common_random_numbers)
    return _Plan(task_name(task), g, n_rep, entropy, crn, version, n_workers, fixed_chunk)


def _compute(
    task: Task,
    plan: _Plan,
    todo: np.ndarray,
    results: Results,
    st: Store | None,
    scheduler: Any,
    quiet: bool,
) -> None:
    """Run the units ``todo`` on the backend the plan asks for, into ``results`` and ``st``."""
    if scheduler is None and plan.workers > 1:
        try:
            pickle.dumps(task)
        except Exception as exc:
            raise InvalidParameterError(
                f"task {plan.name} cannot be sent to worker processes ({exc}); define it at the "
                "top level of an importable module, or pass workers=1"
            ) from exc
    backend = _backend(plan, scheduler, _processes(plan, scheduler, len(todo)))
    total, initial = results.done.size, int(results.done.sum())
    try:
        _Driver(task, plan, todo, results, st, backend).run(
            lambda: progress_bar(
                total,
                initial=initial,
                desc=plan.name.rsplit(":")[-1],
                unit="unit",
                show=False if quiet else None,
                delay=1.0,
            )
        )
    finally:
        backend.close()


def _processes(plan: _Plan, scheduler: Any, n_units: int) -> int:
    """Local worker processes for ``n_units`` units (:func:`~crlb.sweep._workers.worker_count`)."""
    if scheduler is not None:
        return 0
    n, why = worker_count(plan.workers, math.ceil(n_units / (plan.chunk_size or 1)))
    if why is not None:
        warnings.warn(f"run_sweep: {why}", SweepWorkersWarning, stacklevel=4)
    return n


def _backend(plan: _Plan, scheduler: Any, processes: int) -> Serial:
    if scheduler is not None:
        try:
            return Dask(scheduler)
        except OSError as exc:
            msg = f"cannot connect to the Dask scheduler at {scheduler!r}: {exc}"
            raise SweepError(msg) from exc
    return Processes(processes) if processes > 1 else Serial()


def _write_result(st: Store, ds: xr.Dataset) -> None:
    try:
        st.write_result(ds)
    except Exception as exc:  # the units are stored and the dataset is here: do not lose it
        warnings.warn(
            f"sweep store: could not write {st.root / 'result.nc'} "
            f"({type(exc).__name__}: {exc}); every unit is saved in the store's units/ and "
            "run_sweep returns the dataset",
            SweepStoreWarning,
            stacklevel=3,
        )


# ---------------------------------------------------------------------- the driver loop


class _Driver:
    """Submits chunks of ``todo`` through ``backend``, stores and assembles what returns."""

    def __init__(
        self,
        task: Task,
        plan: _Plan,
        todo: np.ndarray,
        results: Results,
        st: Store | None,
        backend: Serial,
    ) -> None:
        self.task, self.plan, self.todo = task, plan, todo
        self.results, self.st, self.backend = results, st, backend
        self.pos = 0  # units of todo submitted so far
        self.saved = 0  # units of todo written to the store
        self.per_unit: float | None = None  # seconds per unit, measured on the workers
        self.bar: Any = None

    def next_chunk(self) -> np.ndarray | None:
        remaining = len(self.todo) - self.pos
        if remaining <= 0:
            return None
        if self.plan.chunk_size is not None:
            size = self.plan.chunk_size
        elif self.per_unit is None:
            size = 1  # probe the cost of a unit first
        else:  # guided self-scheduling, capped by the target chunk duration
            size = max(1, math.ceil(remaining / (2 * self.backend.slots)))
            size = min(size, max(1, int(_CHUNK_SECONDS / max(self.per_unit, 1e-9))))
        chunk = self.todo[self.pos : self.pos + size]
        self.pos += len(chunk)
        return chunk

    def submit(self, chunk: np.ndarray) -> Any:
        g, plan = self.plan.grid, self.plan
        units = [(g.points[p], g.keys[p], int(r)) for p, r in chunk]
        return self.backend.submit(
            run_chunk,
            self.task,
            plan.entropy,
            plan.common_random_numbers,
            units,
            self.backend.portable,
        )

    def collect(self, fut: Any, chunk: np.ndarray) -> SweepError | None:
        """Store and assemble the units a chunk completed; the error of its failure, if any."""
        g, name = self.plan.grid, self.plan.name
        try:
            outputs, n_done, seconds, failure = fut.result()
        except Exception as exc:
            return _backend_error(exc, name, g.points[chunk[0][0]], int(chunk[0][1]), len(chunk))
        if n_done:
            part = chunk[:n_done]
            self.results.add(part[:, 0], part[:, 1], outputs, f"point {g.points[part[0][0]]}")
            self.save(part, outputs)
            rate = seconds / n_done
            self.per_unit = rate if self.per_unit is None else 0.5 * (self.per_unit + rate)
            if self.bar is not None:
                self.bar.update(n_done)
        if failure is None:
            return None
        p, r = (int(x) for x in chunk[failure[0]])
        return _task_error(failure, self.plan, g.points[p], g.keys[p], r, self.st)

    def save(self, part: np.ndarray, outputs: dict[str, np.ndarray]) -> None:
        """Write the completed units ``part`` to the store, if it can still be written."""
        st, keys = self.st, self.plan.grid.keys
        if st is None or not st.writable:
            return
        try:
            st.write_chunk([keys[p] for p in part[:, 0]], part[:, 1].tolist(), outputs)
        except OSError as exc:  # the disk filled up, the directory became read-only...
            why = f"cannot be written any more ({type(exc).__name__}: {exc.strerror or exc})"
            st.read_only_warning(len(self.todo) - self.saved, why, stacklevel=6)
            return
        self.saved += len(part)

    def run(self, make_bar: Callable[[], Any]) -> None:
        pending: dict[Any, np.ndarray] = {}
        error: SweepError | None = None
        try:
            while True:
                while error is None and len(pending) < self.backend.window:
                    chunk = self.next_chunk()
                    if chunk is None:
                        break
                    pending[self.submit(chunk)] = chunk
                if self.bar is None:  # after the first submission: workers fork before its thread
                    self.bar = make_bar()
                if not pending:
                    break
                done, _ = self.backend.wait(pending)
                for fut in done:
                    failed = self.collect(fut, pending.pop(fut))
                    error = error or failed  # report the first failure
                if error is not None:
                    for fut in self.backend.abort(list(pending)):  # already running: keep them
                        cf.wait([fut])
                        self.collect(fut, pending[fut])
                    raise error
        finally:
            if self.bar is not None:
                self.bar.close()


# ---------------------------------------------------------------------- errors


def _task_error(
    failure: tuple[int, BaseException, str, bool],
    plan: _Plan,
    params: Params,
    key: str,
    rep: int,
    st: Store | None,
) -> SweepError:
    _, exc, tb, invalid = failure
    name, entropy = plan.name, plan.entropy
    seq = np.random.SeedSequence(entropy, spawn_key=spawn_key(key, rep, plan.common_random_numbers))
    what = "returned an invalid result" if invalid else "raised"
    msg = (
        f"task {name} {what} at point {params}, replicate {rep} "
        f"(seed np.random.SeedSequence({entropy}, spawn_key={seq.spawn_key})): "
        f"{type(exc).__name__}: {exc}"
    )
    if st is not None:
        msg += f"; the units completed so far are kept in {st.root}"
    err = SweepError(msg, params=dict(params), replicate=rep, seed=seq)
    if tb:  # raised in another process: show where
        err.add_note("traceback in the worker:\n" + tb.rstrip())
    err.__cause__ = exc
    return err


def _backend_error(exc: BaseException, name: str, params: Params, rep: int, n: int) -> SweepError:
    hint = ""
    if isinstance(exc, ImportError | AttributeError | pickle.UnpicklingError):
        hint = f"; the workers must be able to import the task {name} (install its package there)"
    if isinstance(exc, cf.process.BrokenProcessPool):
        hint = "; a worker process died (killed, out of memory or crashed)"
    err = SweepError(
        f"the backend failed running {n} unit(s) of task {name} from point {params}, "
        f"replicate {rep}: {type(exc).__name__}: {exc}{hint}",
        params=dict(params),
        replicate=rep,
    )
    err.__cause__ = exc
    return err
