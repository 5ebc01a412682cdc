"""What estimating a receiver clock costs the vehicles of Section VI, and what the bound costs.

Run ``python benchmarks/bench_mobile_clock.py`` (about 15 s; ``--quick``: 20
steps, a few seconds). The paper's scenario (``crlb.vehicular.Scenario()``
defaults, 32 vehicles, 100 steps of 0.1 s, seed 0) with its satellite links
as ranges (known clocks, the paper) or as pseudoranges with a random-walk
receiver clock per vehicle (``satellite_links="pseudorange"``,
``clock_drift_sigma`` [m per step]), through
:func:`crlb.vehicular.scenario_bounds` (:func:`crlb.mobile_bounds`). Per row:
satellites seen per vehicle and step, the mean full and causal position
bounds [m], the mean full clock bound [m] and the CPU time of the bound [s].

1. The paper's mask, [55, 85] deg: a vehicle sees at most one satellite per
   step, so its pseudorange informs only its clock, and the bound is that
   of a road without satellites (the "no satellites" row, mask 90 deg).
2. Open-sky masks (30 and 10 deg, fixed): three and eight satellites per
   vehicle and step, so the clock can be estimated; the rows show its cost.

The last line is the speed target: the CPU time of the bound with clocks
(``d N + C = 96`` unknowns per step) over the bound with known clocks
(``d N = 64``), for the paper's mask.
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # one core against one core
os.environ.setdefault("NUMBA_NUM_THREADS", "1")

import argparse
import time

import numpy as np

from crlb.vehicular import Scenario, scenario_bounds, simulate

DRIFTS = (0.01, 0.1, 1.0, 10.0)  # [m per step]


def row(label: str, sc: Scenario, seed: int, repeat: int = 3) -> dict:
    """Bounds of one scenario: means over vehicles and steps, best CPU time of ``repeat``."""
    sim = simulate(sc, rng=seed)
    best = np.inf
    for _ in range(repeat):
        t = time.process_time()
        b = scenario_bounds(sim)
        best = min(best, time.process_time() - t)
    clock = b.full_clock_rmse
    out = {
        "label": label,
        "satellites": sim.mean_satellites_seen(),
        "full": float(np.mean(b.full_rmse)),
        "causal": float(np.mean(b.causal_rmse)),
        "clock": float(np.nanmean(clock)) if not np.isnan(clock).all() else None,
        "cpu": best,
    }
    clock_text = "-" if out["clock"] is None else f"{out['clock']:.3f}"
    print(f"{label:>34} {out['satellites']:6.2f} {out['full']:9.3f} {out['causal']:9.3f} "
          f"{clock_text:>9} {best:8.3f}")  # fmt: skip
    return out


def table(title: str, base: Scenario, seed: int, *, drifts=DRIFTS, none: bool = False):
    print(f"\n{title}")
    print(f"{'satellite links':>34} {'sat/veh':>6} {'full [m]':>9} {'causal':>9} "
          f"{'clock [m]':>9} {'CPU [s]':>8}")  # fmt: skip
    rows = [row("ranges (known clocks)", base, seed)]
    for d in drifts:
        sc = base.replace(satellite_links="pseudorange", clock_drift_sigma=d)
        rows.append(row(f"pseudoranges, drift {d:g} m/step", sc, seed))
    if none:
        rows.append(row("no satellites (mask 90 deg)", base.replace(mask_deg=(90.0, 90.0)), seed))
    return rows


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="20 steps")
    parser.add_argument("--steps", type=int, default=None, help="time steps (default 100)")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)
    steps = args.steps or (20 if args.quick else 100)
    base = Scenario(n_steps=steps)
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(f"Section VI, {base.n_vehicles} vehicles, {steps} steps, seed {args.seed}; "
          f"load average {load:.2f}")  # fmt: skip
    out = {"paper": table("1. the paper's mask [55, 85] deg", base, args.seed, none=True)}
    for part, mask in (("2a", 30.0), ("2b", 10.0)):
        out[f"mask{mask:g}"] = table(f"{part}. open sky, mask {mask:g} deg",
                                     base.replace(mask_deg=(mask, mask)), args.seed,
                                     drifts=(0.1, 1.0))  # fmt: skip
    paper = out["paper"]
    ratio = np.mean([r["cpu"] for r in paper[1 : 1 + len(DRIFTS)]]) / paper[0]["cpu"]
    print(f"\nCPU time of the bound with clocks / with known clocks (paper's mask): {ratio:.2f}")
    out["cpu_ratio"] = float(ratio)
    return out


if __name__ == "__main__":
    main()
