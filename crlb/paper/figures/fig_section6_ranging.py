"""Section VI, Fig. "ErrorRanging" and Table "Neff": error and N_eff against the ranging noise.

Claims: with sigma_sat = 10 m, sigma_INS = 1 m/s and alpha = 0.5, "at very low
values of sigma_R, the performance of the algorithm is close to the lower
bound. However as sigma_R increases, the performance quickly deviates from
the bound though it follows the scaling trend without diverging"; and the
average effective number of particles grows with sigma_R: the paper's table
gives 84.3, 162.2, 245.1, 306.3, 402.2 for sigma_R = 1, ..., 5 m (2000
particles, resampling below 30).

Writes ``fig_section6_ranging.{png,pdf}`` and ``table_section6_neff.{md,csv}``
(our average N_eff, before resampling, over vehicles and steps after the
burn-in, next to the paper's).

Run ``python figures/fig_section6_ranging.py OUT_DIR [--quick]``.
"""

from __future__ import annotations

from pathlib import Path

from crlb.plotting import plot_sweep, save_figure
from crlb.vehicular import reduce_sweep, run_section6_sweep

from ._common import figure_main

FIXED = {"sigma_sat": [10.0], "sigma_ins": [1.0], "alpha": [0.5]}
SIGMA_R = [1.0, 2.0, 3.0, 4.0, 5.0]
QUICK_SIGMA_R = [1.0, 3.0]
#: The paper's Table: average N_eff against sigma_R [m].
PAPER_NEFF = {1.0: 84.3, 2.0: 162.2, 3.0: 245.1, 4.0: 306.3, 5.0: 402.2}


def main(out_dir: str | Path, quick: bool = False) -> list[Path]:
    """Run the sweep; write the figure and the N_eff table into ``out_dir``."""
    out = Path(out_dir)
    store = None if quick else out / "sweeps" / "ranging"
    grid = {**FIXED, "sigma_r": QUICK_SIGMA_R if quick else SIGMA_R}
    r = reduce_sweep(run_section6_sweep(grid, quick=quick, store=store), "sigma_r")
    fig = plot_sweep(
        r["x"], r, xlabel="$\\sigma_R$, LOS ranging noise [m]",
        title="$\\sigma_{sat}$ = 10 m, $\\sigma_{INS}$ = 1 m/s, $\\alpha$ = 0.5, radius 50 m",
    )  # fmt: skip
    paths = save_figure(fig, out, "fig_section6_ranging")
    rows = [(float(x), float(n), PAPER_NEFF.get(float(x))) for x, n in zip(r["x"], r["neff_mean"])]
    md = ["| sigma_R [m] | average N_eff (ours) | paper |", "|---|---|---|"]
    md += [f"| {x:g} | {n:.1f} | {'' if p is None else p} |" for x, n, p in rows]
    csv = ["sigma_r_m,neff_ours,neff_paper"]
    csv += [f"{x:g},{n:.2f},{'' if p is None else p}" for x, n, p in rows]
    (out / "table_section6_neff.md").write_text("\n".join(md) + "\n")
    (out / "table_section6_neff.csv").write_text("\n".join(csv) + "\n")
    return [*paths, out / "table_section6_neff.md", out / "table_section6_neff.csv"]


if __name__ == "__main__":
    figure_main(main)
