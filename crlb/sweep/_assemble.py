"""Assembling a sweep's results (private helper of :mod:`crlb.sweep`).

:class:`Results` holds one array per task output, of shape ``(points,
replicates, ...)``, and which units are done; units arrive from a store
(:func:`load`) or from the backends in any order. :func:`dataset` lays the
arrays out as an :class:`xarray.Dataset` on the grid's dimensions.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from crlb.errors import InvalidParameterError, SweepError

from ._grid import RESERVED, Grid
from ._store import Store

if TYPE_CHECKING:
    import xarray as xr

__all__ = ["Results", "dataset", "load", "xarray_module"]


class Results:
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


def xarray_module() -> Any:
    try:
        import xarray
    except ImportError as exc:
        raise ImportError("crlb.sweep returns xarray Datasets: pip install xarray") from exc
    return xarray


def dataset(
    grid: Grid,
    results: Results,
    dims: Mapping[str, Sequence[str]],
    attrs: dict[str, Any],
) -> xr.Dataset:
    xr_ = xarray_module()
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
        if name in grid.names or name in RESERVED:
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


def load(st: Store, g: Grid, results: Results) -> None:
    """Fill ``results`` with the stored units of this grid.

    A unit held by two chunk files must have the same values in both (bit for
    bit, NaN equal to NaN): the results are deterministic, so a difference
    means that the store mixes runs of different code under one ``version``
    (or a file was altered), and no file can be preferred. Such a store is
    refused with a :class:`SweepError` naming both files.
    """
    index = {k: i for i, k in enumerate(g.keys)}
    n_rep = results.done.shape[1]
    source = np.full(results.done.shape, -1, dtype=np.int64)  # which file gave each unit
    paths: list[Any] = []
    for chunk in st.chunks():
        pidx = np.array([index.get(str(k), -1) for k in chunk.keys], dtype=np.int64)
        ridx = chunk.replicates.astype(np.int64)
        rows = np.flatnonzero((pidx >= 0) & (ridx < n_rep))
        if not rows.size:
            continue
        p, r = pidx[rows], ridx[rows]
        again = results.done[p, r]
        where = f"units stored in {chunk.path}"
        if again.any():
            seen = (rows[again], p[again], r[again])
            _check_agree(st, g, results, chunk, seen, source, paths, where)
        new = rows[~again]
        if new.size:
            out = {n: a[new] for n, a in chunk.outputs.items()}
            results.add(pidx[new], ridx[new], out, where)
            source[pidx[new], ridx[new]] = len(paths)
        paths.append(chunk.path)


def _same(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Per unit (first axis): whether two stacks of values are equal, NaN equal to NaN."""
    eq = a == b
    if a.dtype.kind == "f" or b.dtype.kind == "f":
        eq |= np.isnan(a.astype(float)) & np.isnan(b.astype(float))
    return eq.reshape(len(eq), -1).all(axis=1)


def _check_agree(st, g, results, chunk, seen, source, paths, where) -> None:
    """Raise if units of ``chunk`` loaded before from other files differ from those files.

    ``seen`` holds their rows in the chunk and their point and replicate indices.
    """
    rows, pidx, ridx = seen
    if set(chunk.outputs) != set(results.data):
        raise SweepError(
            f"{where} has outputs {sorted(chunk.outputs)} but other units have "
            f"{sorted(results.data)}; if the task changed, pass a new version= (or overwrite=True)"
        )
    for name, a in chunk.outputs.items():
        stored = results.data[name][pidx, ridx]
        if stored.shape[1:] != a.shape[1:]:
            raise SweepError(
                f"{where}: output {name!r} has shape {a.shape[1:]} but {stored.shape[1:]} "
                "at other units; an output must have the same shape at every grid point"
            )
        bad = np.flatnonzero(~_same(stored, a[rows]))
        if bad.size:
            i = int(bad[0])
            first = paths[source[pidx[i], ridx[i]]]
            raise SweepError(
                f"sweep store {st.root} is inconsistent: chunk files {first.name} and "
                f"{chunk.path.name} (in {st.units}) hold different values of output {name!r} "
                f"for {bad.size} unit(s), e.g. point {g.points[pidx[i]]}, replicate {ridx[i]}. "
                "Results are deterministic, so the store mixes runs of different code under one "
                "version (or a file was altered): remove the file(s) you do not trust (their "
                "units are computed again), or pass overwrite=True to discard the store",
                params=dict(g.points[pidx[i]]),
                replicate=int(ridx[i]),
                path=str(st.root),
            )
