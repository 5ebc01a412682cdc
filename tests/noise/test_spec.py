"""Tests of the location key of noise specifications: ``loc``, and ``mean`` deprecated."""

from __future__ import annotations

import pytest

from crlb.errors import InvalidParameterError
from crlb.noise import ExGaussian, Gaussian, Mixture, Uniform, load_noise_file, noise_from_spec


def test_loc_is_the_location_key_of_every_type() -> None:
    assert noise_from_spec({"type": "gaussian", "sigma": 2.0, "loc": 1.0}) == Gaussian(2.0, loc=1.0)
    spec = {"type": "exgaussian", "sigma": 1.0, "tau": 5.0, "loc": -1.0}
    assert noise_from_spec(spec) == ExGaussian(1.0, tau=5.0, loc=-1.0)
    assert noise_from_spec({"type": "uniform", "low": 0.0, "high": 2.0}) == Uniform(0.0, high=2.0)
    mix = {
        "type": "mixture",
        "weights": [0.5, 0.5],
        "components": [{"type": "gaussian", "sigma": 1}] * 2,
    }
    assert noise_from_spec(mix) == Mixture([Gaussian(1.0)] * 2, weights=[0.5, 0.5])


def test_mean_is_a_deprecated_alias_of_loc(tmp_path) -> None:
    path = tmp_path / "noise.toml"
    path.write_text('[veh]\ntype = "gaussian"\nsigma = 1.0\nmean = 3.0\n')
    with pytest.warns(
        FutureWarning, match=r"veh\.mean: the key 'mean' of a gaussian is deprecated"
    ):
        models = load_noise_file(path)
    assert models == {"veh": Gaussian(1.0, loc=3.0)}


def test_mean_and_loc_together_are_refused() -> None:
    spec = {"type": "los_nlos", "alpha": 0.5, "los": {"type": "gaussian", "sigma": 1.0}}
    spec["nlos"] = {"type": "gaussian", "sigma": 1.0, "mean": 1.0, "loc": 1.0}
    with pytest.raises(InvalidParameterError, match=r"noise\.nlos: give loc .*not both"):
        noise_from_spec(spec)


def test_mean_is_not_a_key_of_the_exgaussian() -> None:
    with pytest.raises(InvalidParameterError, match=r"unknown key\(s\) mean for exgaussian"):
        noise_from_spec({"type": "exgaussian", "sigma": 1.0, "tau": 1.0, "mean": 0.0})
