"""What persistent LOS/NLOS states cost: the valid bound against rho, and the filter against it.

Scenario: the paper's Section VI road (32 vehicles on a 100 m ring, 4
lanes, alpha = 0.5, sigma_r = 1 m, tau = 5 m, satellites under the [55, 85]
deg mask, the 10 m coarse fix), 30 steps (3 s) to keep the dense Fisher
matrix of all steps small. Every link's LOS/NLOS state is a Markov chain
with persistence rho (:class:`crlb.vehicular.Scenario`, ``los_persistence``);
the simulations of all rho share their random numbers, so the geometry and
the noise draws are the same and only the states' persistence changes.

Left: RMS over vehicles and steps of the full (smoothing) CRLB with
persistent states (:func:`crlb.vehicular.persistent_bounds`, score
correlations from 20000 simulated sequences per link class), in total and
its relative part (the common translation removed), in per cent of the
i.i.d. mixture bound that ignores the persistence (constant in rho). Right: the
cooperative particle filter (1000 particles, 3 replicates) at rho = 0.5 and
0.9 against the valid bounds (causal and full) and the i.i.d. ones (RMS
over the replicates). The numbers are written to
``fig_persistence.json``.

Run ``python figures/fig_persistence.py [OUT_DIR] [--quick]``.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from crlb.vehicular import (
    Scenario,
    experiment,
    persistent_bounds,
    scenario_bounds,
    simulate,
    split_bounds,
)

from ._common import figure_main, save_figure

RHOS = (0.0, 0.25, 0.5, 0.75, 0.9, 0.95)
FILTER_RHOS = (0.5, 0.9)
FULL = {"n_steps": 30, "sequences": 20000, "particles": 1000, "replicates": 3}
QUICK = {"n_steps": 8, "vehicles_per_lane": 2, "sequences": 2000, "particles": 100,
         "replicates": 1}  # fmt: skip


def _rms(a) -> float:
    a = np.asarray(a, dtype=float)
    return float(np.sqrt(np.mean(a * a)))


def bound_curve(scenario: dict, rhos, n_sequences: int, seed: int = 1) -> dict:
    """The persistent and i.i.d. RMS bounds of one simulation per rho (common random numbers)."""
    rows = []
    for i, rho in enumerate(rhos):
        sim = simulate(Scenario(**scenario, los_persistence=rho), rng=seed)
        b = persistent_bounds(sim, n_sequences=n_sequences, rng=[seed, i])
        rows.append({"rho": rho, "full": _rms(b.full_rmse), "full_rel": _rms(b.full_rel),
                     "full_cm": _rms(b.full_cm)})  # fmt: skip
    sim = simulate(Scenario(**scenario), rng=seed)
    iid, split = scenario_bounds(sim), split_bounds(sim)
    return {
        "persistent": rows,
        "iid": {"full": _rms(iid.full_rmse), "causal": _rms(iid.causal_rmse),
                "full_rel": _rms(split["full_rel"]), "causal_rel": _rms(split["causal_rel"])},
    }  # fmt: skip


def filter_runs(scenario: dict, rho: float, size: dict, seed: int = 7) -> dict:
    """Particle filter replicates at one rho with the valid and the i.i.d. bounds of each."""
    out = {"rho": rho, "rmse": [], "persistent_full": [], "persistent_causal": [],
           "iid_full": [], "iid_causal": []}  # fmt: skip
    tables = None
    for child in np.random.SeedSequence([seed, int(rho * 1000)]).spawn(size["replicates"]):
        cfg = {"seed": int(child.generate_state(1)[0]), "burn_in": 0, "baseline": False,
               "filter": {"n_particles": size["particles"]},
               "scenario": {**scenario, "los_persistence": rho}}  # fmt: skip
        ex = experiment(cfg)
        b = persistent_bounds(ex.sim, n_sequences=size["sequences"], tables=tables,
                              causal=True, rng=child)  # fmt: skip
        tables = b.tables  # one table per link class, reused by every replicate
        out["rmse"].append(_rms(ex.errors))
        out["persistent_full"].append(_rms(b.full_rmse))
        out["persistent_causal"].append(_rms(b.causal_rmse))
        out["iid_full"].append(_rms(ex.bounds.full_rmse))
        out["iid_causal"].append(_rms(ex.bounds.causal_rmse))
    return out


def _draw(curve: dict, runs: list[dict], quick: bool) -> Figure:
    fig = Figure(figsize=(7.5, 3.4) if quick else (9.0, 3.8))
    ax, ax2 = fig.subplots(1, 2, width_ratios=(3, 2))
    rho = [r["rho"] for r in curve["persistent"]]
    for key, color, label in (("full", "tab:blue", "RMS"),
                              ("full_rel", "tab:green", "relative part")):  # fmt: skip
        change = [100.0 * (r[key] / curve["iid"][key] - 1.0) for r in curve["persistent"]]
        ax.plot(rho, change, "o-", color=color,
                label=f"{label} ({curve['iid'][key]:.2f} m i.i.d.)")  # fmt: skip
    ax.axhline(0.0, color="k", lw=0.8)
    ax.set_xlabel("LOS/NLOS persistence rho")
    ax.set_ylabel("full CRLB vs the i.i.d. mixture bound [%]")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7, frameon=False)
    ax.set_title("the valid bound against rho", fontsize=9)
    for i, r in enumerate(runs):
        x = i + np.linspace(-0.1, 0.1, len(r["rmse"]))
        ax2.plot(x, r["rmse"], "o", color="k", ms=4, label="filter RMSE" if i == 0 else None)
        for key, color, ls, side, label in (
            ("persistent_causal", "tab:blue", "-", -1, "persistent causal CRLB"),
            ("persistent_full", "tab:blue", ":", -1, "persistent full CRLB"),
            ("iid_causal", "tab:red", "-", 1, "i.i.d. causal CRLB"),
            ("iid_full", "tab:red", ":", 1, "i.i.d. full CRLB"),
        ):  # fmt: skip
            lo, hi = (i - 0.35, i) if side < 0 else (i, i + 0.35)
            ax2.hlines(np.sqrt(np.mean(np.square(r[key]))), lo, hi, color=color, ls=ls,
                       label=label if i == 0 else None)  # fmt: skip
    ax2.set_xticks(range(len(runs)), [f"rho = {r['rho']:g}" for r in runs])
    ax2.set_xlim(-0.5, len(runs) - 0.5)
    ax2.set_yscale("log")
    ax2.set_ylabel("RMSE [m]")
    ax2.grid(True, which="both", axis="y", alpha=0.3)
    ax2.legend(fontsize=7, frameon=False)
    ax2.set_title("particle filter against the bounds", fontsize=9)
    fig.tight_layout()
    return fig


def redraw(numbers: str | Path, out_dir: str | Path) -> list[Path]:
    """Draw the figure again from a ``fig_persistence.json`` written by :func:`main`."""
    d = json.loads(Path(numbers).read_text())
    return save_figure(_draw(d["bounds"], d["filter"], False), out_dir, "fig_persistence")


def main(out_dir: str | Path, quick: bool = False) -> list[Path]:
    """Compute the bounds against rho and the filter runs; write the figure and its numbers.

    Parameters
    ----------
    out_dir : str or Path
        Output directory (created if needed).
    quick : bool
        Small version: 8 vehicles, 8 steps, 2000 sequences, one 100-particle replicate.

    Returns
    -------
    list of Path
        The PNG and PDF files and ``fig_persistence.json``.
    """
    size = QUICK if quick else FULL
    scenario = {"n_steps": size["n_steps"]}
    if "vehicles_per_lane" in size:
        scenario["vehicles_per_lane"] = size["vehicles_per_lane"]
    rhos = (0.0, 0.5, 0.9) if quick else RHOS
    curve = bound_curve(scenario, rhos, size["sequences"])
    runs = [filter_runs(scenario, rho, size) for rho in FILTER_RHOS]
    paths = save_figure(_draw(curve, runs, quick), out_dir, "fig_persistence", draft=quick)
    numbers = Path(out_dir) / "fig_persistence.json"
    numbers.write_text(json.dumps({"size": size, "bounds": curve, "filter": runs}, indent=1))
    return [*paths, numbers]


if __name__ == "__main__":
    figure_main(main)
