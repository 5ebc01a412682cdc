"""Tests of crlb.noise.from_scipy: g of scipy.stats distributions against closed forms.

The score is a controlled finite difference of scipy's logpdf; the tolerances
below are those the module docstring states (1e-10 normal, 1e-9 ex-Gaussian,
1e-8 Student t and logistic), measured at or below 1e-12.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import stats

import crlb
from crlb.errors import InvalidParameterError, IrregularDensityError
from crlb.information import fisher_information
from crlb.noise import ExGaussian, ScipyNoise, from_scipy


@pytest.mark.parametrize("s", [1e-3, 0.5, 1.0, 7.0, 1e3])
@pytest.mark.parametrize("loc", [0.0, 2.5])
def test_normal_gives_one_over_sigma_squared(s, loc):
    g = fisher_information(from_scipy(stats.norm(loc, s)))
    assert g == pytest.approx(1.0 / s**2, rel=1e-10)


def test_new_infrastructure_normal_too():
    g = fisher_information(from_scipy(stats.Normal(mu=1.0, sigma=2.0)))
    assert g == pytest.approx(0.25, rel=1e-10)


@pytest.mark.parametrize(
    "K, loc, scale",
    [(3.0, 0.0, 1.0), (0.5, 1.0, 2.0), (10.0, -1.0, 0.1), (0.05, 0.0, 1.0), (50.0, 3.0, 1.0)],
)
def test_exponnorm_matches_crlbs_exgaussian(K, loc, scale):
    g = fisher_information(from_scipy(stats.exponnorm(K, loc, scale)))
    ref = fisher_information(ExGaussian(scale, tau=K * scale, loc=loc))
    assert g == pytest.approx(ref, rel=1e-9)


@pytest.mark.parametrize("nu", [0.5, 1.0, 3.0, 10.0, 100.0])
@pytest.mark.parametrize("s", [0.2, 1.0])
def test_student_t_closed_form(nu, s):
    g = fisher_information(from_scipy(stats.t(nu, scale=s)))
    assert g == pytest.approx((nu + 1) / ((nu + 3) * s**2), rel=1e-8)


@pytest.mark.parametrize("s", [0.3, 1.0, 3.0])
def test_logistic_closed_form(s):
    assert fisher_information(from_scipy(stats.logistic(scale=s))) == pytest.approx(
        1 / (3 * s**2), rel=1e-8
    )


def test_finite_support_ends_where_the_density_vanishes_smoothly():
    # location Fisher information of gamma(a, scale th): 1 / ((a - 2) th^2) for a > 2;
    # of beta(a, b): computed in closed form with mpmath (54 for beta(4, 6))
    assert fisher_information(from_scipy(stats.gamma(4.0, scale=2.0))) == pytest.approx(
        1 / (2 * 4), rel=1e-8
    )
    assert fisher_information(from_scipy(stats.beta(4, 6))) == pytest.approx(54.0, rel=1e-8)


def test_a_narrow_component_of_a_mixture_is_resolved():
    # 4988.80346317998: mpmath quadrature of p'^2/p, 30 digits
    mix = stats.Mixture([stats.Normal(), stats.Normal(mu=3.0, sigma=0.01)], weights=[0.5, 0.5])
    assert fisher_information(from_scipy(mix)) == pytest.approx(4988.80346317998, rel=1e-8)


@pytest.mark.parametrize(
    "dist, reason",
    [
        (stats.uniform(0.0, 2.0), "jumps from 0 to p=0.5"),
        (stats.expon(scale=3.0), "not differentiable at n=0"),
        (stats.gamma(1.5), "infinite Fisher information"),
        (stats.gamma(0.5), "unbounded"),
        (stats.laplace(), "not smooth"),
    ],
)
def test_irregular_densities_are_refused_with_the_reason(dist, reason):
    with pytest.raises(IrregularDensityError, match=reason):
        fisher_information(from_scipy(dist))
    assert reason in from_scipy(dist).regularity()


def test_score_is_the_derivative_of_logpdf():
    p = from_scipy(stats.t(4.0, loc=1.0, scale=0.5))
    x = np.linspace(-10.0, 10.0, 101)
    z = (x - 1.0) / 0.5
    exact = -(4.0 + 1.0) * z / (4.0 + z * z) / 0.5
    np.testing.assert_allclose(p.score(x), exact, rtol=1e-10, atol=1e-12)
    g = from_scipy(stats.norm(2.0, 3.0))
    assert float(g.score(2.0 + 30.0)) == pytest.approx(-30.0 / 9.0, rel=1e-10)
    assert math.isnan(float(from_scipy(stats.gamma(4.0)).score(-1.0)))  # outside the support


def test_model_interface():
    d = stats.gumbel_r(loc=1.0, scale=2.0)
    p = from_scipy(d)
    assert isinstance(p, crlb.NoiseModel) and p.to_scipy() is d
    assert p.mean == pytest.approx(d.mean()) and p.var == pytest.approx(d.var())
    assert p.support == (-math.inf, math.inf)
    np.testing.assert_allclose(p.pdf([0.0, 1.0]), d.pdf([0.0, 1.0]), rtol=1e-14)
    draws = p.sample(2000, rng=3)
    assert np.array_equal(draws, p.sample(2000, rng=3))
    assert stats.kstest(draws, d.cdf).pvalue > 1e-3
    assert p == ScipyNoise(d) and p != from_scipy(stats.gumbel_r(loc=1.0, scale=2.0))
    assert repr(p) == "ScipyNoise(gumbel_r(loc=1.0, scale=2.0))"


def test_network_bounds_take_a_scipy_noise():
    G = crlb.random_network(10, 4, radius=0.7, size=1.0, rng=5)
    s = 0.3
    b = crlb.network_bounds(G, from_scipy(stats.norm(0.0, s)))
    ref = crlb.network_bounds(G, crlb.Gaussian(s))
    np.testing.assert_allclose(b.rmse, ref.rmse, rtol=1e-9)


def test_not_a_continuous_distribution():
    with pytest.raises(InvalidParameterError, match="frozen distribution"):
        from_scipy(stats.norm)
    with pytest.raises(InvalidParameterError, match="continuous"):
        from_scipy(stats.poisson(3.0))
    with pytest.raises(InvalidParameterError, match="continuous"):
        from_scipy("norm")


@pytest.mark.parametrize("j", [-400, -50, 50, 400])
def test_g_in_any_unit(j):
    # g is computed for the distribution standardized by a power of two near its scale:
    # a classic one (its loc and scale changed) gives g bit for bit; one of the new
    # infrastructure is shifted and scaled by scipy, which evaluates the original density
    # (to the module's stated 1e-10)
    s = 0.7
    ref = fisher_information(from_scipy(stats.t(4, loc=s, scale=s)))
    t = from_scipy(stats.t(4, loc=math.ldexp(s, j), scale=math.ldexp(s, j)))
    assert fisher_information(t) == math.ldexp(ref, -2 * j)
    normal = from_scipy(stats.Normal(sigma=math.ldexp(s, j)))
    assert fisher_information(normal) == pytest.approx(math.ldexp(1 / s**2, -2 * j), rel=1e-10)


@pytest.mark.parametrize(
    "s, match", [(1e-200, "above the largest float"), (1e200, "below the smallest")]
)
def test_g_beyond_the_float_range_is_refused_as_for_any_model(s, match):
    with pytest.raises(InvalidParameterError, match=match):
        fisher_information(from_scipy(stats.norm(0.0, s)))
