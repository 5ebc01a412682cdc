"""Tests of crlb.noise: densities against scipy and mpmath, scores against finite
differences, moments against Monte Carlo, regularity and bad input."""

from __future__ import annotations

import functools
import itertools
import math
import os

import mpmath as mp
import numpy as np
import pytest
from scipy import integrate, stats

from crlb.errors import InvalidParameterError
from crlb.noise import ExGaussian, Exponential, Gaussian, Mixture, Uniform, los_nlos

EPS = np.finfo(float).eps
SIGMAS = (1e-3, 1.0, 1e3)
RATIOS = (0.01, 0.1, 1.0, 10.0, 100.0)  # tau / sigma
FULL = os.environ.get("CRLB_FULL") == "1"

REGULAR = [
    Gaussian(1.0),
    Gaussian(2.0, loc=-3.0),
    ExGaussian(1.0, tau=3.0),
    ExGaussian(0.5, tau=0.01, loc=1.0),
    los_nlos(0.3, Gaussian(1.0), ExGaussian(1.0, tau=5.0)),
    Mixture(
        [Gaussian(1.0), Gaussian(3.0, loc=4.0), ExGaussian(2.0, tau=2.0)], weights=[0.2, 0.5, 0.3]
    ),
]
IRREGULAR = [Exponential(2.0), Uniform(-1.0, high=1.0)]


def _grid(p: ExGaussian) -> np.ndarray:
    """Points from 8 sigma left of loc to 8 sigma + 6 tau right of it."""
    return p.loc + p.sigma * np.linspace(-8.0, 8.0 + 6.0 * p.tau / p.sigma, 301)


# ---------------------------------------------------------------- tier 1: reference values


@pytest.mark.parametrize("sigma", SIGMAS)
@pytest.mark.parametrize("loc", [0.0, -2.5])
def test_gaussian_matches_scipy(sigma: float, loc: float) -> None:
    p = Gaussian(sigma, loc=loc * sigma)
    x = p.mean + sigma * np.linspace(-30, 30, 121)
    ref = stats.norm(p.mean, sigma)
    # Same formula up to the order of rounding: a few ulps of |logpdf| <= 460.
    np.testing.assert_allclose(p.logpdf(x), ref.logpdf(x), rtol=1e-14, atol=1e-13)
    np.testing.assert_allclose(p.pdf(x), ref.pdf(x), rtol=1e-12)
    assert (p.mean, p.var) == (loc * sigma, sigma**2)


@pytest.mark.parametrize("sigma", SIGMAS)
@pytest.mark.parametrize("ratio", RATIOS)
@pytest.mark.parametrize("loc", [0.0, 2.5])
def test_exgaussian_matches_scipy_exponnorm(sigma: float, ratio: float, loc: float) -> None:
    tau = ratio * sigma
    p = ExGaussian(sigma, tau=tau, loc=loc * sigma)
    ref = stats.exponnorm(ratio, loc=loc * sigma, scale=sigma)
    x = _grid(p)
    x_rel = x - p.loc
    u = x_rel / sigma - sigma / tau
    # Sizes of the terms the log-density adds: its rounding is a few ulps of them.
    size = 1 + abs(math.log(tau)) + 0.5 * (sigma / tau) ** 2 + np.abs(x_rel) / tau + 0.5 * u**2
    err = np.abs(p.logpdf(x) - ref.logpdf(x))
    same = u >= 0.0  # there we use scipy's formula (log_ndtr): rounding only
    np.testing.assert_array_less(err[same], 4 * EPS * size[same])
    np.testing.assert_allclose(p.pdf(x[same]), ref.pdf(x[same]), rtol=1e-12)
    # For u < 0 we use the erfcx form; scipy's adds terms of size sigma^2/(2 tau^2),
    # |x|/tau and u^2/2 that cancel, so it is off by a few ulps of those.
    np.testing.assert_array_less(err[~same], 8 * EPS * size[~same])
    assert p.mean == pytest.approx(ref.mean(), rel=1e-14)
    assert p.var == pytest.approx(ref.var(), rel=1e-12)


def _mp_exgauss_logpdf(x: float, sigma: float, tau: float) -> mp.mpf:
    s, t, xx = mp.mpf(sigma), mp.mpf(tau), mp.mpf(x)
    return mp.log(mp.exp(s**2 / (2 * t**2) - xx / t) * mp.ncdf(xx / s - s / t) / t)


def _mp_exgauss_score(x: float, sigma: float, tau: float) -> mp.mpf:
    s, t, xx = mp.mpf(sigma), mp.mpf(tau), mp.mpf(x)
    u = xx / s - s / t
    return -1 / t + mp.npdf(u) / (s * mp.ncdf(u))


@pytest.mark.parametrize("ratio", [1e-3, 0.01, 1.0, 100.0])
@pytest.mark.parametrize("z", [-1e6, -1e3, -40.0, -3.0, 0.0, 3.0, 40.0, 1e3, 1e6])
def test_exgaussian_far_tails_against_mpmath(ratio: float, z: float) -> None:
    """logpdf and score stay finite and accurate where pdf underflows (z in sigmas)."""
    sigma, tau = 1.0, ratio
    p = ExGaussian(sigma, tau=tau)
    with mp.workdps(40):
        ref_log = float(_mp_exgauss_logpdf(z, sigma, tau))
        ref_score = float(_mp_exgauss_score(z, sigma, tau))
    # logpdf: a few ulps of the largest term, |z|^2/2 (no cancellation in our forms).
    assert abs(float(p.logpdf(z)) - ref_log) <= 16 * EPS * (1 + 0.5 * z * z + abs(z) / tau)
    # score: -1/tau + mills/sigma loses at most ulps of 1/tau (it cancels near the mode).
    assert abs(float(p.score(z)) - ref_score) <= 16 * EPS * (abs(ref_score) + 1 / tau + 1)


@pytest.mark.parametrize("model", REGULAR, ids=repr)
def test_score_is_derivative_of_logpdf(model) -> None:
    """Central difference with h = 1e-4 s (s the smallest scale of the model).

    Truncation error h^2/6 |f'''|, with |f'''| <= 1/s^3 for these densities
    (Gaussian: 0; log Phi has |d^3/du^3| < 0.3); rounding 2 eps |f| / h.
    """
    scale = min(
        [getattr(model, "sigma", math.inf)] + [c.sigma for c in getattr(model, "components", ())]
    )
    h = 1e-4 * scale
    x = np.linspace(model.mean - 8 * math.sqrt(model.var), model.mean + 8 * math.sqrt(model.var))
    fd = (model.logpdf(x + h) - model.logpdf(x - h)) / (2 * h)
    f_max = np.max(np.abs(model.logpdf(x))) + 1.0
    tol = h**2 / 6 / scale**3 + 4 * EPS * f_max / h
    np.testing.assert_array_less(np.abs(fd - model.score(x)), tol)


@pytest.mark.parametrize("sigma", SIGMAS)
@pytest.mark.parametrize("ratio", RATIOS)
def test_exgaussian_score_finite_difference_grid(sigma: float, ratio: float) -> None:
    p = ExGaussian(sigma, tau=ratio * sigma)
    x = _grid(p)
    h = 1e-4 * sigma  # as in test_score_is_derivative_of_logpdf (measured error 5e-10/sigma)
    fd = (p.logpdf(x + h) - p.logpdf(x - h)) / (2 * h)
    tol = h**2 / 6 / sigma**3 + 4 * EPS * (np.max(np.abs(p.logpdf(x))) + 1) / h
    np.testing.assert_array_less(np.abs(fd - p.score(x)), tol)


def test_exgaussian_score_limits() -> None:
    p = ExGaussian(2.0, tau=3.0, loc=1.0)
    # Left: -(n - loc)/sigma^2 + O(1/|u|) -> relative 1e-10 at n - loc = -1e6 sigma.
    assert p.score(1.0 - 2e6) == pytest.approx(2e6 / 4.0, rel=1e-10)
    # Right: -1/tau + phi(u)/(sigma Phi(u)) = -1/tau exactly once phi(u) underflows.
    assert p.score(1e4) == -1.0 / 3.0


def test_mixture_logpdf_and_score_against_direct_formula() -> None:
    comps = [Gaussian(1.0), ExGaussian(1.0, tau=4.0), Gaussian(2.0, loc=3.0)]
    w = [0.2, 0.5, 0.3]
    m = Mixture(comps, weights=w)
    x = np.linspace(-6, 20, 200)
    p = sum(wi * c.pdf(x) for wi, c in zip(w, comps))
    dp = sum(wi * c.pdf(x) * c.score(x) for wi, c in zip(w, comps))
    # Direct p'/p is fine where p is not small: rounding of a three-term sum.
    np.testing.assert_allclose(m.pdf(x), p, rtol=1e-13)
    np.testing.assert_allclose(m.score(x), dp / p, rtol=1e-12, atol=1e-14)


def test_mixture_score_finite_where_pdf_underflows() -> None:
    m = los_nlos(0.5, Gaussian(1.0), ExGaussian(1.0, tau=2.0))
    x = np.array([-1e4, -100.0, 2e3, 1e5])
    assert np.all(m.pdf(x) == 0.0)
    s = m.score(x)
    assert np.all(np.isfinite(s))
    # Far left both components have score -n/sigma^2; far right the NLOS -1/tau.
    np.testing.assert_allclose(s, [1e4, 100.0, -0.5, -0.5], rtol=1e-6)


@pytest.mark.parametrize("model", [*REGULAR, *IRREGULAR], ids=repr)
def test_pdf_integrates_to_one(model) -> None:
    lo, hi = model.support
    lo = max(lo, model.mean - 60 * math.sqrt(model.var))
    hi = min(hi, model.mean + 60 * math.sqrt(model.var))
    pts = np.unique(np.clip(model.quadrature_points(), lo, hi))
    total = sum(
        integrate.quad(lambda t: float(model.pdf(t)), a, b, epsabs=0, epsrel=1e-13)[0]
        for a, b in itertools.pairwise(pts)
    )
    assert total == pytest.approx(1.0, abs=1e-10)  # quad's requested accuracy plus tails


def test_scalar_and_array_shapes() -> None:
    p = ExGaussian(1.0, tau=2.0)
    assert np.ndim(p.logpdf(0.5)) == 0 and np.ndim(p.score(0.5)) == 0
    assert p.logpdf(np.zeros((2, 3))).shape == (2, 3)
    assert p.score(np.zeros((2, 3))).shape == (2, 3)
    m = los_nlos(0.5, Gaussian(1.0), p)
    assert m.score(np.zeros((4, 1))).shape == (4, 1)
    assert p.sample((3, 2), rng=1).shape == (3, 2)
    assert m.sample(5, rng=1).shape == (5,)


def test_models_are_hashable_and_equal_by_value() -> None:
    a = los_nlos(0.25, Gaussian(1.0), ExGaussian(1.0, tau=3.0))
    b = Mixture([Gaussian(1), ExGaussian(1, tau=3)], weights=[0.25, 0.75])
    assert a == b and hash(a) == hash(b)
    assert {Gaussian(1.0), Gaussian(1)} == {Gaussian(1.0)}
    assert isinstance(b.components, tuple) and isinstance(b.weights, tuple)
    with pytest.raises(AttributeError):
        a.weights = (0.5, 0.5)  # type: ignore[misc]


# ------------------------------------------------------------------- regularity


@pytest.mark.parametrize("model", REGULAR, ids=repr)
def test_regular_models(model) -> None:
    assert model.regularity() is None
    assert model.support == (-math.inf, math.inf)


def test_exponential_is_irregular() -> None:
    p = Exponential(2.0, loc=1.0)
    reason = p.regularity()
    assert "not differentiable at n=1" in reason
    assert "p(1+)=1/tau=0.5 differs from p(-inf)=0" in reason
    assert p.support == (1.0, math.inf)
    assert p.pdf(0.5) == 0.0 and p.pdf(1.0) == 0.5
    assert np.isnan(p.score(0.0)) and p.score(2.0) == -0.5


def test_uniform_is_irregular() -> None:
    p = Uniform(-1.0, high=3.0)
    reason = p.regularity()
    assert "not differentiable at n=-1 and n=3" in reason
    assert "jumps from 0 to 1/(high-low)=0.25 at both ends" in reason
    assert p.score(0.0) == 0.0 and np.isnan(p.score(5.0))
    assert (p.mean, p.var) == (1.0, 16.0 / 12.0)


def test_mixture_regularity_follows_positive_weight_components() -> None:
    bad = Mixture([Gaussian(1.0), Exponential(1.0)], weights=[0.5, 0.5])
    assert bad.regularity().startswith("component 1 (Exponential(tau=1.0, loc=0.0), weight 0.5)")
    assert "not differentiable at n=0" in bad.regularity()
    ignored = Mixture([Gaussian(1.0), Uniform(0.0, high=1.0)], weights=[1.0, 0.0])
    assert ignored.regularity() is None
    assert ignored.support == (-math.inf, math.inf)
    assert ignored.mean == 0.0 and ignored.var == 1.0
    np.testing.assert_allclose(ignored.score([-1.0, 0.5, 2.0]), [1.0, -0.5, -2.0])


def test_mixture_of_irregular_components_outside_support() -> None:
    m = Mixture([Uniform(0.0, high=1.0), Exponential(1.0, loc=2.0)], weights=[0.5, 0.5])
    assert m.support == (0.0, math.inf)
    assert m.logpdf(-1.0) == -math.inf and m.pdf(0.5) == 0.5
    assert np.isnan(m.score(-1.0))
    assert m.score(0.5) == 0.0 and m.score(3.0) == -1.0


# -------------------------------------------------------------- tier 2: moments


@pytest.mark.parametrize("model", [*REGULAR, *IRREGULAR], ids=repr)
def test_mean_and_var_against_sample_moments(model) -> None:
    """Sample mean and variance within 5 standard errors (false alarm ~6e-7 each).

    SE(mean) = sqrt(var / N); SE(var) = sqrt((m4 - var^2) / N) with the sample's
    fourth central moment m4.
    """
    n = 400_000 if FULL else 40_000
    x = model.sample(n, rng=np.random.SeedSequence(20240611).spawn(1)[0])
    se_mean = math.sqrt(model.var / n)
    c = x - x.mean()
    se_var = math.sqrt((np.mean(c**4) - np.mean(c**2) ** 2) / n)
    assert abs(x.mean() - model.mean) < 5 * se_mean
    assert abs(x.var() - model.var) < 5 * se_var


def test_sampling_is_reproducible() -> None:
    m = los_nlos(0.4, Gaussian(1.0), ExGaussian(1.0, tau=2.0))
    np.testing.assert_array_equal(m.sample(10, rng=7), m.sample(10, rng=7))
    assert not np.array_equal(m.sample(10, rng=7), m.sample(10, rng=8))


def test_mixture_sample_uses_the_weights() -> None:
    m = Mixture([Uniform(0.0, high=1.0), Uniform(10.0, high=11.0)], weights=[0.25, 0.75])
    n = 40_000
    frac = np.mean(m.sample(n, rng=3) > 5.0)
    assert abs(frac - 0.75) < 5 * math.sqrt(0.25 * 0.75 / n)  # binomial standard error


# ---------------------------------------------------------------------- bad input


@pytest.mark.parametrize(
    ("make", "match"),
    [
        (lambda: Gaussian(0.0), r"Gaussian: sigma must be > 0, got 0\.0"),
        (lambda: Gaussian(-1.0), r"sigma must be > 0, got -1\.0"),
        (lambda: Gaussian(math.nan), r"sigma must be finite, got nan"),
        (lambda: Gaussian(1.0, loc=math.inf), r"Gaussian: loc must be finite, got inf"),
        (lambda: Gaussian("1"), r"sigma must be a real number, got '1'"),
        (lambda: Gaussian(True), r"sigma must be a real number, got True"),
        (lambda: ExGaussian(1.0, tau=0.0), r"tau must be > 0, got 0\.0 \(tau -> 0 is the Gaussian"),
        (lambda: ExGaussian(1.0, tau=-2.0), r"ExGaussian: tau must be > 0, got -2\.0"),
        (lambda: ExGaussian(-1.0, tau=2.0), r"ExGaussian: sigma must be > 0, got -1\.0"),
        (lambda: ExGaussian(1.0, tau=2.0, loc=math.nan), r"loc must be finite, got nan"),
        (lambda: Exponential(0.0), r"Exponential: tau must be > 0, got 0\.0"),
        (lambda: Uniform(1.0, high=1.0), r"low must be < high, got low=1\.0, high=1\.0"),
        (lambda: Uniform(0.0, high=math.inf), r"Uniform: high must be finite, got inf"),
    ],
)
def test_bad_parameters(make, match: str) -> None:
    with pytest.raises(InvalidParameterError, match=match):
        make()


@pytest.mark.parametrize(
    ("components", "weights", "match"),
    [
        ([Gaussian(1.0)], [0.5], r"weights must sum to 1, got sum 0\.5"),
        ([Gaussian(1.0)] * 2, [0.6, 0.6], r"weights must sum to 1, got sum 1\.2"),
        ([Gaussian(1.0)] * 2, [1.5, -0.5], r"weights\[0\] must be in \[0, 1\], got 1\.5"),
        ([Gaussian(1.0)] * 2, [0.5, -0.5], r"weights\[1\] must be in \[0, 1\], got -0\.5"),
        ([Gaussian(1.0)] * 2, [1.0], r"2 components but 1 weights"),
        ([Gaussian(1.0)] * 2, [0.5, math.nan], r"weights\[1\] must be finite, got nan"),
        ([], [], r"components must not be empty"),
        ([Gaussian(1.0), 3.0], [0.5, 0.5], r"components\[1\] must be a noise model, got 3\.0"),
        (Gaussian(1.0), [1.0], r"components must be a sequence of noise models"),
        ([Gaussian(1.0)], "1", r"weights must be a sequence of numbers"),
    ],
)
def test_bad_mixture(components, weights, match: str) -> None:
    with pytest.raises(InvalidParameterError, match=match):
        Mixture(components, weights=weights)


def test_weights_sum_tolerance() -> None:
    Mixture([Gaussian(1.0)] * 3, weights=[0.1, 0.2, 0.7])  # sums to 1 + 1e-16 in floating point
    Mixture([Gaussian(1.0)] * 2, weights=[0.5, 0.5 + 0.9e-12])
    with pytest.raises(InvalidParameterError, match="must sum to 1"):
        Mixture([Gaussian(1.0)] * 2, weights=[0.5, 0.5 + 2e-12])


@pytest.mark.parametrize("alpha", [-0.1, 1.1, math.nan, math.inf])
def test_los_nlos_bad_alpha(alpha: float) -> None:
    with pytest.raises(InvalidParameterError, match="alpha must be"):
        los_nlos(alpha, Gaussian(1.0), ExGaussian(1.0, tau=1.0))


def test_los_nlos_weights() -> None:
    m = los_nlos(0.0, Gaussian(1.0), ExGaussian(1.0, tau=1.0))
    assert m.weights == (0.0, 1.0) and len(m.active()) == 1
    assert m.logpdf(0.3) == ExGaussian(1.0, tau=1.0).logpdf(0.3)


# ----------------------------------------------- extreme magnitudes (issue 11, class 4)


def _mp_exgauss_erfcx_logpdf(x: float, sigma: float, tau: float) -> mp.mpf:
    """The erfcx form at high precision: no cancellation for tiny tau/sigma either."""
    s, t, xx = mp.mpf(sigma), mp.mpf(tau), mp.mpf(x)
    y = -(xx / s - s / t) / mp.sqrt(2)
    return -mp.log(2 * t) - xx**2 / (2 * s**2) + mp.log(mp.erfc(y)) + y**2


@pytest.mark.parametrize("ratio", [1e-3, 1e-5, 1e-8])
def test_exgaussian_deep_left_branch_against_mpmath(ratio: float) -> None:
    """Where t = sigma/tau - z >= 1e3 the score uses the series of phi/Phi - t: checked on
    both sides of the switch and at the centre, where phi/Phi - sigma/tau used to cancel.
    Measured: logpdf 2e-16, score 9e-14 of max(1, |score|) (the direct form's eps t)."""
    p = ExGaussian(1.0, tau=ratio)
    r = 1.0 / ratio
    z = np.concatenate([np.linspace(-40.0, 40.0, 17), r - np.array([999.0, 1000.0, 1001.0])])
    z = z[z < r - 1.0]  # the left branch (u < 0) only
    lp, sc = p.logpdf(z), p.score(z)
    with mp.workdps(80):
        for zi, a, b in zip(z, lp, sc):
            f = functools.partial(_mp_exgauss_erfcx_logpdf, sigma=1.0, tau=ratio)
            ref_log, ref_score = f(float(zi)), mp.diff(f, float(zi))
            assert abs(a - float(ref_log)) <= 4 * EPS * max(1.0, abs(float(ref_log)))
            assert abs(b - float(ref_score)) <= 1e-12 * max(1.0, abs(float(ref_score)))


@pytest.mark.parametrize("ratio", [1e-300, 1e-100, 1e-20])
def test_exgaussian_below_1e_8_is_the_shifted_gaussian(ratio: float) -> None:
    """For K = tau/sigma < 1e-8 the density is N(loc + tau, sigma^2 + tau^2) to float
    precision at |z| <= 40 (the next cumulant enters as K^3 z^3 < 1e-19): tau = 1e-300
    used to raise OverflowError, and the score cancelled to 0."""
    for sigma in (1.0, 2e-100, 5e120) if ratio > 1e-200 else (1.0, 5e120):
        p = ExGaussian(sigma, tau=ratio * sigma)
        ref = Gaussian(math.sqrt(p.var), loc=p.mean)
        z = np.linspace(-40.0, 40.0, 81)
        n = p.mean + sigma * z
        size = 1 + 0.5 * z * z + abs(math.log(sigma))  # the terms: a few ulps of them
        np.testing.assert_array_less(np.abs(p.logpdf(n) - ref.logpdf(n)), 4 * EPS * size)
        np.testing.assert_allclose(p.score(n), ref.score(n), rtol=1e-13, atol=1e-13 / sigma)


def test_extreme_lengths_are_accepted_and_evaluated() -> None:
    """Any length from the smallest normal float to 1.8e308: no overflow on the way, the
    moments inf where they exceed the float range (documented)."""
    for p in (
        Gaussian(1e-307),
        Gaussian(1.7e308, loc=-1e308),
        ExGaussian(1e300, tau=1e-300 * 1e300),
        ExGaussian(1.0, tau=1e300),
        ExGaussian(1e-300, tau=1e-300),
        Exponential(1e-307),
        Uniform(-1e308, high=1e307),
        los_nlos(0.5, Gaussian(1e-150), Gaussian(1e150, loc=1e150)),
    ):
        n = np.array([-np.inf, -1e308, -1.0, 0.0, 1e-300, 1.0, 1e308, np.inf])
        logp, score = p.logpdf(n), p.score(n)
        assert not np.isnan(logp).any() and not np.isnan(p.pdf(n)).any()
        # nan only where log p is -inf (outside the support, or below e^-1.8e308)
        assert not np.isnan(score[logp > -np.inf]).any()
        assert not np.isnan(p.quadrature_points()).any()
        assert p.mean == p.mean and p.var >= 0  # not nan
    assert Gaussian(1e200).var == math.inf and ExGaussian(1.0, tau=1e200).var == math.inf
    assert Uniform(-1e308, high=7e307).var == math.inf


@pytest.mark.parametrize(
    ("make", "match"),
    [
        (lambda: Gaussian(1e-310), "sigma must be at least 2.2250738585072014e-308"),
        (lambda: ExGaussian(5e-324, tau=1.0), "sigma must be at least"),
        (
            lambda: ExGaussian(1.0, tau=1e-301),
            r"tau / sigma must be in \[1e-300, 1e\+300\].*"
            r"Gaussian\(sigma, loc=loc \+ tau\)",
        ),
        (lambda: ExGaussian(1e-10, tau=1e291), r"tau / sigma must be in"),
        (lambda: Exponential(1e-320), "tau must be at least"),
        (lambda: Uniform(-1e308, high=1.5e308), "high - low must be in"),
        (lambda: Uniform(0.0, high=1e-320), "high - low must be in"),
    ],
)
def test_lengths_outside_the_float_range_are_refused(make, match: str) -> None:
    with pytest.raises(InvalidParameterError, match=match):
        make()


def test_standardized_is_exact_and_keeps_the_model() -> None:
    """The model in units of a power of two of its narrowest scale, centred on that part."""
    m = los_nlos(0.3, Gaussian(3e-200, loc=1e-190), ExGaussian(1e-100, tau=2e-100, loc=5e-190))
    unit, e = m.standardized()
    s = math.ldexp(1.0, e)
    assert 0.5 <= unit.components[0].sigma < 1 and unit.components[0].loc == 0.0
    assert unit.components[0].sigma * s == 3e-200  # exact: a power of two
    assert unit.components[1].tau * s == 2e-100 and unit.weights == m.weights
    assert Gaussian(2.0).standardized() == (Gaussian(0.5), 2)
    with pytest.raises(InvalidParameterError, match="do not fit in the float range"):
        Mixture([Gaussian(1e-300), Gaussian(1e300)], weights=[0.5, 0.5]).standardized()


def test_paper_mixture_with_a_gaussian_nlos_of_huge_tau() -> None:
    from crlb.noise import paper_mixture

    nlos = paper_mixture(0.0, 1.0, tau=1e200, nlos="gaussian")
    assert nlos == Gaussian(1e200, loc=1e200)  # hypot(1, 1e200): var would overflow
    with pytest.raises(InvalidParameterError, match="tau must be > 0"):
        paper_mixture(0.5, 1.0, tau=0.0, nlos="gaussian")
