"""The configuration of one Section VI experiment: a :class:`RunConfig` and its sources.

A configuration is a :class:`RunConfig` (a :class:`crlb.vehicular.Scenario`,
:class:`crlb.vehicular.FilterSettings` and the evaluation options), or a
TOML/YAML/JSON mapping of the same keys (:func:`config_from_mapping`,
:func:`load_config`), command-line overrides (:func:`parse_overrides`,
:func:`merge_config`) or the flat parameters of a sweep
(:func:`config_from_params`).

Configuration file (TOML)::

    seed = 1          # all randomness; replicates use spawned seeds
    burn_in = 10      # steps left out of the summary statistics
    [scenario]        # fields of crlb.vehicular.Scenario
    sigma_r = 2.0
    mask_deg = [55.0, 85.0]
    [filter]          # fields of crlb.vehicular.FilterSettings
    n_particles = 2000
"""

from __future__ import annotations

import dataclasses
import math
import tomllib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from crlb._lib.files import parse_json, parse_toml, parse_yaml, read_text, suffix
from crlb._lib.quote import quote
from crlb._lib.validate import integer, real
from crlb.errors import InvalidParameterError

from ._filter import FilterSettings
from ._scenario import Scenario, _dataclass_from_mapping, infinite_from_text

__all__ = [
    "RunConfig",
    "as_config",
    "config_from_mapping",
    "config_from_params",
    "load_config",
    "merge_config",
    "parse_overrides",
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

    Raises
    ------
    InvalidParameterError
        A field of the wrong type or outside its domain, or a ``burn_in``
        that leaves no step.

    Examples
    --------
    >>> cfg = RunConfig(burn_in=2, scenario=Scenario(n_steps=5))
    >>> cfg.to_dict()["scenario"]["n_steps"], config_from_mapping(cfg.to_dict()) == cfg
    (5, True)
    >>> RunConfig(burn_in=5, scenario=Scenario(n_steps=5))
    Traceback (most recent call last):
    ...
    crlb.errors.InvalidParameterError: burn_in=5 leaves no step of scenario.n_steps=5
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
            raise InvalidParameterError(
                f"scenario must be a Scenario, got {quote(self.scenario)}", param="scenario"
            )
        if not isinstance(self.filter, FilterSettings):
            raise InvalidParameterError(
                f"filter must be FilterSettings, got {quote(self.filter)}", param="filter"
            )
        s = self.seed
        if s is not None and (isinstance(s, bool) or not isinstance(s, (int, np.integer)) or s < 0):
            raise InvalidParameterError(
                f"seed must be a non-negative integer or None, got {quote(s)}", param="seed"
            )
        b = integer("burn_in", self.burn_in, minimum=0)
        if b >= self.scenario.n_steps:
            raise InvalidParameterError(
                f"burn_in={b} leaves no step of scenario.n_steps={self.scenario.n_steps}",
                param="burn_in",
            )
        for name in ("baseline", "bounds", "keep_errors"):
            if not isinstance(getattr(self, name), bool):
                raise InvalidParameterError(
                    f"{name} must be true or false, got {quote(getattr(self, name))}", param=name
                )
        if self.progress is not None and not isinstance(self.progress, bool):
            raise InvalidParameterError(
                f"progress must be true, false or None, got {quote(self.progress)}",
                param="progress",
            )
        real("lost_error", self.lost_error, unit="m", minimum=0.0, allow_inf=True)

    def to_dict(self) -> dict:
        """The configuration as plain data (the inverse of :func:`config_from_mapping`).

        Strict JSON: an infinite setting (``prior_sigma``, ``lost_error``) is
        the text ``"inf"``, which :func:`config_from_mapping` reads back as
        the float.
        """

        def plain(obj):
            out = {}
            for f in dataclasses.fields(obj):
                if not f.init:
                    continue
                v = getattr(obj, f.name)
                if isinstance(v, float) and math.isinf(v):  # JSON has no inf: the reader's text
                    v = "inf" if v > 0 else "-inf"
                elif isinstance(v, tuple):
                    v = [x if isinstance(x, (int, float, str)) else str(x) for x in v]
                elif not isinstance(v, (int, float, str, bool, type(None))):
                    v = str(v)
                out[f.name] = v
            return out

        top = {k: v for k, v in plain(self).items() if k not in ("scenario", "filter")}
        return {**top, "scenario": plain(self.scenario), "filter": plain(self.filter)}


_TOP_KEYS = {f.name for f in dataclasses.fields(RunConfig)}
_TOP_FIELDS = {f.name: f for f in dataclasses.fields(RunConfig)}


def config_from_mapping(spec: Mapping, source: str = "config") -> RunConfig:
    """Build a :class:`RunConfig` from a mapping with optional ``scenario`` and ``filter`` tables.

    Parameters
    ----------
    spec : mapping
        Fields of :class:`RunConfig`; ``scenario`` and ``filter`` are tables of
        :class:`crlb.vehicular.Scenario` and
        :class:`crlb.vehicular.FilterSettings` fields (lists become tuples).
    source : str
        Where the mapping comes from, for the messages (a file name).

    Returns
    -------
    RunConfig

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
        raise InvalidParameterError(f"{source}: expected a table of settings, got {quote(spec)}")
    for key in spec:
        if key not in _TOP_KEYS:
            raise InvalidParameterError(
                f"{source}: unknown key {quote(key)} (known: {', '.join(sorted(_TOP_KEYS))})",
                param=str(key),
            )
    try:
        kw: dict[str, Any] = {
            k: infinite_from_text(v, _TOP_FIELDS[k])
            for k, v in spec.items()
            if k not in ("scenario", "filter")
        }
        kw["scenario"] = _dataclass_from_mapping(Scenario, spec.get("scenario", {}), "scenario")
        kw["filter"] = _dataclass_from_mapping(FilterSettings, spec.get("filter", {}), "filter")
        return RunConfig(**kw)
    except InvalidParameterError as exc:  # the fields (the key path in exc.param) carry over
        raise InvalidParameterError(f"{source}: {exc}", **exc.fields) from None


def load_config(path: str | Path) -> RunConfig:
    """Read a configuration file: TOML (``.toml``), YAML (``.yaml``/``.yml``, PyYAML) or JSON.

    Parameters
    ----------
    path : str or Path
        The file; its suffix gives the format.

    Returns
    -------
    RunConfig

    Raises
    ------
    InvalidParameterError
        Unreadable, undecodable (not UTF-8) or malformed file (with the
        parser's line and column), or an invalid setting (with the key path
        and the file name).

    Notes
    -----
    The file is read by :mod:`crlb._lib.files` (strict UTF-8, at most 16 MiB).
    YAML is read with PyYAML's safe loader: no tag builds a Python object,
    and aliases (``*name``) and repeated keys are refused. Values follow
    crlb's rule for types: numbers are numbers (``sigma_r = "2"`` is an
    error), flags are booleans (``baseline = 1`` is an error). In YAML 1.1,
    ``1e3`` without a decimal point is a string: write ``1.0e3``.

    Examples
    --------
    >>> import tempfile
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     path = Path(tmp) / "run.toml"
    ...     _ = path.write_text("seed = 3\\n[scenario]\\nsigma_r = 2.0\\n")
    ...     cfg = load_config(path)
    >>> cfg.seed, cfg.scenario.sigma_r
    (3, 2.0)
    """
    name, kind = str(path), suffix(path)
    parsers = {".toml": parse_toml, ".yaml": parse_yaml, ".yml": parse_yaml, ".json": parse_json}
    if kind not in parsers:
        raise InvalidParameterError(
            f"{name}: unknown configuration format {kind!r} (use .toml, .yaml or .json)",
            path=name,
        )
    spec = parsers[kind](read_text(path, what="configuration file"), path=name)
    try:
        return config_from_mapping({} if spec is None else spec, source=name)
    except InvalidParameterError as exc:  # name the file (an almanac it names keeps its own)
        if exc.path is None:
            exc.path = name
        raise


def as_config(config: RunConfig | Mapping | str | Path | None) -> RunConfig:
    """A :class:`RunConfig` from itself, a mapping, or a file path.

    Parameters
    ----------
    config : RunConfig, mapping, str, Path or None
        None gives the defaults (the paper's setting); a mapping goes through
        :func:`config_from_mapping`, a path through :func:`load_config`.

    Returns
    -------
    RunConfig

    Raises
    ------
    InvalidParameterError
        Anything else, or an invalid mapping or file.

    Examples
    --------
    >>> as_config({"seed": 4}).seed, as_config(None).burn_in
    (4, 10)
    """
    if config is None:
        return RunConfig()
    if isinstance(config, RunConfig):
        return config
    if isinstance(config, Mapping):
        return config_from_mapping(config)
    if isinstance(config, (str, Path)):
        return load_config(config)
    raise InvalidParameterError(
        f"config must be a RunConfig, a mapping or a path, got {quote(config)}", param="config"
    )


def parse_overrides(items: Sequence[str]) -> dict:
    """``["scenario.sigma_r=2", "seed=3", "scenario.mask_deg=[50, 60]"]`` -> a nested mapping.

    Values are parsed as TOML values (numbers, booleans, strings in quotes,
    arrays); anything that does not parse is taken as a bare string. For a
    command line: ``crlb simulate --set scenario.sigma_r=2``.

    Parameters
    ----------
    items : sequence of str
        ``KEY=VALUE`` items; dots in ``KEY`` name nested tables.

    Returns
    -------
    dict
        A nested mapping for :func:`merge_config`.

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
            raise InvalidParameterError(f"override {quote(item)}: expected KEY=VALUE (e.g. seed=3)")
        try:
            value = tomllib.loads(f"v = {text.strip()}")["v"]
        except tomllib.TOMLDecodeError:
            value = text.strip()
        node = out
        *heads, last = key.split(".")
        for h in heads:
            node = node.setdefault(h, {})
            if not isinstance(node, dict):
                raise InvalidParameterError(f"override {quote(item)}: {quote(h)} is not a table")
        node[last] = value
    return out


def merge_config(base: Mapping, overrides: Mapping) -> dict:
    """Nested merge of two configuration mappings (``overrides`` wins).

    Parameters
    ----------
    base, overrides : mapping
        Configuration mappings (:func:`config_from_mapping`); neither is changed.

    Returns
    -------
    dict

    Examples
    --------
    >>> merge_config({"seed": 1, "scenario": {"sigma_r": 1.0, "alpha": 0.5}},
    ...              {"scenario": {"sigma_r": 2.0}})
    {'seed': 1, 'scenario': {'sigma_r': 2.0, 'alpha': 0.5}}
    """
    out = {k: (dict(v) if isinstance(v, Mapping) else v) for k, v in base.items()}
    for k, v in overrides.items():
        if isinstance(v, Mapping) and isinstance(out.get(k), Mapping):
            out[k] = merge_config(out[k], v)
        else:
            out[k] = v
    return out


_SCENARIO_FIELDS = tuple(f.name for f in dataclasses.fields(Scenario) if f.init)
_FILTER_FIELDS = tuple(f.name for f in dataclasses.fields(FilterSettings))
_RUN_FIELDS = ("burn_in", "baseline", "bounds", "lost_error")
_SHORTCUTS = ("mask", "mask_low", "mask_high")
#: Every name :func:`config_from_params` takes (a sweep task's parameters).
_SWEEP_PARAMETERS = _SCENARIO_FIELDS + _FILTER_FIELDS + _RUN_FIELDS + _SHORTCUTS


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

    Returns
    -------
    RunConfig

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
            known = sorted(_SWEEP_PARAMETERS)
            raise InvalidParameterError(
                f"unknown sweep parameter {quote(key)} (known: {', '.join(known)})"
            )
    return config_from_mapping({**top, "scenario": scn, "filter": flt}, source="params")
