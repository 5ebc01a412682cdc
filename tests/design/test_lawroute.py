"""The design law's routes: sparse F_G against the dense geometry matrices, selected inversion
against the pencil (today's route), the secant search against bisection, the law's per-agent
statistics and answers the same on either route, and the cost model's refusals."""

import math

import numpy as np
import pytest

from crlb import InvalidParameterError
from crlb.design import (
    DesignProblem,
    EvaluationBudget,
    _lawroute,
    check_law,
    design,
    smallest_meeting,
)
from crlb.design import _design as design_mod
from crlb.design._design import _Law
from crlb.design._lawroute import LawRoute, law_estimate, sparse_geometry
from crlb.design._search import smallest_below
from crlb.design._statistics import deployment_statistic
from crlb.scaling import (
    Field,
    anchor_coverage,
    block_diagonal_increment,
    geometry_matrices,
    jensen_terms,
    law_spectrum,
)
from crlb.sweep import unit_seed

# selected inversion and the pencil are both backward stable: they agree to round-off times
# the condition of F_G + M D (below 1e6 here), far inside the brief's 1e-9
RTOL = 1e-9


def _deployment(N=30, L=200.0, M0=0, seed=0):
    rng = np.random.default_rng(seed)
    return rng.uniform(0, L, (N, 2)), rng.uniform(0, L, (M0, 2))


@pytest.mark.parametrize("torus", [None, 200.0])
@pytest.mark.parametrize("M0", [0, 4])
def test_sparse_geometry_equals_the_dense_geometry_matrices(torus, M0):
    P, Q = _deployment(N=40, M0=M0, seed=1)
    F = sparse_geometry(P, Q, 45.0, torus)
    want = geometry_matrices(P[None], Q[None], 45.0, torus=torus)[0]
    np.testing.assert_allclose(F.toarray(), want, rtol=1e-13, atol=1e-14)


def test_sparse_geometry_links_exactly_within_r_and_refuses_coincident_links():
    P = np.array([[0.0, 0.0], [3.0, 4.0], [3.0, 4.000001]])  # distances 5 and 5.000001
    F = sparse_geometry(P[:2], np.zeros((0, 2)), 5.0).toarray()
    assert F[0, 1] == pytest.approx(-0.36)  # linked at exactly R
    F = sparse_geometry(P[[0, 2]], np.zeros((0, 2)), 5.0).toarray()
    assert F[0, 1] == 0.0
    with pytest.raises(InvalidParameterError, match=r"agents .* same position"):
        sparse_geometry(np.zeros((2, 2)), np.zeros((0, 2)), 1.0)
    with pytest.raises(InvalidParameterError, match=r"agent and anchor .* same position"):
        sparse_geometry(np.zeros((1, 2)), np.zeros((1, 2)), 1.0)


@pytest.mark.parametrize("paper", [False, True])
def test_selected_inversion_equals_the_pencil_for_every_agent(paper):
    P, Q = _deployment(N=30, M0=2, seed=2)
    F = sparse_geometry(P, Q, 50.0)
    D = 0.07 if paper else anchor_coverage(P, 50.0, Field.square(200.0))
    sparse = LawRoute(F, D, pencil=False)
    dense = LawRoute(F, D)
    assert (sparse.route, dense.route) == ("sparse", "pencil")
    Dm = 0.07 * np.eye(60) if paper else block_diagonal_increment(D)
    for m in [1, 3, 17, 250, 10**4, 10**7]:
        got = sparse.mse(m)
        np.testing.assert_allclose(got, dense.mse(m), rtol=RTOL)
        d = np.diag(np.linalg.inv(F.toarray() + m * Dm))  # a third route: the dense inverse
        np.testing.assert_allclose(got, d[:30] + d[30:], rtol=RTOL)
    assert sparse.route == "sparse"  # never built: not allowed


def test_the_route_moves_to_the_pencil_once_the_inversions_would_have_paid_for_it(monkeypatch):
    monkeypatch.setattr(_lawroute, "START_PENCIL_CALLS", 0)
    monkeypatch.setattr(_lawroute, "SPARSE_LOAD_SECONDS", 0.0)
    monkeypatch.setattr(_lawroute, "EIGH_SECONDS", 1e-7)  # a pencil worth about 25 inversions
    P, _ = _deployment(N=30, seed=3)
    route = LawRoute(sparse_geometry(P, np.zeros((0, 2)), 50.0), 0.05)
    assert route.route == "sparse"
    calls = math.floor(route.pencil_cost / route.sparse_cost)  # these cost less than it
    assert calls > 5
    first = [route.mse(m) for m in range(1, calls + 1)]
    assert route.route == "sparse"
    route.mse(calls + 1)
    assert route.route == "pencil"
    np.testing.assert_allclose(route.mse(1), first[0], rtol=RTOL)


def _pencil_law(problem, n_base, seed, m):
    """Today's route, written out: dense F_G, law_spectrum on the full D, times the Jensen term."""
    params = {**design_mod._task_points(problem), "n_anchors": 0}
    field = Field.square(problem.size)
    out = []
    for r in range(n_base):
        rng = np.random.default_rng(unit_seed(params, r, seed=seed, common_random_numbers=True))
        P = design_mod._draw_agents(params, rng)
        Q = design_mod._existing(params)
        F = geometry_matrices(P[None], Q[None], problem.radius)[0]
        D = anchor_coverage(P, problem.radius, field)
        law = law_spectrum(F, block_diagonal_increment(D)).agent_mse([m])[0]
        q, tr_inv = jensen_terms(P, problem.radius, field)
        J, tr_phi, d = q / tr_inv, np.trace(D, axis1=1, axis2=2), np.diag(F)
        w = m * tr_phi / (d[: len(P)] + d[len(P) :] + m * tr_phi)
        out.append(law * (1 + w * w * (J / m + 1.75 * (J / m) ** 2)))
    return np.stack(out)


@pytest.mark.parametrize("force", ["sparse", "pencil"])
def test_the_law_per_agent_statistics_equal_todays_pencil_route(monkeypatch, force):
    if force == "sparse":
        monkeypatch.setattr(_lawroute, "START_PENCIL_CALLS", 0)
        monkeypatch.setattr(_lawroute, "SPARSE_LOAD_SECONDS", 0.0)
        monkeypatch.setattr(_lawroute, "PENCIL_SECONDS", 1e9)  # never switch
    p = DesignProblem(n_agents=25, size=250.0, radius=60.0, target=1.0, statistic="q90",
                      anchors=[[10.0, 10.0]])  # fmt: skip
    law = _Law(p, 3, seed=4)
    assert {r.route for r in law.routes} == {force}
    for m in [1, 12, 150, 4000]:
        want = _pencil_law(p, 3, 4, m)
        np.testing.assert_allclose(law.mse(m), want, rtol=RTOL)
        for stat in ("q90", "mean", "worst"):
            np.testing.assert_allclose(
                deployment_statistic(law.mse(m), stat), deployment_statistic(want, stat), rtol=RTOL
            )


def test_m_zero_is_the_base_networks_exact_bound():
    from crlb import position_bounds

    p = DesignProblem(n_agents=10, size=100.0, radius=50.0, target=1.0,
                      anchors=[[0.0, 0.0], [100.0, 0.0], [50.0, 90.0]])  # fmt: skip
    law = _Law(p, 2, seed=0)
    for b, F in enumerate(law.F):
        cov = position_bounds(F.toarray(), allow_singular=True).covariance
        np.testing.assert_allclose(law.mse(0)[b], np.trace(cov, axis1=1, axis2=2), rtol=RTOL)


def test_design_answers_are_the_same_on_both_routes(monkeypatch):
    p = DesignProblem(n_agents=20, size=200.0, radius=50.0, target=1.0, statistic="q90",
                      alpha=(0.4, 0.8), max_anchors=10**4)  # fmt: skip
    pencil = design(p, method="law", n_base=4)
    monkeypatch.setattr(_lawroute, "START_PENCIL_CALLS", 0)
    monkeypatch.setattr(_lawroute, "SPARSE_LOAD_SECONDS", 0.0)
    monkeypatch.setattr(_lawroute, "PENCIL_SECONDS", 1e9)
    sparse = design(p, method="law", n_base=4)
    assert sparse.law_anchors == pencil.law_anchors
    assert sparse.paper_anchors == pencil.paper_anchors
    common = np.intersect1d(sparse.law.m, pencil.law.m)  # the sparse route's plot grid is thinner
    assert set(sparse.law_anchors) <= set(common)
    for m in common:
        assert sparse.law.at(int(m))["value"] == pytest.approx(pencil.law.at(int(m))["value"],
                                                              rel=RTOL)  # fmt: skip


def test_the_law_answer_is_the_bisection_answer():
    """The secant search answers what the galloping bisection of search_many answers."""
    from crlb.design._curves import _Rows

    p = DesignProblem(n_agents=15, size=150.0, radius=50.0, target=0.7, statistic="q90",
                      alpha=(0.3, 0.6, 0.9), max_anchors=5000)  # fmt: skip
    res = design(p, method="law", n_base=4)
    rows = _Rows(p, _Law(p, 4, seed=0).mse)
    for i, g in enumerate(p.g()):
        tg = p.target * math.sqrt(g)
        want = smallest_meeting(lambda m, tg=tg: rows(m)["value"] <= tg, 1, 5000, 1)
        assert res.law_anchors[i] == want


def test_the_law_statistic_falls_with_m():
    """The premise of the secant search: every agent's corrected law value falls with M."""
    p = DesignProblem(n_agents=30, size=200.0, radius=50.0, target=1.0)
    law = _Law(p, 4, seed=2)
    values = np.stack([law.mse(m) for m in range(1, 400)])
    assert np.all(np.diff(values, axis=0) <= 1e-12 * values[1:])


@pytest.mark.parametrize("seed", range(40))
def test_smallest_below_equals_smallest_meeting(seed):
    rng = np.random.default_rng(seed)
    lo = int(rng.integers(0, 3))
    hi = int(rng.integers(lo, 10 ** int(rng.integers(1, 8))))
    kind = seed % 3
    if kind == 0:  # a power law
        a, q = rng.uniform(0.1, 100), rng.uniform(0.2, 2)

        def f(m):
            return a / m**q if m > 0 else math.inf
    elif kind == 1:  # a staircase
        xs, vals = np.sort(rng.uniform(0, hi + 1, 20)), np.sort(rng.uniform(0, 10, 21))[::-1]

        def f(m):
            return float(vals[np.searchsorted(xs, m)])
    else:  # not localizable below c
        c = rng.uniform(0, hi + 2)

        def f(m):
            return math.inf if m < c else 1.0 / (m + 1)

    target, start = float(rng.uniform(0.01, 5)), int(rng.integers(lo, hi + 1))
    calls = []
    got = smallest_below(lambda m: calls.append(m) or f(m), target, lo, hi, start)
    assert got == smallest_meeting(lambda m: f(m) <= target, lo, hi, start)
    assert len(calls) == len(set(calls))  # never the same M twice
    assert len(calls) <= 12 + 2 * math.log2(hi - lo + 2)


def test_n_1000_fits_the_default_budget_and_the_estimate_names_its_route():
    p = DesignProblem(n_agents=1000, size=1342.0, radius=50.0, target=1.0)
    check_law(p, 16, EvaluationBudget())
    assert law_estimate(1000, p.rho_value()[0], 16, 2.0**30)[2] == "sparse"
    assert law_estimate(50, 0.1, 16, 2.0**30)[2] == "pencil"
    # the pencil only where it fits the memory budget
    assert law_estimate(50, 0.1, 16, 1e4)[2] == "sparse"
    with pytest.raises(InvalidParameterError, match=r"n_agents = 1000: .*selected inversions"):
        check_law(p, 16, EvaluationBudget(seconds=0.1))


# --- the pencil per connected component, F_G + m D on F_G's layout, the plot grid on request ---


def _fragmented(seed=5):
    """30 agents, R = 25 m in 200 m: many components, isolated agents among them; 2 anchors."""
    P, Q = _deployment(N=30, M0=2, seed=seed)
    F = sparse_geometry(P, Q, 25.0)
    return P, F


def test_agent_components_partition_the_agents_as_the_dense_graph():
    from scipy.sparse.csgraph import connected_components

    _, F = _fragmented()
    comps = _lawroute.agent_components(F)
    assert len(comps) > 5 and min(c.size for c in comps) == 1  # fragmented, some isolated
    assert sorted(np.concatenate(comps).tolist()) == list(range(30))
    A = np.abs(F.toarray())
    n, label = connected_components(A[:30, :30] + A[30:, 30:] + A[:30, 30:] + A[30:, :30] > 0)
    assert n == len(comps)
    for c in comps:
        assert np.unique(label[c]).size == 1


@pytest.mark.parametrize("paper", [False, True])
def test_the_component_pencil_equals_the_dense_inverse_and_law_spectrum(paper):
    P, F = _fragmented()
    D = 0.07 if paper else anchor_coverage(P, 25.0, Field.square(200.0))
    route = LawRoute(F, D)
    assert route.route == "pencil" and isinstance(route._pencil, _lawroute._ComponentPencil)
    Dm = 0.07 * np.eye(60) if paper else block_diagonal_increment(D)
    whole = None if paper else law_spectrum(F.toarray(), D)  # the pencil on the whole F_G
    for m in [1, 3, 17, 250, 10**4, 10**7]:
        got = route.mse(m)
        d = np.diag(np.linalg.inv(F.toarray() + m * Dm))
        np.testing.assert_allclose(got, d[:30] + d[30:], rtol=RTOL)
        np.testing.assert_allclose(got, route.sparse_mse(m), rtol=RTOL)
        if whole is not None:
            np.testing.assert_allclose(got, whole.agent_mse([m])[0], rtol=RTOL)


def test_the_pencil_cost_is_the_components_sum_of_cubes():
    _, F = _fragmented()
    route = LawRoute(F, 0.07)
    sizes = np.array([c.size for c in route.components], dtype=float)
    whole, _, _ = _lawroute.law_costs(30, F.nnz, paper=True)
    assert route.pencil_cost == pytest.approx(whole * np.sum(sizes**3) / 30**3, rel=1e-12)


def test_selected_inversion_on_a_layout_without_the_diagonal_blocks():
    # a CSR F_G without explicit zeros on its agents' blocks: F_G + m D on the union layout
    import scipy.sparse as sp

    P, F = _fragmented()
    F0 = sp.csr_array(F.toarray())  # drops the zero (x_k, y_k) entries
    D = anchor_coverage(P, 25.0, Field.square(200.0))
    full = LawRoute(F, D, pencil=False)
    bare = LawRoute(F0, D, pencil=False)
    assert bare._aligned()[0].nnz > F0.nnz  # the union, not F0's own layout
    assert full._aligned()[0].nnz == F.nnz  # sparse_geometry's layout holds D
    for m in [2, 900]:
        np.testing.assert_allclose(bare.mse(m), full.mse(m), rtol=RTOL)


def _force_sparse(monkeypatch):
    monkeypatch.setattr(_lawroute, "START_PENCIL_CALLS", 0)
    monkeypatch.setattr(_lawroute, "SPARSE_LOAD_SECONDS", 0.0)
    monkeypatch.setattr(_lawroute, "PENCIL_SECONDS", 1e9)  # never switch
    monkeypatch.setattr(_lawroute, "EIGH_SECONDS", 1e9)
    monkeypatch.setattr(design_mod, "PLOT_SECONDS", 1e-9)  # every M too dear for the full grid


def test_the_plot_grid_of_selected_inversions_is_on_request(monkeypatch):
    _force_sparse(monkeypatch)
    p = DesignProblem(n_agents=20, size=200.0, radius=60.0, target=1.0, statistic="q90")
    lean = design(p, method="law", n_base=2)
    full = design(p, method="law", n_base=2, plot_grid=True)
    assert (lean.law_anchors, lean.paper_anchors) == (full.law_anchors, full.paper_anchors)
    assert set(lean.law.m) < set(full.law.m) and len(full.law.m) >= len(lean.law.m) + 6
    assert len(lean.law.m) <= 12  # the M the search evaluated (no grid, no M = max_anchors)
    for m in lean.law.m:  # the same values on both
        assert lean.law.at(int(m)) == full.law.at(int(m))


def test_a_feasible_law_only_design_does_not_evaluate_max_anchors():
    p = DesignProblem(n_agents=12, size=150.0, radius=60.0, target=1.0, max_anchors=50_000)
    res = design(p, method="law", n_base=2)
    assert res.feasible and p.max_anchors not in res.law.m
    q = DesignProblem(n_agents=12, size=150.0, radius=60.0, target=1e-4, max_anchors=300)
    bad = design(q, method="law", n_base=2)  # infeasible: the reason quotes the law at 300
    assert not bad.feasible and "even 300 anchors give a law" in bad.reason


def test_theorem_2_reuses_the_field_laws_base_deployments():
    p = DesignProblem(n_agents=20, size=200.0, radius=40.0, target=1.0, statistic="q90")
    law = _Law(p, 3, seed=2)
    alone = _Law(p, 3, seed=2, paper=True)
    shared = _Law(p, 3, seed=2, paper=True, like=law)
    assert all(a is b for a, b in zip(shared.F, law.F))
    for m in [1, 40, 900]:
        np.testing.assert_array_equal(shared.mse(m), alone.mse(m))
