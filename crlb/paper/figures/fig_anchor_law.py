"""Theorem 2 (anchors): exact mean ``Tr(F~^-1)`` with error bars against the law, vs ``M~``.

Claim shown: for large ``M~``, ``Tr(F~^-1) = (1/g) sum_i 1/(lambda_i + rho M~/2)``.
Top: the exact Monte Carlo mean (+-2 standard errors) and the law, on a torus
(no boundary: ``rho = pi R^2/A`` is exact) and in a square (``rho_square``,
and the paper's ``pi R^2/A``). Bottom: the relative gap, with the Jensen
allowance ``2/m + 7/m^2`` (``m = rho M~``) within which the torus gap must
stay. Unit g (multiply the traces by ``1/g``). Parameters as in
``paper_checks/check_anchor_law.py``: N = 20, M = 6, R = 30 m, 100 m field.

Run ``python figures/fig_anchor_law.py OUT_DIR [--quick]``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from crlb.paper.checks.check_anchor_law import N_AGENTS, N_ANCHORS, RADIUS, SIZE, allowance, study
from crlb.scaling import rho_disk, rho_square, rho_torus

from ._common import figure_main, save_figure


def main(out_dir: str | Path, quick: bool = False) -> list[Path]:
    """Write ``fig_anchor_law.png`` and ``.pdf``.

    Parameters
    ----------
    out_dir : str or Path
        Output directory (created if needed).
    quick : bool
        40 deployments and 6 levels instead of 500 and 13.

    Returns
    -------
    list of Path
        The PNG and PDF files written.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    B = 40 if quick else 500
    levels = np.unique(
        np.round(np.logspace(1, 3.5 if quick else 4, 6 if quick else 13)).astype(int)
    )
    fig = Figure(figsize=(10.0, 6.5))
    axes = fig.subplots(2, 2, sharex=True, height_ratios=(3, 2))
    cases = (
        (True, "torus", ((rho_torus(RADIUS, SIZE), r"law, $\rho = \pi R^2/A$", "-"),)),
        (
            False,
            "square",
            (
                (rho_square(RADIUS, SIZE), r"law, $\rho$ = rho_square", "-"),
                (rho_disk(RADIUS, SIZE**2), r"law, $\rho = \pi R^2/A$", "--"),
            ),
        ),
    )
    trials = dict(zip((True, False), study(levels, B, quick)))  # torus, square
    for col, (torus, field, laws) in enumerate(cases):
        t = trials[torus]
        top, bottom = axes[0, col], axes[1, col]
        s0 = t.summary(laws[0][0])
        top.errorbar(
            levels, s0.exact_mean, yerr=2 * s0.exact_se, fmt="o", ms=3, color="k",
            capsize=2, label="exact mean (+-2 s.e.)",
        )  # fmt: skip
        for rho, label, ls in laws:
            s = t.summary(rho)
            top.plot(levels, s.law_mean, ls=ls, color="tab:blue", label=label)
            bottom.errorbar(
                levels, s.rel_gap, yerr=2 * s.rel_gap_se, fmt="o" + ls, ms=3, capsize=2,
                color="tab:blue", label=label,
            )  # fmt: skip
        m = laws[0][0] * levels
        bottom.fill_between(
            levels, -allowance(m), 0 * m, color="0.85", label="allowance 2/m + 7/m^2"
        )
        bottom.axhline(0.0, color="0.3", lw=0.8)
        top.set_xscale("log")
        top.set_yscale("log")
        top.set_ylabel(r"$\mathrm{Tr}(\tilde F_G^{-1})$ [m$^2$] (unit g)")
        top.set_title(
            f"{field}: N = {N_AGENTS}, M = {N_ANCHORS}, R = {RADIUS:g} m, {SIZE:g} m field\n"
            f"{s0.n_used} deployments ({s0.n_skipped} skipped: singular F_G)",
            fontsize=9,
        )
        top.legend(fontsize=7, frameon=False)
        top.grid(alpha=0.3, which="both")
        bottom.set_ylim(-0.5, 0.1)
        bottom.set_xlabel(r"new anchors $\tilde M$")
        bottom.set_ylabel("(law - exact) / exact")
        bottom.grid(alpha=0.3, which="both")
        bottom.legend(fontsize=7, frameon=False, loc="lower right")
    fig.suptitle("Theorem 2 (scaling law for anchors): exact Monte Carlo vs the law", fontsize=10)
    fig.tight_layout()
    return save_figure(fig, out, "fig_anchor_law", draft=quick)


if __name__ == "__main__":
    figure_main(main)
