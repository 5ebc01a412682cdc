"""The design question: law answers against brute force over M and Theorem 2's
eigenvalue trace, exact answers against direct enumeration of M, reproducibility,
interval coverage, the separation principle across alpha, infeasible answers,
bad inputs and the JSON/text reports (the figures: tests/plotting, tests/paper)."""

import json
import math
import os
from dataclasses import replace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from crlb import (
    ExGaussian,
    Gaussian,
    InvalidParameterError,
    IrregularDensityError,
    Uniform,
    fisher_information,
    geometry_matrix,
    los_nlos,
    los_nlos_information,
    network_bounds,
)
from crlb.design import (
    DesignProblem,
    deployment_graph,
    design,
    design_task,
    exact_curve,
    law_curve,
    min_replicates,
    parse_statistic,
    search_many,
    smallest_meeting,
    summarize_bounds,
    wilson_interval,
)
from crlb.design._design import LAW_RELIABLE_CORRECTION, _Law, _task_points
from crlb.design._statistics import _quantile_interval
from crlb.scaling import anchor_law, rho_square, rho_torus
from crlb.sweep import unit_seed

FULL = os.environ.get("CRLB_FULL") == "1"
STATS = ["mean", "worst", "q80"]
TARGET = {"mean": 0.8, "worst": 1.4, "q80": 0.9}  # [m] answers inside the budgets below


def small(**kw):
    base = dict(
        n_agents=6, size=100.0, radius=60.0, target=0.8, alpha=0.5, max_anchors=40, reliability=0.8
    )
    base.update(kw)
    return DesignProblem(**base)


def agents_of_replicate(problem, r, seed):
    """The agents of Monte Carlo replicate r, drawn as design_task draws them."""
    rng = np.random.default_rng(unit_seed({}, r, seed=seed, common_random_numbers=True))
    return rng, rng.uniform(0.0, problem.size, (problem.n_agents, 2))


def statistic_direct(mse, statistic, reliability=0.9):
    """The design statistic written out plainly: per deployment, then the quantile."""
    r = np.sqrt(mse)
    if statistic == "mean":
        s = np.sqrt(mse.mean(axis=1))
    elif statistic == "worst":
        s = r.max(axis=1)
    else:
        s = np.quantile(r, parse_statistic(statistic)[1], axis=1, method="inverted_cdf")
    return float(np.quantile(s, reliability, method="inverted_cdf"))


# ---------------------------------------------------------------- the law


@pytest.mark.parametrize("statistic", STATS)
def test_law_answer_equals_brute_force_over_m(statistic):
    """Independent route: dense inverses of F_G + rho M/2 I for every M, statistic by numpy."""
    p = small(statistic=statistic, target=TARGET[statistic], alpha=(0.2, 0.7), max_anchors=120)
    n_base, seed = 5, 2
    res = design(p, method="law", n_base=n_base, seed=seed)
    rho = rho_square(p.radius, p.size)
    N = p.n_agents
    bases = []
    for r in range(n_base):
        _, A = agents_of_replicate(p, r, seed)
        bases.append(geometry_matrix(deployment_graph(A, None, p.radius)))
    for i, g in enumerate(los_nlos_information(p.alphas, p.los, p.nlos)):
        want = None
        for M in range(1, p.max_anchors + 1):
            mse = []
            for F in bases:
                inv = np.linalg.inv(F + 0.5 * rho * M * np.eye(2 * N))
                mse.append((np.diag(inv)[:N] + np.diag(inv)[N:]) / g)
            if statistic_direct(np.array(mse), statistic, p.reliability) <= p.target:
                want = M
                break
        assert want is not None and want > 1  # an interior answer: the test is not vacuous
        assert res.paper_anchors[i] == want  # Theorem 2's answer, reported beside the law's
    assert res.exact is None and res.n_anchors == res.law_anchors[0]


@pytest.mark.parametrize("statistic", STATS)
def test_bounded_law_answer_equals_brute_force_over_m(statistic):
    """Independent route: dense inverses of F_G + M blockdiag(Phi_k) for every M, each agent's
    MSE times (1 + its Jensen term), statistic by numpy."""
    from crlb.scaling import Field, anchor_coverage, jensen_terms

    p = small(statistic=statistic, target=TARGET[statistic], alpha=(0.2, 0.7), max_anchors=300)
    n_base, seed = 5, 2
    res = design(p, method="law", n_base=n_base, seed=seed)
    N = p.n_agents
    f = Field.square(p.size)
    bases = []
    for r in range(n_base):
        _, A = agents_of_replicate(p, r, seed)
        F = geometry_matrix(deployment_graph(A, None, p.radius))
        Phi = anchor_coverage(A, p.radius, f)
        D = np.zeros((2 * N, 2 * N))
        for k in range(N):
            D[np.ix_([k, N + k], [k, N + k])] = Phi[k]
        q, tr_inv = jensen_terms(A, p.radius, f)
        tr_phi = np.trace(Phi, axis1=1, axis2=2)
        tr_f = np.diag(F)[:N] + np.diag(F)[N:]
        bases.append((F, D, q / tr_inv, tr_phi, tr_f))
    for i, g in enumerate(los_nlos_information(p.alphas, p.los, p.nlos)):
        want = None
        for M in range(1, p.max_anchors + 1):
            mse = []
            for F, D, J, tr_phi, tr_f in bases:
                inv = np.linalg.inv(F + M * D)
                w = M * tr_phi / (tr_f + M * tr_phi)
                a = J / M
                corr = 1 + w * w * (a + 1.75 * a * a)
                mse.append((np.diag(inv)[:N] + np.diag(inv)[N:]) * corr / g)
            if statistic_direct(np.array(mse), statistic, p.reliability) <= p.target:
                want = M
                break
        assert want is not None and want > 1
        assert res.law_anchors[i] == want
        assert want >= res.paper_anchors[i]  # boundary agents: the field's law needs more


def test_law_trace_equals_theorem_2_eigenvalue_sum():
    """With existing anchors F_G is full rank and crlb.scaling.anchor_law applies."""
    p = small(n_agents=8, anchors=[[10.0, 10.0], [90.0, 20.0], [50.0, 90.0]])
    law = _Law(p, n_base=3, seed=1, paper=True)
    ms = np.array([1, 5, 40, 300])
    rho = rho_square(p.radius, p.size)
    for b, F in enumerate(F.toarray() for F in law.F):  # F_G is kept sparse
        want = anchor_law(F, ms, rho)
        np.testing.assert_allclose(law.trace(ms)[b], want, rtol=1e-12)
        # the per-agent extension sums to the trace
        per_agent = np.array([law.mse(int(m))[b].sum() for m in ms])
        np.testing.assert_allclose(per_agent, want, rtol=1e-10)
        # and its blocks are those of the dense inverse
        inv = np.linalg.inv(F + 0.5 * rho * 5 * np.eye(16))
        np.testing.assert_allclose(law.mse(5)[b], np.diag(inv)[:8] + np.diag(inv)[8:], rtol=1e-10)


def test_law_singular_base_each_null_direction_contributes_2_over_rho_m():
    """Agents alone: F_G has the null space of translations and rotation; the law's
    trace still has the form sum 1/(lambda + rho M/2), the zero eigenvalues giving 2/(rho M)."""
    p = small(n_agents=7)
    law = _Law(p, n_base=1, seed=0, paper=True)
    lam = np.linalg.eigvalsh(law.F[0].toarray())  # F_G is kept sparse
    assert np.sum(lam < 1e-9 * lam[-1]) >= 3
    M = 17
    c = 0.5 * law.rho * M
    want = np.sum(1.0 / (np.where(lam < 1e-9 * lam[-1], 0.0, lam) + c))
    assert law.mse(M)[0].sum() == pytest.approx(want, rel=1e-9)


def test_rho_is_exact_square_or_torus():
    assert small().rho_value()[0] == rho_square(60.0, 100.0)
    assert small(torus=True, radius=40.0).rho_value()[0] == rho_torus(40.0, 100.0)
    assert small(rho=0.3).rho_value() == (0.3, "given")


# ---------------------------------------------------------------- exact Monte Carlo


def test_design_task_equals_network_bounds_of_the_same_deployment():
    p = small(n_agents=9, anchors=[[0.0, 0.0]], torus=True)
    params = {**_task_points(p), "n_anchors": 6}
    out = design_task(params, np.random.default_rng(5))
    rng = np.random.default_rng(5)
    A = rng.uniform(0, 100, (9, 2))
    B = np.vstack([[[0.0, 0.0]], rng.uniform(0, 100, (6, 2))])
    G = deployment_graph(A, B, 60.0, torus=100.0)
    b = network_bounds(G, Gaussian(1.0), allow_singular=True)
    np.testing.assert_allclose(out["mse"], b.rmse**2, rtol=1e-10)


def test_common_random_numbers_nest_anchor_sets_so_bounds_fall_with_m():
    p = small(n_agents=10, radius=40.0)
    prev = None
    for M in (0, 1, 2, 5, 9, 20):
        rng = np.random.default_rng(unit_seed({}, 3, seed=4, common_random_numbers=True))
        mse = design_task({**_task_points(p), "n_anchors": M}, rng)["mse"]
        if prev is not None:  # adding an anchor never raises a bound (Loewner order)
            fin = np.isfinite(prev)
            assert np.all(mse[fin] <= prev[fin] * (1 + 1e-9))
            assert np.all(np.isfinite(mse[fin]))
        prev = mse


@pytest.mark.parametrize("statistic", STATS)
def test_exact_answer_equals_direct_enumeration_of_m(statistic):
    """Every M from 1 to the budget, each deployment computed by calling the task with
    its unit seed (no sweep, no search): the smallest M meeting each criterion."""
    p = small(statistic=statistic, target=TARGET[statistic], max_anchors=60)
    reps, seed = 40, 3
    res = design(p, replicates=reps, seed=seed, workers=1)
    g = float(los_nlos_information(0.5, p.los, p.nlos))
    tg = p.target * math.sqrt(g)
    meets = {"upper": [], "value": [], "lower": []}
    for M in range(1, p.max_anchors + 1):
        params = {**_task_points(p), "n_anchors": M}
        seeds = [unit_seed(params, r, seed=seed, common_random_numbers=True) for r in range(reps)]
        mse = np.stack([design_task(params, np.random.default_rng(s))["mse"] for s in seeds])
        s = summarize_bounds(mse, statistic, p.reliability, p.confidence)
        for level in meets:
            meets[level].append(s[level] <= tg)
        if M in res.exact.m:  # the sweep gave the very same numbers
            assert res.exact.at(M) == pytest.approx(s, rel=0, abs=0)
    for level, ok in meets.items():  # nested deployments: each criterion is monotone in M
        first = ok.index(True)
        assert all(ok[first:]), level
    first = {level: 1 + ok.index(True) for level, ok in meets.items()}
    assert 1 < first["lower"] <= first["value"] <= first["upper"] < p.max_anchors
    assert res.exact_anchors[0] == first["upper"]
    assert res.exact_point_anchors[0] == first["value"]
    assert res.exact_lower_anchors[0] == first["lower"]
    # the reported gap is exact minus law
    d = res.to_dict()["per_alpha"][0]
    assert d["exact"]["gap_anchors"] == res.exact_anchors[0] - res.law_anchors[0]


def test_exact_answer_reproducible_across_workers():
    p = small(alpha=(0.3, 0.8), statistic="q80")
    a = design(p, replicates=16, seed=11, workers=1)
    b = design(p, replicates=16, seed=11, workers=2)
    assert a.to_dict() == b.to_dict()
    c = design(p, replicates=16, seed=12, workers=1)
    assert not np.array_equal(
        c.exact.value[: len(a.exact.value)], a.exact.value[: len(c.exact.value)]
    )


def test_store_resumes_and_serves_other_targets(tmp_path):
    p = small()
    a = design(p, replicates=16, seed=1, workers=1, store=tmp_path / "s")
    # another target and alpha reuse the stored geometry (same task, seed and Ms)
    b = design(small(target=1.2, alpha=0.9), replicates=16, seed=1, workers=1, store=tmp_path / "s")
    c = design(small(target=1.2, alpha=0.9), replicates=16, seed=1, workers=1)
    assert b.to_dict() == c.to_dict()
    assert a.exact_anchors[0] >= b.exact_anchors[0]


@pytest.mark.slow
@pytest.mark.parametrize("reliability", [0.5, 0.8])
def test_confidence_intervals_cover(reliability):
    """Coverage sanity: 95% intervals from batches of 40 deployments cover the quantile
    of a large independent run. With true coverage 0.95 over B batches, fewer than
    0.82 B covering has probability < 1e-3 (binomial); the reference's own error
    (a 40/R share of a batch's variance) barely lowers the rate."""
    B = 120 if FULL else 40
    p = small(n_agents=8, radius=50.0, reliability=reliability)
    M = 12
    ref_reps = 12000 if FULL else 4000
    ref = exact_curve(p, [M], replicates=ref_reps, seed=100, workers=1).value[0]
    batches = exact_curve(p, [M], replicates=40 * B, seed=7, workers=1).samples[0]
    assert np.isfinite(ref)
    covered = widths = 0
    for k in range(B):
        s = batches[40 * k : 40 * (k + 1)]
        _, lo, hi = _quantile_interval(s, reliability, 0.95)
        covered += lo <= ref <= hi
        widths += hi - lo
    assert covered >= 0.82 * B
    assert 0 < widths < np.inf


# ---------------------------------------------------------------- separation principle


def test_exact_statistic_scales_as_sqrt_g_across_alpha():
    """Same deployments, noise at alpha_1 and alpha_2 through network_bounds: every
    per-agent bound differs by exactly sqrt(g2 / g1), so every statistic does."""
    los, nlos = Gaussian(0.7), ExGaussian(0.7, tau=4.0)
    a1, a2 = 0.15, 0.85
    g1 = fisher_information(los_nlos(a1, los, nlos))
    g2 = fisher_information(los_nlos(a2, los, nlos))
    rng = np.random.default_rng(3)
    mse1, mse2 = [], []
    for _ in range(8):
        A, B = rng.uniform(0, 100, (9, 2)), rng.uniform(0, 100, (12, 2))
        G = deployment_graph(A, B, 55.0)
        b1 = network_bounds(G, los_nlos(a1, los, nlos))
        b2 = network_bounds(G, los_nlos(a2, los, nlos))
        # round-off only: the two Fisher matrices are exact multiples of one another
        np.testing.assert_allclose(b1.rmse / b2.rmse, math.sqrt(g2 / g1), rtol=1e-12)
        mse1.append(b1.rmse**2)
        mse2.append(b2.rmse**2)
    for statistic in STATS:
        s1 = summarize_bounds(np.array(mse1), statistic, reliability=0.5)
        s2 = summarize_bounds(np.array(mse2), statistic, reliability=0.5)
        for key in ("value", "lower", "upper"):
            assert s1[key] / s2[key] == pytest.approx(math.sqrt(g2 / g1), rel=1e-12)


def test_design_result_alphas_share_one_monte_carlo():
    p = small(alpha=(0.5, 0.9))
    res = design(p, replicates=16, seed=0, workers=1)
    g = np.asarray(res.g)
    M = int(res.exact.m[0])
    s0, s1 = res.statistic("exact", 0, M), res.statistic("exact", 1, M)
    assert s0["value"] / s1["value"] == pytest.approx(math.sqrt(g[1] / g[0]), rel=1e-13)
    assert res.exact_anchors[0] >= res.exact_anchors[1]  # more LOS, fewer anchors


# ---------------------------------------------------------------- statistics


def test_summarize_bounds_values():
    x = np.array([[1.0, 4.0], [9.0, 16.0], [4.0, 4.0]])
    s = summarize_bounds(x, "mean", reliability=0.5)
    assert s["value"] == pytest.approx(math.sqrt(4.0), rel=1e-15)  # median of 2.5, 12.5, 4
    assert summarize_bounds(x, "worst", reliability=0.9)["value"] == 4.0
    assert summarize_bounds(x, "q50", reliability=0.5)["value"] == 2.0  # per row 1, 3, 2
    inf = np.array([[1.0, np.inf], [1.0, 1.0]])
    s = summarize_bounds(inf, "mean", reliability=0.5)
    assert s["value"] == 1.0 and s["localizable"] == 0.5 and s["finite"] == 0.5
    assert summarize_bounds(inf, "mean", reliability=0.9)["value"] == np.inf
    assert summarize_bounds(inf, "q50", reliability=0.9)["value"] == 1.0  # 1 of 2 agents
    with pytest.raises(InvalidParameterError, match="deployments, agents"):
        summarize_bounds([1.0, 2.0], "mean")


def test_wilson_interval_and_min_replicates():
    lo, hi = wilson_interval(9, 10)  # the textbook value (Wilson 1927; Newcombe 1998)
    assert (round(float(lo), 3), round(float(hi), 3)) == (0.596, 0.982)
    lo, hi = wilson_interval(np.array([0, 10]), 10)
    assert lo[0] == 0.0 and hi[1] == 1.0
    for r in (0.5, 0.8, 0.9, 0.95, 0.99):
        n = min_replicates(r)
        assert wilson_interval(n, n)[0] >= r > wilson_interval(n - 1, n - 1)[0]


@settings(max_examples=80, deadline=None)
@given(st.integers(1, 60), st.floats(0.05, 0.95), st.integers(0, 2**31), st.floats(0, 5))
def test_quantile_interval_is_the_wilson_test_inverted(D, r, seed, v):
    rng = np.random.default_rng(seed)
    s = rng.lognormal(0, 1, D)
    s[rng.random(D) < 0.1] = np.inf
    value, lo, hi = _quantile_interval(s, r, 0.95)
    assert value == np.quantile(s, r, method="inverted_cdf")
    assert lo <= value <= hi
    k = int(np.sum(s <= v))
    w_lo, w_hi = wilson_interval(k, D)
    assert (hi <= v) == (w_lo >= r)  # "upper limit meets v" = "Wilson lower limit >= r"
    assert (lo <= v) == (w_hi >= r)


@settings(max_examples=80, deadline=None)
@given(st.integers(0, 60), st.integers(0, 60), st.integers(0, 60))
def test_smallest_meeting_equals_linear_scan(threshold, start, hi):
    calls = []

    def pred(m):
        calls.append(m)
        return m >= threshold

    got = smallest_meeting(pred, 0, hi, start)
    want = next((m for m in range(0, hi + 1) if m >= threshold), None)
    assert got == want
    assert len(calls) <= 4 * math.log2(hi + 2) + 4


# ---------------------------------------------------------------- infeasible answers


def test_budget_too_small_is_an_answer():
    res = design(small(max_anchors=5, target=0.3, radius=90.0), replicates=16, seed=0, workers=1)
    assert res.feasible is False and res.exact_anchors == (None,) and res.n_anchors is None
    assert "even 5 anchors give an exact network RMSE bound" in res.reason
    assert res.alpha_min is None or res.alpha_min > 0.5
    json.dumps(res.to_dict(), allow_nan=False)
    assert "infeasible" in res.to_text()


def test_low_alpha_infeasible_and_alpha_min_reported():
    p = small(alpha=(0.0, 1.0), target=0.7, max_anchors=30)
    res = design(p, replicates=16, seed=1, workers=1)
    assert res.per_alpha_feasible == (False, True) and not res.feasible
    assert res.reason.startswith("alpha = 0:")
    assert 0 < res.alpha_min < 1
    # at alpha_min the budget's upper confidence limit is exactly the target
    up = res.exact.at(30)["upper"] / math.sqrt(
        float(los_nlos_information(res.alpha_min, p.los, p.nlos))
    )
    assert up == pytest.approx(p.target, rel=1e-8)
    assert f"alpha >= {res.alpha_min:.3g}" in res.reason


def test_radius_too_small_says_agents_do_not_link():
    res = design(small(radius=2.0, max_anchors=20), replicates=16, seed=0, workers=1)
    assert not res.feasible
    assert "localizable" in res.reason and "radius is too small" in res.reason
    q = design(small(radius=2.0, max_anchors=20, statistic="q90"), replicates=16, seed=0,
               workers=1)  # fmt: skip
    assert not q.feasible and "radius is too small" in q.reason


def test_law_only_infeasible():
    res = design(small(max_anchors=3, target=0.1), method="law")
    assert not res.feasible and "even 3 anchors give a law network RMSE bound" in res.reason
    assert res.alpha_min is None  # even alpha = 1 needs more than 3 anchors by the law
    assert "No alpha in [0, 1]" in res.reason


# ---------------------------------------------------------------- inputs


@pytest.mark.parametrize(
    ("kw", "match"),
    [
        ({"target": 0.0}, r"target \[m\] must be a positive"),
        ({"target": -1.0}, r"target \[m\] must be a positive"),
        ({"n_agents": 0}, "n_agents must be an integer >= 1"),
        ({"radius": 0.0}, r"radius \[m\] must be a positive"),
        ({"size": math.inf}, r"size \[m\] must be a positive"),
        ({"alpha": 1.5}, r"alpha must be in \[0, 1\], got 1.5"),
        ({"alpha": (0.2, -0.1)}, r"alpha must be in \[0, 1\], got -0.1"),
        ({"alpha": "high"}, "alpha must be a number"),
        ({"statistic": "q0"}, r"quantile must be in \(0, 100\)"),
        ({"statistic": "q100"}, r"quantile must be in \(0, 100\)"),
        ({"statistic": "median"}, "statistic must be 'mean', 'worst' or a quantile"),
        ({"max_anchors": 0}, "max_anchors must be an integer >= 1"),
        ({"confidence": 1.0}, r"confidence must be in \(0, 1\)"),
        ({"reliability": 1.0}, r"reliability must be in \(0, 1\)"),
        ({"rho": 1.5}, r"rho must be in \(0, 1\]"),
        ({"agent_positions": [[1.0, 2.0]]}, "agent_positions has 1 positions but n_agents = 6"),
        ({"anchors": [[1.0, np.nan]]}, r"anchors\[0\] is not finite"),
        ({"los": 1.0}, "los must be a crlb.noise model"),
    ],
)
def test_bad_inputs_raise(kw, match):
    with pytest.raises(InvalidParameterError, match=match):
        small(**kw)


def test_irregular_noise_is_refused():
    with pytest.raises(IrregularDensityError):
        small(nlos=Uniform(0.0, high=3.0))


def test_bad_design_arguments():
    with pytest.raises(InvalidParameterError, match="method must be"):
        design(small(), method="fast")
    with pytest.raises(InvalidParameterError, match="replicates must be an integer >= 2"):
        design(small(), replicates=1)
    with pytest.raises(InvalidParameterError, match="use replicates >= 35"):
        design(small(reliability=0.9), replicates=34)
    with pytest.raises(InvalidParameterError, match="use replicates >= 16"):
        exact_curve(small(), [3], replicates=15)
    with pytest.raises(InvalidParameterError, match="seed must be an integer >= 0"):
        design(small(), seed=-1)


def test_from_density():
    p = DesignProblem.from_density(50, 0.005, radius=30.0, target=1.0)
    assert p.size == pytest.approx(100.0)


# ---------------------------------------------------------------- given deployments


def test_existing_anchors_allow_zero_new_anchors():
    anchors = [[0.0, 0.0], [100.0, 0.0], [0.0, 100.0], [100.0, 100.0], [50.0, 50.0]]
    p = small(anchors=anchors, target=50.0, radius=90.0)
    res = design(p, replicates=16, seed=0, workers=1)
    assert res.law_anchors[0] == 0 and res.exact_anchors[0] == 0  # already met


def test_given_agents_fix_the_deployment():
    rng = np.random.default_rng(0)
    A = rng.uniform(0, 100, (6, 2))
    p = small(agent_positions=A, anchors=[[0.0, 0.0], [100.0, 100.0], [0.0, 100.0]], radius=150.0)
    c = exact_curve(p, [0], replicates=16, seed=0, workers=1)
    assert c.lower[0] == c.value[0] == c.upper[0]  # no randomness at M = 0
    law = law_curve(p, [0, 4])
    assert law.n_deployments == 1
    G = deployment_graph(A, [[0.0, 0.0], [100.0, 100.0], [0.0, 100.0]], p.radius)
    b = network_bounds(G, Gaussian(1.0))
    assert law.value[0] == pytest.approx(math.sqrt(np.mean(b.rmse**2)), rel=1e-10)


# ---------------------------------------------------------------- reports and plots


def test_text_and_dict_reports():
    res = design(small(alpha=(0.4, 0.9), max_anchors=200), replicates=16, seed=0, workers=1)
    text = res.to_text()
    m = res.exact_anchors[0]
    s = res.statistic("exact", 0, m)
    assert text.splitlines()[0] == (
        f"Answer (alpha = 0.4): M = {m} anchors: in 80% of deployments the network RMSE bound "
        f"sqrt(tr F^-1 / N) is at most {s['value']:.3g} m [{s['lower']:.3g}, {s['upper']:.3g}] "
        f"(95% CI, 16 deployments); {100 * s['p_meet']:.1f}% [{100 * s['p_meet_lower']:.1f}, "
        f"{100 * s['p_meet_upper']:.1f}] of deployments meet 0.8 m."
    )
    assert s["p_meet_lower"] >= 0.8  # the conservative answer: Wilson lower limit >= reliability
    assert "rho = " in text and "Assumptions:" in text
    d = json.loads(json.dumps(res.to_dict(), allow_nan=False))
    assert d["answer"] == m and d["per_alpha"][1]["exact"]["n_anchors"] == res.exact_anchors[1]
    assert s["upper"] <= res.problem.target
    law_text = design(small(), method="law").to_text()
    assert law_text.startswith("Answer by the scaling law (alpha = 0.5): M = ")


def test_law_says_where_its_expansion_fails():
    """Few anchors per agent (alpha = 1, M ~ 14 in a 150 m field): the law's answer carries a
    note naming the agent that sets the statistic and its Jensen term; many (alpha = 0.2) none."""
    p = DesignProblem(n_agents=20, size=150.0, radius=50.0, target=1.0, alpha=(0.2, 1.0),
                      statistic="mean", max_anchors=2000)  # fmt: skip
    res = design(p, method="law", n_base=4)
    assert res.law_notes[0] is None
    note = res.law_notes[1]
    head = f"the law may be more than 10% off at M = {res.law_anchors[1]}: the worst agent"
    assert note.startswith(head + " (it sets the mean statistic) expects only about")
    share = float(note.split("Jensen term is ")[1].split("%")[0])
    assert share > 100 * LAW_RELIABLE_CORRECTION
    text = res.to_text()
    assert f"Law at alpha = 1: {note}." in text
    rows = [line for line in text.splitlines() if line.lstrip().startswith(("0.2 ", "1 "))]
    assert f"{res.law_anchors[1]}*" in rows[1] and "*" not in rows[0]
    d = json.loads(json.dumps(res.to_dict(), allow_nan=False))
    assert [a["law"]["note"] for a in d["per_alpha"]] == [None, note]
    assert [a["paper_law"]["n_anchors"] for a in d["per_alpha"]] == list(res.paper_anchors)
    q90 = design(replace(p, statistic="q90"), method="law", n_base=4)
    assert all(n is None or "agent at the 90th percentile" in n for n in q90.law_notes)


@settings(max_examples=60, deadline=None)
@given(st.lists(st.integers(0, 80), min_size=1, max_size=6), st.integers(0, 80), st.integers(1, 80))
def test_search_many_equals_separate_searches(thresholds, start, hi):
    preds = [lambda m, t=t: m >= t for t in thresholds]
    rounds = []
    got = search_many(preds, [start] * len(preds), 0, hi, prefetch=rounds.append)
    assert got == [smallest_meeting(p, 0, hi, start) for p in preds]
    assert len(rounds) <= 2 * math.log2(hi + 2) + 3  # lockstep: rounds, not evaluations


def test_results_compare_by_identity_hash_and_have_read_only_arrays():
    from crlb.design import greedy_placement

    res = design(small(), replicates=35, seed=0, workers=1)
    agents = [[2.0, 2.0], [8.0, 3.0], [5.0, 8.0]]
    sites = [[0.0, 0.0], [10.0, 0.0], [0.0, 10.0], [10.0, 10.0]]
    placement = greedy_placement(agents, sites, 2, radius=9.0)
    for obj, field in ((res, None), (res.law, "value"), (res.exact, "samples"),
                       (placement, "objective")):  # fmt: skip
        assert obj == obj and obj != type(obj).__new__(type(obj))  # identity, never raises
        assert hash(obj) == hash(obj)
        if field is not None:
            with pytest.raises(ValueError, match="read-only"):
                getattr(obj, field)[0] = 99.0
    with pytest.raises(ValueError, match="read-only"):
        placement.sites[0, 0] = 1.0
    assert design(small(), method="law") != design(small(), method="law")  # no field-wise ==
