"""Figures of the Section VI experiment (:mod:`crlb.vehicular`).

:func:`plot_sweep` draws the errors and bounds against a swept parameter
(:func:`crlb.vehicular.reduce_sweep`), :func:`plot_steps` against the
distance travelled (:func:`crlb.vehicular.reduce_steps`), both with a right
panel that splits them into the network's common translation and the
relative geometry (:func:`crlb.vehicular.split_bounds`); :func:`plot_run`
draws the per-step metrics of one :func:`crlb.vehicular.run`. Each returns a
:class:`matplotlib.figure.Figure` (no pyplot, no backend chosen) and, given
``path``, also writes it through :func:`crlb.plotting.save_figure`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from ._save import _finish

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = ["plot_run", "plot_split", "plot_steps", "plot_sweep"]


def _columns(data: Mapping[str, Any]):
    def col(key: str):
        return np.asarray(data[key], dtype=float)

    return col


def plot_split(
    ax: Axes, x: ArrayLike, data: Mapping[str, ArrayLike], *, marker: str = "", xlabel: str = ""
) -> None:
    """Draw the common translation and the relative errors, each with its bounds, into ``ax``.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
    x : array_like, shape (n,)
        Abscissae.
    data : mapping
        ``cm_rmse``, ``rel_rmse`` (the filter's) and ``bound_causal_cm``,
        ``bound_full_cm``, ``bound_causal_rel``, ``bound_full_rel`` [m], each
        of shape (n,); optionally ``rel_rmse_median``.
    marker : str
        Marker of the filter's curves (``""``: lines only).
    xlabel : str

    Examples
    --------
    >>> from matplotlib.figure import Figure
    >>> keys = ("cm_rmse", "rel_rmse", "bound_causal_cm", "bound_full_cm",
    ...         "bound_causal_rel", "bound_full_rel")
    >>> ax = Figure().subplots()
    >>> plot_split(ax, [1.0, 2.0], {k: [1.0, 0.5] for k in keys}, marker="o")
    >>> len(ax.get_lines())
    6
    """
    col = _columns(data)
    ax.plot(x, col("cm_rmse"), marker + "-", color="0.45", ms=4,
            label="filter: common translation (RMS)")  # fmt: skip
    ax.plot(x, col("bound_causal_cm"), "--", color="0.45", label="causal CRLB, translation")
    ax.plot(x, col("bound_full_cm"), "-", color="0.7", label="full CRLB, translation")
    ax.plot(x, col("rel_rmse"), marker + "-", color="tab:green", ms=4,
            label="filter: relative to the mean (RMSE)")  # fmt: skip
    if "rel_rmse_median" in data:
        ax.plot(x, col("rel_rmse_median"), marker or "o", color="tab:green", mfc="none", ls="",
                label="filter: relative, median replicate")  # fmt: skip
    ax.plot(x, col("bound_causal_rel"), "k--", lw=1, label="causal CRLB, relative")
    ax.plot(x, col("bound_full_rel"), "k-", lw=1, label="full CRLB, relative")
    ax.set_yscale("log")
    ax.set_xlabel(xlabel)
    ax.set_ylabel("error [m]")
    ax.set_title("split: network translation / relative geometry", fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=6)


def plot_steps(
    steps: Mapping[str, ArrayLike],
    path: str | Path | None = None,
    *,
    title: str,
    xlabel: str = "distance travelled [m]",
    divergence: bool = False,
) -> Figure:
    """Error against distance travelled: mean with 10-90 % bars, RMSE, full and causal CRLB;
    right panel: the split of :func:`crlb.vehicular.split_bounds` (:func:`plot_split`).

    Parameters
    ----------
    steps : mapping
        :func:`crlb.vehicular.reduce_steps` of a sweep without a swept
        dimension: arrays of shape (T,).
    path : str or Path, optional
        Also write the figure there (format from the suffix).
    title, xlabel : str
    divergence : bool
        Draw the fraction of vehicles flagged as diverged on a right axis.

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> keys = ("distance", "mean_error", "p10_error", "p90_error", "rmse", "bound_full_rms",
    ...         "bound_causal_rms", "diverged_fraction", "cm_rmse", "rel_rmse",
    ...         "bound_causal_cm", "bound_full_cm", "bound_causal_rel", "bound_full_rel")
    >>> steps = {k: np.linspace(1.0, 2.0, 4) for k in keys}
    >>> fig = plot_steps(steps, title="demo", divergence=True)
    >>> len(fig.axes)  # errors, the divergence axis, the split
    3
    """
    from matplotlib.figure import Figure

    col = _columns(steps)
    x, m = col("distance"), col("mean_error")
    fig = Figure(figsize=(10.5, 4.0))
    ax, ax2 = fig.subplots(1, 2)
    ax.errorbar(x, m, yerr=[m - col("p10_error"), col("p90_error") - m], fmt="-",
                color="tab:blue", capsize=2, elinewidth=0.7, errorevery=max(1, x.size // 20),
                label="filter: mean error (10-90 %)")  # fmt: skip
    ax.plot(x, col("rmse"), ":", color="tab:blue", label="filter: RMSE")
    ax.plot(x, col("bound_full_rms"), "k-", label="full CRLB")
    ax.plot(x, col("bound_causal_rms"), "k--", label="causal CRLB")
    if divergence:
        right = ax.twinx()
        right.plot(x, col("diverged_fraction"), "r-", lw=1, alpha=0.7)
        right.set_ylabel("fraction of vehicles flagged diverged", color="red", fontsize=8)
        right.set_ylim(0.0, 1.05)
        right.tick_params(axis="y", colors="red", labelsize=7)
    ax.set_xlabel(xlabel)
    ax.set_ylabel("localization error [m]")
    ax.set_title(title, fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    plot_split(ax2, x, steps, marker="", xlabel=xlabel)
    fig.tight_layout()
    return _finish(fig, path)


def plot_sweep(
    x: ArrayLike,
    points: Mapping[str, ArrayLike],
    path: str | Path | None = None,
    *,
    xlabel: str,
    title: str,
    baseline: bool = False,
    logy: bool = False,
    top_axis: tuple[str, Sequence[float]] | None = None,
) -> Figure:
    """One Section VI sweep figure from :func:`crlb.vehicular.reduce_sweep` results.

    Left: the filter's mean error with bars from the 10th to the 90th
    percentile, its RMSE, the full and the causal CRLB (RMS over vehicles and
    steps), and optionally the LS GPS baseline; points where some vehicle
    diverged are circled in red. Right: the same errors and bounds split into
    the common translation of the whole network and the errors relative to it
    (:func:`plot_split`).

    Parameters
    ----------
    x : array_like, shape (n,)
        The swept values.
    points : mapping
        :func:`crlb.vehicular.reduce_sweep`'s arrays of shape (n,).
    path : str or Path, optional
        Also write the figure there (format from the suffix).
    xlabel, title : str
    baseline : bool
        Draw ``ls_mean_error``, the least-squares GPS receiver.
    logy : bool
        Logarithmic error axis.
    top_axis : (str, sequence of float), optional
        A label and one value per point for a secondary x axis on top.

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> keys = ("mean_error", "p10_error", "p90_error", "rmse", "bound_full_rms",
    ...         "bound_causal_rms", "diverged_fraction", "cm_rmse", "rel_rmse",
    ...         "bound_causal_cm", "bound_full_cm", "bound_causal_rel", "bound_full_rel")
    >>> points = {k: np.array([2.0, 1.0]) for k in keys} | {"diverged_fraction": [0.0, 0.5]}
    >>> fig = plot_sweep([1.0, 3.0], points, xlabel="sigma_R [m]", title="demo", logy=True)
    >>> fig.axes[0].get_yscale()
    'log'
    """
    from matplotlib.figure import Figure

    x = np.asarray(x, dtype=float)
    col = _columns(points)
    fig = Figure(figsize=(10.5, 4.0))
    ax, ax2 = fig.subplots(1, 2)
    m, lo, hi = col("mean_error"), col("p10_error"), col("p90_error")
    ax.errorbar(x, m, yerr=[m - lo, hi - m], fmt="o-", color="tab:blue", capsize=3,
                label="filter: mean error (10-90 %)")  # fmt: skip
    ax.plot(x, col("rmse"), "s:", color="tab:blue", ms=4, alpha=0.7, label="filter: RMSE")
    ax.plot(x, col("bound_full_rms"), "k-", label="full CRLB")
    ax.plot(x, col("bound_causal_rms"), "k--", label="causal CRLB")
    if baseline:
        lm = col("ls_mean_error")
        ax.plot(x, lm, "^-", color="tab:red", label="LS GPS (steps with a fix)")
    div = col("diverged_fraction")
    bad = np.flatnonzero(div > 0)
    if bad.size:
        ax.plot(x[bad], m[bad], "o", ms=12, mfc="none", mec="red", label="divergence flagged")
    if logy:
        ax.set_yscale("log")
    ax.set_xlabel(xlabel)
    ax.set_ylabel("localization error [m]")
    ax.set_title(title, fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    if top_axis is not None:
        label, values = top_axis
        top = ax.secondary_xaxis("top")
        top.set_xticks(x)
        top.set_xticklabels([f"{v:.1f}" for v in values], fontsize=7)
        top.set_xlabel(label, fontsize=8)
    plot_split(ax2, x, points, marker="o", xlabel=xlabel)
    fig.tight_layout()
    return _finish(fig, path)


def plot_run(metrics: Mapping[str, Any], path: str | Path | None = None) -> Figure:
    """Error against distance of one :func:`crlb.vehicular.run`: the filter, the bounds, LS GPS.

    Parameters
    ----------
    metrics : mapping
        :func:`crlb.vehicular.run`'s result; its ``per_step`` lists are drawn
        (``None`` entries as gaps).
    path : str or Path, optional
        Also write the figure there (format from the suffix).

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> per_step = {k: [1.0, None, 0.5] for k in ("distance", "mean_error", "p90_error",
    ...             "bound_full_rms", "bound_causal_rms")}
    >>> len(plot_run({"per_step": per_step}).axes[0].get_lines())
    4
    """
    from matplotlib.figure import Figure

    ps = metrics["per_step"]

    def arr(key):
        return np.array([np.nan if v is None else v for v in ps[key]], dtype=float)

    fig = Figure(figsize=(5.5, 4.0))
    ax = fig.subplots()
    x = arr("distance")
    ax.plot(x, arr("mean_error"), "-", label="filter: mean error")
    ax.plot(x, arr("p90_error"), ":", color="tab:blue", label="filter: 90th percentile")
    ax.plot(x, arr("bound_full_rms"), "k-", label="full CRLB")
    ax.plot(x, arr("bound_causal_rms"), "k--", label="causal CRLB")
    if "ls_mean_error" in ps:
        ax.plot(x, arr("ls_mean_error"), "^", color="tab:red", ms=3, label="LS GPS")
    ax.set_xlabel("distance travelled [m]")
    ax.set_ylabel("localization error [m]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    return _finish(fig, path)
