"""Fig. 5(a) of the paper: ``1/g`` against the LOS fraction alpha, and ``sigma^2/alpha``.

Claim reproduced: Fig. 5(a) shows "the behavior of g(p_NOISE) as a function of
alpha for p_NLOS being ex-gaussian and positive mean gaussian having the same
mean and variance", compared against ``sigma^2/alpha``. The paper does not give
the NLOS parameters: the three panels use ``sigma = 1 m`` and ``tau = 1, 3,
5 m`` (the NLOS Gaussian is ``N(tau, sigma^2 + tau^2)``). Values from
:func:`crlb.los_nlos_information`; ``paper_checks/check_fig5a.py`` tests the
claims made about the figure.

Run ``python figures/fig_5a.py OUT_DIR [--quick]``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from crlb.paper.checks.check_fig5a import SIGMA, TAUS, curves

from ._common import figure_main, save_figure


def main(out_dir: str | Path, quick: bool = False) -> list[Path]:
    """Write ``fig_5a.png`` and ``fig_5a.pdf``.

    Parameters
    ----------
    out_dir : str or Path
        Output directory (created if needed).
    quick : bool
        200 alpha points instead of 2000, lower resolution.

    Returns
    -------
    list of Path
        The PNG and PDF files written.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    alpha = np.linspace(0.0, 1.0, 201 if quick else 2001)
    fig = Figure(figsize=(11.0, 3.6))
    axes = fig.subplots(1, len(TAUS), sharey=True)
    with np.errstate(divide="ignore"):
        oracle = np.where(alpha > 0, SIGMA**2 / np.where(alpha > 0, alpha, 1.0), np.inf)
    for ax, tau in zip(axes, TAUS):
        c = curves(tau, alpha)
        ax.plot(alpha, c["ex-Gaussian"], color="tab:blue", label="ex-Gaussian NLOS")
        ax.plot(
            alpha, c["Gaussian"], color="tab:orange", ls="--", label="Gaussian NLOS, same mean, var"
        )
        ax.plot(
            alpha[1:],
            oracle[1:],
            color="0.3",
            ls=":",
            label=r"$\sigma^2/\alpha$ (oracle LOS labels)",
        )
        ax.set_yscale("log")
        ax.set_ylim(0.8, 40.0)
        ax.set_xlim(0.0, 1.0)
        ax.set_xlabel(r"LOS fraction $\alpha$")
        ax.set_title(rf"$\tau$ = {tau:g} m", fontsize=10)
        ax.grid(alpha=0.3, which="both")
    axes[0].set_ylabel(r"$1/g(p_{NOISE})$ [m$^2$]")
    axes[0].legend(fontsize=7, frameon=False, loc="upper right")
    fig.suptitle(
        rf"Fig. 5(a): CRLB scale 1/g, LOS N(0, $\sigma^2$) mixed with NLOS, "
        rf"$\sigma$ = {SIGMA:g} m",
        fontsize=10,
    )
    fig.tight_layout()
    return save_figure(fig, out, "fig_5a", draft=quick)


if __name__ == "__main__":
    figure_main(main)
