"""Section VI, Fig. "div": the filter diverges when the INS noise is large.

Claim: for sigma_R = 3 m and sigma_INS = 10 m/s "clearly the algorithm
diverges ... since each vehicle extrapolates the neighbor's location using
the INS measurements and uses that to compute its own belief". Error against
the distance travelled (as in :mod:`figures.fig_section6_convergence`), with
the fraction of vehicles the filter flags as diverged (right axis; rule in
:mod:`crlb.vehicular`), over 30 s (about 400 m) at full size.

Run ``python figures/fig_section6_divergence.py OUT_DIR [--quick]``.
"""

from __future__ import annotations

from pathlib import Path

from crlb.plotting import plot_steps, save_figure
from crlb.vehicular import reduce_steps, run_section6_sweep

from ._common import figure_main

GRID = {"sigma_r": [3.0], "sigma_sat": [10.0], "sigma_ins": [10.0], "alpha": [0.5],
        "radius": [50.0], "burn_in": [0]}  # fmt: skip
#: 30 s (about 400 m driven): three times the other figures, to see whether the error grows.
FULL_STEPS = 300


def main(out_dir: str | Path, quick: bool = False) -> list[Path]:
    """Run the filter and write ``fig_section6_divergence.{png,pdf}`` into ``out_dir``."""
    out = Path(out_dir)
    store = None if quick else out / "sweeps" / "divergence"
    grid = GRID if quick else {**GRID, "n_steps": [FULL_STEPS]}
    s = reduce_steps(run_section6_sweep(grid, quick=quick, store=store))
    fig = plot_steps(
        s, divergence=True,
        title="$\\sigma_R$ = 3 m, $\\sigma_{INS}$ = 10 m/s, $\\sigma_{sat}$ = 10 m, "
        "$\\alpha$ = 0.5, radius 50 m",
    )  # fmt: skip
    return save_figure(fig, out, "fig_section6_divergence")


if __name__ == "__main__":
    figure_main(main)
