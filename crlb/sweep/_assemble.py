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
