"""Tests of crlb.noise fitting: maximum likelihood of the LOS/NLOS families.

Three routes check the fits: closed forms (the Gaussian MLE and its standard
errors, labelled class means and deviations), an independent optimizer
(scipy's ``exponnorm.fit`` and ``scipy.optimize`` on a likelihood written from
``scipy.stats``), and Monte Carlo coverage of the stated intervals.
"""

from __future__ import annotations

import json
import math
import os
import pickle
from dataclasses import FrozenInstanceError

import numpy as np
import pytest
from scipy import optimize, stats

import crlb
from crlb.errors import InvalidParameterError, NotIdentifiableError
from crlb.information import fisher_information
from crlb.noise import (
    FAMILIES,
    ExGaussian,
    Gaussian,
    NoiseFit,
    fit_los_nlos,
    fit_noise,
    los_nlos,
)
from crlb.noise._families import family

FULL = os.environ.get("CRLB_FULL") == "1"
PAPER = los_nlos(0.6, Gaussian(1.0), ExGaussian(1.0, tau=5.0))
TRUE = {"alpha": 0.6, "loc": 0.0, "sigma": 1.0, "tau": 5.0}


@pytest.fixture(scope="module")
def paper_errors() -> np.ndarray:
    return PAPER.sample(3000, rng=11)


@pytest.fixture(scope="module")
def paper_fit(paper_errors) -> NoiseFit:
    return fit_los_nlos(paper_errors)


# ---------------------------------------------------------------------------
# The families: gradients and EM
# ---------------------------------------------------------------------------

POINT = {"alpha": 0.6, "loc": 0.1, "sigma": 1.1, "nlos_sigma": 1.3, "tau": 4.0, "nlos_loc": 4.0}


@pytest.mark.parametrize("name", list(FAMILIES))
@pytest.mark.parametrize("labelled", [False, True])
def test_analytic_gradient_matches_central_differences(name, labelled, paper_errors):
    fam = family(name)
    if labelled and not fam.mixture:
        pytest.skip("labels apply to mixtures")
    x = paper_errors[:500]
    labels = np.random.default_rng(0).random(500) < 0.6 if labelled else None
    eta = fam.to_eta(fam.vector(POINT))
    grad = fam.gradient(eta, x, labels)
    h = 1e-5
    fd = np.array(
        [
            (fam.loglik(eta + h * e, x, labels) - fam.loglik(eta - h * e, x, labels)) / (2 * h)
            for e in np.eye(len(eta))
        ]
    )
    # central differences of a log-likelihood of ~2000: truncation h^2 * l''' ~ 1e-7,
    # rounding 1e-16 * 2000 / 1e-5 ~ 2e-8
    np.testing.assert_allclose(grad, fd, rtol=1e-6, atol=1e-5)


@pytest.mark.parametrize("name", ["exgaussian", "los_nlos", "los_nlos_2sigma", "gaussian_mixture"])
def test_em_steps_never_lower_the_likelihood(name, paper_errors):
    fam = family(name)
    p = fam.starts(paper_errors)[1 if fam.mixture else 0]
    lls = []
    for _ in range(30):
        p, ll = fam.em_step(paper_errors, p, None)
        lls.append(ll)
    assert np.all(np.diff(lls) >= -1e-9 * abs(lls[0]))


def test_the_coordinates_round_trip():
    fam = family("gaussian_mixture")
    theta = fam.vector(POINT)
    np.testing.assert_allclose(fam.from_eta(fam.to_eta(theta)), theta, rtol=1e-14)


# ---------------------------------------------------------------------------
# Closed forms
# ---------------------------------------------------------------------------


def test_gaussian_fit_is_the_sample_mean_and_deviation_with_closed_form_errors():
    x = np.random.default_rng(5).normal(3.0, 0.7, 800)
    fit = fit_noise(x, "gaussian")
    mu, sd, n = x.mean(), x.std(), x.size
    np.testing.assert_allclose(fit.estimate, [mu, sd], rtol=1e-13)
    # observed information of N(mu, sigma^2) at the MLE: diag(n / s^2, 2 n / s^2); the
    # Hessian by central differences of the analytic gradient is good to ~1e-9
    np.testing.assert_allclose(fit.stderr, [sd / math.sqrt(n), sd / math.sqrt(2 * n)], rtol=1e-7)
    assert fit.loglik == pytest.approx(-0.5 * n * (math.log(2 * math.pi * sd**2) + 1), rel=1e-13)
    assert fit.g == pytest.approx(1 / sd**2, rel=1e-13)
    # log g = -2 log sigma, se(log sigma) = 1 / sqrt(2n)
    assert fit.g_stderr == pytest.approx(fit.g * math.sqrt(2 / n), rel=1e-6)
    assert fit.aic == pytest.approx(4 - 2 * fit.loglik) and fit.k == 2
    assert fit.bic == pytest.approx(2 * math.log(n) - 2 * fit.loglik)
    assert fit.alpha == 1.0 and fit.los is fit.model and fit.nlos is fit.model


def test_gaussian_with_fixed_loc_is_the_root_mean_square():
    x = np.random.default_rng(6).normal(0.2, 1.5, 300)
    fit = fit_noise(x, "gaussian", loc=0.0)
    assert fit.names == ("sigma",) and fit.params["loc"] == 0.0
    assert fit.estimate[0] == pytest.approx(math.sqrt(np.mean(x**2)), rel=1e-13)


def test_labelled_gaussian_mixture_is_class_means_and_deviations():
    gen = np.random.default_rng(7)
    labels = gen.random(1000) < 0.7
    x = np.where(labels, gen.normal(0.1, 0.5, 1000), gen.normal(4.0, 2.0, 1000))
    fit = fit_los_nlos(x, labels, nlos="gaussian")
    los, nlos = x[labels], x[~labels]
    expect = [labels.mean(), los.mean(), los.std(), nlos.mean(), nlos.std()]
    assert fit.names == ("alpha", "loc", "sigma", "nlos_loc", "nlos_sigma")
    np.testing.assert_allclose(fit.estimate, expect, rtol=1e-10)
    assert fit.labelled
    # alpha's standard error from the labelled likelihood: sqrt(a (1 - a) / n)
    a = labels.mean()
    assert fit.stderr[0] == pytest.approx(math.sqrt(a * (1 - a) / x.size), rel=1e-6)


def test_labelled_exgaussian_part_matches_scipy_exponnorm_fit():
    # loc fixed at 0 and separate sigmas: the classes separate; the LOS sigma is the
    # root mean square, the NLOS part scipy's ex-Gaussian MLE with floc=0
    gen = np.random.default_rng(8)
    labels = gen.random(2000) < 0.5
    x = np.where(
        labels, Gaussian(0.8).sample(2000, rng=gen), ExGaussian(1.2, tau=3.0).sample(2000, rng=gen)
    )
    fit = fit_los_nlos(x, labels, shared_sigma=False, loc=0.0)
    assert fit.names == ("alpha", "sigma", "nlos_sigma", "tau")
    p = fit.params
    assert p["sigma"] == pytest.approx(math.sqrt(np.mean(x[labels] ** 2)), rel=1e-10)
    K, loc, scale = stats.exponnorm.fit(x[~labels], floc=0.0)
    ours = ExGaussian(p["nlos_sigma"], tau=p["tau"]).logpdf(x[~labels]).sum()
    theirs = stats.exponnorm(K, loc, scale).logpdf(x[~labels]).sum()
    assert ours >= theirs - 1e-9 * abs(theirs)  # ours is the maximum
    # scipy's optimizer stops at about 1e-4 relative
    assert p["nlos_sigma"] == pytest.approx(scale, rel=2e-3)
    assert p["tau"] == pytest.approx(K * scale, rel=2e-3)


def test_unlabelled_fit_is_the_maximum_of_a_likelihood_written_from_scipy(paper_errors):
    fit = fit_los_nlos(paper_errors)

    def nll(v):
        a, loc, sigma, tau = v
        if not (0 < a < 1 and sigma > 0 and tau > 0):
            return np.inf
        lp = np.logaddexp(
            np.log(a) + stats.norm(loc, sigma).logpdf(paper_errors),
            np.log1p(-a) + stats.exponnorm(tau / sigma, loc, sigma).logpdf(paper_errors),
        )
        return -lp.sum()

    res = optimize.minimize(
        nll,
        fit.estimate * 1.05,
        method="Nelder-Mead",
        options={"xatol": 1e-9, "fatol": 1e-9, "maxiter": 4000},
    )
    assert -res.fun <= fit.loglik + 1e-7 * abs(fit.loglik)
    np.testing.assert_allclose(res.x, fit.estimate, rtol=1e-4, atol=1e-5)
    assert fit.loglik == pytest.approx(-nll(fit.estimate), rel=1e-12)


def test_labelled_alpha_is_the_los_fraction(paper_errors):
    labels = np.random.default_rng(9).random(paper_errors.size) < 0.4
    fit = fit_los_nlos(paper_errors, labels)
    assert fit.alpha == pytest.approx(labels.mean(), rel=1e-12)


# ---------------------------------------------------------------------------
# The result
# ---------------------------------------------------------------------------


def test_result_is_frozen_with_read_only_arrays(paper_fit):
    with pytest.raises(FrozenInstanceError):
        paper_fit.g = 1.0
    with pytest.raises(ValueError, match="read-only"):
        paper_fit.estimate[0] = 0.0
    with pytest.raises(TypeError):
        paper_fit.fixed["loc"] = 0.0
    assert paper_fit == paper_fit and paper_fit != fit_los_nlos(PAPER.sample(500, rng=1))
    hash(paper_fit)


def test_fitted_model_is_the_model_of_the_estimates(paper_fit):
    p = paper_fit.params
    expect = los_nlos(
        p["alpha"],
        Gaussian(p["sigma"], loc=p["loc"]),
        ExGaussian(p["sigma"], tau=p["tau"], loc=p["loc"]),
    )
    assert paper_fit.model == expect
    assert paper_fit.g == pytest.approx(fisher_information(expect), rel=1e-14)
    assert (paper_fit.alpha, paper_fit.los, paper_fit.nlos) == (
        p["alpha"],
        expect.components[0],
        expect.components[1],
    )
    lo, hi = paper_fit.interval_of("tau")
    assert lo < p["tau"] < hi
    with pytest.raises(InvalidParameterError, match="no parameter 'nlos_loc'"):
        paper_fit.interval_of("nlos_loc")


def test_report_and_json(paper_fit):
    d = json.loads(json.dumps(paper_fit.to_dict()))
    assert d["family"] == "los_nlos" and set(d["params"]) == {"alpha", "loc", "sigma", "tau"}
    assert d["bic"] == pytest.approx(paper_fit.bic)
    text = paper_fit.summary()
    assert "tau" in text and "AIC" in text and "g = " in text


def test_fitted_noise_goes_into_bounds_and_design(paper_fit):
    G = crlb.random_network(12, 4, radius=0.6, size=1.0, rng=3)
    b = crlb.network_bounds(G, paper_fit.model)
    ref = crlb.network_bounds(G, crlb.Gaussian(1.0 / math.sqrt(paper_fit.g)))
    np.testing.assert_allclose(b.rmse, ref.rmse, rtol=1e-9)  # F = g F_G
    from crlb.design import DesignProblem

    prob = DesignProblem(
        n_agents=8,
        size=50.0,
        radius=30.0,
        target=1.0,
        alpha=paper_fit.alpha,
        los=paper_fit.los,
        nlos=paper_fit.nlos,
    )
    assert prob.g()[0] == pytest.approx(paper_fit.g, rel=1e-10)


# ---------------------------------------------------------------------------
# Intervals: coverage over repeated fits
# ---------------------------------------------------------------------------


def _binomial_band(m: int, level: float = 0.95) -> tuple[float, float]:
    """Coverage band: the nominal level +- 2 binomial standard errors for m fits."""
    half = 2.0 * math.sqrt(level * (1 - level) / m)
    return level - half, level + half


@pytest.mark.slow
def test_observed_information_intervals_cover_the_truth_at_their_level():
    # 200 fits of 2000 errors (CRLB_FULL=1): band 95% +- 3.1%; by default 60 fits: +- 5.6%
    m, n = (200, 2000) if FULL else (60, 2000)
    g_true = fisher_information(PAPER)
    hits = {name: 0 for name in (*TRUE, "g")}
    for child in np.random.default_rng(2026).spawn(m):
        fit = fit_los_nlos(PAPER.sample(n, rng=child))
        for name, value in TRUE.items():
            lo, hi = fit.interval_of(name)
            hits[name] += lo <= value <= hi
        hits["g"] += fit.g_interval[0] <= g_true <= fit.g_interval[1]
    low, high = _binomial_band(m)
    coverage = {name: h / m for name, h in hits.items()}
    assert all(low <= c <= high for c in coverage.values()), (coverage, (low, high))


@pytest.mark.slow
@pytest.mark.skipif(not FULL, reason="20000 refits: CRLB_FULL=1 only")
def test_bootstrap_intervals_cover_the_truth_at_their_level():
    # 100 fits of 2000 errors with 200 resamples each: band 95% +- 4.4%. Percentile
    # intervals from B resamples reach their level only for large B (from B = 40 the
    # 2.5% and 97.5% points are the 2nd and 39th of 40 draws, a 90% interval), so
    # there is no small version of this test; the CI checks the bootstrap spread
    # against the observed information instead (below).
    m, n, B = 100, 2000, 200
    g_true = fisher_information(PAPER)
    hits = {name: 0 for name in (*TRUE, "g")}
    for child in np.random.default_rng(7).spawn(m):
        data, boot = child.spawn(2)
        fit = fit_los_nlos(
            PAPER.sample(n, rng=data), intervals="bootstrap", n_bootstrap=B, rng=boot
        )
        for name, value in TRUE.items():
            lo, hi = fit.interval_of(name)
            hits[name] += lo <= value <= hi
        hits["g"] += fit.g_interval[0] <= g_true <= fit.g_interval[1]
    low, high = _binomial_band(m)
    coverage = {name: h / m for name, h in hits.items()}
    assert all(low <= c <= high for c in coverage.values()), (coverage, (low, high))


def test_bootstrap_spread_agrees_with_the_observed_information(paper_errors):
    fit = fit_los_nlos(paper_errors, intervals="bootstrap", n_bootstrap=100, rng=4)
    assert fit.interval_method == "bootstrap" and fit.bootstrap.shape == (100, 5)
    assert fit.bootstrap_failures == 0
    # the bootstrap s.d. estimates the s.e. with relative error ~ 1/sqrt(2 B) = 7%;
    # 4 of those (28%) for a deterministic seed without flakiness
    sd = fit.bootstrap.std(axis=0, ddof=1)
    np.testing.assert_allclose(sd[:-1], fit.stderr, rtol=0.28)
    assert sd[-1] == pytest.approx(fit.g_stderr, rel=0.28)


def test_bootstrap_is_seeded(paper_errors):
    x = paper_errors[:1000]
    runs = [fit_los_nlos(x, intervals="bootstrap", n_bootstrap=20, rng=4) for _ in range(2)]
    np.testing.assert_array_equal(runs[0].bootstrap, runs[1].bootstrap)
    other = fit_los_nlos(x, intervals="bootstrap", n_bootstrap=20, rng=5)
    assert not np.array_equal(other.bootstrap, runs[0].bootstrap)


# ---------------------------------------------------------------------------
# Identifiability and bad input
# ---------------------------------------------------------------------------


def test_too_few_errors_names_the_minimum():
    with pytest.raises(NotIdentifiableError, match="at least 40 are needed") as exc:
        fit_los_nlos(PAPER.sample(39, rng=1))
    assert exc.value.reason == "too_few_samples" and exc.value.family == "los_nlos"
    with pytest.raises(NotIdentifiableError, match="at least 30 are needed"):
        fit_los_nlos(PAPER.sample(29, rng=1), loc=0.0)  # 3 free parameters
    fit_noise(PAPER.sample(20, rng=1), "gaussian")  # 10 per parameter suffices


def test_repeated_values_are_not_enough():
    with pytest.raises(NotIdentifiableError, match="fewer than 3 distinct values"):
        fit_noise([1.0, 2.0] * 50, "gaussian")


def test_symmetric_errors_have_no_nlos_tail_and_the_gaussian_is_suggested():
    x = stats.norm.ppf((np.arange(2000) + 0.5) / 2000)  # Gaussian, no skew at all
    with pytest.raises(NotIdentifiableError, match=r"no NLOS tail|flat") as exc:
        fit_los_nlos(x)
    assert exc.value.suggestion == "gaussian"
    assert "fit 'gaussian' instead" in str(exc.value)
    assert exc.value.reason in ("tau_collapse", "no_nlos", "flat_likelihood")


def test_all_nlos_errors_have_no_los_core():
    # quantiles of the ex-Gaussian (no LOS core at all), by interpolating its cdf
    # (scipy's exponnorm.ppf inverts numerically, point by point: seconds)
    grid = np.linspace(-10.0, 80.0, 400_001)
    x = np.interp((np.arange(1500) + 0.5) / 1500, stats.exponnorm(4.0).cdf(grid), grid)
    with pytest.raises(NotIdentifiableError) as exc:
        fit_los_nlos(x)
    assert exc.value.suggestion == "exgaussian"
    fit = fit_noise(x, "exgaussian")
    lo, hi = fit.interval[:, 0], fit.interval[:, 1]
    assert np.all((lo <= [0.0, 1.0, 4.0]) & ([0.0, 1.0, 4.0] <= hi)), fit.summary()


def test_labels_of_one_class_only():
    x = PAPER.sample(200, rng=2)
    with pytest.raises(NotIdentifiableError, match="0 errors are labelled NLOS") as exc:
        fit_los_nlos(x, np.ones(200, dtype=bool))
    assert (exc.value.reason, exc.value.suggestion) == ("no_nlos", "gaussian")
    labels = np.ones(200, dtype=bool)
    labels[:5] = False
    with pytest.raises(NotIdentifiableError, match="5 errors are labelled NLOS"):
        fit_los_nlos(x, labels)


def test_bad_errors_and_labels_are_named():
    x = PAPER.sample(100, rng=3)
    bad = x.copy()
    bad[17] = np.nan
    with pytest.raises(InvalidParameterError, match=r"errors\[17\] is nan") as exc:
        fit_los_nlos(bad)
    assert exc.value.param == "errors"
    with pytest.raises(InvalidParameterError, match="labels has 99 entries but there are 100"):
        fit_los_nlos(x, np.ones(99, dtype=bool))
    with pytest.raises(InvalidParameterError, match=r"labels\[2\] is 'maybe'"):
        fit_los_nlos(x, ["los", "nlos", "maybe"] + ["los"] * 97)
    with pytest.raises(InvalidParameterError, match=r"1-D"):
        fit_los_nlos(x.reshape(10, 10))
    with pytest.raises(InvalidParameterError, match="labels apply to the LOS/NLOS mixtures"):
        fit_noise(x, "gaussian", labels=np.ones(100, dtype=bool))
    with pytest.raises(InvalidParameterError, match="model must be one of"):
        fit_noise(x, "weibull")
    with pytest.raises(InvalidParameterError, match="nlos must be"):
        fit_los_nlos(x, nlos="cauchy")
    with pytest.raises(InvalidParameterError, match="shared_sigma=True"):
        fit_los_nlos(x, nlos="gaussian", shared_sigma=True)
    with pytest.raises(InvalidParameterError, match="intervals must be"):
        fit_los_nlos(x, intervals="profile")
    with pytest.raises(InvalidParameterError, match="confidence"):
        fit_los_nlos(x, confidence=1.0)


def test_label_words_and_numbers():
    x = PAPER.sample(300, rng=4)
    lab = np.random.default_rng(1).random(300) < 0.5
    words = np.where(lab, "LOS", "nlos").tolist()
    a = fit_los_nlos(x, lab)
    b = fit_los_nlos(x, words)
    c = fit_los_nlos(x, lab.astype(int))
    np.testing.assert_array_equal(a.estimate, b.estimate)
    np.testing.assert_array_equal(a.estimate, c.estimate)


def test_not_identifiable_error_survives_pickling():
    exc = NotIdentifiableError("x", family="los_nlos", reason="no_nlos", suggestion="gaussian")
    back = pickle.loads(pickle.dumps(exc))
    assert (back.family, back.reason, back.suggestion, back.param) == (
        "los_nlos",
        "no_nlos",
        "gaussian",
        "errors",
    )
    assert isinstance(back, crlb.CrlbError) and isinstance(back, ValueError)


# ---------------------------------------------------------------------------
# Units: the fit is exactly equivariant under powers of two
# ---------------------------------------------------------------------------


@pytest.mark.parametrize("j", [-400, -30, 7, 300])
def test_errors_in_any_unit_fit_alike_bit_for_bit(j, paper_errors):
    # the fit runs on the errors divided by a power of two near their spread, so scaling
    # the errors by 2**j scales every length by 2**j and g by 4**-j exactly
    x = paper_errors[:600]
    ref = fit_los_nlos(x)
    fit = fit_los_nlos(np.ldexp(x, j))
    lengths = np.array([n != "alpha" for n in ref.names])
    np.testing.assert_array_equal(
        fit.estimate, np.where(lengths, np.ldexp(ref.estimate, j), ref.estimate)
    )
    np.testing.assert_array_equal(
        fit.stderr, np.where(lengths, np.ldexp(ref.stderr, j), ref.stderr)
    )
    assert fit.g == math.ldexp(ref.g, -2 * j)
    np.testing.assert_array_equal(fit.g_interval, np.ldexp(ref.g_interval, -2 * j))
    assert fit.loglik == pytest.approx(ref.loglik - x.size * j * math.log(2.0), rel=1e-14)


def test_errors_beyond_the_float_range_of_g_are_refused_with_the_reason(paper_errors):
    x = paper_errors[:600]
    with pytest.raises(InvalidParameterError, match="above the largest float"):
        fit_los_nlos(np.ldexp(x, -600))  # sigma ~ 2.4e-181 m: g ~ 1e361 1/m^2
    with pytest.raises(InvalidParameterError, match="below the smallest"):
        fit_noise(np.ldexp(x, 600), "gaussian")  # sigma ~ 4e180 m


def test_an_error_far_beyond_the_others_is_refused_by_index():
    x = PAPER.sample(200, rng=5)
    x[42] = 1e120
    with pytest.raises(
        InvalidParameterError, match=r"errors\[42\] = 1e\+120 m is more than"
    ) as exc:
        fit_los_nlos(x)
    assert exc.value.param == "errors"
    with pytest.raises(InvalidParameterError, match=r"loc = 1e\+200 m is more than"):
        fit_noise(PAPER.sample(200, rng=5), "gaussian", loc=1e200)
