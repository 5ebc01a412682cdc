"""Tests of crlb.noise.compare_noise_models: AIC/BIC pick the true family on clear cases."""

from __future__ import annotations

import json

import numpy as np
import pytest

from crlb.errors import InvalidParameterError, NotIdentifiableError
from crlb.noise import ExGaussian, Gaussian, compare_noise_models, los_nlos

CASES = {
    "gaussian": Gaussian(1.0, loc=0.3),
    "exgaussian": ExGaussian(1.0, tau=3.0),
    "los_nlos": los_nlos(0.6, Gaussian(1.0), ExGaussian(1.0, tau=5.0)),
    "gaussian_mixture": los_nlos(0.6, Gaussian(1.0), Gaussian(2.0, loc=8.0)),
}


@pytest.mark.parametrize("truth", list(CASES))
def test_the_true_family_wins_on_clear_cases(truth):
    x = CASES[truth].sample(2000, rng=21)
    cmp = compare_noise_models(x)
    assert cmp.best == truth, cmp.table()
    assert cmp.delta[0] == 0.0 and np.all(cmp.delta[1:][np.isfinite(cmp.delta[1:])] > 0)
    assert cmp.weight.sum() == pytest.approx(1.0)
    assert cmp.models[int(np.nanargmin(cmp.aic))] == truth  # AIC agrees
    by_aic = compare_noise_models(x, list(cmp.fits), criterion="aic")
    assert by_aic.best == truth and by_aic.criterion == "aic"


def test_table_lists_failures_with_their_reason():
    x = np.random.default_rng(3).normal(0.0, 1.0, 1000)
    cmp = compare_noise_models(x)
    assert cmp.best == "gaussian"
    assert set(cmp.failures) <= {"exgaussian", "los_nlos", "gaussian_mixture"}
    for name, exc in cmp.failures.items():
        assert isinstance(exc, NotIdentifiableError) and "not identifiable" in cmp.table()
        assert cmp.weight[cmp.models.index(name)] == 0.0
    d = json.loads(json.dumps(cmp.to_dict()))
    assert d["best"] == "gaussian" and d["models"][0]["identifiable"]


def test_columns_are_the_fits_criteria():
    x = CASES["los_nlos"].sample(1500, rng=5)
    cmp = compare_noise_models(x, ["gaussian", "los_nlos"])
    for i, name in enumerate(cmp.models):
        fit = cmp.fits[name]
        assert (cmp.aic[i], cmp.bic[i], cmp.loglik[i], cmp.k[i]) == (
            fit.aic,
            fit.bic,
            fit.loglik,
            fit.k,
        )
    assert cmp.best_fit is cmp.fits["los_nlos"]


def test_bad_arguments():
    x = CASES["gaussian"].sample(100, rng=1)
    with pytest.raises(InvalidParameterError, match="criterion"):
        compare_noise_models(x, criterion="dic")
    with pytest.raises(InvalidParameterError, match="distinct"):
        compare_noise_models(x, ["gaussian", "gaussian"])
    with pytest.raises(InvalidParameterError, match="model must be one of"):
        compare_noise_models(x, ["gaussian", "weibull"])
    with pytest.raises(NotIdentifiableError, match="at least 40"):
        compare_noise_models(x[:30], ["los_nlos"])
