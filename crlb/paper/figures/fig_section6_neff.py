"""Section VI, Fig. "Neff": the effective number of particles against time.

Claim: starting from 2000 particles (resampling below N_eff = 30), "the
effective number of particles is around 100 depending on the parameters",
and "N_eff ... increases over time since, after resampling we would have a
larger number of distinct particles closer to the mean value". Shown for the
default setting (sigma_sat = 10 m, sigma_INS = 1 m/s, alpha = 0.5, radius
50 m) at two ranging noises; N_eff is recorded before resampling and
averaged over vehicles and replicates.

Run ``python figures/fig_section6_neff.py OUT_DIR [--quick]``.
"""

from __future__ import annotations

from pathlib import Path

from matplotlib.figure import Figure

from crlb.vehicular import reduce_steps, run_section6_sweep

from ._common import figure_main, save_figure

FIXED = {"sigma_sat": [10.0], "sigma_ins": [1.0], "alpha": [0.5], "burn_in": [0]}
SIGMA_R = [1.0, 3.0]


def main(out_dir: str | Path, quick: bool = False) -> list[Path]:
    """Run the filter and write ``fig_section6_neff.{png,pdf}`` into ``out_dir``."""
    out = Path(out_dir)
    store = None if quick else out / "sweeps" / "neff"
    s = reduce_steps(run_section6_sweep({**FIXED, "sigma_r": SIGMA_R}, quick=quick,
                                        store=store), "sigma_r")  # fmt: skip
    fig = Figure(figsize=(5.5, 4.0))
    ax = fig.subplots()
    for i, sr in enumerate(s["x"]):
        t = range(1, s["neff_mean"].shape[1] + 1)
        ax.plot(t, s["neff_mean"][i], ".-", label=f"$\\sigma_R$ = {sr:g} m")
    ax.axhline(30, color="0.5", ls=":", label="resampling threshold 30")
    ax.set_xlabel("time step (100 ms)")
    ax.set_ylabel("average $N_{eff}$ (before resampling)")
    ax.set_yscale("log")
    ax.set_title("$\\sigma_{sat}$ = 10 m, $\\sigma_{INS}$ = 1 m/s, $\\alpha$ = 0.5, radius 50 m",
                 fontsize=9)  # fmt: skip
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    return save_figure(fig, out, "fig_section6_neff", draft=quick)


if __name__ == "__main__":
    figure_main(main)
