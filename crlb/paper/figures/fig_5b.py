"""Fig. 5(b) of the paper: ``g'(alpha) = dg/dalpha`` for the ex-Gaussian NLOS mixture.

Claim reproduced: Fig. 5(b) plots "g'(alpha) as a function of alpha for
ex-gaussian". Two independent computations are overlaid: the integral over n
of the sympy-derived integrand ``d/dalpha (p'^2/p)``
(:func:`crlb.symbolic.noise.numeric_integrands`, markers) and the log-space
quadrature of :func:`crlb.los_nlos_information` with ``derivative=True``
(lines); the closed-form end values ``g'(0) = 0`` and ``g'(1) = 2 tau^2 /
sigma^4`` are marked at alpha = 1. The right panel shows how slowly ``g'``
approaches ``g'(1)``: the NLOS tail dominates the Gaussian one only beyond
``n ~ sigma sqrt(2 ln(1/(1 - alpha)))``, so ``g'(1 - 1e-15)`` is still a
quarter of ``g'(1)`` for ``tau = 5 sigma``. ``sigma = 1 m``, ``tau = 1, 3, 5 m`` (the
paper does not give its parameters). ``paper_checks/check_fig5b.py`` tests the
claims made about the figure.

Run ``python figures/fig_5b.py OUT_DIR [--quick]``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from crlb.paper.checks.check_fig5b import SIGMA, TAUS, dg_curve, symbolic_dg

from ._common import figure_main, save_figure


def main(out_dir: str | Path, quick: bool = False) -> list[Path]:
    """Write ``fig_5b.png`` and ``fig_5b.pdf``.

    Parameters
    ----------
    out_dir : str or Path
        Output directory (created if needed).
    quick : bool
        Fewer alpha points and symbolic markers, lower resolution.

    Returns
    -------
    list of Path
        The PNG and PDF files written.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    alpha = np.linspace(0.0, 0.999, 200 if quick else 2000)
    marks = np.linspace(0.05, 0.95, 7 if quick else 19)
    fig = Figure(figsize=(10.0, 4.2))
    ax, ax2 = fig.subplots(1, 2, width_ratios=(3, 2))
    gap = np.logspace(-15, 0, 61 if quick else 301)
    for tau, color in zip(TAUS, ("tab:blue", "tab:orange", "tab:green")):
        _, dg_end = dg_curve(1.0 - gap[:-1], tau)
        ax2.plot(gap[:-1], dg_end, color=color)
        ax2.axhline(2 * tau**2 / SIGMA**4, color=color, ls=":", lw=1)
        _, dg = dg_curve(alpha, tau)
        ax.plot(alpha, dg, color=color, label=rf"$\tau$ = {tau:g} m (log-space quadrature)")
        sym = [symbolic_dg(a, tau) for a in marks]
        ax.plot(marks, sym, "o", ms=4, mfc="none", color=color)
        ax.plot([1.0], [2 * tau**2 / SIGMA**4], "*", ms=9, color=color)
    ax.plot([], [], "o", mfc="none", color="0.3", label="sympy integrand, integrated over n")
    ax.plot([], [], "*", color="0.3", label=r"$g'(1) = 2\tau^2/\sigma^4$ (closed form)")
    ax.set_yscale("log")
    ax.set_ylim(1e-3, 100.0)
    ax.set_xlim(0.0, 1.02)
    ax.set_xlabel(r"LOS fraction $\alpha$")
    ax.set_ylabel(r"$g'(\alpha) = dg/d\alpha$ [m$^{-2}$]")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=7, frameon=False, loc="upper left")
    ax.set_title(
        rf"Fig. 5(b): $dg/d\alpha$, LOS N(0, $\sigma^2$) + ex-Gaussian NLOS, "
        rf"$\sigma$ = {SIGMA:g} m;"
        "\n"
        r"$g'(0) = 0$ exactly, $g'$ non-decreasing ($g$ convex)",
        fontsize=9,
    )
    ax2.set_xscale("log")
    ax2.set_yscale("log")
    ax2.set_ylim(1e-1, 100.0)
    ax2.set_xlabel(r"NLOS fraction $1 - \alpha$")
    ax2.set_ylabel(r"$g'(\alpha)$ [m$^{-2}$]")
    ax2.grid(alpha=0.3, which="both")
    ax2.set_title(
        r"near $\alpha = 1$: $g'$ reaches $2\tau^2/\sigma^4$ (dotted) only as"
        "\n"
        r"$1 - \alpha \to 0$ faster than any power",
        fontsize=9,
    )
    fig.tight_layout()
    return save_figure(fig, out, "fig_5b", draft=quick)


if __name__ == "__main__":
    figure_main(main)
