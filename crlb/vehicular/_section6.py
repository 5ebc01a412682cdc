"""The Section VI sweeps: :func:`section6_task` over a grid, and the figures' reductions.

:func:`run_section6_sweep` runs :func:`crlb.vehicular.section6_task` over a
parameter grid with :func:`crlb.sweep.run_sweep` at the paper's size
(:data:`FULL_SIZE`) or a quick one (:data:`QUICK_SIZE`); :func:`reduce_sweep`
and :func:`reduce_steps` reduce its result to the curves that
:func:`crlb.plotting.plot_sweep` and :func:`crlb.plotting.plot_steps` draw
(``crlb/paper/figures/fig_section6_*.py``).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from crlb.errors import InvalidParameterError

from ._bounds import SPLIT_KEYS
from ._experiment import _STEP_OUTPUTS, section6_task

__all__ = [
    "FULL_REPLICATES",
    "FULL_SIZE",
    "QUICK_REPLICATES",
    "QUICK_SIZE",
    "SECTION6_DIMS",
    "SECTION6_VERSION",
    "reduce_steps",
    "reduce_sweep",
    "run_section6_sweep",
]

#: Sizes of the Section VI figures: the paper's (32 vehicles, 2000 particles; 100 steps =
#: 10 s, about 134 m driven) and a quick version that runs in seconds.
FULL_SIZE: dict[str, Any] = {"n_steps": 100, "n_particles": 2000, "burn_in": 10}
QUICK_SIZE: dict[str, Any] = {"vehicles_per_lane": 2, "n_steps": 12, "n_particles": 100,
                              "burn_in": 2}  # fmt: skip
#: Replicates per grid point of the figures.
FULL_REPLICATES, QUICK_REPLICATES = 5, 1
#: Names of the array dimensions of :func:`section6_task`'s outputs.
SECTION6_DIMS = {
    "errors": ("step_after_burn_in", "vehicle"),
    "ls_errors": ("step_after_burn_in", "vehicle"),
    **{name: ("step",) for _, name in _STEP_OUTPUTS},
}
#: Recorded in sweep stores; change it when :func:`section6_task`'s results change.
SECTION6_VERSION = "2"


def run_section6_sweep(
    grid: Mapping[str, Sequence[Any]],
    *,
    quick: bool = False,
    seed: int = 0,
    replicates: int | None = None,
    store: str | Path | None = None,
    workers: int | None = None,
):
    """Run :func:`section6_task` over a grid with :func:`crlb.sweep.run_sweep`.

    The sizes of :data:`FULL_SIZE` (or :data:`QUICK_SIZE`) fill in every size
    parameter the grid does not set; every grid point uses the same random
    numbers per replicate (``common_random_numbers``), so curves are smooth in
    the swept parameter.

    Parameters
    ----------
    grid : mapping
        ``{parameter: [values]}`` (see :func:`config_from_params`).
    quick : bool
        Quick sizes, one replicate, in-process, no progress bar.
    seed : int
        Root seed.
    replicates : int, optional
        Default :data:`FULL_REPLICATES` (:data:`QUICK_REPLICATES` if quick).
    store : path, optional
        Resumable store directory (see :mod:`crlb.sweep`).
    workers : int, optional
        Worker processes (default: every core; 1 if quick).

    Returns
    -------
    xarray.Dataset

    Raises
    ------
    InvalidParameterError
        An unknown or invalid parameter, or a bad grid (:func:`crlb.sweep.run_sweep`).

    Examples
    --------
    >>> ds = run_section6_sweep({"sigma_r": [1.0, 3.0], "n_steps": [3], "vehicles_per_lane": [1],
    ...                          "n_particles": [50], "burn_in": [0]}, quick=True)
    >>> ds["mean_error"].shape  # (sigma_r, the other one-value parameters..., replicate)
    (2, 1, 1, 1, 1, 1)
    """
    from crlb.sweep import run_sweep

    sizes = QUICK_SIZE if quick else FULL_SIZE
    full = {**{k: [v] for k, v in sizes.items() if k not in grid}, **grid}
    if replicates is None:
        replicates = QUICK_REPLICATES if quick else FULL_REPLICATES
    return run_sweep(
        section6_task,
        full,
        replicates=replicates,
        seed=seed,
        store=store,
        workers=1 if quick else workers,
        quiet=quick,
        version=SECTION6_VERSION,
        dims=SECTION6_DIMS,
        common_random_numbers=True,
    )


def reduce_sweep(ds, dim: str) -> dict[str, NDArray[np.float64]]:
    """Per value of the swept parameter ``dim``: pooled error statistics and RMS bounds.

    Parameters
    ----------
    ds : xarray.Dataset
        A :func:`crlb.sweep.run_sweep` result of :func:`section6_task`; every
        grid dimension other than ``dim`` must have length 1.
    dim : str
        The swept parameter.

    Returns
    -------
    dict of ndarray, each of shape (n_values,)
        ``x``; ``mean_error``, ``p10_error``, ``p90_error``, ``rmse`` pooled
        over replicates, steps after the burn-in and vehicles; ``ls_*`` the
        same over the LS fixes; ``bound_full_rms``, ``bound_causal_rms`` RMS
        over replicates; the replicate means of the other summary scalars
        (``neff_mean``, ``diverged_fraction``, ``mean_satellites_seen``, ...);
        ``cm_rmse``, ``rel_rmse`` and the split bounds RMS over replicates, and
        ``rel_rmse_median`` the median over replicates of the relative RMSE.

    Raises
    ------
    InvalidParameterError
        ``dim`` is not a grid dimension of ``ds``.

    Examples
    --------
    >>> ds = run_section6_sweep({"sigma_r": [1.0, 3.0], "n_steps": [3], "vehicles_per_lane": [1],
    ...                          "n_particles": [50], "burn_in": [0]}, quick=True)
    >>> r = reduce_sweep(ds, "sigma_r")
    >>> r["x"].tolist(), r["mean_error"].shape, bool((r["rmse"] >= r["mean_error"]).all())
    ([1.0, 3.0], (2,), True)
    """
    _check_dim(ds, dim)
    others = [d for d in ds.coords if d in ds.dims and d not in (dim, "replicate")]
    others = [d for d in others if not d.startswith("errors_") and not d.startswith("ls_")]
    sq = ds.squeeze([d for d in others if ds.sizes[d] == 1])
    x = np.asarray(sq[dim].values)
    out: dict[str, NDArray] = {"x": x}
    E = sq["errors"].transpose(dim, ...).values.reshape(x.size, -1)
    L = sq["ls_errors"].transpose(dim, ...).values.reshape(x.size, -1)
    out["mean_error"] = E.mean(axis=1)
    out["p10_error"], out["p90_error"] = np.percentile(E, [10, 90], axis=1)
    out["rmse"] = np.sqrt(np.mean(E * E, axis=1))
    with np.errstate(invalid="ignore"):
        out["ls_mean_error"] = np.array([np.nanmean(r) if np.isfinite(r).any() else np.nan
                                         for r in L])  # fmt: skip
        out["ls_p10_error"] = np.array([np.nanpercentile(r, 10) if np.isfinite(r).any()
                                        else np.nan for r in L])  # fmt: skip
        out["ls_p90_error"] = np.array([np.nanpercentile(r, 90) if np.isfinite(r).any()
                                        else np.nan for r in L])  # fmt: skip
    for name in ("bound_full_rms", "bound_causal_rms", "cm_rmse", "rel_rmse",
                 *(f"bound_{k}" for k in SPLIT_KEYS)):  # fmt: skip
        v = sq[name].transpose(dim, ...).values.reshape(x.size, -1)
        out[name] = np.sqrt(np.mean(v * v, axis=1))
    v = sq["rel_rmse"].transpose(dim, ...).values.reshape(x.size, -1)
    out["rel_rmse_median"] = np.median(v, axis=1)
    for name in ("neff_mean", "neff_median", "resampling_count", "redraw_count",
                 "diverged_fraction", "lost_fraction", "ls_fix_rate", "mean_neighbours",
                 "mean_satellites_seen", "diverged_vehicles", "runtime"):  # fmt: skip
        v = sq[name].transpose(dim, ...).values.reshape(x.size, -1)
        out[name] = v.mean(axis=1)
    return out


def reduce_steps(ds, dim: str | None = None) -> dict[str, NDArray[np.float64]]:
    """Per-step statistics of a sweep run with ``burn_in = 0`` (for the time figures).

    Parameters
    ----------
    ds : xarray.Dataset
        A :func:`run_section6_sweep` result; grid dimensions other than ``dim``
        must have length 1.
    dim : str, optional
        A swept parameter to keep as the first axis.

    Returns
    -------
    dict of ndarray, shape (T,) or (n_values, T)
        ``distance`` [m]; ``mean_error``, ``p10_error``, ``p90_error``,
        ``rmse`` pooled over replicates and vehicles; ``bound_full_rms``,
        ``bound_causal_rms`` RMS over replicates; ``neff_mean`` and
        ``diverged_fraction`` (means over replicates and vehicles); ``x`` the
        values of ``dim``.

    Raises
    ------
    InvalidParameterError
        The sweep has a burn-in (the per-step errors would miss its steps), or
        ``dim`` is not a grid dimension of ``ds``.

    Examples
    --------
    >>> ds = run_section6_sweep({"sigma_r": [1.0, 3.0], "n_steps": [3], "vehicles_per_lane": [1],
    ...                          "n_particles": [50], "burn_in": [0]}, quick=True)
    >>> s = reduce_steps(ds, "sigma_r")
    >>> s["x"].tolist(), s["mean_error"].shape  # (sigma_r, step)
    ([1.0, 3.0], (2, 3))
    """
    if "burn_in" not in ds.coords or np.any(np.asarray(ds["burn_in"]) != 0):
        raise InvalidParameterError("reduce_steps needs a sweep with burn_in = 0")
    if dim is not None:
        _check_dim(ds, dim)
    grid = [d for d in ds.coords if d in ds.dims and d not in ("replicate", dim)]
    sq = ds.squeeze([d for d in grid if ds.sizes[d] == 1])
    lead = [dim] if dim else []

    def arr(name, *tail):
        return sq[name].transpose(*lead, "replicate", *tail).values

    E = arr("errors", "step_after_burn_in", "vehicle")
    E = np.moveaxis(E, -2, -3)  # (..., step, replicate, vehicle)
    E = E.reshape(*E.shape[:-2], -1)
    out = {
        "mean_error": E.mean(axis=-1),
        "p10_error": np.percentile(E, 10, axis=-1),
        "p90_error": np.percentile(E, 90, axis=-1),
        "rmse": np.sqrt(np.mean(E * E, axis=-1)),
        "distance": arr("step_distance", "step").mean(axis=-2),
        "neff_mean": arr("step_neff", "step").mean(axis=-2),
        "diverged_fraction": arr("step_diverged_fraction", "step").mean(axis=-2),
    }
    for name, key in (("bound_full_rms", "step_bound_full"),
                      ("bound_causal_rms", "step_bound_causal"), ("cm_rmse", "step_cm_error"),
                      ("rel_rmse", "step_rel_rmse"),
                      *((f"bound_{k}", f"step_bound_{k}") for k in SPLIT_KEYS)):  # fmt: skip
        v = arr(key, "step")
        out[name] = np.sqrt(np.mean(v * v, axis=-2))
    if dim:
        out["x"] = np.asarray(sq[dim].values)
    return out


def _check_dim(ds, dim: str) -> None:
    grid = [d for d in ds.dims if d in ds.coords and d != "replicate"]
    if dim not in grid:
        raise InvalidParameterError(
            f"{dim!r} is not a swept parameter of this sweep (its grid: {', '.join(grid)})"
        )
