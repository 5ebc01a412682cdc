"""Section VI, Fig. "ErrorAlpha": error against the fraction of LOS readings alpha.

Claim: with sigma_sat = 10 m, sigma_R = 1 m and sigma_INS = 1 m/s, "the errors
are seen to be quite reasonable over a wide range of alpha ... the performance
is close to the bound at higher signal-to-noise ratio i.e. large alpha". The
same alpha applies to the V2V and the satellite readings.

Run ``python figures/fig_section6_alpha.py OUT_DIR [--quick]``.
"""

from __future__ import annotations

from pathlib import Path

from crlb.plotting import plot_sweep, save_figure
from crlb.vehicular import reduce_sweep, run_section6_sweep

from ._common import figure_main

FIXED = {"sigma_sat": [10.0], "sigma_r": [1.0], "sigma_ins": [1.0]}
ALPHA = [0.1, 0.3, 0.5, 0.7, 0.9, 1.0]
QUICK_ALPHA = [0.3, 0.9]


def main(out_dir: str | Path, quick: bool = False) -> list[Path]:
    """Run the sweep and write ``fig_section6_alpha.{png,pdf}`` into ``out_dir``."""
    out = Path(out_dir)
    store = None if quick else out / "sweeps" / "alpha"
    grid = {**FIXED, "alpha": QUICK_ALPHA if quick else ALPHA}
    r = reduce_sweep(run_section6_sweep(grid, quick=quick, store=store), "alpha")
    fig = plot_sweep(
        r["x"], r, xlabel="$\\alpha$, fraction of LOS readings",
        title="$\\sigma_{sat}$ = 10 m, $\\sigma_R$ = 1 m, $\\sigma_{INS}$ = 1 m/s, radius 50 m",
    )  # fmt: skip
    return save_figure(fig, out, "fig_section6_alpha")


if __name__ == "__main__":
    figure_main(main)
