"""Tests of NoiseModel.to_scipy: the scipy.stats distribution equals the model.

Densities and moments agree to 1e-12 on a grid, draws of ``model.sample`` pass
a Kolmogorov-Smirnov test against the scipy cdf, and the keyword-only
constructors refuse the positional calls that scipy's order would suggest.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import stats

from crlb.errors import CrlbError, NoScipyEquivalentError
from crlb.noise import ExGaussian, Exponential, Gaussian, Mixture, NoiseModel, Uniform, los_nlos

RTOL = 1e-12
# KS level: a correct sampler fails with probability 1e-3; the seeds are fixed, so
# the outcome is reproducible.
KS_LEVEL = 1e-3
KS_DRAWS = 20_000

SINGLE = [
    Gaussian(1.0),
    Gaussian(0.3, loc=-2.0),
    Gaussian(1e3, loc=5e3),
    ExGaussian(1.0, tau=3.0),
    ExGaussian(2.0, tau=1.0, loc=1.5),
    ExGaussian(1e-3, tau=5e-3, loc=-1e-2),
    Exponential(2.0),
    Exponential(0.5, loc=-1.0),
    Uniform(-1.0, high=3.0),
]
MIXTURES = [
    los_nlos(0.3, Gaussian(1.0), ExGaussian(1.0, tau=5.0)),
    los_nlos(1.0, Gaussian(1.0), ExGaussian(1.0, tau=5.0)),  # a weight 0 is dropped
    Mixture(
        [Gaussian(1.0), Gaussian(3.0, loc=4.0), ExGaussian(2.0, tau=2.0)], weights=[0.2, 0.5, 0.3]
    ),
    Mixture([Uniform(0.0, high=1.0), Exponential(1.0, loc=2.0)], weights=[0.4, 0.6]),
    Mixture(  # nested: weights multiply out
        [los_nlos(0.5, Gaussian(1.0), ExGaussian(1.0, tau=3.0)), Gaussian(2.0, loc=-3.0)],
        weights=[0.7, 0.3],
    ),
]
MODELS = SINGLE + MIXTURES


def _grid(model: NoiseModel) -> np.ndarray:
    """+-10 standard deviations around the mean, plus the ends of a finite support."""
    x = model.mean + math.sqrt(model.var) * np.linspace(-10.0, 10.0, 401)
    ends = [e for e in model.support if math.isfinite(e)]
    return np.sort(np.concatenate([x, ends]))


def _moments(dist) -> tuple[float, float]:
    if hasattr(dist, "variance"):  # scipy's new infrastructure (Mixture)
        return float(dist.mean()), float(dist.variance())
    return float(dist.mean()), float(dist.var())


@pytest.mark.parametrize("model", MODELS, ids=repr)
def test_density_equals_scipy(model: NoiseModel) -> None:
    dist = model.to_scipy()
    x = _grid(model)
    with np.errstate(divide="ignore"):  # scipy's Mixture takes log(0) outside a support
        ours, ref = model.logpdf(x), dist.logpdf(x)
    np.testing.assert_array_equal(np.isneginf(ours), np.isneginf(ref))  # same support
    inside = np.isfinite(ref)
    # An error e in log p is a relative error e in p: 1e-12 of max(1, |log p|).
    err = np.abs(ours[inside] - ref[inside])
    np.testing.assert_array_less(err, RTOL * np.maximum(1.0, np.abs(ref[inside])))
    # Subnormal densities (< 2.2e-308) carry no relative precision: atol = tiny.
    np.testing.assert_allclose(model.pdf(x), dist.pdf(x), rtol=RTOL, atol=np.finfo(float).tiny)


@pytest.mark.parametrize("model", MODELS, ids=repr)
def test_moments_equal_scipy(model: NoiseModel) -> None:
    mean, var = _moments(model.to_scipy())
    scale = math.sqrt(model.var)
    assert mean == pytest.approx(model.mean, rel=RTOL, abs=RTOL * scale)
    assert var == pytest.approx(model.var, rel=RTOL)


@pytest.mark.parametrize("k", range(len(MODELS)), ids=[repr(m) for m in MODELS])
def test_samples_follow_the_scipy_distribution(k: int) -> None:
    model = MODELS[k]
    draws = model.sample(KS_DRAWS, rng=np.random.SeedSequence([20250101, k]))
    result = stats.kstest(draws, model.to_scipy().cdf)
    assert result.pvalue > KS_LEVEL, result


def test_ks_test_sees_the_scipy_order_misreading() -> None:
    """ExGaussian(1, tau=5) is not exponnorm(1, 5) read in scipy's order (K=1, loc=5)."""
    draws = ExGaussian(1.0, tau=5.0).sample(KS_DRAWS, rng=3)
    assert stats.kstest(draws, stats.exponnorm(1.0, 5.0).cdf).pvalue < 1e-12
    assert stats.kstest(draws, ExGaussian(1.0, tau=5.0).to_scipy().cdf).pvalue > KS_LEVEL


def test_classic_parameters() -> None:
    assert ExGaussian(2.0, tau=6.0, loc=1.0).to_scipy().kwds == {"K": 3.0, "loc": 1.0, "scale": 2.0}
    assert Gaussian(2.0, loc=1.0).to_scipy().kwds == {"loc": 1.0, "scale": 2.0}
    assert Exponential(2.0, loc=1.0).to_scipy().kwds == {"loc": 1.0, "scale": 2.0}
    assert Uniform(-1.0, high=3.0).to_scipy().kwds == {"loc": -1.0, "scale": 4.0}
    assert [
        ExGaussian(1.0, tau=1.0).to_scipy().dist.name,
        Exponential(1.0).to_scipy().dist.name,
    ] == [
        "exponnorm",
        "expon",
    ]


def test_mixture_flattens_and_drops_zero_weights() -> None:
    inner = los_nlos(0.5, Gaussian(1.0), ExGaussian(1.0, tau=3.0))
    m = Mixture([inner, Gaussian(2.0), Uniform(0.0, high=1.0)], weights=[0.8, 0.2, 0.0])
    dist = m.to_scipy()
    assert isinstance(dist, stats.Mixture)
    np.testing.assert_allclose(dist.weights, [0.4, 0.4, 0.2], rtol=1e-15)
    assert len(dist.components) == 3


def test_mixture_without_scipy_mixture(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delattr(stats, "Mixture")
    m = los_nlos(0.5, Gaussian(1.0), ExGaussian(1.0, tau=3.0))
    with pytest.raises(NoScipyEquivalentError, match=r"scipy.stats.Mixture needs scipy 1.15") as e:
        m.to_scipy()
    assert e.value.model is m
    assert isinstance(e.value, CrlbError) and isinstance(e.value, NotImplementedError)
    assert m.components[0].to_scipy().mean() == 0.0  # single models need no Mixture


# ------------------------------------------------------------ keyword-only constructors


@pytest.mark.parametrize(
    "make",
    [
        lambda: ExGaussian(1.0, 5.0),
        lambda: ExGaussian(1.0, 5.0, 0.0),
        lambda: Gaussian(1.0, 2.0),
        lambda: Gaussian(1.0, mean=2.0),
        lambda: Mixture([Gaussian(1.0)], [1.0]),
        lambda: Exponential(1.0, 2.0),
        lambda: Uniform(0.0, 1.0),
        lambda: ExGaussian(1.0),
        lambda: Gaussian(1.0).sample(3, 7),
    ],
)
def test_positional_parameters_are_refused(make) -> None:
    """A programming error, so Python's TypeError (not a CrlbError)."""
    with pytest.raises(
        TypeError, match=r"positional argument|keyword-only argument|keyword argument"
    ):
        make()


def test_repr_names_every_parameter() -> None:
    assert repr(ExGaussian(1.0, tau=5.0)) == "ExGaussian(sigma=1.0, tau=5.0, loc=0.0)"
    assert repr(Gaussian(1.0, loc=2.0)) == "Gaussian(sigma=1.0, loc=2.0)"
    assert repr(Uniform(0.0, high=1.0)) == "Uniform(low=0.0, high=1.0)"
    assert Uniform(low=0.0, high=1.0) == Uniform(0.0, high=1.0)
    assert Gaussian(sigma=2.0).loc == 0.0 and Gaussian(2.0, loc=3.0).mean == 3.0
