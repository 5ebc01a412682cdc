"""Beyond the paper: the anchor law that holds in bounded fields, against Theorem 2 and exact.

Claim shown: in a square, a 4:1 rectangle and an L shape (same area), the law
``(1/g) Tr((F_G + M~ D)^-1)`` with ``D = blockdiag(Phi(u_k))`` (what a random
anchor gives each agent in that field) has a gap to the exact mean that
shrinks like ``1/(rho M~)``, within its Jensen allowance, while Theorem 2
(with the field's mean link probability ``rho_field``) tends to a constant
7-10% below the exact mean (15-18% at ``M~ = 100``). Top: exact mean
(+-2 s.e.) and both laws; bottom: relative gaps, with the allowance of the
bounded law shaded. Inset: the field and its ``rho_field``.
Parameters as in ``paper_checks/check_bounded_laws.py`` (N = 20, M = 6, R = 30 m).

Run ``python figures/fig_bounded_laws.py OUT_DIR [--quick]``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from crlb.paper.checks.check_bounded_laws import FIELDS, N_AGENTS, N_ANCHORS, RADIUS, anchor_study
from crlb.scaling import AnchorTrials

from ._common import figure_main, save_figure


def levels(quick: bool = False) -> np.ndarray:
    """The figure's ``M~``: 13 log-spaced levels from 10 to 10^4 (6 from 32 to 3162 quick)."""
    lo, hi, n = (1.5, 3.5, 6) if quick else (1.0, 4.0, 13)
    return np.unique(np.round(np.logspace(lo, hi, n)).astype(int))


def main(
    out_dir: str | Path, quick: bool = False, *, trials: list[AnchorTrials] | None = None
) -> list[Path]:
    """Write ``fig_bounded_laws.png`` and ``.pdf``.

    Parameters
    ----------
    out_dir : str or Path
        Output directory (created if needed).
    quick : bool
        40 deployments and 6 levels instead of 300 and 13.
    trials : list of AnchorTrials, optional
        The study of every field of ``FIELDS`` (``anchor_study(levels(quick), B, quick)``),
        already run, e.g. to report its numbers as well; default: run it here.

    Returns
    -------
    list of Path
        The PNG and PDF files written.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    if trials is None:
        trials = anchor_study(levels(quick), 40 if quick else 300, quick)
    fig = Figure(figsize=(13.0, 6.5))
    axes = fig.subplots(2, 3, sharex=True, height_ratios=(3, 2))
    for col, ((name, field), t) in enumerate(zip(FIELDS, trials)):
        ms = t.n_new_anchors
        top, bottom = axes[0, col], axes[1, col]
        new, paper = t.summary(kind="bounded"), t.summary()
        top.errorbar(
            ms, new.exact_mean, yerr=2 * new.exact_se, fmt="o", ms=3, color="k", capsize=2,
            label="exact mean (+-2 s.e.)",
        )  # fmt: skip
        top.plot(ms, new.law_mean, color="tab:green", label="bounded-field law")
        top.plot(ms, paper.law_mean, "--", color="tab:blue", label="Theorem 2 (rho_field)")
        for s, color, label in (
            (new, "tab:green", "bounded-field law"),
            (paper, "tab:blue", "Theorem 2 (rho_field)"),
        ):
            bottom.errorbar(
                ms, s.rel_gap, yerr=2 * s.rel_gap_se, fmt="o-", ms=3, capsize=2, color=color,
                label=label,
            )  # fmt: skip
        bottom.fill_between(ms, -t.allowance(), 0 * ms, color="0.85", label="Jensen allowance")
        bottom.axhline(0.0, color="0.3", lw=0.8)
        top.set_xscale("log")
        top.set_yscale("log")
        top.set_title(
            f"{name}: {field.describe()}\n{new.n_used} deployments ({new.n_skipped} skipped)",
            fontsize=9,
        )
        top.grid(alpha=0.3, which="both")
        top.legend(fontsize=7, frameon=False, loc="lower left")
        _inset(top, field, t)
        bottom.set_ylim(-0.4, 0.05)
        bottom.set_xlabel(r"new anchors $\tilde M$")
        bottom.grid(alpha=0.3, which="both")
        bottom.legend(fontsize=7, frameon=False, loc="lower right")
    axes[0, 0].set_ylabel(r"$\mathrm{Tr}(\tilde F_G^{-1})$ [m$^2$] (unit g)")
    axes[1, 0].set_ylabel("(law - exact) / exact")
    fig.suptitle(
        f"Anchor law in bounded fields (N = {N_AGENTS}, M = {N_ANCHORS}, R = {RADIUS:g} m): "
        "exact Monte Carlo, Theorem 2, and Tr((F_G + M~ D)^-1)",
        fontsize=10,
    )
    fig.tight_layout()
    return save_figure(fig, out, "fig_bounded_laws", draft=quick)


def _inset(ax, field, t) -> None:
    """The field's outline in the upper right corner of ``ax``."""
    ins = ax.inset_axes((0.68, 0.6, 0.3, 0.36))
    v = np.vstack([field.vertices, field.vertices[:1]])
    ins.fill(v[:, 0], v[:, 1], color="0.92", ec="0.3", lw=0.8)
    ins.set_aspect("equal")
    ins.set_xticks([])
    ins.set_yticks([])
    ins.set_title(f"rho = {t.rho():.3f}", fontsize=6)


if __name__ == "__main__":
    figure_main(main)
