"""Fuzz the readers of settings: noise specifications and files, run configurations.

Same property as every reader fuzz test: a valid result or a
:class:`crlb.errors.CrlbError`, never another exception, never a warning.
(The deprecated key ``mean`` of a Gaussian warns on purpose; the strategies
never draw it.)
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import pytest
import yaml
from hypothesis import given
from hypothesis import strategies as st

from crlb.noise import NoiseModel, load_noise_file, noise_from_spec
from crlb.vehicular import FilterSettings, RunConfig, Scenario, config_from_mapping, load_config

from ._profile import fuzz_settings
from ._readers import EXTREME_FLOATS, JSON_SCALARS, JSON_VALUES, dumps, maybe, one_in, outcome

NUMBERS = maybe(st.floats(0.1, 10.0), st.one_of(EXTREME_FLOATS, JSON_SCALARS))
KEYS = st.text(max_size=6).filter(lambda k: k != "mean")


@st.composite
def noise_specs(draw, depth: int = 0):
    """A noise specification, valid in most positions (nested up to 3 levels, deeper rarely)."""
    kinds = ["gaussian", "exgaussian", "uniform"] + (["los_nlos", "mixture"] if depth < 3 else [])
    kind = draw(maybe(st.sampled_from(kinds), JSON_SCALARS, p_wild=10))
    spec: dict = {"type": kind}
    if kind in ("gaussian", "exgaussian"):
        spec["sigma"] = draw(NUMBERS)
        if draw(st.booleans()):
            spec["loc"] = draw(maybe(st.floats(-5.0, 5.0), JSON_SCALARS))
    if kind == "exgaussian":
        spec["tau"] = draw(NUMBERS)
    if kind == "uniform":
        spec["low"], spec["high"] = draw(maybe(st.just(-1.0))), draw(maybe(st.just(1.0)))
    if kind == "los_nlos":
        spec["alpha"] = draw(maybe(st.floats(0.0, 1.0), JSON_SCALARS))
        spec["los"] = draw(noise_specs(depth + 1))
        spec["nlos"] = draw(noise_specs(depth + 1))
    if kind == "mixture":
        comps = draw(st.lists(noise_specs(depth + 1), min_size=1, max_size=3))
        spec["components"] = draw(maybe(st.just(comps), JSON_VALUES, p_wild=10))
        weights = [1.0 / len(comps)] * len(comps)
        spec["weights"] = draw(
            maybe(st.just(weights), st.lists(st.one_of(EXTREME_FLOATS, JSON_SCALARS), max_size=4))
        )
    if one_in(draw, 8):
        spec[draw(KEYS)] = draw(JSON_VALUES)
    if one_in(draw, 8) and len(spec) > 1:
        spec.pop(draw(st.sampled_from(sorted(spec, key=str))))
    return draw(maybe(st.just(spec), JSON_VALUES, p_wild=15))


@fuzz_settings(max_examples=200)
@given(spec=noise_specs())
def test_noise_specifications(spec):
    model = outcome(lambda: noise_from_spec(spec))
    assert model is None or isinstance(model, NoiseModel)


def _deep(levels: int) -> dict:
    spec: dict = {"type": "gaussian", "sigma": 1.0}
    for _ in range(levels):
        nlos = {"type": "gaussian", "sigma": 1.0}
        spec = {"type": "los_nlos", "alpha": 0.5, "los": spec, "nlos": nlos}
    return spec


@pytest.mark.parametrize("levels", [15, 16, 400])
def test_deeply_nested_noise_specifications(levels):
    model = outcome(lambda: noise_from_spec(_deep(levels)))
    assert (model is not None) == (levels < 16)


@pytest.fixture(scope="module")
def folder(tmp_path_factory) -> Path:
    return tmp_path_factory.mktemp("fuzz_settings")


@fuzz_settings(max_examples=60)
@given(classes=st.dictionaries(KEYS, noise_specs(), max_size=3) | JSON_VALUES)
def test_noise_files(folder, classes):
    path = folder / "noise.json"
    path.write_text(dumps(classes))
    models = outcome(lambda: load_noise_file(path))
    assert models is None or all(isinstance(m, NoiseModel) for m in models.values())


# --------------------------------------------------------------------------- run configurations

_VALID = {
    "n_lanes": st.integers(1, 4),
    "vehicles_per_lane": st.integers(1, 4),
    "lane_directions": st.lists(st.sampled_from([1, -1]), min_size=1, max_size=4),
    "n_steps": st.integers(1, 50),
    "sigma_r": st.floats(0.1, 5.0),
    "alpha": st.floats(0.0, 1.0),
    "alpha_sat": st.none() | st.floats(0.0, 1.0),
    "los_persistence": st.floats(0.0, 0.99),
    "constellation": st.sampled_from(["gps", "galileo", "gps+galileo", "GPS", "glonass"]),
    "week": st.none() | st.integers(0, 3000),
    "tow": st.floats(0.0, 604799.0),
    "lat": st.floats(-90.0, 90.0),
    "lon": st.floats(-180.0, 359.0),
    "mask_deg": st.lists(st.floats(-90.0, 90.0), min_size=2, max_size=2),
    "prior_sigma": st.floats(0.1, 100.0) | st.just(math.inf),
    "n_particles": st.integers(2, 500),
    "min_distinct": st.integers(0, 10),
    "use_neighbour_covariance": st.booleans(),
    "seed": st.none() | st.integers(0, 2**40),
    "burn_in": st.integers(0, 5),
    "baseline": st.booleans(),
    "bounds": st.booleans(),
    "keep_errors": st.booleans(),
    "progress": st.none() | st.booleans(),
    "lost_error": st.floats(0.0, 100.0),
}


def _value(name: str) -> st.SearchStrategy:
    valid = _VALID.get(name, st.floats(0.01, 10.0))
    return maybe(valid, st.one_of(JSON_SCALARS, JSON_VALUES), p_wild=6)


def _table(names: list[str]) -> st.SearchStrategy[dict]:
    keys = st.sampled_from(names) | KEYS
    return st.lists(keys, max_size=5, unique=True).flatmap(
        lambda ks: st.fixed_dictionaries({k: _value(k) for k in ks})
    )


SCENARIO = [f.name for f in dataclasses.fields(Scenario) if f.init]
FILTER = [f.name for f in dataclasses.fields(FilterSettings)]
TOP = [f.name for f in dataclasses.fields(RunConfig) if f.name not in ("scenario", "filter")]


@st.composite
def configurations(draw):
    spec = draw(_table(TOP))
    if draw(st.integers(0, 3)):
        spec["scenario"] = draw(maybe(_table(SCENARIO), JSON_VALUES, p_wild=12))
    if draw(st.booleans()):
        spec["filter"] = draw(maybe(_table(FILTER), JSON_VALUES, p_wild=12))
    return draw(maybe(st.just(spec), JSON_VALUES, p_wild=20))


@fuzz_settings(max_examples=200)
@given(spec=configurations())
def test_configuration_mappings(spec):
    cfg = outcome(lambda: config_from_mapping(spec))
    assert cfg is None or isinstance(cfg, RunConfig)


@pytest.mark.parametrize("suffix", [".json", ".yaml"])
@fuzz_settings(max_examples=40)
@given(spec=configurations())
def test_configuration_files(folder, suffix, spec):
    path = folder / f"run{suffix}"
    path.write_text(dumps(spec) if suffix == ".json" else yaml.safe_dump(spec))
    cfg = outcome(lambda: load_config(path))
    assert cfg is None or isinstance(cfg, RunConfig)


@pytest.mark.parametrize("suffix", [".toml", ".json", ".yaml"])
@fuzz_settings(max_examples=25)
@given(text=st.text(max_size=200))
def test_configuration_text(folder, suffix, text):
    path = folder / f"text{suffix}"
    path.write_text(text, encoding="utf-8")
    cfg = outcome(lambda: load_config(path))
    assert cfg is None or isinstance(cfg, RunConfig)
