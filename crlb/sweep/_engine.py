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
qualified name, the root seed, the user's ``version`` string and the seeding
scheme; a store of another study is refused (``overwrite=True`` discards it).
Change ``version`` when the task's code changes in a way that changes results.

Parallelism. The task must be a top-level function of an importable module
(it is pickled by reference for worker processes; Dask pickles functions
defined in ``__main__`` by value but imports everything else on the workers,
so the task's package must be installed there). ``workers=None`` uses every
local core; ``workers=1`` runs in-process (for debugging); ``scheduler=`` runs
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

import argparse
import concurrent.futures as cf
import itertools
import math
import numbers
import os
import pickle
import sys
import warnings
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from crlb._lib.validate import integer
from crlb.errors import CrlbError, InvalidParameterError, SweepError

from ._executors import Dask, Params, Processes, Serial, Task, run_chunk, spawn_key
from ._store import FORMAT, Store, SweepStoreWarning, canonical_json

if TYPE_CHECKING:
    import xarray as xr

__all__ = [
    "SweepError",
    "SweepStoreWarning",
    "add_sweep_arguments",
    "gaussian_mean_task",
    "run_sweep",
    "summarize",
    "sweep_options",
    "unit_seed",
]

_RESERVED = ("replicate", "point")
_CHUNK_SECONDS = 0.25  # target compute time of an automatic chunk: <2% overhead, small losses


# ---------------------------------------------------------------------- a built-in task


def gaussian_mean_task(params: Mapping[str, Any], rng: np.random.Generator) -> dict[str, float]:
    """Squared error of the sample mean of ``n`` Gaussian samples (a tiny example study).

    Parameters
    ----------
    params : mapping
        ``n`` (int, number of samples) and ``sigma`` (float, noise standard
        deviation [m]).
    rng : numpy.random.Generator
        Source of the samples.

    Returns
    -------
    dict
        ``error`` [m]: the sample mean minus the true location 0;
        ``sq_error`` [m^2]: its square, whose expectation is the CRLB
        :math:`\\sigma^2 / n` (the sample mean is efficient).
    """
    x = rng.normal(0.0, params["sigma"], size=params["n"])
    err = float(x.mean())
    return {"error": err, "sq_error": err * err}


gaussian_mean_task.sweep_parameters = ("n", "sigma")  # type: ignore[attr-defined]


# ---------------------------------------------------------------------- grids and seeds


def _canonical_value(name: str, v: Any) -> bool | int | float | str:
    """A grid value as a plain Python scalar, or an error naming it."""
    if isinstance(v, bool | np.bool_):
        return bool(v)
    if isinstance(v, numbers.Integral):
        return int(v)
    if isinstance(v, numbers.Real):
        f = float(v)
        if not math.isfinite(f):
            raise InvalidParameterError(f"grid parameter {name!r} has non-finite value {v!r}")
        return f
    if isinstance(v, str):
        return str(v)
    raise InvalidParameterError(
        f"grid parameter {name!r} has value {v!r} of type {type(v).__name__}; sweep "
        "parameters are numbers, booleans or strings (build objects such as noise "
        "models inside the task from them)"
    )


def _kind(v: bool | int | float | str) -> str:
    return "bool" if isinstance(v, bool) else "str" if isinstance(v, str) else "number"


def _point_key(point: Mapping[str, Any]) -> str:
    """Canonical JSON of a point; integral floats hash like ints (1.0 is 1)."""
    norm = {
        k: int(v) if isinstance(v, float) and v.is_integer() and abs(v) < 2**63 else v
        for k, v in point.items()
    }
    return canonical_json(norm)


def unit_seed(
    params: Mapping[str, Any],
    replicate: int,
    *,
    seed: int = 0,
    common_random_numbers: bool = False,
) -> np.random.SeedSequence:
    """The seed of one unit of a sweep: ``default_rng`` of it is what the task receives.

    Parameters
    ----------
    params : mapping
        The grid point (parameter name -> number, boolean or string).
    replicate : int
        Replicate index (0-based).
    seed : int
        Root seed of the sweep (``ds.attrs["sweep_seed"]`` of a result).
    common_random_numbers : bool
        As in :func:`run_sweep`: the seed then ignores ``params``.

    Returns
    -------
    numpy.random.SeedSequence
        ``SeedSequence(seed, spawn_key=(h0, h1, h2, h3, replicate))`` where
        ``h`` are the first 16 bytes of the SHA-256 of the point's canonical
        JSON, or ``spawn_key=(replicate,)`` with common random numbers.

    Examples
    --------
    >>> from crlb.sweep import unit_seed
    >>> a = unit_seed({"n": 4, "sigma": 0.5}, 3, seed=1)
    >>> a.spawn_key == unit_seed({"sigma": 0.5, "n": 4.0}, 3, seed=1).spawn_key
    True
    """
    point = {str(k): _canonical_value(str(k), v) for k, v in params.items()}
    rep = integer("replicate", replicate, minimum=0)
    entropy = integer("seed", seed, minimum=0)
    return np.random.SeedSequence(
        entropy, spawn_key=spawn_key(_point_key(point), rep, common_random_numbers)
    )


@dataclass(frozen=True)
class _Grid:
    """Normalized grid: points in order, their keys, and how to lay them out."""

    names: tuple[str, ...]
    points: tuple[Params, ...]
    keys: tuple[str, ...]
    dims: tuple[str, ...]  # the parameter names (Cartesian) or ("point",)
    shape: tuple[int, ...]
    coords: dict[str, Any]


def _values(name: str, values: Any) -> list[bool | int | float | str]:
    if isinstance(values, str | bytes | Mapping | set | frozenset) or not isinstance(
        values, Sequence | np.ndarray | range
    ):
        hint = " (a set has no order)" if isinstance(values, set | frozenset) else ""
        raise InvalidParameterError(
            f"grid[{name!r}] must be a list of values{hint}, got {values!r}"
        )
    if isinstance(values, np.ndarray) and values.ndim != 1:
        raise InvalidParameterError(f"grid[{name!r}] must be 1-D, got shape {values.shape}")
    out = [_canonical_value(name, v) for v in values]
    if not out:
        raise InvalidParameterError(f"grid[{name!r}] is an empty list: give at least one value")
    kinds = {_kind(v) for v in out}
    if len(kinds) > 1:
        raise InvalidParameterError(
            f"grid[{name!r}] mixes {' and '.join(sorted(kinds))} values: {out!r}"
        )
    return out


def _check_name(name: Any) -> str:
    if not isinstance(name, str) or not name:
        raise InvalidParameterError(f"grid parameter names must be non-empty strings, got {name!r}")
    if name in _RESERVED:
        raise InvalidParameterError(f"grid parameter name {name!r} is reserved by run_sweep")
    return name


def _make_grid(grid: Any) -> _Grid:
    if isinstance(grid, Mapping):
        if not grid:
            raise InvalidParameterError(
                "grid is empty: give at least one parameter and its values, e.g. {'n': [10]}"
            )
        names = tuple(_check_name(n) for n in grid)
        values = [_values(n, grid[n]) for n in names]
        points = tuple(dict(zip(names, combo)) for combo in itertools.product(*values))
        dims, shape = names, tuple(len(v) for v in values)
        coords: dict[str, Any] = {n: np.asarray(v) for n, v in zip(names, values)}
    elif isinstance(grid, Sequence) and not isinstance(grid, str | bytes):
        if not grid:
            raise InvalidParameterError("grid is an empty list of points")
        first = grid[0]
        if not isinstance(first, Mapping) or not first:
            raise InvalidParameterError(
                f"grid[0] must be a non-empty dict of parameters, got {first!r}"
            )
        names = tuple(_check_name(n) for n in first)
        pts = []
        for i, p in enumerate(grid):
            if not isinstance(p, Mapping) or set(p) != set(names):
                raise InvalidParameterError(
                    f"grid[{i}] = {p!r} must be a dict with the parameters of grid[0]: {names}"
                )
            pts.append({n: _canonical_value(n, p[n]) for n in names})
        for n in names:
            kinds = {_kind(p[n]) for p in pts}
            if len(kinds) > 1:
                raise InvalidParameterError(
                    f"grid parameter {n!r} mixes {' and '.join(sorted(kinds))} values"
                )
        points = tuple(pts)
        dims, shape = ("point",), (len(points),)
        coords = {n: ("point", np.asarray([p[n] for p in points])) for n in names}
    else:
        raise InvalidParameterError(
            f"grid must be a dict of parameter -> list of values or a list of dicts, got {grid!r}"
        )
    keys = tuple(_point_key(p) for p in points)
    if len(set(keys)) != len(keys):
        seen: dict[str, int] = {}
        for i, k in enumerate(keys):
            if k in seen:
                raise InvalidParameterError(
                    f"grid has the point {points[i]} twice (points {seen[k]} and {i})"
                )
            seen[k] = i
    return _Grid(names, points, keys, dims, shape, coords)


def _task_name(task: Any) -> str:
    mod, qual = getattr(task, "__module__", None), getattr(task, "__qualname__", None)
    if isinstance(mod, str) and isinstance(qual, str):
        return f"{mod}:{qual}"
    return repr(task)


# ---------------------------------------------------------------------- assembling results


class _Results:
    """Output arrays of shape (points, replicates, ...) filled as units arrive."""

    def __init__(self, n_points: int, replicates: int) -> None:
        self.done = np.zeros((n_points, replicates), dtype=bool)
        self.data: dict[str, np.ndarray] = {}

    def add(
        self, pidx: np.ndarray, ridx: np.ndarray, outputs: Mapping[str, np.ndarray], where: str
    ):
        if not self.data:
            n_p, n_r = self.done.shape
            self.data = {n: np.zeros((n_p, n_r, *a.shape[1:]), a.dtype) for n, a in outputs.items()}
        if set(outputs) != set(self.data):
            raise SweepError(
                f"{where} has outputs {sorted(outputs)} but other units have {sorted(self.data)}"
                "; if the task changed, pass a new version= (or overwrite=True)"
            )
        for name, a in outputs.items():
            target = self.data[name]
            if a.shape[1:] != target.shape[2:]:
                raise SweepError(
                    f"{where}: output {name!r} has shape {a.shape[1:]} but {target.shape[2:]} "
                    "at other units; an output must have the same shape at every grid point"
                )
            dtype = np.result_type(target.dtype, a.dtype)
            if dtype != target.dtype:
                target = self.data[name] = target.astype(dtype)
            target[pidx, ridx] = a
        self.done[pidx, ridx] = True


def _xarray() -> Any:
    try:
        import xarray
    except ImportError as exc:
        raise ImportError("crlb.sweep returns xarray Datasets: pip install xarray") from exc
    return xarray


def _dataset(
    grid: _Grid,
    results: _Results,
    dims: Mapping[str, Sequence[str]],
    attrs: dict[str, Any],
) -> xr.Dataset:
    xr_ = _xarray()
    unknown = set(dims) - set(results.data)
    if unknown:
        raise InvalidParameterError(
            f"dims names outputs the task does not return: {sorted(unknown)} "
            f"(it returns {list(results.data)})"
        )
    lead = (*grid.dims, "replicate")
    n_rep = results.done.shape[1]
    data_vars = {}
    for name, arr in results.data.items():
        if name in grid.names or name in _RESERVED:
            raise SweepError(f"task output {name!r} has the name of a dimension of the sweep")
        extra = arr.shape[2:]
        odims = tuple(dims.get(name, [f"{name}_dim{k}" for k in range(len(extra))]))
        if len(odims) != len(extra) or set(odims) & set(lead):
            raise InvalidParameterError(
                f"dims[{name!r}] = {odims} must name the {len(extra)} axes of output {name!r} "
                f"(shape {extra}) with names other than {lead}"
            )
        data_vars[name] = ((*lead, *odims), arr.reshape(*grid.shape, n_rep, *extra))
    coords = {**grid.coords, "replicate": np.arange(n_rep)}
    return xr_.Dataset(data_vars, coords=coords, attrs=attrs)


def _progress(total: int, initial: int, desc: str, quiet: bool) -> Any:
    isatty = getattr(sys.stderr, "isatty", None)
    if quiet or isatty is None or not isatty():
        return None
    try:
        from tqdm import tqdm
    except ImportError:  # the progress bar is a convenience
        return None
    return tqdm(total=total, initial=initial, desc=desc, unit="unit", delay=1.0, file=sys.stderr)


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
        Local worker processes; None: every core; 1: in-process.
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
        points, unsupported values), bad arguments, or a store of another study.
    SweepError
        The task raised or returned an invalid result (the message names the
        point, the replicate and the seed), or the backend failed. Completed
        units are already in ``store``.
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
    if not callable(task):
        raise InvalidParameterError(f"task must be callable, got {task!r}")
    g = _make_grid(grid)
    accepted = getattr(task, "sweep_parameters", None)
    if accepted is not None:
        unknown = [n for n in g.names if n not in accepted]
        if unknown:
            raise InvalidParameterError(
                f"task {_task_name(task)} does not take parameter(s) "
                f"{', '.join(map(repr, unknown))}; it takes: {', '.join(map(str, accepted))}"
            )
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
    n_workers = _default_workers() if workers is None else integer("workers", workers, minimum=1)
    fixed_chunk = None if chunk_size is None else integer("chunk_size", chunk_size, minimum=1)
    if not isinstance(version, str):
        raise InvalidParameterError(f"version must be a string, got {version!r}")
    dims = dict(dims or {})
    crn = bool(common_random_numbers)
    name = _task_name(task)
    study = {
        "format": FORMAT,
        "task": name,
        "seed": str(entropy),
        "version": version,
        "common_random_numbers": crn,
    }
    attrs = {
        "sweep_task": name,
        "sweep_seed": str(entropy),
        "sweep_version": version,
        "sweep_common_random_numbers": int(crn),
        "sweep_format": FORMAT,
    }

    st = Store(store, study, overwrite=overwrite) if store is not None else None
    results = _Results(len(g.points), n_rep)
    if st is not None:
        _load(st, g, results)
    todo = np.argwhere(~results.done)  # (point, replicate) pairs, point-major
    if len(todo) and scheduler is None and n_workers > 1:
        try:
            pickle.dumps(task)
        except Exception as exc:
            raise InvalidParameterError(
                f"task {name} cannot be sent to worker processes ({exc}); define it at the top "
                "level of an importable module, or pass workers=1"
            ) from exc

    if len(todo):
        backend: Serial
        if scheduler is not None:
            try:
                backend = Dask(scheduler)
            except OSError as exc:
                msg = f"cannot connect to the Dask scheduler at {scheduler!r}: {exc}"
                raise SweepError(msg) from exc
        elif n_workers > 1 and len(todo) > (fixed_chunk or 1):
            backend = Processes(n_workers)
        else:
            backend = Serial()
        total, initial = results.done.size, int(results.done.sum())
        try:
            _execute(
                task,
                entropy,
                crn,
                g,
                todo,
                results,
                st,
                backend,
                fixed_chunk,
                lambda: _progress(total, initial, name.rsplit(":")[-1], quiet),
            )
        finally:
            backend.close()
    if not results.done.all():  # pragma: no cover - a bug, not a user error
        raise CrlbError("internal error: run_sweep finished with missing units")
    ds = _dataset(g, results, dims, attrs)
    if st is not None:
        try:
            st.write_result(ds)
        except Exception as exc:  # the units are stored and the dataset is here: do not lose it
            warnings.warn(
                f"sweep store: could not write {st.root / 'result.nc'} "
                f"({type(exc).__name__}: {exc}); the units are in the store and run_sweep "
                "returns the dataset (save it with a netCDF engine that supports its dtypes)",
                SweepStoreWarning,
                stacklevel=2,
            )
    return ds


def _default_workers() -> int:
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not on Linux
        return max(1, os.cpu_count() or 1)


def _load(st: Store, g: _Grid, results: _Results) -> None:
    """Fill ``results`` with the stored units of this grid."""
    index = {k: i for i, k in enumerate(g.keys)}
    n_rep = results.done.shape[1]
    for chunk in st.chunks():
        pidx = np.array([index.get(str(k), -1) for k in chunk.keys], dtype=np.int64)
        ridx = chunk.replicates.astype(np.int64)
        sel = (pidx >= 0) & (ridx < n_rep)
        sel[sel] &= ~results.done[pidx[sel], ridx[sel]]
        if sel.any():
            out = {n: a[sel] for n, a in chunk.outputs.items()}
            results.add(pidx[sel], ridx[sel], out, f"units stored in {chunk.path}")


def _execute(
    task: Task,
    entropy: int,
    crn: bool,
    g: _Grid,
    todo: np.ndarray,
    results: _Results,
    st: Store | None,
    backend: Serial,
    fixed_chunk: int | None,
    make_bar: Callable[[], Any],
) -> None:
    """Submit chunks of ``todo`` through ``backend``, store and assemble what returns."""
    name = _task_name(task)
    bar = None  # made after the first submission: worker processes fork before its thread
    pos = 0
    per_unit: float | None = None  # seconds per unit, measured on the workers
    pending: dict[Any, np.ndarray] = {}
    error: SweepError | None = None

    def next_chunk() -> np.ndarray | None:
        nonlocal pos
        remaining = len(todo) - pos
        if remaining <= 0:
            return None
        if fixed_chunk is not None:
            size = fixed_chunk
        else:  # guided self-scheduling, capped by the target chunk duration
            size = max(1, math.ceil(remaining / (2 * backend.slots)))
            if per_unit is None:
                size = 1  # probe the cost of a unit first
            else:
                size = min(size, max(1, int(_CHUNK_SECONDS / max(per_unit, 1e-9))))
        chunk = todo[pos : pos + size]
        pos += len(chunk)
        return chunk

    def collect(fut: Any, chunk: np.ndarray) -> SweepError | None:
        nonlocal per_unit
        try:
            outputs, n_done, seconds, failure = fut.result()
        except Exception as exc:
            first = g.points[chunk[0][0]]
            return _backend_error(exc, name, first, int(chunk[0][1]), len(chunk))
        if n_done:
            part = chunk[:n_done]
            results.add(part[:, 0], part[:, 1], outputs, f"point {g.points[part[0][0]]}")
            if st is not None:
                st.write_chunk([g.keys[p] for p in part[:, 0]], part[:, 1].tolist(), outputs)
            rate = seconds / n_done
            per_unit = rate if per_unit is None else 0.5 * (per_unit + rate)
            if bar is not None:
                bar.update(n_done)
        if failure is None:
            return None
        p, r = (int(x) for x in chunk[failure[0]])
        return _task_error(failure, name, entropy, crn, g.points[p], g.keys[p], r, st)

    try:
        while True:
            while error is None and len(pending) < backend.window:
                chunk = next_chunk()
                if chunk is None:
                    break
                units = [(g.points[p], g.keys[p], int(r)) for p, r in chunk]
                fut = backend.submit(run_chunk, task, entropy, crn, units, backend.portable)
                pending[fut] = chunk
            if bar is None:
                bar = make_bar()
            if not pending:
                break
            done, _ = backend.wait(pending)
            for fut in done:
                failed = collect(fut, pending.pop(fut))
                error = error or failed  # report the first failure
            if error is not None:
                for fut in backend.abort(list(pending)):  # units already running: keep them
                    cf.wait([fut])
                    collect(fut, pending[fut])
                raise error
    finally:
        if bar is not None:
            bar.close()


def _task_error(
    failure: tuple[int, BaseException, str, bool],
    name: str,
    entropy: int,
    crn: bool,
    params: Params,
    key: str,
    rep: int,
    st: Store | None,
) -> SweepError:
    _, exc, tb, invalid = failure
    seq = np.random.SeedSequence(entropy, spawn_key=spawn_key(key, rep, crn))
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


# ---------------------------------------------------------------------- command line


def add_sweep_arguments(parser: argparse.ArgumentParser, *, seed: int = 0) -> None:
    """Add the options of :func:`run_sweep` to a study's command-line parser.

    Adds ``--workers N``, ``--scheduler ADDRESS``, ``--store DIR``,
    ``--overwrite-store``, ``--seed N`` (default ``seed``) and ``--chunk-size N``
    in an argument group; :func:`sweep_options` turns them back into keywords.

    Examples
    --------
    >>> import argparse
    >>> from crlb.sweep import add_sweep_arguments, sweep_options
    >>> p = argparse.ArgumentParser()
    >>> add_sweep_arguments(p)
    >>> opts = sweep_options(p.parse_args(["--workers", "1", "--seed", "5"]), quiet=True)
    >>> opts["workers"], opts["seed"], opts["store"], opts["quiet"]
    (1, 5, None, True)
    >>> run_sweep_keywords = sorted(opts)  # all of them are run_sweep keywords
    >>> run_sweep_keywords
    ['chunk_size', 'overwrite', 'quiet', 'scheduler', 'seed', 'store', 'workers']
    """
    g = parser.add_argument_group("sweep execution (crlb.sweep)")
    g.add_argument(
        "--workers",
        type=int,
        metavar="N",
        help="local worker processes (default: every core; 1: in-process, for debugging)",
    )
    g.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="run on a Dask cluster, e.g. tcp://host:8786 (pip install 'crlb[dask]')",
    )
    g.add_argument(
        "--store",
        metavar="DIR",
        help="keep completed units in DIR; re-running the command resumes where it stopped",
    )
    g.add_argument(
        "--overwrite-store",
        action="store_true",
        help="discard what --store DIR holds instead of refusing a different study",
    )
    g.add_argument(
        "--seed", type=int, default=seed, metavar="N", help=f"root seed (default {seed})"
    )
    g.add_argument(
        "--chunk-size",
        type=int,
        metavar="N",
        help="units per submission (default: adaptive, about 0.25 s of work)",
    )


def sweep_options(args: argparse.Namespace, *, quiet: bool = False) -> dict[str, Any]:
    """Keywords for :func:`run_sweep` from options added by :func:`add_sweep_arguments`."""
    return {
        "workers": args.workers,
        "scheduler": args.scheduler,
        "store": args.store,
        "overwrite": args.overwrite_store,
        "seed": args.seed,
        "chunk_size": args.chunk_size,
        "quiet": quiet,
    }


# ---------------------------------------------------------------------- summaries


def summarize(ds: xr.Dataset, dim: str = "replicate") -> xr.Dataset:
    """Mean and standard error of the mean of every data variable over ``dim``.

    Parameters
    ----------
    ds : xarray.Dataset
        A result of :func:`run_sweep` (or any dataset with dimension ``dim``).
    dim : str
        The dimension of independent replicates.

    Returns
    -------
    xarray.Dataset
        ``<name>_mean`` and ``<name>_sem`` for every variable with ``dim``
        (booleans give fractions), the coordinates and attributes of ``ds``
        and the attribute ``summarized_replicates`` (the count ``n``). The
        standard error is NaN when ``n < 2``. NaN and inf values propagate
        (an inf gives an inf mean and a NaN standard error).

    Raises
    ------
    InvalidParameterError
        If ``ds`` has no dimension ``dim``.

    Notes
    -----
    :math:`\\bar x = \\frac1n \\sum_i x_i`, :math:`\\mathrm{sem} = s/\\sqrt n` with
    the unbiased sample standard deviation :math:`s` (``ddof=1``).

    Examples
    --------
    >>> import numpy as np, xarray as xr
    >>> from crlb.sweep import summarize
    >>> ds = xr.Dataset({"x": (("a", "replicate"), [[1.0, 3.0], [2.0, 2.0]])})
    >>> s = summarize(ds)
    >>> s.x_mean.values.tolist(), s.x_sem.values.tolist()
    ([2.0, 2.0], [1.0, 0.0])
    """
    xr_ = _xarray()
    if dim not in ds.dims:
        raise InvalidParameterError(
            f"dim={dim!r} is not a dimension of the dataset {tuple(ds.dims)}"
        )
    n = int(ds.sizes[dim])
    out = {}
    with np.errstate(invalid="ignore"):  # inf - inf in the deviations: NaN, documented
        for name, da in ds.data_vars.items():
            if dim not in da.dims:
                continue
            x = da.astype(float)
            mean = x.mean(dim, skipna=False)
            if n >= 2:
                sem = x.std(dim, ddof=1, skipna=False) / math.sqrt(n)
            else:
                sem = xr_.full_like(mean, np.nan)
            out[f"{name}_mean"] = mean
            out[f"{name}_sem"] = sem
    coords = {k: v for k, v in ds.coords.items() if dim not in v.dims}
    return xr_.Dataset(out, coords=coords, attrs={**ds.attrs, "summarized_replicates": n})
