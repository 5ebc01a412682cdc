"""Tests of the cooperative particle filter (crlb.vehicular)."""

from __future__ import annotations

import dataclasses
import itertools
import math
import os

import numpy as np
import pytest
from numpy.polynomial import chebyshev
from scipy.special import erfcx

import crlb
from crlb.errors import InvalidParameterError
from crlb.vehicular import Scenario, position_errors, scenario_bounds, simulate
from crlb.vehicular._filter import (
    DIVERGED_OFF_ROAD,
    DIVERGED_READINGS,
    ERFCX_CHEBYSHEV,
    FilterSettings,
    _erfcx,
    link_update,
    multinomial_resample,
    run_filter,
)

FULL = os.environ.get("CRLB_FULL") == "1"


def _links(**cols):
    """Kernel-ready link arrays with defaults for a plain 2-D range link."""
    n = max(np.size(v) for v in cols.values())
    base = dict(k=0, j=0, mx=0.0, my=0.0, mz=0.0, cxx=0.0, cxy=0.0, cyy=0.0, wrap=False,
                sig2=1.0, tau=5.0, alpha=0.5, rho=0.0, new=True)  # fmt: skip
    base.update(cols)
    types = {"k": np.intp, "j": np.intp, "wrap": bool, "new": bool}
    return {
        key: np.broadcast_to(np.asarray(v, dtype=types.get(key, float)), (n,)).copy()
        for key, v in base.items()
    }


def _mixture_logpdf(n, s, tau, alpha):
    if alpha == 1.0:
        return crlb.Gaussian(s).logpdf(n)
    if alpha == 0.0:
        return crlb.ExGaussian(s, tau=tau).logpdf(n)
    return crlb.los_nlos(alpha, crlb.Gaussian(s), crlb.ExGaussian(s, tau=tau)).logpdf(n)


# ----------------------------------------------------------------------------- the kernel


def test_erfcx_fit_is_accurate_on_the_half_line():
    """The Chebyshev fit vs scipy's erfcx: below 1e-13 relative on [0, 1e12].

    The fit's own error is 5.7e-14 (measured on 4e5 points when it was made);
    1e-13 leaves room for the rounding of the Clenshaw sum, and is far below
    what a particle weight can resolve.
    """
    y = np.concatenate([np.linspace(0.0, 30.0, 20001), np.logspace(1.0, 12.0, 2000)])
    approx = np.array([_erfcx(v) for v in y])
    assert np.max(np.abs(approx / erfcx(y) - 1.0)) < 1e-13


def test_erfcx_coefficients_are_the_documented_fit():
    """Refit: least squares of degree 18 at 400 Chebyshev nodes, t = (y - 3.75)/(y + 3.75)."""
    t = np.cos(np.pi * (np.arange(400) + 0.5) / 400)
    y = 3.75 * (1.0 + t) / (1.0 - t)
    c = chebyshev.chebfit(t, (1.0 + 2.0 * y) * erfcx(y), 18)
    # the fit is a well-conditioned least-squares problem: it reproduces to ~1e-15
    np.testing.assert_allclose(ERFCX_CHEBYSHEV, c, rtol=0, atol=1e-13)


@pytest.mark.parametrize(
    ("sigma", "tau", "alpha", "cov"),
    [(1.0, 5.0, 0.5, 0.0), (1.0, 5.0, 0.5, 2.0), (10.0, 5.0, 0.3, 0.0), (0.1, 5.0, 1.0, 0.0),
     (1.0, 5.0, 0.0, 0.5), (2.0, 0.5, 0.7, 0.0)],
)  # fmt: skip
def test_link_likelihood_matches_the_noise_models(sigma, tau, alpha, cov):
    """Per particle: increment = log of the LOS/NLOS mixture density of crlb.noise, with the
    neighbour's variance along the line of sight added to sigma^2; new phi = LOS posterior.

    Particles spread over a 100 m x 60 m box give residuals from -60 m to +12 m,
    both branches of the ex-Gaussian and its far tails. Tolerance 1e-12
    relative: both sides are exact to a few ulps times the magnitude
    (log-densities reach -1e5 here).
    """
    rng = np.random.default_rng(0)
    K = 3000
    px, py = rng.uniform(-50, 50, (1, K)), rng.uniform(-30, 30, (1, K))
    C = np.array([[cov, 0.3 * cov], [0.3 * cov, 0.5 * cov]])
    links = _links(theta=12.0, mx=3.0, my=1.0, cxx=C[0, 0], cxy=C[0, 1], cyy=C[1, 1],
                   sig2=sigma**2, tau=tau, alpha=alpha)  # fmt: skip
    phi = np.zeros((1, 1, K))
    inc = link_update(px, py, links, phi)[0]
    d = np.stack([px[0] - 3.0, py[0] - 1.0], axis=1)
    r = np.linalg.norm(d, axis=1)
    e = d / r[:, None]
    s = np.sqrt(sigma**2 + np.einsum("ka,ab,kb->k", e, C, e))
    n = 12.0 - r
    ref = np.array([_mixture_logpdf(ni, si, tau, alpha)[()] for ni, si in zip(n, s)])
    np.testing.assert_allclose(inc, ref, rtol=1e-12, atol=1e-12)
    los = np.array([crlb.Gaussian(si).logpdf(ni)[()] for ni, si in zip(n, s)])
    post = alpha * np.exp(los - ref) if alpha > 0 else np.zeros(K)
    np.testing.assert_allclose(phi[0, 0], post, rtol=1e-11, atol=1e-14)


def test_weight_update_in_log_space_equals_the_direct_product():
    """Tiny case, two vehicles with three links in all (one satellite, one wrapped V2V link):
    exp(increment) = product over the vehicle's links of the mixture pdf (direct, no logs).

    The residuals are kept moderate so that the direct product does not
    underflow; relative tolerance 1e-12 (a product of three pdfs).
    """
    rng = np.random.default_rng(1)
    K = 50
    px = np.vstack([rng.normal(2.0, 1.0, K), rng.normal(97.0, 1.0, K)])
    py = np.vstack([rng.normal(2.0, 1.0, K), rng.normal(6.0, 1.0, K)])
    sat = np.array([1.0e7, 2.0e6, 2.0e7])
    truth_sat = np.linalg.norm(sat - np.array([2.0, 2.0, 0.0]))
    links = _links(
        k=[0, 0, 1], j=[1, 2, 0], theta=[5.6, truth_sat + 3.0, 5.3],
        mx=[97.0, sat[0], 2.0], my=[6.0, sat[1], 2.0], mz=[0.0, sat[2], 0.0],
        cxx=[0.2, 0.0, 0.1], cyy=[0.3, 0.0, 0.1], wrap=[True, False, True],
        sig2=[1.0, 100.0, 1.0], tau=[5.0, 5.0, 5.0], alpha=[0.5, 0.4, 0.5],
    )  # fmt: skip
    phi = np.zeros((2, 3, K))
    inc = link_update(px, py, links, phi, period=100.0)
    direct = np.ones((2, K))
    for l in range(3):
        k = links["k"][l]
        dx = px[k] - links["mx"][l]
        if links["wrap"][l]:
            dx = dx - 100.0 * np.round(dx / 100.0)
        dy = py[k] - links["my"][l]
        r2 = dx**2 + dy**2 + links["mz"][l] ** 2
        v = (links["cxx"][l] * dx**2 + links["cyy"][l] * dy**2) / r2
        s = np.sqrt(links["sig2"][l] + v)
        n = links["theta"][l] - np.sqrt(r2)
        a, tau = links["alpha"][l], links["tau"][l]
        pdf = [a * crlb.Gaussian(si).pdf(ni) + (1 - a) * crlb.ExGaussian(si, tau=tau).pdf(ni)
               for ni, si in zip(n, s)]  # fmt: skip
        direct[k] *= np.ravel(pdf)
    assert direct.min() > 1e-30  # the direct route is meaningful here
    np.testing.assert_allclose(np.exp(inc), direct, rtol=1e-12)


def test_phi_recursion_equals_brute_force_enumeration():
    """One static particle per row and one link over 7 steps, rho = 0.6, alpha = 0.3:

    the running sum of increments = log sum over all 2^7 LOS/NLOS sequences of
    pi(z_1) prod P(z_t | z_{t-1}) prod p(theta_t | z_t), and the final message =
    P(z_7 = LOS | theta_1..7), exactly (up to rounding: 1e-12 relative).
    """
    alpha, rho, sigma, tau = 0.3, 0.6, 1.0, 2.0
    thetas = [10.3, 14.1, 9.2, 10.9, 16.0, 9.7, 10.1]
    K = 3
    px, py = np.array([[10.0, 8.0, 12.5]]), np.zeros((1, K))
    phi = np.zeros((1, 1, K))
    total = np.zeros(K)
    for t, th in enumerate(thetas):
        links = _links(theta=th, sig2=sigma**2, tau=tau, alpha=alpha, rho=rho, new=t == 0)
        total += link_update(px, py, links, phi)[0]
    P = rho * np.eye(2) + (1 - rho) * np.array([[alpha, 1 - alpha]] * 2)  # rows: from LOS, NLOS
    pi = np.array([alpha, 1 - alpha])
    for i in range(K):
        n = np.array(thetas) - abs(px[0, i])
        lik = np.stack([crlb.Gaussian(sigma).pdf(n), crlb.ExGaussian(sigma, tau=tau).pdf(n)], 1)
        joint, last_los = 0.0, 0.0
        for z in itertools.product((0, 1), repeat=len(thetas)):  # 0 = LOS
            p = pi[z[0]] * lik[0, z[0]]
            for t in range(1, len(thetas)):
                p *= P[z[t - 1], z[t]] * lik[t, z[t]]
            joint += p
            last_los += p if z[-1] == 0 else 0.0
        assert total[i] == pytest.approx(math.log(joint), rel=1e-12)
        assert phi[0, 0, i] == pytest.approx(last_los / joint, rel=1e-12)


def test_product_is_folded_before_it_underflows():
    """60 links of one vehicle, each with a tiny mixture value (alpha = 0, residual -200 sigma):
    the sum of increments equals the sum of the per-link log-densities (no underflow)."""
    K, L = 4, 60
    px, py = np.full((1, K), 300.0), np.zeros((1, K))
    links = _links(k=np.zeros(L), j=np.arange(L), theta=100.0, alpha=0.0, sig2=1.0, tau=5.0)
    phi = np.zeros((1, L, K))
    inc = link_update(px, py, links, phi)[0]
    one = crlb.ExGaussian(1.0, tau=5.0).logpdf(-200.0)[()]
    np.testing.assert_allclose(inc, L * one, rtol=1e-12)


# ------------------------------------------------------------------------------ resampling


@pytest.mark.slow
def test_multinomial_resampling_is_unbiased():
    """E[count_i] = K w_i: mean counts over R resamplings of 8 rows, z-scores below 4.5.

    Each count is Binomial(K, w_i): its mean over R draws has standard error
    sqrt(K w (1 - w) / R). With 8 x 10 = 80 z-scores, |z| < 4.5 fails by chance
    with probability about 80 * 7e-6 = 5e-4.
    """
    rng = np.random.default_rng(2)
    K, R = 10, 4000 if not FULL else 40000
    w = rng.dirichlet(np.full(K, 0.7), size=8)
    counts = np.zeros_like(w)
    for _ in range(R):
        idx = multinomial_resample(w, rng)
        counts += np.stack([np.bincount(row, minlength=K) for row in idx])
    mean = counts / R
    se = np.sqrt(K * w * (1 - w) / R)
    z = (mean - K * w) / np.where(se > 0, se, 1.0)
    assert np.max(np.abs(z)) < 4.5
    assert np.all(mean[w == 0] == 0)


def test_multinomial_resampling_edge_weights():
    idx = multinomial_resample(np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]), rng=0)
    assert idx.tolist() == [[0, 0, 0], [2, 2, 2]]


# ------------------------------------------------------------------------------ the filter


def test_settings_validation():
    with pytest.raises(InvalidParameterError, match="n_particles"):
        FilterSettings(n_particles=1)
    with pytest.raises(InvalidParameterError, match="resample_threshold"):
        FilterSettings(resample_threshold=-1.0)
    with pytest.raises(InvalidParameterError, match="min_distinct"):
        FilterSettings(min_distinct=2.5)


def test_filter_is_reproducible_and_shapes():
    sim = simulate(Scenario(n_steps=4, vehicles_per_lane=2, radius=20.0), rng=3)
    a = run_filter(sim, FilterSettings(n_particles=100), rng=4)
    b = run_filter(sim, FilterSettings(n_particles=100), rng=4)
    np.testing.assert_array_equal(a.mean, b.mean)
    assert a.cov.shape == (4, 8, 2, 2)
    assert np.all(a.neff >= 1.0 - 1e-9) and np.all(a.neff <= 100.0 + 1e-9)
    # broadcast covariances are symmetric positive semidefinite
    assert np.allclose(a.cov, a.cov.transpose(0, 1, 3, 2))
    assert np.all(np.linalg.eigvalsh(a.cov) > -1e-12)


def _ratio(sc, K, seeds, t0):
    """RMSE over seeds, vehicles and steps t >= t0 divided by the RMS causal CRLB."""
    num = den = 0.0
    flagged = 0
    for seed in seeds:
        sim = simulate(sc, rng=seed)
        res = run_filter(sim, FilterSettings(n_particles=K), rng=seed + 100)
        e = position_errors(res.mean, sim)[t0:]
        b = scenario_bounds(sim).causal_rmse[t0:]
        num += np.sum(e**2)
        den += np.sum(b**2)
        flagged += int(res.diverged.sum())
    return math.sqrt(num / den), flagged


@pytest.mark.slow
def test_exact_filter_attains_the_causal_crlb():
    """No V2V links (radius 1 cm): every vehicle's filter is exact (no approximation of the
    coupled HMM). 9 LOS satellites (mask 0, alpha = 1, sigma_sat = 2 m), 1 m prior: the
    problem is nearly linear-Gaussian, so the posterior mean (2000 particles) attains the
    causal CRLB: RMSE / bound in [0.8, 1.25].

    Why that band: the ratio is estimated from 32 independent vehicles per seed
    (64 coordinates); its relative standard error is about sqrt(1/(2 * 64 * seeds))
    ~ 5 % at 3 seeds (less than that is gained from the 20 correlated steps),
    plus a 1 / N_eff excess of the particle estimate (N_eff ~ 100: 1 %). The band
    is over 4 standard errors wide on each side.
    """
    sc = Scenario(n_steps=20, radius=0.01, alpha=1.0, sigma_sat=2.0, mask_deg=(0.0, 0.0),
                  prior_sigma=1.0)  # fmt: skip
    ratio, flagged = _ratio(sc, 2000, seeds=range(3 if not FULL else 10), t0=0)
    assert 0.8 < ratio < 1.25, ratio
    assert flagged == 0


@pytest.mark.slow
def test_cooperative_filter_is_within_a_factor_of_the_causal_crlb():
    """Easy cooperative case (all LOS, sigma_R = 0.5 m, 9 satellites at sigma_sat = 2 m, 1 m
    prior, radius 20 m): RMSE within a factor 2 of the causal CRLB after 10 steps, and no
    divergence flag.

    Why a factor and not equality: each vehicle takes its neighbours' broadcast
    estimates as known positions (the paper's approximation of the coupled
    HMM), so information is reused from step to step and the network's common
    translation is corrected only slowly by the satellites; on this
    configuration the measured ratio is 1.54 (3 seeds). A factor 2 is the
    paper's qualitative claim ("close to the bound" at high SNR) made testable.
    """
    sc = Scenario(n_steps=30, radius=20.0, alpha=1.0, sigma_r=0.5, sigma_sat=2.0,
                  mask_deg=(0.0, 0.0), prior_sigma=1.0)  # fmt: skip
    ratio, flagged = _ratio(sc, 1000, seeds=range(3), t0=10)
    assert 1.0 <= ratio < 2.0, ratio
    assert flagged == 0


def test_readings_that_no_particle_explains_set_the_divergence_flag():
    """Satellite readings 500 m too long: worse than 6 sigma on every link -> flag 2."""
    sim = simulate(Scenario(n_steps=3, vehicles_per_lane=2, radius=0.01,
                            mask_deg=(0.0, 0.0)), rng=5)  # fmt: skip
    bad = dataclasses.replace(sim, link_range=sim.link_range + 500.0)
    res = run_filter(bad, FilterSettings(n_particles=200), rng=6)
    assert np.all(res.divergence & DIVERGED_READINGS)
    good = run_filter(sim, FilterSettings(n_particles=200), rng=6)
    assert not good.diverged.any()


def test_an_estimate_driven_off_the_road_sets_the_divergence_flag():
    """INS readings with a 10 m/step bias across the road and no other information
    (no links, mask 90 deg): the estimate leaves the road -> flag 1 after a few steps."""
    sc = Scenario(n_steps=8, vehicles_per_lane=2, radius=0.01, mask_deg=(90.0, 90.0))
    sim = simulate(sc, rng=7)
    ins = sim.ins.copy()
    ins[1:, :, 1] += 10.0
    res = run_filter(dataclasses.replace(sim, ins=ins), FilterSettings(n_particles=100), rng=8)
    off = (res.divergence & DIVERGED_OFF_ROAD) != 0
    width = sc.n_lanes * sc.lane_width
    expect = res.mean[:, :, 1] > width + FilterSettings().divergence_margin
    np.testing.assert_array_equal(off, expect)
    assert off[-1].all() and not off[0].any()
