"""crlb.quantized: the Fisher information of a quantized log-normal reading, against mpmath."""

import itertools

import mpmath
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from crlb.errors import InvalidParameterError
from crlb.quantized import level_probabilities, quantized_information

DIGITS = 40


def mp_level(lo, hi):
    """Phi(hi) - Phi(lo), taken on the side where it is not a difference of numbers near 1."""
    if lo + hi > 0:
        return mpmath.ncdf(-lo) - mpmath.ncdf(-hi)
    return mpmath.ncdf(hi) - mpmath.ncdf(lo)


@mpmath.workdps(DIGITS)
def mp_information(mu, sigma, thresholds):
    """Direct summation of sum_k (phi(b_{k-1}) - phi(b_k))^2 / (sigma^2 P_k) in 40 digits."""
    mu, sigma = mpmath.mpf(mu), mpmath.mpf(sigma)
    b = [-mpmath.inf] + [(mpmath.mpf(t) - mu) / sigma for t in thresholds] + [mpmath.inf]
    total = mpmath.mpf(0)
    for lo, hi in itertools.pairwise(b):
        p = mp_level(lo, hi)
        if p > 0:
            total += (mpmath.npdf(lo) - mpmath.npdf(hi)) ** 2 / p
    return total / sigma**2


@mpmath.workdps(DIGITS)
def mp_probabilities(mu, sigma, thresholds):
    mu, sigma = mpmath.mpf(mu), mpmath.mpf(sigma)
    b = [-mpmath.inf] + [(mpmath.mpf(t) - mu) / sigma for t in thresholds] + [mpmath.inf]
    return [mp_level(lo, hi) for lo, hi in itertools.pairwise(b)]


def test_information_matches_mpmath_summation():
    # 1e-12: the log-space levels lose about eps * |log Phi| (|log Phi| < 1e3 here), and the
    # narrowest level (0.05 sigma) a few eps / width more.
    rng = np.random.default_rng(11)
    for _ in range(40):
        k = int(rng.integers(1, 8))
        tau = np.sort(rng.uniform(-80.0, -20.0, size=k))
        tau = tau[np.concatenate([[True], np.diff(tau) > 0.2])]
        mu, sigma = rng.uniform(-110.0, 10.0), rng.uniform(1.0, 10.0)
        got = quantized_information([mu], [sigma], [tau])[0]
        ref = float(mp_information(mu, sigma, tau))
        assert got == pytest.approx(ref, rel=1e-12, abs=0.0), (mu, sigma, tau)


def test_probabilities_match_mpmath_and_sum_to_one():
    tau = [-70.0, -60.0, -55.0, -30.0]
    for mu in (-120.0, -62.0, -40.0, 15.0):
        got = level_probabilities([mu], 4.0, [tau])[0]
        ref = [float(p) for p in mp_probabilities(mu, 4.0, tau)]
        np.testing.assert_allclose(got, ref, rtol=1e-12, atol=0.0)
        assert got.sum() == pytest.approx(1.0, abs=1e-15)


def test_one_threshold_is_the_binary_closed_form():
    # proximity: phi(b)^2 / (sigma^2 Phi(b) Phi(-b)); 2/pi of 1/sigma^2 at b = 0
    for b in (-3.0, -0.4, 0.0, 1.7, 9.0):
        sigma = 3.0
        with mpmath.workdps(DIGITS):
            ref = mpmath.npdf(b) ** 2 / (sigma**2 * mpmath.ncdf(b) * mpmath.ncdf(-b))
        got = quantized_information([-50.0], [sigma], [[-50.0 + b * sigma]])[0]
        assert got == pytest.approx(float(ref), rel=1e-12)
    assert quantized_information([0.0], [1.0], [[0.0]])[0] == pytest.approx(2 / np.pi, rel=1e-15)


def test_far_tails_are_finite_and_underflowed_levels_count_zero():
    """No RuntimeWarning (an error in this suite), no nan: tiny levels contribute 0."""
    tau = np.array([[-1.0, 0.0, 1.0]])
    for mu in (-1e308, -1e200, -1e10, -40.0, 40.0, 1e10, 1e200, 1e308):
        info = quantized_information([mu], [1.0], tau)[0]
        p = level_probabilities([mu], [1.0], tau)[0]
        assert np.isfinite(info) and 0.0 <= info < 1e-300
        assert np.all(np.isfinite(p)) and p.sum() == 1.0
    # still accurate where the information is tiny but a normal float
    assert quantized_information([30.0], [1.0], tau)[0] == pytest.approx(
        float(mp_information(30.0, 1.0, [-1.0, 0.0, 1.0])), rel=1e-11
    )


def test_nan_padding_adds_nothing():
    base = quantized_information([-55.0, -61.0], [4.0, 5.0], [[-60.0, -50.0], [-65.0, -58.0]])
    padded = quantized_information(
        [-55.0, -61.0], [4.0, 5.0], [[-60.0, -50.0, np.nan, np.nan], [-65.0, -58.0, np.nan, np.nan]]
    )
    np.testing.assert_allclose(base, padded, rtol=1e-15)  # only the summation order differs
    p = level_probabilities([-55.0], [4.0], [[-60.0, -50.0, np.nan]])
    assert p.shape == (1, 4) and p[0, 3] == 0.0


@settings(max_examples=60, deadline=None)
@given(
    mu=st.floats(-30.0, 30.0),
    sigma=st.floats(0.5, 8.0),
    tau=st.lists(st.floats(-40.0, 40.0), min_size=1, max_size=6, unique=True),
    extra=st.floats(-40.0, 40.0),
)
def test_refining_the_quantizer_never_loses_information(mu, sigma, tau, extra):
    """Data processing: a coarser quantizer is a function of a finer one; I <= 1/sigma^2."""
    tau = sorted(tau)
    fine = sorted(set(tau) | {extra})
    coarse_i = quantized_information([mu], [sigma], [tau])[0]
    pad = [np.nan] * (len(fine) - len(tau))
    both = quantized_information([mu, mu], [sigma, sigma], [tau + pad, fine])
    assert both[0] == pytest.approx(coarse_i, rel=1e-15)  # only the summation order differs
    assert both[1] >= coarse_i * (1 - 1e-12)
    assert both[1] <= (1 + 1e-12) / sigma**2


def test_mirror_symmetry():
    tau = np.array([-62.0, -57.5, -51.0])
    a = quantized_information([-55.3], [3.0], [tau])
    b = quantized_information([55.3], [3.0], [-tau[::-1]])
    assert a[0] == pytest.approx(b[0], rel=1e-14)


def test_uniform_levels_lose_delta_squared_over_twelve():
    """The loss 1 - sigma^2 I of levels delta sigma wide tends to delta^2 / 12 (Sheppard)."""
    ratios = []
    for n in (32, 64, 128, 256):
        delta = 12.0 / n
        tau = np.linspace(-6.0, 6.0, n + 1)[None, :]
        loss = 1.0 - quantized_information([0.37], [1.0], tau)[0]
        ratios.append(loss / (delta**2 / 12.0))
    assert np.all(np.diff(ratios) > 0) and ratios[-1] == pytest.approx(1.0, abs=1e-3)


def test_bad_arguments_are_refused():
    with pytest.raises(InvalidParameterError, match=r"thresholds must have shape \(L, K - 1\)"):
        quantized_information([0.0, 1.0], 1.0, [[0.0]])
    with pytest.raises(InvalidParameterError, match=r"K - 1 >= 1"):
        quantized_information([0.0], 1.0, np.empty((1, 0)))
    with pytest.raises(InvalidParameterError, match=r"sigma_db must be positive"):
        quantized_information([0.0], 0.0, [[0.0]])
    with pytest.raises(InvalidParameterError, match=r"sigma_db must be positive"):
        level_probabilities([0.0], np.inf, [[0.0]])


def test_thresholds_out_of_order_are_refused():
    for tau in ([[0.0, -1.0]], [[0.0, 0.0]], [[np.nan, 0.0]], [[-np.inf, 0.0]], [[0.0, np.inf]]):
        with pytest.raises(InvalidParameterError, match=r"strictly increasing along each row"):
            quantized_information([0.0], 1.0, tau)
    # padding at the end is fine
    assert quantized_information([0.0], 1.0, [[0.0, np.nan, np.nan]])[0] > 0
