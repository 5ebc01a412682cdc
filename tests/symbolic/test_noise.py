"""Tests of crlb.symbolic.noise: sympy closed forms, and the numeric g(alpha) and
dg/dalpha of crlb.information against quadrature of the sympy-derived integrands."""

from __future__ import annotations

import mpmath as mp
import numpy as np
import pytest
import sympy as sp
from scipy import integrate

from crlb.errors import InvalidParameterError
from crlb.information import fisher_information, los_nlos_information
from crlb.noise import ExGaussian, Gaussian, los_nlos
from crlb.symbolic import noise as sym
from crlb.symbolic.noise import alpha, n, sigma, tau

RTOL = 1e-8  # brief: the numeric module agrees with the symbolic integrands to 1e-8


def test_gaussian_fisher_information_is_exactly_one_over_sigma_squared() -> None:
    g = sym.gaussian_fisher_information()
    assert g == sigma**-2
    assert sp.simplify(g - 1 / sigma**2) == 0


def test_limits_of_g() -> None:
    assert sym.fisher_information_limit(1) == sigma**-2
    g0 = sym.fisher_information_limit(0)
    assert isinstance(g0, sp.Integral)  # no elementary closed form for the ex-Gaussian
    assert not g0.function.has(alpha)
    with mp.workdps(30):
        f = sp.lambdify((n, sigma, tau), g0.function, modules="mpmath")
        one, three = mp.mpf(1), mp.mpf(3)  # mpf: Python would evaluate 1/3 in double
        ref = mp.quad(lambda x: f(x, one, three), [-mp.inf, -10, 0, 3, 15, 60, mp.inf])
    assert fisher_information(ExGaussian(1.0, tau=3.0)) == pytest.approx(float(ref), rel=RTOL)


def test_alpha_derivative_closed_forms() -> None:
    assert sym.alpha_derivative_limit(0) == 0
    assert sp.simplify(sym.alpha_derivative_limit(1) - 2 * tau**2 / sigma**4) == 0
    # The numeric curve at the ends, with the cancellation floor of test_information.
    _, dg = los_nlos_information(
        [0.0, 1.0], Gaussian(1.5), ExGaussian(1.5, tau=4.0), derivative=True
    )
    assert abs(dg[0]) < 1e-13 * (1 / 1.5**2 + fisher_information(ExGaussian(1.5, tau=4.0)))
    assert dg[1] == pytest.approx(2 * 4.0**2 / 1.5**4, rel=RTOL)


def test_exgaussian_density_matches_numeric_model() -> None:
    f = sp.lambdify((n, sigma, tau), sym.exgaussian_density(), modules=["scipy", "numpy"])
    x = np.linspace(-5, 20, 101)
    # Same mathematical density, different formulas; rounding of moderate terms.
    np.testing.assert_allclose(f(x, 1.3, 2.0), ExGaussian(1.3, tau=2.0).pdf(x), rtol=1e-12)
    g = sp.lambdify((n, sigma), sym.gaussian_density(), modules="numpy")
    np.testing.assert_allclose(g(x, 1.3), Gaussian(1.3).pdf(x), rtol=1e-13)


def test_exgaussian_derivative_identity() -> None:
    """p_N' = (p_L - p_N) / tau: the ex-Gaussian is its own Gaussian smoothed by an
    exponential, whose generator this is."""
    residual = (
        sp.diff(sym.exgaussian_density(), n)
        - (sym.gaussian_density() - sym.exgaussian_density()) / tau
    )
    assert sp.simplify(residual) == 0


def test_symbolic_alpha_derivative_equals_analytic_form() -> None:
    """sympy's d/dalpha of p'^2/p equals 2 s (p_L' - p_N') - s^2 (p_L - p_N), the
    integrand crlb.information uses, at random points (rounding only)."""
    p_l, p_n = sym.gaussian_density(), sym.exgaussian_density()
    p = sym.mixture_density()
    s = sp.diff(p, n) / p
    analytic = 2 * s * (sp.diff(p_l, n) - sp.diff(p_n, n)) - s**2 * (p_l - p_n)
    lhs = sp.lambdify((n, alpha, sigma, tau), sym.fisher_integrand_alpha_derivative(), "mpmath")
    rhs = sp.lambdify((n, alpha, sigma, tau), analytic, "mpmath")
    rng = np.random.default_rng(5)
    with mp.workdps(30):
        for x, a, sg, t in zip(
            rng.normal(0, 3, 20),
            rng.uniform(0, 1, 20),
            rng.uniform(0.5, 2, 20),
            rng.uniform(0.1, 5, 20),
        ):
            point = [mp.mpf(v) for v in (x, a, sg, t)]
            left, right = lhs(*point), rhs(*point)
            assert abs(left - right) <= mp.mpf(10) ** -25 * (1 + abs(right))


@pytest.mark.parametrize(
    ("sg", "t", "alphas"),
    [
        (1.0, 1.0, (0.0, 0.3, 0.8, 0.99)),
        (1.0, 5.0, (0.1, 0.5, 0.95)),
        (0.01, 0.002, (0.2, 0.7)),
        (100.0, 1e4, (0.05, 0.6)),
    ],
)
def test_numeric_curve_against_quadrature_of_symbolic_integrands(sg, t, alphas) -> None:
    """los_nlos_information (g and dg/dalpha) against scipy quad of the lambdified
    sympy integrands on [-25 sigma, 25 sigma + 45 tau], where the naive closed form
    neither underflows nor overflows; the omitted tails are below exp(-45) relative.
    quad is asked for 1e-12 relative or 1e-14/sigma^2 absolute (dg vanishes at
    alpha = 0). dg has the cancellation floor 1e-13 (g_L + g_N) of
    test_information.test_dg_dalpha_against_mpmath. (At alpha = 1 the naive closed
    form of the dg integrand is 0/0 where the Gaussian underflows, while the
    integrand is not negligible there: test_alpha_derivative_closed_forms covers it.)"""
    f = sym.numeric_integrands()
    g, dg = los_nlos_information(list(alphas), Gaussian(sg), ExGaussian(sg, tau=t), derivative=True)
    floor = 1e-13 * (1 / sg**2 + fisher_information(ExGaussian(sg, tau=t)))
    lo, hi = -25 * sg, 25 * sg + 45 * t
    pts = [k * sg for k in (-10, -3, -1, 0, 1, 3, 10)] + [k * t for k in (1, 5, 20)]
    pts = sorted(x for x in set(pts) if lo < x < hi)

    def quad(fun, a):
        value, _ = integrate.quad(
            fun, lo, hi, args=(a, sg, t), points=pts, epsabs=1e-14 / sg**2, epsrel=1e-12, limit=500
        )
        return value

    for a, g_num, dg_num in zip(alphas, g, dg):
        assert g_num == pytest.approx(quad(f.g_integrand, a), rel=RTOL)
        dg_ref = quad(f.dg_integrand, a)
        assert abs(dg_num - dg_ref) <= RTOL * abs(dg_ref) + floor


def test_one_point_against_mpmath_of_symbolic_integrands() -> None:
    """The same comparison at 30 digits (mpmath lambdification), at one point."""
    f = sym.numeric_integrands("mpmath")
    g, dg = los_nlos_information(0.4, Gaussian(1.0), ExGaussian(1.0, tau=3.0), derivative=True)
    with mp.workdps(30):
        # mpf arguments, or Python would evaluate sigma/tau etc. in double first.
        args = (mp.mpf(0.4), mp.mpf(1), mp.mpf(3))
        pts = [-mp.inf, -10, -3, 0, 3, 15, 60, mp.inf]
        g_ref = mp.quad(lambda x: f.g_integrand(x, *args), pts)
        dg_ref = mp.quad(lambda x: f.dg_integrand(x, *args), pts)
    assert g == pytest.approx(float(g_ref), rel=RTOL)
    assert dg == pytest.approx(float(dg_ref), rel=RTOL)


def test_numpy_integrands_match_numeric_model() -> None:
    """The numpy lambdification against crlb.noise (p s^2), where the naive closed
    form is safe (|n| < 15 sigma)."""
    f = sym.numeric_integrands()
    x = np.linspace(-8, 15, 200)
    for a in (0.0, 0.4, 1.0):
        m = los_nlos(a, Gaussian(1.0), ExGaussian(1.0, tau=2.0))
        np.testing.assert_allclose(f.density(x, a, 1.0, 2.0), m.pdf(x), rtol=1e-12)
        np.testing.assert_allclose(
            f.g_integrand(x, a, 1.0, 2.0), m.pdf(x) * m.score(x) ** 2, rtol=1e-9, atol=1e-300
        )


def test_bad_arguments() -> None:
    with pytest.raises(InvalidParameterError, match=r"at must be 0 or 1 .* got 2"):
        sym.fisher_information_limit(2)
    with pytest.raises(InvalidParameterError, match=r"at must be 0 or 1 .* got 0\.5"):
        sym.alpha_derivative_limit(0.5)
    with pytest.raises(InvalidParameterError, match=r"modules must be 'numpy' or 'mpmath'"):
        sym.numeric_integrands("jax")
