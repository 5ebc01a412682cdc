r"""Run the paper's Section VI experiment: scenario, filter, LS baseline and bounds -> metrics.

One configuration (a :class:`RunConfig`, or a TOML/YAML/JSON mapping of the same
keys) is simulated once (:mod:`crlb.vehicular`), the cooperative particle
filter runs on it (:mod:`crlb.vehicular`), the least-squares GPS receiver
(:mod:`crlb.vehicular`) runs on the satellite readings alone, and the full and
causal CRLB (:mod:`crlb.mobile`) are evaluated on the *same* graphs with the
same noise model per link class. :func:`run` returns a JSON-ready dict of
metrics (:func:`experiment` returns the arrays). :func:`section6_task` is
the same run as a task of :func:`crlb.sweep.run_sweep` (a parameter grid
times replicates, seeded, parallel, resumable), and :func:`reduce_sweep` /
:func:`plot_sweep` turn a sweep into the paper's figures
(``figures/fig_section6_*.py``).

Configuration file (TOML)::

    seed = 1          # all randomness; replicates use spawned seeds
    burn_in = 10      # steps left out of the summary statistics
    [scenario]        # fields of crlb.vehicular.Scenario
    sigma_r = 2.0
    mask_deg = [55.0, 85.0]
    [filter]          # fields of crlb.vehicular.FilterSettings
    n_particles = 2000

Errors and bounds
    The error of vehicle ``k`` at step ``t`` is ``|hat u - u|`` with the
    minimum image along the ring. The bounds are RMSE bounds
    ``sqrt(trace C)``; across vehicles (and steps) they are combined as RMS,
    ``sqrt(mean trace C)``, which bounds the filter's RMSE. The paper plots the
    mean error, which is at most the RMSE; the metrics give both.

Prior information
    The filter starts from the scenario's coarse fix ``N(u0, prior_sigma^2
    I)``; the bounds get the same information, ``I / prior_sigma^2`` added to
    the first step's Fisher block. This matters: under the [55, 85] deg mask a
    vehicle rarely sees more than one satellite, all at nearly the same
    azimuth, so the common translation of the whole network across that
    azimuth is observable only through the satellites' slow motion (full
    CRLB of order 600 m without a prior over 10 s); the prior, shared by 32
    vehicles, fixes it to about ``prior_sigma / sqrt(32)``.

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

import dataclasses
import json
import math
import time
import tomllib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from crlb._lib.jsonio import json_ready
from crlb._lib.torus import min_image
from crlb._lib.validate import integer, real
from crlb.errors import InvalidParameterError
from crlb.fisher import fisher_matrix
from crlb.linalg import filtered_information, smoothed_information
from crlb.mobile import MobileBounds, block_tridiagonal_bounds, mobile_bounds
from crlb.plotting import save_figure

from ._filter import DIVERGED_OFF_ROAD, DIVERGED_READINGS, FilterResult, FilterSettings, run_filter
from ._gps_receiver import LsFixes, ls_track
from ._scenario import Scenario, Simulation, _dataclass_from_mapping, simulate

__all__ = [
    "Experiment",
    "RunConfig",
    "as_config",
    "config_from_mapping",
    "config_from_params",
    "experiment",
    "load_config",
    "merge_config",
    "parse_overrides",
    "plot_steps",
    "plot_sweep",
    "position_errors",
    "reduce_steps",
    "reduce_sweep",
    "run",
    "run_section6_sweep",
    "save_run",
    "scenario_bounds",
    "section6_task",
]


@dataclass(frozen=True)
class RunConfig:
    """One experiment: a scenario, filter settings and the evaluation options.

    Attributes
    ----------
    scenario : Scenario
    filter : FilterSettings
    seed : int or None
        Seed of all randomness (scenario and filter streams are spawned from it).
    burn_in : int
        Leading steps excluded from the summary statistics (10: the paper's
        "errors converge in around 10 steps").
    baseline : bool
        Run the least-squares GPS receiver.
    bounds : bool
        Compute the full and causal CRLB.
    keep_errors : bool
        Include every error after the burn-in in the result (to pool
        replicates for percentiles).
    lost_error : float
        Errors above this [m] count as lost in ``lost_fraction``.
    progress : bool or None
        Progress bar (tqdm) for the filter; ``None`` = only on a terminal.
    """

    scenario: Scenario = field(default_factory=Scenario)
    filter: FilterSettings = field(default_factory=FilterSettings)
    seed: int | None = 0
    burn_in: int = 10
    baseline: bool = True
    bounds: bool = True
    keep_errors: bool = False
    lost_error: float = 25.0
    progress: bool | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.scenario, Scenario):
            raise InvalidParameterError(f"scenario must be a Scenario, got {self.scenario!r}")
        if not isinstance(self.filter, FilterSettings):
            raise InvalidParameterError(f"filter must be FilterSettings, got {self.filter!r}")
        s = self.seed
        if s is not None and (isinstance(s, bool) or not isinstance(s, (int, np.integer)) or s < 0):
            raise InvalidParameterError(f"seed must be a non-negative integer or None, got {s!r}")
        b = integer("burn_in", self.burn_in, minimum=0)
        if b >= self.scenario.n_steps:
            raise InvalidParameterError(
                f"burn_in={b} leaves no step of scenario.n_steps={self.scenario.n_steps}"
            )
        for name in ("baseline", "bounds", "keep_errors"):
            if not isinstance(getattr(self, name), bool):
                raise InvalidParameterError(f"{name} must be true or false, got "
                                            f"{getattr(self, name)!r}")  # fmt: skip
        if self.progress is not None and not isinstance(self.progress, bool):
            raise InvalidParameterError(f"progress must be true, false or None, got "
                                        f"{self.progress!r}")  # fmt: skip
        real("lost_error", self.lost_error, unit="m", minimum=0.0, allow_inf=True)

    def to_dict(self) -> dict:
        """The configuration as plain data (the inverse of :func:`config_from_mapping`)."""

        def plain(obj):
            out = {}
            for f in dataclasses.fields(obj):
                if not f.init:
                    continue
                v = getattr(obj, f.name)
                if isinstance(v, tuple):
                    v = [x if isinstance(x, (int, float, str)) else str(x) for x in v]
                elif not isinstance(v, (int, float, str, bool, type(None))):
                    v = str(v)
                out[f.name] = v
            return out

        top = {k: v for k, v in plain(self).items() if k not in ("scenario", "filter")}
        return {**top, "scenario": plain(self.scenario), "filter": plain(self.filter)}


_TOP_KEYS = {f.name for f in dataclasses.fields(RunConfig)}


def config_from_mapping(spec: Mapping, source: str = "config") -> RunConfig:
    """Build a :class:`RunConfig` from a mapping with optional ``scenario`` and ``filter`` tables.

    Raises
    ------
    InvalidParameterError
        An unknown key or an invalid value; the message names the key path
        (``scenario.alpha``) and ``source``.

    Examples
    --------
    >>> config_from_mapping({"scenario": {"alpha": 1.5}})
    Traceback (most recent call last):
    ...
    crlb.errors.InvalidParameterError: config: scenario.alpha must be in [0, 1], got 1.5
    """
    if not isinstance(spec, Mapping):
        raise InvalidParameterError(f"{source}: expected a table of settings, got {spec!r}")
    for key in spec:
        if key not in _TOP_KEYS:
            raise InvalidParameterError(
                f"{source}: unknown key {key!r} (known: {', '.join(sorted(_TOP_KEYS))})"
            )
    try:
        kw: dict[str, Any] = {k: v for k, v in spec.items() if k not in ("scenario", "filter")}
        kw["scenario"] = _dataclass_from_mapping(Scenario, spec.get("scenario", {}), "scenario")
        kw["filter"] = _dataclass_from_mapping(FilterSettings, spec.get("filter", {}), "filter")
        return RunConfig(**kw)
    except InvalidParameterError as exc:
        raise InvalidParameterError(f"{source}: {exc}") from None


def load_config(path: str | Path) -> RunConfig:
    """Read a configuration file: TOML (``.toml``), YAML (``.yaml``/``.yml``, PyYAML) or JSON.

    Raises
    ------
    InvalidParameterError
        Unreadable or malformed file (with the parser's line and column), or
        an invalid setting (with the key path and the file name).
    """
    p = Path(path)
    try:
        text = p.read_text()
    except OSError as exc:
        raise InvalidParameterError(f"{p}: cannot read the configuration ({exc})") from None
    suffix = p.suffix.lower()
    try:
        if suffix == ".toml":
            spec = tomllib.loads(text)
        elif suffix in (".yaml", ".yml"):
            try:
                import yaml
            except ImportError:
                raise InvalidParameterError(
                    f"{p}: reading YAML needs PyYAML (pip install pyyaml); use TOML instead"
                ) from None
            spec = yaml.safe_load(text)
        elif suffix == ".json":
            spec = json.loads(text)
        else:
            raise InvalidParameterError(
                f"{p}: unknown configuration format {suffix!r} (use .toml, .yaml or .json)"
            )
    except InvalidParameterError:
        raise
    except Exception as exc:  # the parsers' own errors carry line and column
        raise InvalidParameterError(f"{p}: {type(exc).__name__}: {exc}") from None
    return config_from_mapping({} if spec is None else spec, source=str(p))


def as_config(config: RunConfig | Mapping | str | Path | None) -> RunConfig:
    """A :class:`RunConfig` from itself, a mapping, or a file path."""
    if config is None:
        return RunConfig()
    if isinstance(config, RunConfig):
        return config
    if isinstance(config, Mapping):
        return config_from_mapping(config)
    if isinstance(config, (str, Path)):
        return load_config(config)
    raise InvalidParameterError(f"config must be a RunConfig, a mapping or a path, got {config!r}")


def parse_overrides(items: Sequence[str]) -> dict:
    """``["scenario.sigma_r=2", "seed=3", "scenario.mask_deg=[50, 60]"]`` -> a nested mapping.

    Values are parsed as TOML values (numbers, booleans, strings in quotes,
    arrays); anything that does not parse is taken as a bare string. For a
    command line: ``crlb simulate --set scenario.sigma_r=2``.

    Raises
    ------
    InvalidParameterError
        An item without ``=`` or with an empty key.

    Examples
    --------
    >>> parse_overrides(["scenario.sigma_r=2", "scenario.constellation=gps+galileo", "seed=3"])
    {'scenario': {'sigma_r': 2, 'constellation': 'gps+galileo'}, 'seed': 3}
    """
    out: dict = {}
    for item in items:
        key, sep, text = item.partition("=")
        key = key.strip()
        if not sep or not key:
            raise InvalidParameterError(f"override {item!r}: expected KEY=VALUE (e.g. seed=3)")
        try:
            value = tomllib.loads(f"v = {text.strip()}")["v"]
        except tomllib.TOMLDecodeError:
            value = text.strip()
        node = out
        *heads, last = key.split(".")
        for h in heads:
            node = node.setdefault(h, {})
            if not isinstance(node, dict):
                raise InvalidParameterError(f"override {item!r}: {h!r} is not a table")
        node[last] = value
    return out


def merge_config(base: Mapping, overrides: Mapping) -> dict:
    """Nested merge of two configuration mappings (``overrides`` wins)."""
    out = {k: (dict(v) if isinstance(v, Mapping) else v) for k, v in base.items()}
    for k, v in overrides.items():
        if isinstance(v, Mapping) and isinstance(out.get(k), Mapping):
            out[k] = merge_config(out[k], v)
        else:
            out[k] = v
    return out


def save_run(metrics: Mapping, out_dir: str | Path) -> list[Path]:
    """Write ``metrics.json`` and ``errors.{png,pdf}`` (error against distance) of :func:`run`."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    path = out / "metrics.json"
    path.write_text(json.dumps(metrics, indent=1, allow_nan=False))
    ps = metrics["per_step"]

    def arr(key):
        return np.array([np.nan if v is None else v for v in ps[key]], dtype=float)

    fig, ax = plt.subplots(figsize=(5.5, 4.0))
    x = arr("distance")
    ax.plot(x, arr("mean_error"), "-", label="filter: mean error")
    ax.plot(x, arr("p90_error"), ":", color="tab:blue", label="filter: 90th percentile")
    ax.plot(x, arr("bound_full_rms"), "k-", label="full CRLB")
    ax.plot(x, arr("bound_causal_rms"), "k--", label="causal CRLB")
    if "ls_mean_error" in ps:
        ax.plot(x, arr("ls_mean_error"), "^", color="tab:red", ms=3, label="LS GPS")
    ax.set_xlabel("distance travelled [m]")
    ax.set_ylabel("localization error [m]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    return [path, *_save(fig, out / "errors")]


# --------------------------------------------------------------------------------- pieces


def error_vectors(estimate: NDArray[np.float64], sim: Simulation, *, wrap: bool = True):
    """Position error vectors [m], shape (T, N, 2); minimum image along the ring if ``wrap``."""
    d = np.asarray(estimate, dtype=float) - sim.truth
    if wrap:
        L = sim.scenario.road_length
        min_image(d, (L, math.inf), out=d)
    return d


def position_errors(estimate: NDArray[np.float64], sim: Simulation, *, wrap: bool = True):
    """Euclidean position errors [m], shape (T, N); minimum image along the ring if ``wrap``."""
    d = error_vectors(estimate, sim, wrap=wrap)
    return np.hypot(d[..., 0], d[..., 1])


def scenario_bounds(
    sim: Simulation, *, smoothing: bool = True, causal: bool = True
) -> MobileBounds:
    """Full and causal CRLB of a simulation, with the filter's prior information.

    Parameters
    ----------
    sim : Simulation
    smoothing, causal : bool
        Which bounds to compute.

    Returns
    -------
    MobileBounds
        ``full_rmse`` and ``causal_rmse`` of shape (T, N) [m].

    Notes
    -----
    Without a prior (``prior_sigma = inf``) this is
    :func:`crlb.mobile.mobile_bounds` on ``sim.graphs()`` with the scenario's
    noise models per link class and ``sigma_ins``, ``dt``. With a prior, the
    same step Fisher matrices (:func:`crlb.fisher_matrix`) get ``I /
    prior_sigma^2`` on the first step and go through
    :func:`crlb.mobile.block_tridiagonal_bounds` with the INS coupling
    ``1 / (sigma_ins dt)^2``.
    """
    sc = sim.scenario
    if not math.isfinite(sc.prior_sigma):
        return mobile_bounds(sim.graphs(), sc.noise_models(), sigma_ins=sc.sigma_ins, dt=sc.dt,
                             smoothing=smoothing, causal=causal)  # fmt: skip
    return _prior_bounds(sim, _step_blocks(sim), smoothing=smoothing, causal=causal)


def _prior_bounds(
    sim: Simulation, F: NDArray[np.float64], *, smoothing: bool = True, causal: bool = True
) -> MobileBounds:
    """:func:`scenario_bounds` with a prior, from the blocks ``F`` of :func:`_step_blocks`."""
    return block_tridiagonal_bounds(
        F, 1.0 / sim.scenario.sigma_displacement**2, dim=2, agents=tuple(range(sim.n_vehicles)),
        smoothing=smoothing, causal=causal, check_input=False,
    )  # fmt: skip


def _step_blocks(sim: Simulation) -> NDArray[np.float64]:
    """Per-step Fisher blocks (T, 2N, 2N) of the readings, with the prior on the first step."""
    noise = sim.scenario.noise_models()
    F = np.stack([fisher_matrix(G, noise) for G in sim.graphs()])
    if math.isfinite(sim.scenario.prior_sigma):
        F[0] += np.eye(F.shape[1]) / sim.scenario.prior_sigma**2
    return F


def split_bounds(sim: Simulation) -> dict[str, NDArray[np.float64]]:
    r"""The RMS bounds split into the network's common translation and the rest.

    With ``C_t`` the joint (2N x 2N) covariance bound of all positions at step
    ``t`` (``Y_t^{-1}`` causal, ``J_t^{-1}`` full: :mod:`crlb.linalg`), the
    mean error ``c_t = (1/N) sum_k e_k`` and the relative errors ``e_k - c_t``
    have the bounds

    .. math::

        E|c_t|^2 \ge \frac{1}{N^2} \sum_{a \in \{x, y\}} \mathbf 1^T C_{aa} \mathbf 1,
        \qquad
        \frac1N \sum_k E|e_k - c_t|^2 \ge \frac1N \operatorname{tr} C - \frac{1}{N^2}
        \sum_a \mathbf 1^T C_{aa} \mathbf 1,

    which add up to the RMS bound (``tr C / N``). The common translation is
    what cooperation cannot fix (only the prior and the satellites can); the
    relative part is what the V2V ranging resolves.

    Returns
    -------
    dict of ndarray, shape (T,)
        ``causal_cm``, ``causal_rel``, ``full_cm``, ``full_rel`` [m]: square
        roots of the two terms; NaN at steps where the information is singular
        (only without a prior).
    """
    return _split_bounds(sim, _step_blocks(sim))


def _split_bounds(sim: Simulation, F: NDArray[np.float64]) -> dict[str, NDArray[np.float64]]:
    """:func:`split_bounds` from the blocks ``F`` of :func:`_step_blocks`."""
    T, n, _ = F.shape
    N = n // 2
    q = 1.0 / sim.scenario.sigma_displacement**2
    Y = filtered_information(F, q)
    out = {}
    for name, info in (("causal", Y), ("full", smoothed_information(F, q, Y))):
        ones = np.zeros((n, 2))
        ones[:N, 0] = ones[N:, 1] = 1.0
        cm2, tr = np.full(T, np.nan), np.full(T, np.nan)
        for t in range(T):
            try:
                L = np.linalg.cholesky(info[t])
            except np.linalg.LinAlgError:
                continue  # not identifiable: no number
            w = np.linalg.solve(L, ones)  # 1^T C 1 = |L^-1 1|^2
            cm2[t] = np.sum(w * w) / N**2
            Li = np.linalg.solve(L, np.eye(n))
            tr[t] = np.sum(Li * Li) / N  # tr(C) / N = |L^-1|_F^2 / N
        out[f"{name}_cm"] = np.sqrt(cm2)
        out[f"{name}_rel"] = np.sqrt(np.maximum(tr - cm2, 0.0))
    return out


def split_errors(errors_xy: NDArray[np.float64]) -> tuple[NDArray, NDArray]:
    """Common translation ``|c_t|`` (T,) and relative errors ``|e_k - c_t|`` (T, N) [m]."""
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


def experiment(config: RunConfig | Mapping | str | Path | None = None) -> Experiment:
    """Simulate one configuration: scenario, filter, bounds and LS baseline, as arrays."""
    cfg = as_config(config)
    t0 = time.perf_counter()
    seq_sim, seq_filter = _seeds(cfg.seed)
    sim = simulate(cfg.scenario, rng=seq_sim)
    t1 = time.perf_counter()
    res = run_filter(sim, cfg.filter, rng=seq_filter, progress=cfg.progress)
    t2 = time.perf_counter()
    bounds = split = None
    if cfg.bounds:  # the step blocks once, for the bound (with a prior) and its split
        F = _step_blocks(sim)
        with_prior = math.isfinite(sim.scenario.prior_sigma)
        bounds = _prior_bounds(sim, F) if with_prior else scenario_bounds(sim)
        split = _split_bounds(sim, F)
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


_SPLIT_KEYS = ("full_cm", "causal_cm", "full_rel", "causal_rel")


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
        "cm_error": ex.cm_errors,
        "rel_rmse": _rms(ex.rel_errors, axis=1),
        "bound_full_rms": np.full(T, np.nan),
        "bound_causal_rms": np.full(T, np.nan),
        **{f"bound_{k}": np.full(T, np.nan) for k in _SPLIT_KEYS},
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


# --------------------------------------------------------------------------------- sweeps

_SCENARIO_FIELDS = tuple(f.name for f in dataclasses.fields(Scenario) if f.init)
_FILTER_FIELDS = tuple(f.name for f in dataclasses.fields(FilterSettings))
_RUN_FIELDS = ("burn_in", "baseline", "bounds", "lost_error")
_SHORTCUTS = ("mask", "mask_low", "mask_high")


def config_from_params(params: Mapping[str, Any], seed: int | None = 0) -> RunConfig:
    """A :class:`RunConfig` from flat sweep parameters.

    Parameters
    ----------
    params : mapping
        Names of :class:`Scenario` fields (``sigma_r``, ``alpha``, ``radius``,
        ``n_steps``, ``constellation``, ...), of :class:`FilterSettings`
        fields (``n_particles``, ...), ``burn_in``, ``baseline``, ``bounds``,
        ``lost_error``, and the shortcuts ``mask`` (a fixed elevation mask
        [deg]) or ``mask_low`` / ``mask_high`` (the range of the random mask).
    seed : int or None

    Raises
    ------
    InvalidParameterError
        An unknown name, or an invalid value (named).

    Examples
    --------
    >>> config_from_params({"sigma_r": 2.0, "mask": 30.0, "n_particles": 100}).scenario.mask_deg
    (30.0, 30.0)
    """
    scn: dict[str, Any] = {}
    flt: dict[str, Any] = {}
    top: dict[str, Any] = {"seed": seed}
    lo_hi = list(Scenario().mask_deg)
    for key, value in params.items():
        if key in _SCENARIO_FIELDS:
            scn[key] = value
        elif key in _FILTER_FIELDS:
            flt[key] = value
        elif key in _RUN_FIELDS:
            top[key] = value
        elif key == "mask":
            scn["mask_deg"] = (value, value)
        elif key in ("mask_low", "mask_high"):
            lo_hi[key == "mask_high"] = value
            scn["mask_deg"] = tuple(lo_hi)
        else:
            known = sorted(_SCENARIO_FIELDS + _FILTER_FIELDS + _RUN_FIELDS + _SHORTCUTS)
            raise InvalidParameterError(
                f"unknown sweep parameter {key!r} (known: {', '.join(known)})"
            )
    return config_from_mapping({**top, "scenario": scn, "filter": flt}, source="params")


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


section6_task.sweep_parameters = (  # type: ignore[attr-defined]
    _SCENARIO_FIELDS + _FILTER_FIELDS + _RUN_FIELDS + _SHORTCUTS
)


def reduce_sweep(ds, dim: str) -> dict[str, NDArray[np.float64]]:
    """Per value of the swept parameter ``dim``: pooled error statistics and RMS bounds.

    Parameters
    ----------
    ds : xarray.Dataset
        A :func:`crlb.sweep.run_sweep` result of :func:`section6_task`; every
        grid dimension other than ``dim`` must have length 1.
    dim : str
        The swept parameter.

    Returns
    -------
    dict of ndarray, each of shape (n_values,)
        ``x``; ``mean_error``, ``p10_error``, ``p90_error``, ``rmse`` pooled
        over replicates, steps after the burn-in and vehicles; ``ls_*`` the
        same over the LS fixes; ``bound_full_rms``, ``bound_causal_rms`` RMS
        over replicates; the replicate means of the other summary scalars
        (``neff_mean``, ``diverged_fraction``, ``mean_satellites_seen``, ...);
        ``cm_rmse``, ``rel_rmse`` and the split bounds RMS over replicates, and
        ``rel_rmse_median`` the median over replicates of the relative RMSE.
    """
    others = [d for d in ds.coords if d in ds.dims and d not in (dim, "replicate")]
    others = [d for d in others if not d.startswith("errors_") and not d.startswith("ls_")]
    sq = ds.squeeze([d for d in others if ds.sizes[d] == 1])
    x = np.asarray(sq[dim].values)
    out: dict[str, NDArray] = {"x": x}
    E = sq["errors"].transpose(dim, ...).values.reshape(x.size, -1)
    L = sq["ls_errors"].transpose(dim, ...).values.reshape(x.size, -1)
    out["mean_error"] = E.mean(axis=1)
    out["p10_error"], out["p90_error"] = np.percentile(E, [10, 90], axis=1)
    out["rmse"] = np.sqrt(np.mean(E * E, axis=1))
    with np.errstate(invalid="ignore"):
        out["ls_mean_error"] = np.array([np.nanmean(r) if np.isfinite(r).any() else np.nan
                                         for r in L])  # fmt: skip
        out["ls_p10_error"] = np.array([np.nanpercentile(r, 10) if np.isfinite(r).any()
                                        else np.nan for r in L])  # fmt: skip
        out["ls_p90_error"] = np.array([np.nanpercentile(r, 90) if np.isfinite(r).any()
                                        else np.nan for r in L])  # fmt: skip
    for name in ("bound_full_rms", "bound_causal_rms", "cm_rmse", "rel_rmse",
                 *(f"bound_{k}" for k in _SPLIT_KEYS)):  # fmt: skip
        v = sq[name].transpose(dim, ...).values.reshape(x.size, -1)
        out[name] = np.sqrt(np.mean(v * v, axis=1))
    v = sq["rel_rmse"].transpose(dim, ...).values.reshape(x.size, -1)
    out["rel_rmse_median"] = np.median(v, axis=1)
    for name in ("neff_mean", "neff_median", "resampling_count", "redraw_count",
                 "diverged_fraction", "lost_fraction", "ls_fix_rate", "mean_neighbours",
                 "mean_satellites_seen", "diverged_vehicles", "runtime"):  # fmt: skip
        v = sq[name].transpose(dim, ...).values.reshape(x.size, -1)
        out[name] = v.mean(axis=1)
    return out


def reduce_steps(ds, dim: str | None = None) -> dict[str, NDArray[np.float64]]:
    """Per-step statistics of a sweep run with ``burn_in = 0`` (for the time figures).

    Parameters
    ----------
    ds : xarray.Dataset
        A :func:`run_section6_sweep` result; grid dimensions other than ``dim``
        must have length 1.
    dim : str, optional
        A swept parameter to keep as the first axis.

    Returns
    -------
    dict of ndarray, shape (T,) or (n_values, T)
        ``distance`` [m]; ``mean_error``, ``p10_error``, ``p90_error``,
        ``rmse`` pooled over replicates and vehicles; ``bound_full_rms``,
        ``bound_causal_rms`` RMS over replicates; ``neff_mean`` and
        ``diverged_fraction`` (means over replicates and vehicles); ``x`` the
        values of ``dim``.
    """
    if "burn_in" not in ds.coords or np.any(np.asarray(ds["burn_in"]) != 0):
        raise InvalidParameterError("reduce_steps needs a sweep with burn_in = 0")
    grid = [d for d in ds.coords if d in ds.dims and d not in ("replicate", dim)]
    sq = ds.squeeze([d for d in grid if ds.sizes[d] == 1])
    lead = [dim] if dim else []

    def arr(name, *tail):
        return sq[name].transpose(*lead, "replicate", *tail).values

    E = arr("errors", "step_after_burn_in", "vehicle")
    E = np.moveaxis(E, -2, -3)  # (..., step, replicate, vehicle)
    E = E.reshape(*E.shape[:-2], -1)
    out = {
        "mean_error": E.mean(axis=-1),
        "p10_error": np.percentile(E, 10, axis=-1),
        "p90_error": np.percentile(E, 90, axis=-1),
        "rmse": np.sqrt(np.mean(E * E, axis=-1)),
        "distance": arr("step_distance", "step").mean(axis=-2),
        "neff_mean": arr("step_neff", "step").mean(axis=-2),
        "diverged_fraction": arr("step_diverged_fraction", "step").mean(axis=-2),
    }
    for name, key in (("bound_full_rms", "step_bound_full"),
                      ("bound_causal_rms", "step_bound_causal"), ("cm_rmse", "step_cm_error"),
                      ("rel_rmse", "step_rel_rmse"),
                      *((f"bound_{k}", f"step_bound_{k}") for k in _SPLIT_KEYS)):  # fmt: skip
        v = arr(key, "step")
        out[name] = np.sqrt(np.mean(v * v, axis=-2))
    if dim:
        out["x"] = np.asarray(sq[dim].values)
    return out


def _save(fig, stem: Path) -> list[Path]:
    """``stem.png`` and ``stem.pdf`` (see :func:`crlb.plotting.save_figure`)."""
    stem = Path(stem)
    return save_figure(fig, stem.parent, stem.name)


def _split_panel(ax, x, data: Mapping[str, NDArray], *, marker: str, xlabel: str) -> None:
    """Right panel: the common translation and the relative errors, each with its bounds."""

    def col(key):
        return np.asarray(data[key], dtype=float)

    ax.plot(x, col("cm_rmse"), marker + "-", color="0.45", ms=4,
            label="filter: common translation (RMS)")  # fmt: skip
    ax.plot(x, col("bound_causal_cm"), "--", color="0.45", label="causal CRLB, translation")
    ax.plot(x, col("bound_full_cm"), "-", color="0.7", label="full CRLB, translation")
    ax.plot(x, col("rel_rmse"), marker + "-", color="tab:green", ms=4,
            label="filter: relative to the mean (RMSE)")  # fmt: skip
    if "rel_rmse_median" in data:
        ax.plot(x, col("rel_rmse_median"), marker or "o", color="tab:green", mfc="none", ls="",
                label="filter: relative, median replicate")  # fmt: skip
    ax.plot(x, col("bound_causal_rel"), "k--", lw=1, label="causal CRLB, relative")
    ax.plot(x, col("bound_full_rel"), "k-", lw=1, label="full CRLB, relative")
    ax.set_yscale("log")
    ax.set_xlabel(xlabel)
    ax.set_ylabel("error [m]")
    ax.set_title("split: network translation / relative geometry", fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=6)


def plot_steps(
    steps: Mapping[str, NDArray],
    *,
    title: str,
    stem: Path,
    xlabel: str = "distance travelled [m]",
    divergence: bool = False,
) -> list[Path]:
    """Error against distance travelled: mean with 10-90 % bars, RMSE, full and causal CRLB;
    right panel: the split of :func:`split_bounds`.

    With ``divergence``, the fraction of vehicles flagged as diverged is drawn
    on a right axis.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    x, m = steps["distance"], steps["mean_error"]
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(10.5, 4.0))
    ax.errorbar(x, m, yerr=[m - steps["p10_error"], steps["p90_error"] - m], fmt="-",
                color="tab:blue", capsize=2, elinewidth=0.7, errorevery=max(1, x.size // 20),
                label="filter: mean error (10-90 %)")  # fmt: skip
    ax.plot(x, steps["rmse"], ":", color="tab:blue", label="filter: RMSE")
    ax.plot(x, steps["bound_full_rms"], "k-", label="full CRLB")
    ax.plot(x, steps["bound_causal_rms"], "k--", label="causal CRLB")
    if divergence:
        right = ax.twinx()
        right.plot(x, steps["diverged_fraction"], "r-", lw=1, alpha=0.7)
        right.set_ylabel("fraction of vehicles flagged diverged", color="red", fontsize=8)
        right.set_ylim(0.0, 1.05)
        right.tick_params(axis="y", colors="red", labelsize=7)
    ax.set_xlabel(xlabel)
    ax.set_ylabel("localization error [m]")
    ax.set_title(title, fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    _split_panel(ax2, x, steps, marker="", xlabel=xlabel)
    fig.tight_layout()
    return _save(fig, stem)


#: Sizes of the Section VI figures: the paper's (32 vehicles, 2000 particles; 100 steps =
#: 10 s, about 134 m driven) and a quick version that runs in seconds.
FULL_SIZE: dict[str, Any] = {"n_steps": 100, "n_particles": 2000, "burn_in": 10}
QUICK_SIZE: dict[str, Any] = {"vehicles_per_lane": 2, "n_steps": 12, "n_particles": 100,
                              "burn_in": 2}  # fmt: skip
#: Replicates per grid point of the figures.
FULL_REPLICATES, QUICK_REPLICATES = 5, 1
#: Names of the array dimensions of :func:`section6_task`'s outputs.
SECTION6_DIMS = {
    "errors": ("step_after_burn_in", "vehicle"),
    "ls_errors": ("step_after_burn_in", "vehicle"),
    **{name: ("step",) for _, name in _STEP_OUTPUTS},
}
#: Recorded in sweep stores; change it when :func:`section6_task`'s results change.
SECTION6_VERSION = "2"


def run_section6_sweep(
    grid: Mapping[str, Sequence[Any]],
    *,
    quick: bool = False,
    seed: int = 0,
    replicates: int | None = None,
    store: str | Path | None = None,
    workers: int | None = None,
):
    """Run :func:`section6_task` over a grid with :func:`crlb.sweep.run_sweep`.

    The sizes of :data:`FULL_SIZE` (or :data:`QUICK_SIZE`) fill in every size
    parameter the grid does not set; every grid point uses the same random
    numbers per replicate (``common_random_numbers``), so curves are smooth in
    the swept parameter.

    Parameters
    ----------
    grid : mapping
        ``{parameter: [values]}`` (see :func:`config_from_params`).
    quick : bool
        Quick sizes, one replicate, in-process, no progress bar.
    seed : int
        Root seed.
    replicates : int, optional
        Default :data:`FULL_REPLICATES` (:data:`QUICK_REPLICATES` if quick).
    store : path, optional
        Resumable store directory (see :mod:`crlb.sweep`).
    workers : int, optional
        Worker processes (default: every core; 1 if quick).

    Returns
    -------
    xarray.Dataset
    """
    from crlb.sweep import run_sweep

    sizes = QUICK_SIZE if quick else FULL_SIZE
    full = {**{k: [v] for k, v in sizes.items() if k not in grid}, **grid}
    if replicates is None:
        replicates = QUICK_REPLICATES if quick else FULL_REPLICATES
    return run_sweep(
        section6_task,
        full,
        replicates=replicates,
        seed=seed,
        store=store,
        workers=1 if quick else workers,
        quiet=quick,
        version=SECTION6_VERSION,
        dims=SECTION6_DIMS,
        common_random_numbers=True,
    )


def plot_sweep(
    x: Sequence[float],
    points: Mapping[str, NDArray],
    *,
    xlabel: str,
    title: str,
    stem: Path,
    baseline: bool = False,
    logy: bool = False,
    top_axis: tuple[str, Sequence[float]] | None = None,
) -> list[Path]:
    """Draw one Section VI sweep figure (PNG and PDF) from :func:`reduce_sweep` results.

    Left: the filter's mean error with bars from the 10th to the 90th
    percentile, its RMSE, the full and the causal CRLB (RMS over vehicles and
    steps), and optionally the LS GPS baseline; points where some vehicle
    diverged are circled in red. Right: the same errors and bounds split into
    the common translation of the whole network and the errors relative to it
    (:func:`split_bounds`).
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    x = np.asarray(x, dtype=float)

    def col(key):
        return np.asarray(points[key], dtype=float)

    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(10.5, 4.0))
    m, lo, hi = col("mean_error"), col("p10_error"), col("p90_error")
    ax.errorbar(x, m, yerr=[m - lo, hi - m], fmt="o-", color="tab:blue", capsize=3,
                label="filter: mean error (10-90 %)")  # fmt: skip
    ax.plot(x, col("rmse"), "s:", color="tab:blue", ms=4, alpha=0.7, label="filter: RMSE")
    ax.plot(x, col("bound_full_rms"), "k-", label="full CRLB")
    ax.plot(x, col("bound_causal_rms"), "k--", label="causal CRLB")
    if baseline:
        lm = col("ls_mean_error")
        ax.plot(x, lm, "^-", color="tab:red", label="LS GPS (steps with a fix)")
    div = col("diverged_fraction")
    bad = np.flatnonzero(div > 0)
    if bad.size:
        ax.plot(x[bad], m[bad], "o", ms=12, mfc="none", mec="red", label="divergence flagged")
    if logy:
        ax.set_yscale("log")
    ax.set_xlabel(xlabel)
    ax.set_ylabel("localization error [m]")
    ax.set_title(title, fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    if top_axis is not None:
        label, values = top_axis
        top = ax.secondary_xaxis("top")
        top.set_xticks(x)
        top.set_xticklabels([f"{v:.1f}" for v in values], fontsize=7)
        top.set_xlabel(label, fontsize=8)
    _split_panel(ax2, x, points, marker="o", xlabel=xlabel)
    fig.tight_layout()
    return _save(fig, stem)
