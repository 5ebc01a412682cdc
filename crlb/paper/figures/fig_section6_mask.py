"""Section VI, Fig. "ErrorMaskAngle": error against the elevation mask (satellites seen).

Claim: with GPS and Galileo satellites as anchors, sigma_sat = 10 m,
sigma_R = 2 m, sigma_INS = 5 m/s, alpha = 0.5 and a communication radius of
10 m (about 5 neighbours), the cooperative filter stays accurate as the mask
angle rises and fewer satellites are seen, while "a standard least squares
GPS receiver ... is significantly worse off at lower satellite visibility
mainly due to the NLOS nature of the measurements".

Every vehicle uses the same fixed mask at every step (the x axis); the top
axis gives the mean number of satellites a vehicle sees. The LS baseline
(:mod:`crlb.vehicular`, satellites only, two unknowns: no clock bias in the
simulation) is averaged over the steps where it has a fix (at least two
satellites).

Run ``python figures/fig_section6_mask.py OUT_DIR [--quick]``.
"""

from __future__ import annotations

from pathlib import Path

from crlb.plotting import plot_sweep, save_figure
from crlb.vehicular import reduce_sweep, run_section6_sweep

from ._common import figure_main

FIXED = {"constellation": ["gps+galileo"], "sigma_sat": [10.0], "sigma_r": [2.0],
         "sigma_ins": [5.0], "alpha": [0.5], "radius": [10.0]}  # fmt: skip
MASKS = [0.0, 10.0, 20.0, 30.0, 40.0, 50.0, 60.0, 70.0, 80.0]
QUICK_MASKS = [10.0, 60.0]


def main(out_dir: str | Path, quick: bool = False) -> list[Path]:
    """Run the sweep and write ``fig_section6_mask.{png,pdf}`` into ``out_dir``."""
    out = Path(out_dir)
    store = None if quick else out / "sweeps" / "mask"
    grid = {**FIXED, "mask": QUICK_MASKS if quick else MASKS}
    r = reduce_sweep(run_section6_sweep(grid, quick=quick, store=store), "mask")
    fig = plot_sweep(
        r["x"], r, xlabel="elevation mask [deg]", baseline=True, logy=True,
        title="GPS + Galileo, $\\sigma_{sat}$ = 10 m, $\\sigma_R$ = 2 m, "
        "$\\sigma_{INS}$ = 5 m/s, $\\alpha$ = 0.5, radius 10 m",
        top_axis=("satellites seen per vehicle", r["mean_satellites_seen"]),
    )  # fmt: skip
    return save_figure(fig, out, "fig_section6_mask")


if __name__ == "__main__":
    figure_main(main)
