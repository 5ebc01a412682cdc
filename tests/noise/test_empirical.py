"""Tests of crlb.noise.empirical: the kernel density estimate, its g, the warning."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from scipy import stats
from scipy.special import logsumexp

import crlb
from crlb.errors import BandwidthSensitivityWarning, InvalidParameterError, NotIdentifiableError
from crlb.information import fisher_information
from crlb.noise import EmpiricalNoise, ExGaussian, Gaussian, bandwidth_rule, empirical, los_nlos

X = los_nlos(0.6, Gaussian(1.0), ExGaussian(1.0, tau=5.0)).sample(600, rng=1)


def _quiet_empirical(*args, **kw):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", BandwidthSensitivityWarning)
        return empirical(*args, **kw)


def test_density_and_score_are_the_kernel_sum():
    p = EmpiricalNoise(X, bandwidth=0.4)
    n = np.linspace(-8.0, 60.0, 57)
    z = (n[:, None] - X[None, :]) / 0.4
    ref = logsumexp(-0.5 * z * z, axis=1) - math.log(X.size * 0.4 * math.sqrt(2 * math.pi))
    np.testing.assert_allclose(p.logpdf(n), ref, rtol=1e-13, atol=1e-12)
    kde = stats.gaussian_kde(X, bw_method=0.4 / X.std(ddof=1))
    np.testing.assert_allclose(p.pdf(n), kde(n), rtol=1e-10, atol=1e-300)
    h = 1e-5
    fd = (p.logpdf(n + h) - p.logpdf(n - h)) / (2 * h)
    np.testing.assert_allclose(p.score(n), fd, rtol=1e-6, atol=1e-6)


def test_g_by_the_quadrature_matches_a_fine_reference():
    # the quadrature panels are 2h wide; a reference on panels h/8 wide
    p = EmpiricalNoise(X, bandwidth=0.3)
    nodes, weights = np.polynomial.legendre.leggauss(20)
    edges = np.arange(X.min() - 40 * 0.3, X.max() + 40 * 0.3, 0.3 / 8)
    mid, half = 0.5 * (edges[1:] + edges[:-1]), 0.5 * np.diff(edges)
    x = (mid[:, None] + half[:, None] * nodes).ravel()
    ref = float(((p.pdf(x) * p.score(x) ** 2).reshape(-1, 20) @ weights) @ half)
    assert fisher_information(p) == pytest.approx(ref, rel=1e-9)


def test_stam_bound_and_the_bandwidth_warning():
    with pytest.warns(BandwidthSensitivityWarning, match=r"at h/2, h = .* 2h"):
        fit = empirical(X, n_bootstrap=0)
    assert fit.g < fit.bandwidth**-2  # Stam: g(P_n * phi_h) <= 1/h^2
    assert fit.g_half > fit.g > fit.g_double
    assert fit.rule == "silverman" and fit.bandwidth == pytest.approx(bandwidth_rule(X))
    assert np.isnan(fit.g_interval).all() and fit.g_bootstrap.size == 0


def test_bootstrap_interval_is_seeded_and_brackets_g():
    a = _quiet_empirical(X, n_bootstrap=40, rng=3)
    b = _quiet_empirical(X, n_bootstrap=40, rng=3)
    np.testing.assert_array_equal(a.g_bootstrap, b.g_bootstrap)
    lo, hi = a.g_interval
    assert lo < a.g < hi and a.g_bootstrap.size == 40
    assert "bootstrap interval" in a.summary() and a.to_dict()["n_bootstrap"] == 40


def test_given_bandwidth_and_scott():
    fit = _quiet_empirical(X, 0.5, n_bootstrap=0)
    assert (fit.bandwidth, fit.rule) == (0.5, "given")
    fit = _quiet_empirical(X, "scott", n_bootstrap=0)
    assert fit.bandwidth == pytest.approx(1.06 * X.std(ddof=1) * X.size**-0.2)


def test_model_interface_and_equality():
    p = EmpiricalNoise(X, bandwidth=0.5)
    q = EmpiricalNoise(X[::-1].copy(), bandwidth=0.5)
    assert p == q and hash(p) == hash(q) and p != EmpiricalNoise(X, bandwidth=0.6)
    assert p.mean == pytest.approx(X.mean()) and p.var == pytest.approx(X.var() + 0.25)
    with pytest.raises(ValueError, match="read-only"):
        p.data[0] = 0.0
    d = p.sample(4000, rng=2)
    assert abs(d.mean() - X.mean()) < 5 * math.sqrt(p.var / 4000)
    G = crlb.random_network(8, 4, radius=0.7, size=1.0, rng=4)
    b = crlb.network_bounds(G, p)
    ref = crlb.network_bounds(G, crlb.Gaussian(1 / math.sqrt(fisher_information(p))))
    np.testing.assert_allclose(b.rmse, ref.rmse, rtol=1e-9)


def test_bad_input():
    with pytest.raises(NotIdentifiableError, match="at least 10"):
        _quiet_empirical(X[:9])
    with pytest.raises(InvalidParameterError, match="bandwidth"):
        _quiet_empirical(X, -1.0)
    with pytest.raises(InvalidParameterError, match="'silverman' or 'scott'"):
        _quiet_empirical(X, "isj")
    with pytest.raises(InvalidParameterError, match="n_bootstrap must be 0 or at least 20"):
        _quiet_empirical(X, n_bootstrap=5)
    with pytest.raises(InvalidParameterError, match="do not spread"):
        _quiet_empirical(np.ones(20))


@pytest.mark.parametrize("j", [-500, -40, 60, 500])
def test_the_estimate_in_any_unit_bit_for_bit(j):
    # g is computed in units of a power of two near the bandwidth (NoiseModel.standardized),
    # and the rule's spreads on the data divided by a power of two: both scale exactly
    ref = EmpiricalNoise(X, bandwidth=0.4)
    p = EmpiricalNoise(np.ldexp(X, j), bandwidth=math.ldexp(0.4, j))
    assert fisher_information(p) == math.ldexp(fisher_information(ref), -2 * j)
    assert (p.mean, p.var) == (math.ldexp(ref.mean, j), math.ldexp(ref.var, 2 * j))
    assert bandwidth_rule(np.ldexp(X, j)) == math.ldexp(bandwidth_rule(X), j)


def test_errors_at_extreme_magnitudes_give_g_or_the_float_range_error():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        warnings.simplefilter("ignore", BandwidthSensitivityWarning)
        with pytest.raises(InvalidParameterError, match="below the smallest normal float"):
            empirical(X * 1e160, n_bootstrap=0)  # h ~ 4e159 m: g ~ 1e-320 1/m^2
        assert empirical(X * 1e150, n_bootstrap=0).g > 0.0
