"""Reducing a sweep's replicates (private helper of :mod:`crlb.sweep`)."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from crlb.errors import InvalidParameterError

from ._assemble import xarray_module

if TYPE_CHECKING:
    import xarray as xr

__all__ = ["summarize"]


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
    xr_ = xarray_module()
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
