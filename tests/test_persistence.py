"""The persistent-state score correlation: limits, an independent quadrature, the stitching."""

import numpy as np
import pytest

from crlb import fisher_information
from crlb.errors import InvalidParameterError
from crlb.noise import ExGaussian, Gaussian, los_nlos
from crlb.persistence import (
    CorrelationTable,
    fixed_state_information,
    genie_information,
    run_information,
    score_correlation,
)

LOS, NLOS = Gaussian(1.0), ExGaussian(1.0, tau=5.0)
G = fisher_information(los_nlos(0.5, LOS, NLOS))


def test_independent_states_give_g_identity_exactly():
    r = score_correlation(LOS, NLOS, alpha=0.5, rho=0.0, length=4)
    assert r.exact and r.n_sequences == 0
    np.testing.assert_array_equal(r.c, G * np.eye(4))
    assert r.total == 4 * G


def test_independent_states_by_monte_carlo_within_4_se():
    r = score_correlation(LOS, NLOS, alpha=0.5, rho=0.0, length=4, n_sequences=20000, rng=3,
                          simulate_independent=True)  # fmt: skip
    assert not r.exact
    expected = G * np.eye(4)
    assert np.all(np.abs(r.c - expected) <= 4.0 * r.se)


def test_known_states_are_exact():
    r = score_correlation(LOS, NLOS, alpha=0.0, rho=0.7, length=3)
    np.testing.assert_array_equal(r.c, fisher_information(NLOS) * np.eye(3))


def _two_step_quadrature(rho, alpha=0.5):
    """c of a run of 2 by 2-D quadrature of the chain's joint density (independent route)."""
    x = np.linspace(-9.0, 60.0, 1501)  # the ex-Gaussian tail beyond 60 m: exp(-11) of mass
    h = x[1] - x[0]
    f = [np.exp(LOS.logpdf(x)), np.exp(NLOS.logpdf(x))]
    d = [f[0] * LOS.score(x), f[1] * NLOS.score(x)]
    pi = np.array([alpha, 1.0 - alpha])
    P = rho * np.eye(2) + (1.0 - rho) * np.outer(np.ones(2), pi)
    p, p1, p2 = (np.zeros((x.size, x.size)) for _ in range(3))
    for i in range(2):
        for j in range(2):
            w = pi[i] * P[i, j]
            p += w * np.outer(f[i], f[j])
            p1 += w * np.outer(d[i], f[j])
            p2 += w * np.outer(f[i], d[j])
    m = p > 1e-300
    return (p1[m] ** 2 / p[m]).sum() * h * h, (p1[m] * p2[m] / p[m]).sum() * h * h


@pytest.mark.parametrize("rho", [0.5, 0.9])
def test_two_step_run_matches_quadrature(rho):
    c11, c12 = _two_step_quadrature(rho)
    r = score_correlation(LOS, NLOS, alpha=0.5, rho=rho, length=2, n_sequences=40000, rng=7)
    assert abs(r.c[0, 0] - c11) <= 4.0 * r.se[0, 0]
    assert abs(r.c[0, 1] - c12) <= 4.0 * r.se[0, 1]
    assert c12 < 0.0  # the scores of neighbouring steps anticorrelate (both routes agree)


def test_frozen_states_match_the_product_mixture():
    n = 10
    ref, ref_se = fixed_state_information(LOS, NLOS, alpha=0.5, length=n, n_sequences=20000,
                                          rng=11)  # fmt: skip
    for rho in (1.0, 0.999):  # 0.999: a switch within 10 steps has probability 0.5 %
        r = score_correlation(LOS, NLOS, alpha=0.5, rho=rho, length=n, n_sequences=20000,
                              rng=12)  # fmt: skip
        assert abs(r.total - ref) <= 4.0 * np.hypot(r.total_se, ref_se)
    assert ref > n * G  # a state that persists is learnt: more than n independent mixtures


def test_fixed_state_single_reading_is_the_mixture():
    info, se = fixed_state_information(LOS, NLOS, alpha=0.5, length=1, n_sequences=40000, rng=2)
    assert abs(info - G) <= 4.0 * se


@pytest.mark.parametrize("rho", [0.3, 0.9])
def test_never_above_the_genie(rho):
    genie = genie_information(LOS, NLOS, alpha=0.5)
    assert genie == pytest.approx(0.5 * 1.0 + 0.5 * fisher_information(NLOS), rel=1e-15)
    r = score_correlation(LOS, NLOS, alpha=0.5, rho=rho, length=12, n_sequences=20000, rng=4)
    # c <= genie I in the PSD order; the MC error of the largest eigenvalue is at most
    # the spectral norm of the error matrix, bounded here by 4 times the SE's Frobenius norm
    assert np.linalg.eigvalsh(r.c).max() <= genie + 4.0 * np.linalg.norm(r.se)
    assert np.linalg.eigvalsh(r.c).min() >= -1e-12  # a Gram matrix: PSD by construction


def test_stitched_long_run_matches_its_exact_table():
    tab = CorrelationTable(LOS, NLOS, alpha=0.5, rho=0.5, max_length=40, n_sequences=20000,
                           rng=5)  # fmt: skip
    B = tab.band
    assert 0 < B <= 13
    n = 70
    stitched = tab.matrix(n)
    exact = score_correlation(LOS, NLOS, alpha=0.5, rho=0.5, length=n, n_sequences=20000, rng=6)
    i, j = np.triu_indices(n)
    inside = j - i <= B
    # inside the band: two independent MC estimates; outside: dropped, |c| below the tolerance
    err = np.abs(stitched[i, j] - exact.c[i, j])[inside]
    se = np.hypot(exact.se[i, j][inside], tab.correlation(40).se.max())
    assert np.all(err <= 4.0 * se + 1e-3 * G)
    assert np.all(np.abs(exact.c[i, j][~inside]) <= 1e-3 * G + 4.0 * exact.se[i, j][~inside])
    assert np.linalg.eigvalsh(stitched).min() > 0.0


def test_table_reuses_the_exact_branch():
    tab = CorrelationTable(LOS, NLOS, alpha=0.5, rho=0.0, max_length=5)
    assert tab.exact and tab.band == 0
    np.testing.assert_array_equal(tab.matrix(9), G * np.eye(9))


def test_run_information_against_a_loop():
    gen = np.random.default_rng(0)
    c = gen.standard_normal((3, 3))
    c = c @ c.T
    J = gen.standard_normal((3, 4))
    out = run_information(c, J).reshape(12, 12)
    ref = np.zeros((12, 12))
    for t in range(3):
        for s in range(3):
            ref[4 * t : 4 * t + 4, 4 * s : 4 * s + 4] = c[t, s] * np.outer(J[t], J[s])
    np.testing.assert_allclose(out, ref, rtol=1e-14)


def test_bad_input_is_named():
    with pytest.raises(InvalidParameterError, match="rho"):
        score_correlation(LOS, NLOS, alpha=0.5, rho=1.5, length=2)
    with pytest.raises(InvalidParameterError, match="length"):
        score_correlation(LOS, NLOS, alpha=0.5, rho=0.5, length=0)
    with pytest.raises(InvalidParameterError, match="nlos must be a noise model"):
        score_correlation(LOS, 3.0, alpha=0.5, rho=0.5, length=2)
    with pytest.raises(InvalidParameterError, match="max_length"):
        CorrelationTable(LOS, NLOS, alpha=0.5, rho=0.99, max_length=10, n_sequences=500,
                         rng=0).matrix(30)  # fmt: skip
    with pytest.raises(InvalidParameterError, match="rows"):
        run_information(np.eye(2), np.ones((3, 2)))
