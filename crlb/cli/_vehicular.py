"""The paper's Section VI on the command line: ``simulate`` (the cooperative particle filter).

Settings come from a configuration file, then the flags, then ``--set``
overrides (in that order of precedence, the last winning); :mod:`crlb.vehicular`
is imported inside :func:`run_simulate`.
"""

from __future__ import annotations

import argparse

from crlb._lib.outputs import output_directory

from ._common import emit

__all__ = ["add_simulate", "run_simulate"]


def add_simulate(p: argparse.ArgumentParser) -> None:
    p.add_argument("--config", metavar="FILE", help="TOML/YAML/JSON with [scenario] and [filter]")
    p.add_argument(
        "--set",
        dest="sets",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override a setting, e.g. --set scenario.sigma_r=2 (repeatable)",
    )
    p.add_argument("--seed", type=int, help="root seed of every random stream")
    p.add_argument("--steps", type=int, help="time steps (scenario.n_steps; 100 = 10 s)")
    p.add_argument("--particles", type=int, help="particles per vehicle (filter.n_particles)")
    p.add_argument("--no-baseline", action="store_true", help="skip the least-squares GPS fixes")
    p.add_argument("--no-bounds", action="store_true", help="skip the full and causal CRLB")
    p.add_argument("--keep-errors", action="store_true", help="include every error in the output")
    p.add_argument("--out", metavar="DIR", help="write metrics.json and error plots to DIR")
    p.add_argument("--json", action="store_true", help="machine-readable output")


def _flag_settings(args: argparse.Namespace) -> dict:
    """The settings the flags give (a nested mapping, like a configuration file's)."""
    flags: dict = {}
    if args.seed is not None:
        flags["seed"] = args.seed
    if args.steps is not None:
        flags.setdefault("scenario", {})["n_steps"] = args.steps
    if args.particles is not None:
        flags.setdefault("filter", {})["n_particles"] = args.particles
    if args.no_baseline:
        flags["baseline"] = False
    if args.no_bounds:
        flags["bounds"] = False
    if args.keep_errors:
        flags["keep_errors"] = True
    flags["progress"] = False if args.json else None
    return flags


def run_simulate(args: argparse.Namespace) -> None:
    from crlb.vehicular import load_config, merge_config, parse_overrides, run, save_run

    if args.out:  # before the run: a bad directory must not cost the results
        output_directory(args.out, param="--out")
    base = load_config(args.config).to_dict() if args.config else {}
    config = merge_config(merge_config(base, _flag_settings(args)), parse_overrides(args.sets))
    metrics = run(config)
    if args.out:
        save_run(metrics, args.out)
    emit(args, metrics, _summary_text(metrics["summary"]))


def _summary_text(s: dict) -> str:
    def f(key: str) -> str:
        v = s.get(key)
        return "n/a" if v is None else f"{v:.3g}"

    return "\n".join(
        [
            f"{s['n_vehicles']} vehicles, {s['n_steps']} steps (first {s['burn_in']} left out)",
            f"filter: mean error {f('mean_error')} m, RMSE {f('rmse')} m, "
            f"90th percentile {f('p90_error')} m",
            f"bounds: causal CRLB {f('bound_causal_rms')} m, full CRLB {f('bound_full_rms')} m",
            f"least-squares GPS: mean error {f('ls_mean_error')} m, fix rate {f('ls_fix_rate')}",
            f"N_eff mean {f('neff_mean')}; resampled {s.get('resampling_count')} times; "
            f"diverged fraction {f('diverged_fraction')}",
        ]
    )
