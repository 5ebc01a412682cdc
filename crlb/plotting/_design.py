"""Figures of :mod:`crlb.design`: the design curve, the feasible region and bound maps.

:func:`plot_design` and :func:`plot_feasible_region` draw a
:class:`crlb.design.DesignResult`; :func:`plot_bound_map` draws a map of
:func:`crlb.design.bound_map`. Each returns a :class:`matplotlib.figure.Figure`
(no pyplot, no backend chosen) and, given ``path``, also writes it through
:func:`crlb.plotting.save_figure`.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from crlb._lib.validate import positions_2d
from crlb.information import los_nlos_information

from ._save import _finish

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from crlb.design import DesignResult

__all__ = ["plot_bound_map", "plot_design", "plot_feasible_region"]


def plot_design(
    result: DesignResult, path: str | Path | None = None, *, max_alphas: int = 4
) -> Figure:
    """Statistic vs M: the law's curve, exact points with CI bars, the target and the answer.

    Parameters
    ----------
    result : DesignResult
        From :func:`crlb.design.design`.
    path : str or Path, optional
        Also write the figure there (format from the suffix, see
        :func:`crlb.plotting.save_figure`).
    max_alphas : int
        At most this many alphas are drawn (evenly chosen), one colour each.

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> from crlb.design import DesignProblem, design
    >>> res = design(DesignProblem(n_agents=6, size=100.0, radius=60.0, target=0.8),
    ...              method="law", n_base=2)
    >>> fig = plot_design(res)
    >>> fig.axes[0].get_xlabel()
    'number of new anchors M'
    """
    import matplotlib
    from matplotlib.figure import Figure

    p = result.problem
    fig = Figure(figsize=(6.0, 4.2))
    ax = fig.subplots()
    n = min(max_alphas, len(result.alpha))
    idx = np.unique(np.linspace(0, len(result.alpha) - 1, n).round()).astype(int)
    colors = matplotlib.rcParams["axes.prop_cycle"].by_key()["color"]
    law = result.law
    pos = (law.m > 0) & np.isfinite(law.value)
    for c, i in enumerate(idx):
        col = colors[c % len(colors)]
        s = 1.0 / math.sqrt(result.g[i])
        ax.plot(law.m[pos], law.value[pos] * s, "-", color=col, lw=1.3,
                label=f"law, alpha = {result.alpha[i]:g}")  # fmt: skip
        e = result.exact
        if e is not None:
            fin = np.isfinite(e.value) & (e.m > 0)
            v, lo, up = e.value[fin], e.lower[fin], e.upper[fin]
            up = np.where(np.isfinite(up), up, v)  # an uncertifiable limit: no bar
            err = np.vstack([v - lo, up - v]) * s
            label = f"exact, {e.n_deployments} deployments ({100 * p.confidence:g}% CI)"
            ax.errorbar(e.m[fin], v * s, yerr=err, fmt="o", ms=3.5, color=col, capsize=2,
                        label=label if c == 0 else None)  # fmt: skip
        m = result.exact_anchors[i] if e is not None else result.law_anchors[i]
        if m is not None:
            ax.axvline(m, color=col, ls=":", lw=1.0)
            ax.annotate(f"M = {m}", (m, p.target), textcoords="offset points",
                        xytext=(4, 6 + 11 * c), color=col, fontsize=8)  # fmt: skip
    ax.axhline(p.target, color="k", ls="--", lw=1.0, label=f"target {p.target:g} m")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("number of new anchors M")
    ax.set_ylabel(f"{p.describe_statistic()} [m]", fontsize=8)
    ax.set_title(
        f"{100 * p.reliability:g}% of deployments; N = {p.n_agents}, L = {p.size:g} m, "
        f"R = {p.radius:g} m",
        fontsize=9,
    )
    ax.legend(fontsize=7)
    ax.grid(True, which="both", alpha=0.3)
    return _finish(fig, path, bbox_inches="tight")


def plot_feasible_region(
    result: DesignResult, path: str | Path | None = None, *, n_alpha: int = 101
) -> Figure:
    """The feasible region over (alpha, M): smallest M vs alpha, and a contour of the statistic.

    Left: the smallest M meeting the target against alpha, from the law that
    holds in the field (line, every alpha by the separation principle), from
    Theorem 2 (dashed, for comparison), the exact answers at the
    problem's alphas (squares; bars down to the ambiguous range) and, between
    them, the smallest evaluated M whose upper limit meets the target (steps).
    Right: the exact upper limit over ``(alpha, M)`` at the evaluated Ms (each
    column is the g = 1 curve over ``sqrt(g(alpha))``) with the target contour
    (white; M above it is feasible) and the law's (red, dashed).

    Parameters
    ----------
    result : DesignResult
        From :func:`crlb.design.design`.
    path : str or Path, optional
        Also write the figure there (format from the suffix).
    n_alpha : int
        Alpha grid points (over [0, 1] for one alpha, else over the problem's range).

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> from crlb.design import DesignProblem, design
    >>> res = design(DesignProblem(n_agents=6, size=100.0, radius=60.0, target=0.8),
    ...              method="law", n_base=2)
    >>> len(plot_feasible_region(res, n_alpha=11).axes)  # two panels and a colour bar
    3
    """
    from matplotlib.colors import LogNorm
    from matplotlib.figure import Figure

    p = result.problem
    lo_a, hi_a = (0.0, 1.0) if len(result.alpha) == 1 else (min(result.alpha), max(result.alpha))
    A = np.linspace(lo_a, hi_a, n_alpha)
    g = np.atleast_1d(los_nlos_information(A, p.los, p.nlos))
    tg = p.target * np.sqrt(g)
    fig = Figure(figsize=(10.5, 4.2))
    ax1, ax2 = fig.subplots(1, 2)
    law = result.law
    pos = (law.m > 0) & np.isfinite(law.value)

    def first_meeting(values: NDArray[np.float64], ms: NDArray[np.int64]) -> NDArray[np.float64]:
        if ms.size == 0:  # nothing evaluated (the exact route's budget fits no M)
            return np.full(tg.shape, np.nan)
        ok = values[None, :] <= tg[:, None]
        return np.where(ok.any(axis=1), ms[np.argmax(ok, axis=1)], np.nan)

    ax1.plot(A, first_meeting(law.value[pos], law.m[pos]), "-", label="law in the field")
    pp = result.paper
    if pp is not None:
        ppos = (pp.m > 0) & np.isfinite(pp.value)
        ax1.plot(A, first_meeting(pp.value[ppos], pp.m[ppos]), "--", color="tab:purple",
                 label="Theorem 2 (paper)")  # fmt: skip
    e = result.exact
    if e is not None:
        ax1.step(A, first_meeting(e.upper, e.m), where="mid", color="0.5", lw=0.8,
                 label="exact, smallest evaluated M")  # fmt: skip
        ea = np.array([np.nan if m is None else m for m in result.exact_anchors], dtype=float)
        el = np.array([np.nan if m is None else m for m in result.exact_lower_anchors], float)
        ax1.errorbar(result.alpha, ea, yerr=[np.nan_to_num(ea - el), np.zeros_like(ea)], fmt="s",
                     capsize=3, label="exact answer (bar: ambiguous)")  # fmt: skip
    ax1.set_xlabel("LOS fraction alpha")
    ax1.set_ylabel("smallest M meeting the target")
    ax1.set_yscale("log")
    ax1.set_title(
        f"{p.describe_statistic()} <= {p.target:g} m in {100 * p.reliability:g}% of deployments",
        fontsize=8,
    )
    ax1.legend(fontsize=7)
    ax1.grid(True, which="both", alpha=0.3)

    src, col = (e, e.upper) if e is not None and len(e.m) >= 2 else (law, law.value)
    keep = (src.m > 0) & np.isfinite(col)
    Ms = src.m[keep]
    if Ms.size >= 2:
        Z = col[keep][None, :] / np.sqrt(g)[:, None]  # (alpha, M)
        levels = np.geomspace(Z.min(), Z.max(), 15)
        cf = ax2.contourf(A, Ms, Z.T, levels=levels, cmap="viridis", norm=LogNorm())
        cb = fig.colorbar(cf, ax=ax2, format="%.2g")
        cb.set_label(f"{src.method} {'upper limit' if src is e else 'value'} [m]", fontsize=8)
        ax2.contour(A, Ms, Z.T, levels=[p.target], colors="w", linewidths=1.6)
        Zl = law.value[pos][None, :] / np.sqrt(g)[:, None]
        ax2.contour(A, law.m[pos], Zl.T, levels=[p.target], colors="r", linestyles="--",
                    linewidths=1.0)  # fmt: skip
    ax2.set_facecolor("0.85")  # where no finite value was evaluated
    ax2.set_yscale("log")
    ax2.set_xlabel("LOS fraction alpha")
    ax2.set_ylabel("number of new anchors M")
    ax2.set_title(
        "white: target (exact), red dashed: target (law in the field); "
        "grey: infinite or not evaluated",
        fontsize=8,
    )
    fig.tight_layout()
    return _finish(fig, path, bbox_inches="tight")


def plot_bound_map(
    x: ArrayLike,
    y: ArrayLike,
    rmse: ArrayLike,
    anchors: ArrayLike,
    path: str | Path | None = None,
    *,
    target: float | None = None,
    agents: ArrayLike | None = None,
    title: str | None = None,
    ax: Any = None,
) -> Figure:
    """Heat map of a bound map [m] with the anchors marked and the target contour.

    Non-localizable points (``inf``) are drawn grey.

    Parameters
    ----------
    x, y : array_like
        Grid coordinates [m] of :func:`crlb.design.bound_map`.
    rmse : array_like, shape (len(y), len(x))
        The map [m].
    anchors : array_like, shape (A, 2)
        Anchor positions [m], drawn as triangles.
    path : str or Path, optional
        Also write the figure there (format from the suffix).
    target : float, optional
        Draw the contour of this RMSE [m].
    agents : array_like, shape (N, 2), optional
        Agent positions [m], drawn as dots.
    title : str, optional
    ax : matplotlib.axes.Axes, optional
        Draw into these axes (of a figure of the caller's) instead of a new figure.

    Returns
    -------
    matplotlib.figure.Figure
        The new figure, or the one holding ``ax``.

    Raises
    ------
    InvalidParameterError
        ``anchors`` or ``agents`` are not (n, 2) arrays of finite positions.

    Examples
    --------
    >>> from crlb.design import bound_map
    >>> anchors = [[0.0, 0.0], [10.0, 0.0], [0.0, 10.0]]
    >>> x = y = np.linspace(0.0, 10.0, 5)
    >>> fig = plot_bound_map(x, y, bound_map(x, y, anchors, radius=12.0, noise=1.0), anchors)
    >>> fig.axes[0].get_xlabel()
    'x [m]'
    """
    import matplotlib
    from matplotlib.colors import LogNorm
    from matplotlib.figure import Figure

    Z = np.asarray(rmse, dtype=float)
    A = positions_2d("anchors", anchors)
    fig = ax.figure if ax is not None else Figure(figsize=(5.6, 4.6))
    ax = ax if ax is not None else fig.add_subplot()
    finite = Z[np.isfinite(Z)]
    masked = np.ma.masked_invalid(np.where(np.isfinite(Z), Z, np.nan))
    cmap = matplotlib.colormaps["viridis"].with_extremes(bad="0.8")
    if finite.size:
        lo, hi = float(finite.min()), float(finite.max())
        norm = LogNorm(lo, hi) if hi > 1.5 * lo else None
        mesh = ax.pcolormesh(x, y, masked, cmap=cmap, norm=norm, shading="auto")
        fig.colorbar(mesh, ax=ax, label="CRLB RMSE of an agent here [m]")
        if target is not None and lo < target < hi:
            cs = ax.contour(x, y, masked, levels=[target], colors="w", linewidths=1.4)
            ax.clabel(cs, fmt=lambda v: f"target {v:g} m", fontsize=7)
    else:
        ax.pcolormesh(x, y, np.zeros_like(Z), cmap=matplotlib.colormaps["Greys"], vmin=0, vmax=5)
    if agents is not None:
        Ag = positions_2d("agents", agents)
        ax.scatter(Ag[:, 0], Ag[:, 1], s=8, c="k", marker=".", label="agents")
    ax.scatter(A[:, 0], A[:, 1], s=60, c="tab:red", marker="^", edgecolors="k", label="anchors")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_aspect("equal")
    ax.legend(loc="upper right", fontsize=7, framealpha=0.8)
    ax.set_title(title or "Single-agent CRLB map (grey: not localizable)", fontsize=9)
    return _finish(fig, path, bbox_inches="tight")
