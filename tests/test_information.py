"""Tests of crlb.information: g(p) and dg/dalpha against closed forms, mpmath
quadrature, finite differences, Cramer-Rao properties and Monte Carlo."""

from __future__ import annotations

import functools
import math
import os

import mpmath as mp
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from crlb import information
from crlb.errors import InvalidParameterError, IrregularDensityError
from crlb.information import fisher_information, los_nlos_information
from crlb.noise import ExGaussian, Exponential, Gaussian, Mixture, Uniform, los_nlos

SIGMAS = (1e-3, 1.0, 1e3)
RATIOS = (0.01, 0.1, 1.0, 10.0, 100.0)  # tau / sigma
ALPHAS = (0.0, 0.1, 0.5, 0.9, 1.0)
FULL = os.environ.get("CRLB_FULL") == "1"
# Required accuracy of g against the mpmath reference (brief: 1e-8; measured <= 3e-15).
RTOL = 1e-8


@functools.cache
def mp_reference(alpha: float, sigma: float, tau: float, derivative: bool = False) -> float:
    """g (or dg/dalpha) of alpha N(0, sigma^2) + (1 - alpha) ExGaussian(sigma, tau).

    Written directly from the closed-form densities at 30 digits:
    p_N = exp(sigma^2/(2 tau^2) - n/tau) Phi(n/sigma - sigma/tau) / tau, and
    p_N' = -p_N/tau + exp(sigma^2/(2 tau^2) - n/tau) phi(n/sigma - sigma/tau) / (tau sigma);
    tanh-sinh quadrature over breakpoints at multiples of sigma and tau.
    """
    with mp.workdps(30):
        a, s, t = mp.mpf(alpha), mp.mpf(sigma), mp.mpf(tau)

        def integrand(n):
            e = mp.exp(s**2 / (2 * t**2) - n / t)
            u = n / s - s / t
            p_l = mp.npdf(n, 0, s)
            dp_l = -n / s**2 * p_l
            p_n = e * mp.ncdf(u) / t
            dp_n = -p_n / t + e * mp.npdf(u) / (t * s)
            p = a * p_l + (1 - a) * p_n
            dp = a * dp_l + (1 - a) * dp_n
            if not derivative:
                return dp**2 / p
            score = dp / p
            return 2 * score * (dp_l - dp_n) - score**2 * (p_l - p_n)

        points = {s * k for k in (-40, -10, -5, -2, 0, 2, 5, 10, 40)}
        points |= {t * k for k in (1, 5, 20, 60)}
        value, err = mp.quad(integrand, [-mp.inf, *sorted(points), mp.inf], error=True)
        assert err < 1e-20 * (1 / s**2 + abs(value))  # the reference itself is converged
        return float(value)


def nlos_of(sigma: float, ratio: float) -> ExGaussian:
    return ExGaussian(sigma, tau=ratio * sigma)


# ---------------------------------------------------------------- tier 1: reference values


@pytest.mark.parametrize("sigma", [1e-3, 0.37, 1.0, 3.0, 1e3])
def test_gaussian_closed_form_is_exact(sigma: float) -> None:
    assert fisher_information(Gaussian(sigma, loc=5.0)) == 1.0 / sigma**2
    assert fisher_information(los_nlos(1.0, Gaussian(sigma), nlos_of(sigma, 3.0))) == (
        1.0 / sigma**2
    )


@pytest.mark.parametrize("sigma", [1e-3, 1.0, 1e3])
def test_gaussian_by_quadrature(sigma: float) -> None:
    """A two-component mixture of one Gaussian goes through the quadrature route."""
    g = fisher_information(Mixture([Gaussian(sigma), Gaussian(sigma)], weights=[0.5, 0.5]))
    assert g == pytest.approx(1.0 / sigma**2, rel=1e-13)  # measured 2e-16


@pytest.mark.parametrize("ratio", RATIOS)
@pytest.mark.parametrize("alpha", ALPHAS)
def test_g_against_mpmath_grid(ratio: float, alpha: float) -> None:
    """All sigma in SIGMAS: g(sigma, c sigma) = g(1, c) / sigma^2 exactly (n = sigma m)."""
    ref = mp_reference(alpha, 1.0, ratio)
    curve = los_nlos_information(np.array([alpha]), Gaussian(1.0), nlos_of(1.0, ratio))
    for sigma in SIGMAS:
        los, nlos = Gaussian(sigma), nlos_of(sigma, ratio)
        g = fisher_information(los_nlos(alpha, los, nlos))
        assert g * sigma**2 == pytest.approx(ref, rel=RTOL)
        curve = los_nlos_information(np.array([alpha]), los, nlos)
        assert curve[0] * sigma**2 == pytest.approx(ref, rel=RTOL)


@pytest.mark.parametrize(("sigma", "ratio", "alpha"), [(1e-3, 100.0, 0.1), (1e3, 0.01, 0.5)])
def test_g_against_mpmath_direct_extreme_sigma(sigma: float, ratio: float, alpha: float) -> None:
    """The scaling used in the grid test, checked directly at two extreme points."""
    ref = mp_reference(alpha, sigma, ratio * sigma)
    assert ref * sigma**2 == pytest.approx(mp_reference(alpha, 1.0, ratio), rel=1e-20)
    g = fisher_information(los_nlos(alpha, Gaussian(sigma), nlos_of(sigma, ratio)))
    assert g == pytest.approx(ref, rel=RTOL)


@pytest.mark.parametrize("ratio", RATIOS)
def test_dg_dalpha_against_mpmath(ratio: float) -> None:
    """dg/dalpha is a difference of terms of size ~g_L + g_N, which cancel to ~0 at
    small alpha (dg/dalpha(0) = 0 exactly): double precision resolves it only to a few
    ulps of those terms (measured 3e-15 / sigma^2), so the absolute floor is
    1e-13 (g_L + g_N), 30 times that."""
    alphas = [1e-6, 0.1, 0.9, 1 - 1e-6]  # the ends: test_dg_dalpha_closed_forms_at_the_ends
    if FULL:
        alphas = [0.0, 1e-6, 0.1, 0.5, 0.9, 1 - 1e-3, 1 - 1e-6, 1.0]
    for sigma in SIGMAS:
        los, nlos = Gaussian(sigma), nlos_of(sigma, ratio)
        _, dg = los_nlos_information(alphas, los, nlos, derivative=True)
        floor = 1e-13 * (fisher_information(los) + fisher_information(nlos))
        for a, value in zip(alphas, dg):
            ref = mp_reference(float(a), 1.0, ratio, derivative=True) / sigma**2
            assert abs(value - ref) <= RTOL * abs(ref) + floor, (sigma, a)


@pytest.mark.parametrize("ratio", RATIOS)
def test_dg_dalpha_closed_forms_at_the_ends(ratio: float) -> None:
    """dg/dalpha(0) = 0 and dg/dalpha(1) = 2 tau^2 / sigma^4 (crlb.symbolic.noise)."""
    sigma = 2.0
    tau = ratio * sigma
    g, dg = los_nlos_information(
        [0.0, 1.0], Gaussian(sigma), ExGaussian(sigma, tau=tau), derivative=True
    )
    assert abs(dg[0]) <= 1e-13 * (1 / sigma**2 + g[0])  # the floor of the mpmath test
    assert dg[1] == pytest.approx(2 * tau**2 / sigma**4, rel=RTOL)


@pytest.mark.parametrize(
    "nlos",
    [
        Gaussian(2.0, loc=1.5),
        Gaussian(0.3, loc=-4.0),
        ExGaussian(0.5, tau=2.0, loc=1.0),
        ExGaussian(3.0, tau=0.2),
    ],
    ids=repr,
)
def test_dg_dalpha_at_the_ends_general_formulas(nlos) -> None:
    """Any NLOS density with LOS N(0, s^2), by parts in the dg integrand:
    dg/dalpha(1) = (E_N[n^2] - s^2) / s^4, and for a Gaussian NLOS N(mu, v)
    dg/dalpha(0) = (v - s^2 - mu^2) / v^2 (a second route to both ends)."""
    s = 1.3
    g, dg = los_nlos_information([0.0, 1.0], Gaussian(s), nlos, derivative=True)
    second_moment = nlos.var + nlos.mean**2
    assert dg[1] == pytest.approx((second_moment - s**2) / s**4, rel=RTOL)
    if isinstance(nlos, Gaussian):
        v, mu = nlos.var, nlos.mean
        floor = 1e-13 * (1 / s**2 + g[0])
        assert abs(dg[0] - (v - s**2 - mu**2) / v**2) <= RTOL * abs(dg[0]) + floor


def test_curve_matches_pointwise_g() -> None:
    los, nlos = Gaussian(1.0), ExGaussian(1.0, tau=5.0)
    alphas = np.linspace(0, 1, 11)
    curve = los_nlos_information(alphas, los, nlos)
    single = [fisher_information(los_nlos(a, los, nlos)) for a in alphas]
    np.testing.assert_allclose(curve, single, rtol=1e-13)  # same nodes, summation order only


def test_curve_shapes() -> None:
    los, nlos = Gaussian(1.0), ExGaussian(1.0, tau=2.0)
    assert np.ndim(los_nlos_information(0.5, los, nlos)) == 0
    g, dg = los_nlos_information(0.5, los, nlos, derivative=True)
    assert np.ndim(g) == 0 and np.ndim(dg) == 0
    g, dg = los_nlos_information(np.full((2, 3), 0.5), los, nlos, derivative=True)
    assert g.shape == dg.shape == (2, 3)


@pytest.mark.parametrize("alpha", [0.05, 0.3, 0.6, 0.95])
@pytest.mark.parametrize(
    "nlos", [ExGaussian(1.0, tau=3.0), Gaussian(math.sqrt(10.0), loc=3.0)], ids=repr
)
def test_dg_dalpha_against_finite_differences(alpha: float, nlos) -> None:
    """Central difference of g with h = 1e-4: truncation h^2 |g'''| / 6 with
    |g'''| < 1e3 inside [0.05, 0.95] (from the curve: g'' < 40 there), rounding
    2 * 1e-15 g / h; tolerance 2e-6."""
    los, h = Gaussian(1.0), 1e-4
    g_plus, g_minus = los_nlos_information([alpha + h, alpha - h], los, nlos)
    _, dg = los_nlos_information(alpha, los, nlos, derivative=True)
    assert abs((g_plus - g_minus) / (2 * h) - dg) < 2e-6


def test_gaussian_nlos_mixture_against_mpmath() -> None:
    """Fig. 5(a)'s second curve: Gaussian NLOS of the same mean tau and variance
    sigma^2 + tau^2; mpmath of the two-Gaussian mixture written directly."""
    tau = 5.0
    nlos = Gaussian(math.sqrt(1 + tau**2), loc=tau)
    alphas = [0.0, 0.2, 0.9]
    g = los_nlos_information(alphas, Gaussian(1.0), nlos)
    with mp.workdps(30):
        sn = mp.sqrt(1 + tau**2)
        for a, value in zip(alphas, g):
            a = mp.mpf(a)

            def f(n, a=a):
                p = a * mp.npdf(n, 0, 1) + (1 - a) * mp.npdf(n, tau, sn)
                dp = -a * n * mp.npdf(n, 0, 1) - (1 - a) * (n - tau) / sn**2 * mp.npdf(n, tau, sn)
                return dp**2 / p

            ref = mp.quad(f, [-mp.inf, -10, -3, 0, 3, 10, 50, 200, mp.inf])
            assert value == pytest.approx(float(ref), rel=RTOL)


@pytest.mark.parametrize("ratio", [0.02, 0.05])
def test_near_gaussian_deficiency(ratio: float) -> None:
    """g Var - 1 -> 2 K^6 as K = tau/sigma -> 0 (half the squared skewness 2K^3):
    an O(1e-10) quantity that needs g to ~1e-15. The next order is O(K^2) relative
    (measured coefficient 0.05); the tolerance 0.5 K^2 allows 10 times that."""
    p = ExGaussian(1.0, tau=ratio)
    ratio_to_limit = (fisher_information(p) * p.var - 1) / (2 * ratio**6)
    assert abs(ratio_to_limit - 1) < 0.5 * ratio**2


def test_cache_returns_same_value() -> None:
    p = los_nlos(0.37, Gaussian(1.0), ExGaussian(1.0, tau=2.5))
    before = information._fisher_information_cached.cache_info().hits
    first = fisher_information(p)
    second = fisher_information(los_nlos(0.37, Gaussian(1.0), ExGaussian(1.0, tau=2.5)))
    assert first == second
    assert information._fisher_information_cached.cache_info().hits > before


@pytest.mark.parametrize("sigma", SIGMAS)
@pytest.mark.parametrize("ratio", RATIOS)
def test_extreme_alphas_are_finite(sigma: float, ratio: float) -> None:
    """No overflow or NaN (RuntimeWarnings are errors) next to the ends of [0, 1]."""
    alphas = np.array([0.0, 1e-300, 1e-12, 1e-6, 0.5, 1 - 1e-12, np.nextafter(1.0, 0.0), 1.0])
    g, dg = los_nlos_information(alphas, Gaussian(sigma), nlos_of(sigma, ratio), derivative=True)
    assert np.all(np.isfinite(g)) and np.all(np.isfinite(dg))
    assert np.all(g > 0)
    assert np.all(np.diff(g) >= -1e-13 * g[:-1])  # g non-decreasing: g convex, g'(0) = 0


def test_g_convex_in_alpha() -> None:
    """Fisher information is convex in the density, the mixture linear in alpha."""
    for nlos in (
        ExGaussian(1.0, tau=10.0),
        Gaussian(2.0, loc=1.0),
        ExGaussian(0.5, tau=0.2, loc=1.0),
    ):
        alphas = np.linspace(0, 1, 201)
        _, dg = los_nlos_information(alphas, Gaussian(1.0), nlos, derivative=True)
        assert np.all(np.diff(dg) >= -1e-12 * np.max(np.abs(dg)))


# ------------------------------------------------------------------- irregular and bad input


@pytest.mark.parametrize(
    ("model", "match"),
    [
        (Exponential(2.0), r"not differentiable at n=0 and p\(0\+\)=1/tau=0\.5 differs"),
        (Uniform(-1.0, high=1.0), r"not differentiable at n=-1 and n=1: it jumps"),
        (
            los_nlos(0.5, Gaussian(1.0), Exponential(1.0)),
            r"component 1 \(Exponential\(tau=1\.0, loc=0\.0\), weight 0\.5\) is irregular",
        ),
        (Mixture([Uniform(0.0, high=1.0), Gaussian(1.0)], weights=[0.1, 0.9]), r"infinite"),
    ],
)
def test_irregular_densities_raise(model, match: str) -> None:
    with pytest.raises(IrregularDensityError, match=match):
        fisher_information(model)
    with pytest.raises(IrregularDensityError, match=r"violates the assumptions of Theorem 1"):
        fisher_information(model)


def test_zero_weight_irregular_component_is_ignored() -> None:
    assert fisher_information(los_nlos(1.0, Gaussian(2.0), Exponential(1.0))) == 0.25
    assert los_nlos_information([1.0], Gaussian(2.0), Exponential(1.0))[0] == 0.25
    with pytest.raises(IrregularDensityError, match=r"nlos Exponential"):
        los_nlos_information([0.5, 1.0], Gaussian(2.0), Exponential(1.0))
    with pytest.raises(IrregularDensityError, match=r"los Uniform"):
        los_nlos_information([0.5], Uniform(0.0, high=1.0), Gaussian(1.0))
    assert los_nlos_information([0.0], Uniform(0.0, high=1.0), Gaussian(1.0))[0] == 1.0


@pytest.mark.parametrize(
    ("alpha", "match"),
    [
        ([0.5, 1.5], r"alpha\[1\] must be in \[0, 1\], got 1\.5"),
        (-0.1, r"alpha must be in \[0, 1\], got -0\.1"),
        ([[0.5, np.nan]], r"alpha\[0, 1\] must be in \[0, 1\], got nan"),
        ([np.inf], r"alpha\[0\] must be in \[0, 1\], got inf"),
        ("half", r"alpha must be numbers in \[0, 1\], got 'half'"),
    ],
)
def test_bad_alpha(alpha, match: str) -> None:
    with pytest.raises(InvalidParameterError, match=match):
        los_nlos_information(alpha, Gaussian(1.0), ExGaussian(1.0, tau=1.0))


def test_not_a_model() -> None:
    with pytest.raises(InvalidParameterError, match=r"noise must be a crlb.noise model, got 1"):
        fisher_information(1.0)
    with pytest.raises(InvalidParameterError, match=r"nlos must be a crlb.noise model"):
        los_nlos_information(0.5, Gaussian(1.0), "exgauss")


# ------------------------------------------------------------- tier 2: properties (hypothesis)

log_sigma = st.floats(-3, 3)
log_ratio = st.floats(-2, 2)  # tau / sigma in [0.01, 100]


@settings(max_examples=40, deadline=None)
@given(log_sigma, log_ratio)
def test_exgaussian_strictly_above_cramer_rao(ls: float, lr: float) -> None:
    """g >= 1/Var for every location family (the Cramer-Rao inequality for the
    mean), equality only for the Gaussian. For the ex-Gaussian the margin
    g Var - 1 exceeds K^6/(1+K^2)^3 = gamma_1^2/8 (gamma_1 the skewness), half
    its small-K limit gamma_1^2/2 / 2 -- measured at least 1.36 times that bound
    over K in [0.01, 100]; the bound (>= 1e-12) is far above g's error (3e-15)."""
    sigma, k = 10.0**ls, 10.0**lr
    p = ExGaussian(sigma, tau=k * sigma)
    assert fisher_information(p) * p.var - 1 > k**6 / (1 + k**2) ** 3


@settings(max_examples=40, deadline=None)
@given(log_sigma, st.floats(-10, 10), st.floats(0.05, 0.95))
def test_gaussian_equality_in_cramer_rao(ls: float, mean: float, w: float) -> None:
    """A mixture of two copies of one Gaussian (quadrature route): g Var = 1."""
    sigma = 10.0**ls
    g_ = Gaussian(sigma, loc=mean * sigma)
    m = Mixture([g_, g_], weights=[w, 1 - w])
    assert fisher_information(m) * m.var == pytest.approx(1.0, abs=1e-9)


@settings(max_examples=40, deadline=None)
@given(
    log_sigma,
    st.floats(1.0, 10.0),  # separation of the means, in units of the first sigma
    st.floats(0.1, 0.9),
    st.floats(0.0, 2.0),  # log10 of the ratio of the standard deviations
)
def test_gaussian_mixture_strictly_above_cramer_rao(
    ls: float, sep: float, w: float, lr: float
) -> None:
    """Two Gaussians whose means differ by >= 1 sigma: g Var - 1 measured >= 0.01
    on 3000 random draws of this domain; 1e-4 leaves a factor 100 and is 1e10
    times g's error."""
    s = 10.0**ls
    m = Mixture([Gaussian(s), Gaussian(s * 10.0**lr, loc=sep * s)], weights=[w, 1 - w])
    assert fisher_information(m) * m.var - 1 > 1e-4


@settings(max_examples=40, deadline=None)
@given(log_sigma, st.floats(np.log10(0.2), 2), st.floats(0.0, 0.95))
def test_exgaussian_mixture_strictly_above_cramer_rao(ls: float, lr: float, a: float) -> None:
    """LOS/NLOS mixtures with tau/sigma >= 0.2, alpha <= 0.95: g Var - 1 measured
    >= 1.2e-5 on 2000 random draws (smallest at tau/sigma = 0.2, alpha = 0.9);
    1e-6 leaves a factor 10 and is 1e8 times g's error."""
    s = 10.0**ls
    m = los_nlos(a, Gaussian(s), ExGaussian(s, tau=s * 10.0**lr))
    assert fisher_information(m) * m.var - 1 > 1e-6


@settings(max_examples=30, deadline=None)
@given(log_sigma, log_ratio, st.floats(0.0, 1.0), st.floats(-3, 3), st.floats(-5, 5))
def test_scale_and_location_invariance(ls: float, lr: float, a: float, lc: float, shift: float):
    """g(c sigma, c tau) = g(sigma, tau) / c^2 and g is shift invariant. The nodes
    scale and shift with the model, so only rounding differs (measured 1e-15)."""
    sigma, c = 10.0**ls, 10.0**lc
    tau = sigma * 10.0**lr
    base = fisher_information(los_nlos(a, Gaussian(sigma), ExGaussian(sigma, tau=tau)))
    scaled = fisher_information(
        los_nlos(a, Gaussian(c * sigma), ExGaussian(c * sigma, tau=c * tau))
    )
    assert scaled * c**2 == pytest.approx(base, rel=1e-12)
    d = shift * sigma
    moved = fisher_information(
        los_nlos(a, Gaussian(sigma, loc=d), ExGaussian(sigma, tau=tau, loc=d))
    )
    assert moved == pytest.approx(base, rel=1e-10)  # shift rounds nodes: ~|d|/sigma ulps


@settings(max_examples=30, deadline=None)
@given(st.permutations(range(3)), st.floats(0.05, 0.9), st.floats(0.05, 0.9))
def test_mixture_order_invariance(order: list[int], w0: float, w1: float) -> None:
    comps = [Gaussian(1.0), ExGaussian(0.5, tau=2.0, loc=1.0), Gaussian(3.0, loc=-2.0)]
    w = np.array([w0, w1, 1.0])
    w /= w.sum()
    w[-1] = 1.0 - w[:-1].sum()
    base = fisher_information(Mixture(comps, weights=list(w)))
    perm = Mixture([comps[i] for i in order], weights=[float(w[i]) for i in order])
    assert fisher_information(perm) == pytest.approx(base, rel=1e-12)  # summation order only


# -------------------------------------------------------------------- tier 3: Monte Carlo


@pytest.mark.slow
@pytest.mark.parametrize(
    "model",
    [
        ExGaussian(1.0, tau=3.0),
        los_nlos(0.5, Gaussian(1.0), ExGaussian(1.0, tau=5.0)),
        los_nlos(0.9, Gaussian(2.0), Gaussian(4.0, loc=3.0)),
    ],
    ids=repr,
)
def test_g_equals_mean_squared_score_monte_carlo(model) -> None:
    """g = E[score(n)^2]; the sample mean is within 5 standard errors (false alarm
    6e-7). Also E[score] = 0, the condition Theorem 1's proof needs."""
    n = 1_000_000 if FULL else 50_000
    rng = np.random.default_rng(np.random.SeedSequence(1234).spawn(1)[0])
    s = model.score(model.sample(n, rng=rng))
    se = np.std(s**2) / math.sqrt(n)
    assert abs(np.mean(s**2) - fisher_information(model)) < 5 * se
    assert abs(np.mean(s)) < 5 * np.std(s) / math.sqrt(n)


# ----------------------------------------------- extreme magnitudes (issue 11, class 4)


@pytest.mark.parametrize("ratio", [1e-300, 1e-100, 1e-20, 1e-8, 1e-4])
def test_exgaussian_tiny_ratio_reaches_the_gaussian_limit(ratio: float) -> None:
    """g Var - 1 = 2 K^6 + O(K^8) (test_near_gaussian_deficiency): below K = 1e-3 it is
    under 2e-18, so g = 1 / Var to a few ulps; tau = 1e-300 used to overflow."""
    for sigma in (1.0, 3e-120, 7e140) if ratio > 1e-150 else (1.0, 7e140):
        p = ExGaussian(sigma, tau=ratio * sigma)
        assert fisher_information(p) * p.var == pytest.approx(1.0, rel=4e-16)


@pytest.mark.parametrize("ratio", [1e3, 1e5, 1e8])
@pytest.mark.parametrize("alpha", [0.0, 0.5])
def test_g_against_mpmath_far_outside_the_paper_range(ratio: float, alpha: float) -> None:
    """tau >> sigma, beyond RATIOS: the same 1e-8 accuracy (measured <= 2e-15)."""
    ref = mp_reference(alpha, 1.0, ratio)
    g = fisher_information(los_nlos(alpha, Gaussian(1.0), nlos_of(1.0, ratio)))
    assert g == pytest.approx(ref, rel=RTOL)


def test_exgaussian_huge_ratio_is_the_smoothed_exponential() -> None:
    """K = tau/sigma -> inf: g sigma tau -> int phi^2/Phi (the exponential's jump smoothed
    over sigma); the O(1/K) correction has a coefficient below 1, so K = 1e200 and 1e300
    give the constant to 1e-12. tau = 1e200 used to overflow."""
    with mp.workdps(30):
        limit = float(mp.quad(lambda z: mp.npdf(z) ** 2 / mp.ncdf(z), [-mp.inf, -5, 0, 5, mp.inf]))
    for ratio in (1e200, 1e300):
        for sigma in (1.0, 1e-5):
            p = ExGaussian(sigma, tau=ratio * sigma)
            assert fisher_information(p) * sigma * p.tau == pytest.approx(limit, rel=1e-12)


@pytest.mark.parametrize("k", [-510, -300, -37, 0, 41, 200, 505])
def test_g_is_scale_free_by_powers_of_two(k: int) -> None:
    """g(2^k sigma, 2^k tau) = 4^-k g(sigma, tau) bit for bit: the model is computed in
    units of a power of two of its scale, so the rescaling is exact (2^-510 to 2^505: g
    from 4e306 down to 1e-304)."""
    s = math.ldexp(1.0, k)
    for alpha in (0.0, 0.3, 1.0):
        base = fisher_information(los_nlos(alpha, Gaussian(1.3), ExGaussian(1.3, tau=4.1)))
        g = fisher_information(los_nlos(alpha, Gaussian(1.3 * s), ExGaussian(1.3 * s, tau=4.1 * s)))
        assert g == math.ldexp(base, -2 * k)
        curve, dg = los_nlos_information(
            [alpha, 0.5], Gaussian(1.3 * s), ExGaussian(1.3 * s, tau=4.1 * s), derivative=True
        )
        ref, dref = los_nlos_information(
            [alpha, 0.5], Gaussian(1.3), ExGaussian(1.3, tau=4.1), derivative=True
        )
        np.testing.assert_array_equal(curve, np.ldexp(ref, -2 * k))
        np.testing.assert_array_equal(dg, np.ldexp(dref, -2 * k))


@pytest.mark.parametrize(
    ("model", "side"),
    [
        (Gaussian(1e300), "below the smallest normal"),  # g = 1e-600
        (Gaussian(1e-300), "above the largest"),
        (ExGaussian(1e-200, tau=1e-190), "above the largest"),
        (los_nlos(0.5, Gaussian(1e300), ExGaussian(1e300, tau=5.0)), "below the smallest normal"),
    ],
)
def test_g_outside_the_float_range_is_refused(model, side: str) -> None:
    """The issue's `crlb g --sigma 1e300 --tau 5` raised OverflowError: now a clear error."""
    with pytest.raises(InvalidParameterError, match=f"{side} float.*sigma in") as exc:
        fisher_information(model)
    assert exc.value.param == "sigma"


def test_curve_outside_the_float_range_is_refused() -> None:
    with pytest.raises(InvalidParameterError, match="below the smallest normal"):
        los_nlos_information([0.5], Gaussian(1e300), ExGaussian(1e300, tau=5.0))
    # an end of the curve is the component's own g, in the component's own scale
    with pytest.raises(InvalidParameterError, match=r"g of Gaussian\(sigma=1e\+200"):
        los_nlos_information([0.0], Gaussian(1.0), Gaussian(1e200, loc=1e200))


def test_gaussian_nlos_of_huge_tau() -> None:
    """`crlb g --alpha 0.5 --sigma 1 --tau 1e200 --nlos gaussian` raised OverflowError (var):
    the NLOS density is 1e-200 of the LOS one where that matters, so g = alpha exactly."""
    from crlb.noise import paper_mixture

    m = paper_mixture(0.5, 1.0, tau=1e200, nlos="gaussian")
    assert m.components[1] == Gaussian(1e200, loc=1e200)
    assert fisher_information(m) == pytest.approx(0.5, rel=1e-15)
    g, dg = los_nlos_information([0.25, 0.5], Gaussian(1.0), m.components[1], derivative=True)
    np.testing.assert_allclose(g, [0.25, 0.5], rtol=1e-15)
    np.testing.assert_allclose(dg, [1.0, 1.0], rtol=1e-13)


def test_widely_separated_scales_in_one_mixture() -> None:
    """sigma_L = 1e-150 and sigma_N = 1e150: each g is representable (1e300, 1e-300), and so
    is every point of the curve; the wide component adds 1e-600 of the narrow one's g."""
    los, nlos = Gaussian(1e-150), Gaussian(1e150)
    g = los_nlos_information([0.0, 1e-10, 0.5, 1.0], los, nlos)
    np.testing.assert_allclose(g, [1e-300, 1e290, 5e299, 1e300], rtol=1e-14)


@pytest.mark.parametrize("alpha", ["0.5", True, [0.5, "0.2"], [True], 1 + 0j, None, object()])
def test_alpha_must_be_numbers(alpha) -> None:
    """numpy would read "0.5" as 0.5 and True as 1.0: the rule is numbers for numbers."""
    with pytest.raises(InvalidParameterError, match="alpha must be"):
        los_nlos_information(alpha, Gaussian(1.0), ExGaussian(1.0, tau=2.0))
