r"""Run the paper's Section VI experiment: scenario, filter, LS baseline and bounds -> metrics.

One configuration (a :class:`RunConfig`, or a TOML/YAML/JSON mapping of the same
keys) is simulated once (:mod:`crlb.vehicular`), the cooperative particle
filter runs on it (:mod:`crlb.vehicular`), the least-squares GPS receiver
(:mod:`crlb.vehicular`) runs on the satellite readings alone, and the full and
causal CRLB (:mod:`crlb.mobile`) are evaluated on the *same* graphs with the
same noise model per link class. :func:`run` returns a JSON-ready dict of
metrics (:func:`experiment` returns the arrays). :func:`section6_task` is
the same run as a task of :func:`crlb.sweep.run_sweep` (a parameter grid
times replicates, seeded, parallel, resumable; :func:`crlb.vehicular.run_section6_sweep`).
The configuration is described in :class:`crlb.vehicular.RunConfig`, the
bounds and their prior in :func:`crlb.vehicular.scenario_bounds`.

Errors and bounds
    The error of vehicle ``k`` at step ``t`` is ``|hat u - u|`` with the
    minimum image along the ring. The bounds are RMSE bounds
    ``sqrt(trace C)``; across vehicles (and steps) they are combined as RMS,
    ``sqrt(mean trace C)``, which bounds the filter's RMSE. The paper plots the
    mean error, which is at most the RMSE; the metrics give both.

Divergence
    The filter's own flags (:mod:`crlb.vehicular`) are reported per step and as
    fractions; independently, the truth-based ``lost_fraction`` counts
    errors above ``lost_error`` (25 m by default). Summary errors are over all
    vehicles, including diverged ones, and the flags say so.

Examples
--------
>>> m = run({"seed": 1, "burn_in": 1,
...          "scenario": {"n_steps": 4, "vehicles_per_lane": 2, "radius": 20.0},
...          "filter": {"n_particles": 200}})
>>> m["summary"]["n_vehicles"], len(m["per_step"]["mean_error"])
(8, 4)
>>> s = m["summary"]  # smoothing can only help: full <= causal
>>> bool(s["bound_full_rms"] <= s["bound_causal_rms"])
True
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from crlb._lib.frozen import freeze_arrays, readonly
from crlb._lib.jsonio import json_ready
from crlb._lib.outputs import output_directory
from crlb._lib.torus import min_image
from crlb.mobile import MobileBounds
from crlb.plotting import plot_run, save_figure
from crlb.sweep import task as sweep_task

from ._bounds import SPLIT_KEYS, bounds_and_split
from ._config import _SWEEP_PARAMETERS, RunConfig, as_config, config_from_params
from ._filter import DIVERGED_OFF_ROAD, DIVERGED_READINGS, FilterResult, run_filter
from ._gps_receiver import LsFixes, ls_track
from ._scenario import Simulation, simulate

__all__ = [
    "Experiment",
    "error_vectors",
    "experiment",
    "mirror_locked",
    "position_errors",
    "run",
    "save_run",
    "section6_task",
    "split_errors",
]


def error_vectors(estimate: NDArray[np.float64], sim: Simulation, *, wrap: bool = True):
    """Position error vectors [m], shape (T, N, 2); minimum image along the ring if ``wrap``.

    Parameters
    ----------
    estimate : ndarray, shape (T, N, 2)
        Estimated positions [m], x unwrapped like ``sim.truth``.
    sim : Simulation
    wrap : bool
        Take the x error modulo the ring (``road_length``) into
        ``[-road_length/2, road_length/2]``.

    Returns
    -------
    ndarray, shape (T, N, 2)

    Examples
    --------
    >>> from crlb.vehicular import Scenario, simulate
    >>> sim = simulate(Scenario(n_steps=2, vehicles_per_lane=1), rng=0)
    >>> shifted = sim.truth + [sim.scenario.road_length + 0.5, 0.0]  # one lap ahead
    >>> bool(np.allclose(position_errors(shifted, sim), 0.5))
    True
    >>> bool(np.allclose(position_errors(shifted, sim, wrap=False), 100.5))
    True
    """
    d = np.asarray(estimate, dtype=float) - sim.truth
    if wrap:
        L = sim.scenario.road_length
        min_image(d, (L, math.inf), out=d)
    return d


def position_errors(estimate: NDArray[np.float64], sim: Simulation, *, wrap: bool = True):
    """Euclidean position errors [m], shape (T, N); minimum image along the ring if ``wrap``.

    Parameters as in :func:`error_vectors`.
    """
    d = error_vectors(estimate, sim, wrap=wrap)
    return np.hypot(d[..., 0], d[..., 1])


def mirror_locked(estimate: NDArray[np.float64], sim: Simulation) -> NDArray[np.bool_]:
    """Truth-based mirror lock: the estimate is nearer the mirror image of the lane, shape (T, N).

    A vehicle is mirror-locked at a step when its cross-road estimate is more
    than half a lane width from the truth and nearer the truth's mirror image
    across the road axis (``y -> n_lanes lane_width - y``) than the truth. For
    judging the filter's own detector (:class:`crlb.vehicular.FilterResult`),
    which never sees the truth.

    Parameters
    ----------
    estimate : ndarray, shape (T, N, 2)
        Estimated positions [m].
    sim : Simulation

    Returns
    -------
    ndarray of bool, shape (T, N)

    Examples
    --------
    >>> from crlb.vehicular import Scenario, simulate
    >>> sim = simulate(Scenario(n_steps=1, vehicles_per_lane=1), rng=0)
    >>> flipped = sim.truth * [1.0, -1.0] + [0.0, 16.0]  # every vehicle in its mirror lane
    >>> mirror_locked(flipped, sim).tolist(), bool(mirror_locked(sim.truth, sim).any())
    ([[True, True, True, True]], False)
    """
    sc = sim.scenario
    y = np.asarray(estimate, dtype=float)[..., 1]
    true_y = sim.truth[..., 1]
    mirror = sc.n_lanes * sc.lane_width - true_y
    off = np.abs(y - true_y)
    return (off > 0.5 * sc.lane_width) & (np.abs(y - mirror) < off)


def split_errors(errors_xy: NDArray[np.float64]) -> tuple[NDArray, NDArray]:
    """Common translation ``|c_t|`` (T,) and relative errors ``|e_k - c_t|`` (T, N) [m].

    Parameters
    ----------
    errors_xy : ndarray, shape (T, N, 2)
        Error vectors [m] (:func:`error_vectors`); ``c_t`` is their mean over
        the vehicles.

    Returns
    -------
    (ndarray, ndarray)
        Shapes (T,) and (T, N).

    Examples
    --------
    >>> cm, rel = split_errors(np.array([[[1.0, 0.0], [3.0, 0.0]]]))
    >>> cm.tolist(), rel.tolist()
    ([2.0], [[1.0, 1.0]])
    """
    c = errors_xy.mean(axis=1)
    return np.hypot(c[:, 0], c[:, 1]), np.linalg.norm(errors_xy - c[:, None, :], axis=2)


def _num(x) -> float | None:
    return json_ready(float(x))


def _list(a) -> list:
    return json_ready(np.asarray(a, dtype=float).ravel())


def _rms(a, axis=None):
    a = np.asarray(a, dtype=float)
    return np.sqrt(np.mean(a * a, axis=axis))


def _seeds(seed: int | None) -> list[np.random.SeedSequence]:
    return np.random.SeedSequence(seed).spawn(2)


@dataclass(frozen=True, eq=False)
class Experiment:
    """Everything one configuration produced (arrays over steps ``t`` and vehicles ``k``).

    Attributes
    ----------
    config : RunConfig
    sim : Simulation
    filter : FilterResult
    errors : ndarray, shape (T, N)
        Filter position errors [m] (minimum image along the ring).
    bounds : MobileBounds or None
    ls : LsFixes or None
    ls_errors : ndarray, shape (T, N), or None
        LS errors [m]; NaN where there is no fix.
    cm_errors : ndarray, shape (T,)
        Norm of the filter's mean error over the vehicles (common translation) [m].
    rel_errors : ndarray, shape (T, N)
        Filter errors with the common translation removed [m].
    split : dict or None
        :func:`split_bounds`.
    runtime : dict
        Seconds per part.

    Examples
    --------
    An experiment compares by identity, and its arrays are read-only:

    >>> ex = experiment({"seed": 2, "burn_in": 1, "filter": {"n_particles": 50},
    ...                  "scenario": {"n_steps": 2, "vehicles_per_lane": 1}})
    >>> ex == ex, ex.errors.flags.writeable
    (True, False)
    """

    config: RunConfig
    sim: Simulation
    filter: FilterResult
    errors: NDArray[np.float64]
    cm_errors: NDArray[np.float64]
    rel_errors: NDArray[np.float64]
    bounds: MobileBounds | None
    split: dict | None
    ls: LsFixes | None
    ls_errors: NDArray[np.float64] | None
    runtime: dict

    def __post_init__(self) -> None:
        freeze_arrays(self)
        if self.split is not None:
            object.__setattr__(self, "split", {k: readonly(v) for k, v in self.split.items()})


def experiment(config: RunConfig | Mapping | str | Path | None = None) -> Experiment:
    """Simulate one configuration: scenario, filter, bounds and LS baseline, as arrays.

    Parameters
    ----------
    config : RunConfig, mapping, path or None
        See :func:`crlb.vehicular.as_config`.

    Returns
    -------
    Experiment

    Raises
    ------
    InvalidParameterError
        An invalid configuration (named by its key path).

    Examples
    --------
    >>> ex = experiment({"seed": 2, "burn_in": 1, "filter": {"n_particles": 100},
    ...                  "scenario": {"n_steps": 3, "vehicles_per_lane": 1, "radius": 20.0}})
    >>> ex.errors.shape, ex.bounds.full_rmse.shape, sorted(ex.split)
    ((3, 4), (3, 4), ['causal_cm', 'causal_rel', 'full_cm', 'full_rel'])
    """
    cfg = as_config(config)
    t0 = time.perf_counter()
    seq_sim, seq_filter = _seeds(cfg.seed)
    sim = simulate(cfg.scenario, rng=seq_sim)
    t1 = time.perf_counter()
    res = run_filter(sim, cfg.filter, rng=seq_filter, progress=cfg.progress)
    t2 = time.perf_counter()
    bounds, split = bounds_and_split(sim) if cfg.bounds else (None, None)
    t3 = time.perf_counter()
    ls = ls_track(sim) if cfg.baseline else None
    t4 = time.perf_counter()
    runtime = {
        "scenario": t1 - t0,
        "filter": t2 - t1,
        "bounds": t3 - t2,
        "baseline": t4 - t3,
        "total": t4 - t0,
        "filter_per_step": (t2 - t1) / sim.n_steps,
    }
    d = error_vectors(res.mean, sim)
    cm, rel = split_errors(d)
    return Experiment(
        config=cfg,
        sim=sim,
        filter=res,
        errors=np.hypot(d[..., 0], d[..., 1]),
        cm_errors=cm,
        rel_errors=rel,
        bounds=bounds,
        split=split,
        ls=ls,
        ls_errors=None if ls is None else position_errors(ls.position, sim, wrap=False),
        runtime=runtime,
    )


def _summary(ex: Experiment) -> dict[str, Any]:
    """Statistics over the steps after the burn-in (floats; NaN where undefined)."""
    cfg, res, sim = ex.config, ex.filter, ex.sim
    b = cfg.burn_in
    after = ex.errors[b:]
    out: dict[str, Any] = {
        "mean_error": after.mean(),
        "p10_error": np.percentile(after, 10),
        "p90_error": np.percentile(after, 90),
        "rmse": _rms(after),
        "neff_mean": res.neff[b:].mean(),
        "neff_median": np.median(res.neff[b:]),
        "resampling_count": int(res.resampled.sum()),
        "redraw_count": int(res.redrawn.sum()),
        "diverged_fraction": res.diverged[b:].mean(),
        "diverged_vehicles": int(res.diverged.any(axis=0).sum()),
        "diverged_off_road": int(((res.divergence & DIVERGED_OFF_ROAD) != 0).sum()),
        "diverged_readings": int(((res.divergence & DIVERGED_READINGS) != 0).sum()),
        "lost_fraction": (after > cfg.lost_error).mean(),
        "mirror_flag_fraction": res.mirror[b:].mean(),
        "mirror_locked_fraction": mirror_locked(res.mean, sim)[b:].mean(),
        "mean_neighbours": sim.mean_neighbours(),
        "mean_satellites_seen": sim.mean_satellites_seen(),
        "cm_rmse": _rms(ex.cm_errors[b:]),
        "prior_cm_error": float(np.linalg.norm((sim.prior_mean - sim.truth[0]).mean(axis=0))),
        "rel_rmse": _rms(ex.rel_errors[b:]),
        "bound_full_rms": np.nan,
        "bound_causal_rms": np.nan,
        "bound_full_cm": np.nan,
        "bound_causal_cm": np.nan,
        "bound_full_rel": np.nan,
        "bound_causal_rel": np.nan,
        "ls_mean_error": np.nan,
        "ls_p90_error": np.nan,
        "ls_rmse": np.nan,
        "ls_fix_rate": np.nan,
    }
    if ex.bounds is not None:
        out["bound_full_rms"] = _rms(ex.bounds.full_rmse[b:])
        out["bound_causal_rms"] = _rms(ex.bounds.causal_rmse[b:])
    if ex.split is not None:
        for key, v in ex.split.items():
            out[f"bound_{key}"] = _rms(v[b:])
    if ex.ls is not None:
        e = ex.ls_errors[b:][np.isfinite(ex.ls_errors[b:])]
        if e.size:
            out["ls_mean_error"] = e.mean()
            out["ls_p90_error"] = np.percentile(e, 90)
            out["ls_rmse"] = _rms(e)
        out["ls_fix_rate"] = ex.ls.has_fix[b:].mean()
    return {k: (v if isinstance(v, int) else float(v)) for k, v in out.items()}


def _per_step(ex: Experiment) -> dict[str, NDArray]:
    sim, res, err = ex.sim, ex.filter, ex.errors
    T = sim.n_steps
    out = {
        "distance": np.abs(sim.truth[:, :, 0] - sim.truth[0, :, 0]).mean(axis=1),
        "mean_error": err.mean(axis=1),
        "p90_error": np.percentile(err, 90, axis=1),
        "rmse": _rms(err, axis=1),
        "neff_mean": res.neff.mean(axis=1),
        "resampled": res.resampled.sum(axis=1),
        "diverged": res.diverged.sum(axis=1),
        "diverged_fraction": res.diverged.mean(axis=1),
        "mirror_flagged": res.mirror.sum(axis=1),
        "cm_error": ex.cm_errors,
        "rel_rmse": _rms(ex.rel_errors, axis=1),
        "bound_full_rms": np.full(T, np.nan),
        "bound_causal_rms": np.full(T, np.nan),
        **{f"bound_{k}": np.full(T, np.nan) for k in SPLIT_KEYS},
        "ls_mean_error": np.full(T, np.nan),
        "ls_fixes": np.zeros(T, dtype=int),
    }
    if ex.bounds is not None:
        out["bound_full_rms"] = _rms(ex.bounds.full_rmse, axis=1)
        out["bound_causal_rms"] = _rms(ex.bounds.causal_rmse, axis=1)
    if ex.split is not None:
        out.update({f"bound_{k}": v for k, v in ex.split.items()})
    if ex.ls is not None:
        fixes = ex.ls.has_fix.sum(axis=1)
        total = np.where(ex.ls.has_fix, ex.ls_errors, 0.0).sum(axis=1)
        out["ls_mean_error"] = np.where(fixes > 0, total / np.maximum(fixes, 1), np.nan)
        out["ls_fixes"] = fixes
    return out


def run(config: RunConfig | Mapping | str | Path | None = None) -> dict:
    """Simulate one configuration and return its metrics (JSON-ready).

    Parameters
    ----------
    config : RunConfig, mapping, path or None
        See :class:`RunConfig` and :func:`config_from_mapping`; a path is read by
        :func:`load_config`.

    Returns
    -------
    dict
        ``config`` (the settings used), ``summary`` (statistics over the
        steps ``t >= burn_in``: ``mean_error``, ``p10_error``, ``p90_error``,
        ``rmse``, ``bound_full_rms``, ``bound_causal_rms``, ``neff_mean``,
        ``neff_median``, ``resampling_count``, ``redraw_count``,
        ``diverged_fraction``, ``diverged_vehicles``, ``diverged_off_road``,
        ``diverged_readings``, ``lost_fraction``, ``ls_mean_error``,
        ``ls_p90_error``, ``ls_rmse``, ``ls_fix_rate``, ``ls_no_fix``
        (counts by reason), ``mean_neighbours``, ``mean_satellites_seen``),
        ``per_step`` (lists over all steps: ``mean_error``, ``p90_error``,
        ``rmse``, ``bound_full_rms``, ``bound_causal_rms``, ``neff_mean``,
        ``resampled``, ``diverged``, ``ls_mean_error``, ``ls_fixes``,
        ``distance`` = mean distance travelled [m]), ``runtime`` [s] per part,
        and ``errors`` / ``ls_errors`` (flat lists after the burn-in) if
        ``keep_errors``. Non-finite numbers are ``None``.

    Raises
    ------
    InvalidParameterError
        An invalid configuration (named by its key path).

    Examples
    --------
    >>> m = run({"seed": 2, "burn_in": 1, "baseline": False, "filter": {"n_particles": 100},
    ...          "scenario": {"n_steps": 3, "vehicles_per_lane": 1, "radius": 20.0}})
    >>> m["summary"]["n_steps"], m["summary"]["ls_fix_rate"], len(m["per_step"]["rmse"])
    (3, None, 3)
    """
    ex = experiment(config)
    summary = {k: (v if isinstance(v, int) else _num(v)) for k, v in _summary(ex).items()}
    if ex.ls is not None:
        summary["ls_no_fix"] = {k: v for k, v in ex.ls.counts().items() if k != "fix"}
    summary.update(n_vehicles=ex.sim.n_vehicles, n_steps=ex.sim.n_steps, burn_in=ex.config.burn_in)
    per_step = {
        k: (v.tolist() if v.dtype.kind in "iub" else _list(v)) for k, v in _per_step(ex).items()
    }
    out = {
        "config": ex.config.to_dict(),
        "summary": summary,
        "per_step": per_step,
        "runtime": ex.runtime,
    }
    if ex.config.keep_errors:
        b = ex.config.burn_in
        out["errors"] = _list(ex.errors[b:])
        if ex.ls is not None:
            e = ex.ls_errors[b:]
            out["ls_errors"] = _list(e[np.isfinite(e)])
    return out


def save_run(metrics: Mapping, out_dir: str | Path) -> list[Path]:
    """Write ``metrics.json`` and ``errors.{png,pdf}`` (error against distance) of :func:`run`.

    Parameters
    ----------
    metrics : mapping
        :func:`run`'s result.
    out_dir : str or Path
        Directory, created if needed.

    Returns
    -------
    list of Path
        The JSON file, the PNG and the PDF (:func:`crlb.plotting.plot_run`).

    Raises
    ------
    InvalidParameterError
        ``out_dir`` is a file or cannot be created or written (checked before
        anything is written).
    ValueError
        ``metrics`` holds a non-finite number (:func:`run` gives None instead).

    Examples
    --------
    >>> import tempfile
    >>> m = run({"seed": 2, "burn_in": 1, "filter": {"n_particles": 100},
    ...          "scenario": {"n_steps": 3, "vehicles_per_lane": 1, "radius": 20.0}})
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     names = [p.name for p in save_run(m, tmp)]
    >>> names
    ['metrics.json', 'errors.png', 'errors.pdf']
    """
    out = output_directory(out_dir, param="out_dir")
    text = json.dumps(metrics, indent=1, allow_nan=False)  # refuses NaN before writing
    figure = plot_run(metrics)
    out.mkdir(parents=True, exist_ok=True)
    path = out / "metrics.json"
    path.write_text(text)
    return [path, *save_figure(figure, out, "errors")]


_STEP_OUTPUTS = (
    ("mean_error", "step_mean_error"),
    ("rmse", "step_rmse"),
    ("bound_full_rms", "step_bound_full"),
    ("bound_causal_rms", "step_bound_causal"),
    ("neff_mean", "step_neff"),
    ("distance", "step_distance"),
    ("ls_mean_error", "step_ls_mean_error"),
    ("diverged_fraction", "step_diverged_fraction"),
    ("cm_error", "step_cm_error"),
    ("rel_rmse", "step_rel_rmse"),
    ("bound_causal_cm", "step_bound_causal_cm"),
    ("bound_causal_rel", "step_bound_causal_rel"),
    ("bound_full_cm", "step_bound_full_cm"),
    ("bound_full_rel", "step_bound_full_rel"),
)


@sweep_task("crlb.simulate:section6_task")
def section6_task(params: Mapping[str, Any], rng: np.random.Generator) -> dict[str, Any]:
    """One replicate of a Section VI experiment, for :func:`crlb.sweep.run_sweep`.

    Parameters
    ----------
    params : mapping
        Flat parameters, see :func:`config_from_params`.
    rng : numpy.random.Generator
        The unit's generator; one draw of it seeds the scenario and the filter.

    Returns
    -------
    dict
        The scalar summary of :func:`run` (NaN where undefined), the arrays
        ``errors`` and ``ls_errors`` of shape (T - burn_in, N) [m] (NaN =
        no LS fix), and per-step arrays of shape (T,): ``step_mean_error``,
        ``step_rmse``, ``step_bound_full``, ``step_bound_causal``,
        ``step_neff``, ``step_distance`` [m], ``step_ls_mean_error``,
        ``step_diverged_fraction``.

    Raises
    ------
    InvalidParameterError
        An unknown or invalid parameter (:func:`crlb.vehicular.config_from_params`).

    Examples
    --------
    >>> out = section6_task({"n_steps": 3, "vehicles_per_lane": 1, "n_particles": 50,
    ...                      "burn_in": 1}, np.random.default_rng(0))
    >>> out["errors"].shape, out["step_bound_causal"].shape
    ((2, 4), (3,))
    """
    seed = int(rng.integers(2**62))
    ex = experiment(config_from_params(dict(params), seed=seed))
    out: dict[str, Any] = dict(_summary(ex))
    b = ex.config.burn_in
    out["errors"] = ex.errors[b:]
    out["ls_errors"] = (
        ex.ls_errors[b:] if ex.ls_errors is not None else np.full(ex.errors[b:].shape, np.nan)
    )
    steps = _per_step(ex)
    for key, name in _STEP_OUTPUTS:
        out[name] = np.asarray(steps[key], dtype=float)
    out["runtime"] = ex.runtime["total"]
    return out


section6_task.sweep_parameters = _SWEEP_PARAMETERS  # type: ignore[attr-defined]
