"""Theorem 3 (agents) and its corollary: exact mean ``Tr(S^-1)`` against both, vs ``N~``.

Claim shown: the Schur complement onto the existing agents after adding ``N~``
agents tends to ``F + g C`` (Theorem 3, with the factor g), and
``Tr(F~^-1) ~ (1/g) sum_i 1/(lambda_i + rho N~/2)`` (corollary). Left: full
connectivity on a torus with M = 10 and M = 4 anchors (Theorem 3 within
``1/K`` for M = 10, off by ~``1/(M^2 - 1)`` for M = 4; the corollary off by
~``1/(M + 1)``). Right: a finite radius (R = 35 m), torus and square, where
Theorem 3 is not an information matrix (``rho (N + M) < N + 1``) and only the
corollary can be drawn. The y axis is ``N~ Tr(S^-1)``, which tends to a
constant, so that the asymptotic gaps are visible. Unit g; N = 20 existing
agents, 100 m field, as in ``paper_checks/check_agent_law.py``.

Run ``python figures/fig_agent_law.py OUT_DIR [--quick]``.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from crlb.paper.checks.check_agent_law import RADIUS, SIZE, N, study

from ._common import figure_main, save_figure


def _exact(ax, s, color, label):
    ax.errorbar(
        s.levels, s.levels * s.exact_mean, yerr=2 * s.levels * s.exact_se, fmt="o", ms=3,
        capsize=2, color=color, label=f"exact mean +-2 s.e. ({label})",
    )  # fmt: skip


def main(out_dir: str | Path, quick: bool = False) -> list[Path]:
    """Write ``fig_agent_law.png`` and ``.pdf``.

    Parameters
    ----------
    out_dir : str or Path
        Output directory (created if needed).
    quick : bool
        20 deployments and 5 levels instead of 200 and 9.

    Returns
    -------
    list of Path
        The PNG and PDF files written.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    B = 20 if quick else 200
    levels = np.unique(np.round(np.logspace(1, 3, 5 if quick else 9)).astype(int))
    fig = Figure(figsize=(10.5, 4.3))
    left, right = fig.subplots(1, 2)
    full = study(((10, math.inf, True), (4, math.inf, True)), levels, B, quick)
    for (M, color), t in zip(((10, "tab:blue"), (4, "tab:red")), full):
        law, cor = t.summary(1.0, kind="law"), t.summary(1.0, kind="corollary")
        _exact(left, law, color, f"M = {M}")
        left.plot(levels, levels * law.law_mean, "-", color=color, label=f"Theorem 3 (M = {M})")
        left.plot(levels, levels * cor.law_mean, ":", color=color, label=f"corollary (M = {M})")
    left.set_title(f"full connectivity, torus, N = {N}, {B} deployments", fontsize=9)
    finite = study(((4, RADIUS, True), (4, RADIUS, False)), levels, B, quick)
    for (torus, color), t in zip(((True, "tab:green"), (False, "tab:purple")), finite):
        field = "torus" if torus else "square"
        cor = t.summary(kind="corollary")
        _exact(right, cor, color, f"{field}, {cor.n_used} used")
        right.plot(levels, levels * cor.law_mean, ":", color=color, label=f"corollary ({field})")
    right.set_title(
        f"R = {RADIUS:g} m, M = 4: Theorem 3 not applicable (rho(N+M) < N+1)", fontsize=9
    )
    for ax in (left, right):
        ax.set_xscale("log")
        ax.set_xlabel(r"new agents $\tilde N$")
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=7, frameon=False)
    left.set_ylabel(r"$\tilde N\,\mathrm{Tr}(S^{-1})$, existing agents [m$^2$] (unit g)")
    left.set_ylim(bottom=0)
    # a few nearly singular square deployments dominate the mean at small N~: log scale
    right.set_yscale("log")
    right.set_ylabel(r"$\tilde N\,\mathrm{Tr}(S^{-1})$ [m$^2$] (unit g, log scale)")
    fig.suptitle(
        f"Theorem 3 (scaling law for agents): exact Schur complement vs the law, {SIZE:g} m field",
        fontsize=10,
    )
    fig.tight_layout()
    return save_figure(fig, out, "fig_agent_law", draft=quick)


if __name__ == "__main__":
    figure_main(main)
