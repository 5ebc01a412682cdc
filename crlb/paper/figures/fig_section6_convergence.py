"""Section VI, Fig. "conv": error convergence against the distance travelled.

Claim: for sigma_R = 1 m, sigma_sat = 10 m, sigma_INS = 1 m/s, alpha = 0.5 and a
communication radius of 50 m the errors converge, "in around 10 steps"
(Conclusion). Per step: the filter's mean error over vehicles and replicates
with 10-90 % bars, its RMSE, and the full and causal CRLB.

Run ``python figures/fig_section6_convergence.py OUT_DIR [--quick]``.
"""

from __future__ import annotations

from pathlib import Path

from crlb.plotting import plot_steps, save_figure
from crlb.vehicular import reduce_steps, run_section6_sweep

from ._common import figure_main

GRID = {"sigma_r": [1.0], "sigma_sat": [10.0], "sigma_ins": [1.0], "alpha": [0.5],
        "radius": [50.0], "burn_in": [0]}  # fmt: skip


def main(out_dir: str | Path, quick: bool = False) -> list[Path]:
    """Run the filter and write ``fig_section6_convergence.{png,pdf}`` into ``out_dir``."""
    out = Path(out_dir)
    store = None if quick else out / "sweeps" / "convergence"
    s = reduce_steps(run_section6_sweep(GRID, quick=quick, store=store))
    fig = plot_steps(
        s, title="$\\sigma_R$ = 1 m, $\\sigma_{sat}$ = 10 m, $\\sigma_{INS}$ = 1 m/s, "
        "$\\alpha$ = 0.5, radius 50 m",
    )  # fmt: skip
    return save_figure(fig, out, "fig_section6_convergence")


if __name__ == "__main__":
    figure_main(main)
