"""Section VI, Fig. "ErrorINS": error against the INS noise sigma_INS.

Claim: with sigma_sat = 10 m, sigma_R = 3 m and alpha = 0.5, "clearly the
performance diverges from the bound as the measurement noise becomes large.
This is an inherent limitation of the algorithm given that each vehicle uses
an estimate of the neighbor's location extrapolated using only the INS
measurements"; errors below 1 m/s "can be tolerated by the algorithm".
Points where the filter flagged a divergence are circled.

Run ``python figures/fig_section6_ins.py OUT_DIR [--quick]``.
"""

from __future__ import annotations

from pathlib import Path

from crlb.plotting import plot_sweep, save_figure
from crlb.vehicular import reduce_sweep, run_section6_sweep

from ._common import figure_main

FIXED = {"sigma_sat": [10.0], "sigma_r": [3.0], "alpha": [0.5]}
SIGMA_INS = [0.25, 0.5, 1.0, 2.0, 5.0, 10.0]
QUICK_SIGMA_INS = [1.0, 10.0]


def main(out_dir: str | Path, quick: bool = False) -> list[Path]:
    """Run the sweep and write ``fig_section6_ins.{png,pdf}`` into ``out_dir``."""
    out = Path(out_dir)
    store = None if quick else out / "sweeps" / "ins"
    grid = {**FIXED, "sigma_ins": QUICK_SIGMA_INS if quick else SIGMA_INS}
    r = reduce_sweep(run_section6_sweep(grid, quick=quick, store=store), "sigma_ins")
    fig = plot_sweep(
        r["x"], r, xlabel="$\\sigma_{INS}$, INS velocity noise [m/s]", logy=True,
        title="$\\sigma_{sat}$ = 10 m, $\\sigma_R$ = 3 m, $\\alpha$ = 0.5, radius 50 m",
    )  # fmt: skip
    return save_figure(fig, out, "fig_section6_ins")


if __name__ == "__main__":
    figure_main(main)
