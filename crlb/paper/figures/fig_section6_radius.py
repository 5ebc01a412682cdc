"""Section VI, Fig. "ErrorVeh": error against the communication radius.

Claim: with sigma_sat = 10 m, sigma_R = 1 m, sigma_INS = 1 m/s and alpha = 0.5,
"there is diminishing returns with increased radius". The top axis gives the
mean number of V2V neighbours. On the 100 m ring the minimum-image distance
is at most about 51.4 m, so 50 m links nearly every pair.

Run ``python figures/fig_section6_radius.py OUT_DIR [--quick]``.
"""

from __future__ import annotations

from pathlib import Path

from crlb.plotting import plot_sweep, save_figure
from crlb.vehicular import reduce_sweep, run_section6_sweep

from ._common import figure_main

FIXED = {"sigma_sat": [10.0], "sigma_r": [1.0], "sigma_ins": [1.0], "alpha": [0.5]}
RADIUS = [5.0, 10.0, 20.0, 30.0, 40.0, 50.0]
QUICK_RADIUS = [10.0, 50.0]


def main(out_dir: str | Path, quick: bool = False) -> list[Path]:
    """Run the sweep and write ``fig_section6_radius.{png,pdf}`` into ``out_dir``."""
    out = Path(out_dir)
    store = None if quick else out / "sweeps" / "radius"
    grid = {**FIXED, "radius": QUICK_RADIUS if quick else RADIUS}
    r = reduce_sweep(run_section6_sweep(grid, quick=quick, store=store), "radius")
    fig = plot_sweep(
        r["x"], r, xlabel="communication radius [m]", logy=True,
        title="$\\sigma_{sat}$ = 10 m, $\\sigma_R$ = 1 m, $\\sigma_{INS}$ = 1 m/s, $\\alpha$ = 0.5",
        top_axis=("V2V neighbours per vehicle", r["mean_neighbours"]),
    )  # fmt: skip
    return save_figure(fig, out, "fig_section6_radius")


if __name__ == "__main__":
    figure_main(main)
