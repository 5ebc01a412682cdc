"""Anchor placement and bound maps: against crlb.network_bounds, dense joint Fisher
matrices, brute-force enumeration of sites, and the (1 - 1/e) guarantee of log det."""

import itertools
import math

import networkx as nx
import numpy as np
import pytest

from crlb import (
    ExGaussian,
    Gaussian,
    InvalidParameterError,
    fisher_information,
    geometry_matrix,
    los_nlos,
    network_bounds,
    position_bounds,
)
from crlb.design._placement import (
    _candidate_links,
    _score_candidates,
    bound_at,
    bound_map,
    deployment_graph,
    greedy_placement,
    placement_objective,
)
from crlb.linalg import dense_inverse as _inverse

# The bound map and the greedy's Woodbury scores are exact linear algebra: they differ
# from the dense route only by round-off, ~1e-15 relative per operation on matrices of
# condition number <= 1e4 here, so 1e-10 leaves a wide margin and still catches any
# wrong term (which changes results at the 1e-2 level).
RTOL = 1e-10


def single_agent_graph(p, refs, R, torus=None):
    G = nx.Graph()
    if torus:
        G.graph["torus"] = torus
    G.add_node("u", pos=tuple(p))
    for i, a in enumerate(refs):
        G.add_node(i, pos=tuple(a), anchor=True)
        d = np.asarray(p) - np.asarray(a)
        if torus:
            d -= torus * np.round(d / torus)
        if 0 < np.hypot(*d) <= R:
            G.add_edge("u", i)
    return G


# ---------------------------------------------------------------- bound map


@pytest.mark.parametrize("torus", [None, 50.0])
def test_bound_map_equals_network_bounds(torus):
    rng = np.random.default_rng(4)
    anchors = rng.uniform(0, 50, (7, 2))
    noise = los_nlos(0.4, Gaussian(0.5), ExGaussian(0.5, tau=3.0))
    x = np.linspace(1, 49, 9)
    y = np.linspace(2, 48, 7)
    Z = bound_map(x, y, anchors, radius=22.0, noise=noise, torus=torus)
    assert Z.shape == (7, 9)
    checked = 0
    for i, yy in enumerate(y):
        for j, xx in enumerate(x):
            G = single_agent_graph((xx, yy), anchors, 22.0, torus)
            b = network_bounds(G, noise, allow_singular=True)
            if b.localizable[0]:
                assert Z[i, j] == pytest.approx(b.rmse[0], rel=RTOL)
                checked += 1
            else:
                assert Z[i, j] == np.inf
    assert checked > 20  # the comparison is not vacuous


def test_bound_map_inf_exactly_where_not_localizable():
    anchors = np.array([[0.0, 0.0], [10.0, 0.0]])
    pts = np.array(
        [
            [5.0, 3.0],  # two non-collinear anchors: localizable
            [5.0, 0.0],  # on the segment between them: collinear
            [15.0, 0.0],  # on the line beyond them: collinear
            [-8.0, 3.0],  # only anchor 0 within R = 9: one link
            [40.0, 40.0],  # no link
        ]
    )
    r = bound_at(pts, anchors, radius=9.0, noise=1.0)
    assert np.isfinite(r[0])
    assert np.all(np.isinf(r[1:]))
    # the core agrees: the same points are non-localizable there
    for p, v in zip(pts, r):
        b = network_bounds(single_agent_graph(p, anchors, 9.0), Gaussian(1.0), allow_singular=True)
        assert bool(b.localizable[0]) == bool(np.isfinite(v))


def test_two_anchors_at_right_angles_closed_form():
    # u1 = (1, 0), u2 = (0, 1): F = g I, RMSE = sqrt(2 / g)
    r = bound_at([[0.0, 0.0]], [[-3.0, 0.0], [0.0, -4.0]], radius=5.0, noise=Gaussian(0.2))
    assert r[0] == pytest.approx(math.sqrt(2) * 0.2, rel=1e-14)


def test_known_cooperators_act_as_anchors():
    rng = np.random.default_rng(2)
    anchors = rng.uniform(0, 20, (2, 2))
    coop = rng.uniform(0, 20, (3, 2))
    pts = rng.uniform(0, 20, (30, 2))
    a = bound_at(pts, anchors, radius=12.0, noise=2.0, cooperators=coop)
    b = bound_at(pts, np.vstack([anchors, coop]), radius=12.0, noise=2.0)
    np.testing.assert_allclose(a, b, rtol=1e-14)


def test_uncertain_cooperators_equal_schur_complement_of_joint_fisher():
    """Independent route: the joint hybrid information of (p, c_1..c_C) with a Gaussian
    prior on each cooperator, inverted densely; the agent's block is its bound."""
    rng = np.random.default_rng(8)
    anchors = np.array([[0.0, 0.0], [20.0, 3.0]])
    coop = np.array([[5.0, 15.0], [14.0, 12.0], [18.0, 18.0]])
    cov = np.array([[[1.0, 0.3], [0.3, 0.5]], [[0.2, 0.0], [0.0, 0.2]], [[2.0, -0.5], [-0.5, 1.0]]])
    g = 1 / 0.7**2
    R = 16.0
    pts = rng.uniform(2, 18, (12, 2))
    got = bound_at(pts, anchors, radius=R, noise=g, cooperators=coop, cooperator_std=cov)
    for p, v in zip(pts, got):
        n = 2 + 2 * len(coop)
        J = np.zeros((n, n))
        for a in anchors:
            d = p - a
            if np.hypot(*d) <= R:
                u = d / np.hypot(*d)
                J[:2, :2] += g * np.outer(u, u)
        for c, (q, S) in enumerate(zip(coop, cov)):
            sl = slice(2 + 2 * c, 4 + 2 * c)
            J[sl, sl] += np.linalg.inv(S)  # prior information on the cooperator
            d = p - q
            if np.hypot(*d) <= R:
                u = d / np.hypot(*d)
                uu = g * np.outer(u, u)  # gradient u w.r.t. p, -u w.r.t. c
                J[:2, :2] += uu
                J[sl, sl] += uu
                J[:2, sl] -= uu
                J[sl, :2] -= uu
        want = math.sqrt(np.trace(np.linalg.inv(J)[:2, :2]))
        assert v == pytest.approx(want, rel=1e-10)


def test_isotropic_cooperator_std():
    pts = np.array([[1.0, 2.0], [3.0, 1.0]])
    anchors = np.array([[0.0, 0.0], [5.0, 0.0]])
    coop = np.array([[2.0, 5.0]])
    a = bound_at(pts, anchors, radius=10.0, noise=1.0, cooperators=coop, cooperator_std=0.5)
    b = bound_at(pts, anchors, radius=10.0, noise=1.0, cooperators=coop,
                 cooperator_std=np.array([0.25 * np.eye(2)]))  # fmt: skip
    np.testing.assert_allclose(a, b, rtol=1e-14)
    known = bound_at(pts, anchors, radius=10.0, noise=1.0, cooperators=coop)
    assert np.all(a > known)  # an uncertain cooperator helps less


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"radius": 0.0}, "radius must be a positive"),
        ({"noise": -1.0}, "noise"),
        ({"anchors": [[0.0, np.nan]]}, r"anchors\[0\] is not finite"),
        ({"anchors": [[0.0, 1.0, 2.0]]}, "shape"),
        ({"cooperators": [[1.0, 1.0]], "cooperator_std": [-1.0]}, "cooperator_std"),
        ({"rtol": 2.0}, "rtol"),
    ],
)
def test_bound_map_bad_inputs(kwargs, match):
    base = {"anchors": [[0.0, 0.0], [1.0, 0.0]], "radius": 5.0, "noise": 1.0}
    base.update(kwargs)
    anchors = base.pop("anchors")
    with pytest.raises(InvalidParameterError, match=match):
        bound_at([[0.5, 0.5]], anchors, **base)


# ---------------------------------------------------------------- greedy placement


def tiny_case(seed, n_agents=5, n_sites=8, existing=2):
    rng = np.random.default_rng(seed)
    agents = rng.uniform(0, 10, (n_agents, 2))
    sites = rng.uniform(-1, 11, (n_sites, 2))
    anchors = rng.uniform(0, 10, (existing, 2)) if existing else None
    return agents, sites, anchors


def brute_objective(agents, anchors, chosen_sites, R, objective, g=1.0):
    B = chosen_sites if anchors is None else np.vstack([anchors, chosen_sites])
    F = g * geometry_matrix(deployment_graph(agents, B, R))
    b = position_bounds(F, allow_singular=True)
    return placement_objective(b, objective, F)


@pytest.mark.parametrize("objective", ["trace", "worst", "logdet"])
@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_greedy_k1_equals_exhaustive(objective, seed):
    agents, sites, anchors = tiny_case(seed)
    R = 7.0
    p = greedy_placement(agents, sites, 1, radius=R, objective=objective, anchors=anchors)
    vals = [brute_objective(agents, anchors, sites[[s]], R, objective) for s in range(len(sites))]
    assert np.isfinite(min(vals))  # a nonsingular start: the comparison is exact
    assert vals[p.chosen[0]] == pytest.approx(min(vals), rel=RTOL)
    assert p.objective[0] == pytest.approx(min(vals), rel=RTOL)


@pytest.mark.parametrize("objective", ["trace", "worst", "logdet"])
@pytest.mark.parametrize("seed", [0, 5, 6])
def test_greedy_k2_against_brute_force(objective, seed):
    agents, sites, anchors = tiny_case(seed)
    R = 7.0
    p = greedy_placement(agents, sites, 2, radius=R, objective=objective, anchors=anchors)
    first = p.chosen[0]
    # step 2 is the best completion of step 1
    second = [
        brute_objective(agents, anchors, sites[[first, s]], R, objective) if s != first else np.inf
        for s in range(len(sites))
    ]
    assert p.objective[1] == pytest.approx(min(second), rel=RTOL)
    # and the exhaustive optimum over pairs is no worse than the greedy
    best = min(
        brute_objective(agents, anchors, sites[list(pair)], R, objective)
        for pair in itertools.combinations(range(len(sites)), 2)
    )
    assert best <= p.objective[1] + RTOL * abs(p.objective[1])


def test_woodbury_scores_equal_refactoring_every_candidate():
    agents, sites, anchors = tiny_case(11, n_agents=7, n_sites=10)
    R, g = 6.5, 2.5
    F = g * geometry_matrix(deployment_graph(agents, anchors, R))
    C = _inverse(F, 1e-10)
    assert C is not None  # nonsingular: the exact inverse, never a regularized one
    K, u, mask = _candidate_links(agents, sites, R, None, g)
    dmse, dlogdet = _score_candidates(C, K, np.where(mask[..., None], u, 0.0), chunk=3)
    base = np.diag(C)[:7] + np.diag(C)[7:]
    _, ld0 = np.linalg.slogdet(F)
    for s in range(len(sites)):
        Fs = g * geometry_matrix(deployment_graph(agents, np.vstack([anchors, sites[[s]]]), R))
        inv = np.linalg.inv(Fs)
        np.testing.assert_allclose(base - dmse[s], np.diag(inv)[:7] + np.diag(inv)[7:], rtol=RTOL)
        assert ld0 + dlogdet[s] == pytest.approx(np.linalg.slogdet(Fs)[1], rel=RTOL)


@pytest.mark.parametrize("objective", ["trace", "worst", "logdet"])
def test_objective_monotone_in_k(objective):
    agents, sites, _ = tiny_case(3, n_agents=8, n_sites=15, existing=0)
    p = greedy_placement(agents, sites, 8, radius=6.0, objective=objective)
    fin = p.objective[np.isfinite(p.objective)]
    assert fin.size >= 5  # localizable after a few anchors
    assert np.all(np.diff(fin) <= 1e-12 * np.abs(fin[:-1]))
    assert len(set(p.chosen)) == 8
    np.testing.assert_array_equal(p.sites, sites[list(p.chosen)])


def test_singular_start_first_pick_minimizes_unobservable_directions():
    """No anchors: range-only agents can translate and rotate. The first pick must leave
    the fewest unobservable directions (the nullity of F, by eigenvalues)."""
    for seed in range(4):
        agents, sites, _ = tiny_case(20 + seed, n_agents=6, n_sites=10, existing=0)
        R = 6.0

        def nullity(B, agents=agents, R=R):
            F = geometry_matrix(deployment_graph(agents, B, R))
            w = np.linalg.eigvalsh(F)
            return int(np.sum(w <= 1e-9 * w[-1]))

        null = [nullity(sites[[s]]) for s in range(len(sites))]
        p = greedy_placement(agents, sites, 1, radius=R)
        assert null[p.chosen[0]] == min(null)


def test_logdet_greedy_meets_submodular_guarantee():
    """Nemhauser-Wolsey-Fisher: with a nonsingular start, greedy log det gain >= (1 - 1/e)
    of the best K-subset's gain. Exhaustive over subsets of tiny cases."""
    worst_ratio = 1.0
    for seed in range(6):
        agents, sites, anchors = tiny_case(40 + seed, n_agents=5, n_sites=9, existing=2)
        R = 7.0
        F0 = geometry_matrix(deployment_graph(agents, anchors, R))
        ld0 = np.linalg.slogdet(F0)[1]
        for K in (2, 3):
            p = greedy_placement(agents, sites, K, radius=R, objective="logdet", anchors=anchors)
            greedy_gain = -p.objective[-1] - ld0
            best_gain = max(
                -brute_objective(agents, anchors, sites[list(c)], R, "logdet") - ld0
                for c in itertools.combinations(range(len(sites)), K)
            )
            assert greedy_gain >= (1 - 1 / math.e) * best_gain - 1e-12
            worst_ratio = min(worst_ratio, greedy_gain / best_gain)
    assert worst_ratio <= 1.0


def test_placement_is_independent_of_g_and_reports_bounds():
    agents, sites, anchors = tiny_case(7)
    a = greedy_placement(agents, sites, 3, radius=7.0, anchors=anchors, noise=1.0)
    b = greedy_placement(agents, sites, 3, radius=7.0, anchors=anchors, noise=Gaussian(0.1))
    assert a.chosen == b.chosen
    np.testing.assert_allclose(b.objective, a.objective / fisher_information(Gaussian(0.1)),
                               rtol=RTOL)  # fmt: skip
    G = deployment_graph(agents, np.vstack([anchors, a.sites]), 7.0)
    np.testing.assert_allclose(a.bounds.rmse, network_bounds(G, Gaussian(1.0)).rmse, rtol=RTOL)
    assert "submodular" in greedy_placement(agents, sites, 1, radius=7.0, objective="logdet",
                                            anchors=anchors).guarantee  # fmt: skip


def test_deployment_graph_links_and_given_agent_edges():
    agents = [[0.0, 0.0], [3.0, 0.0], [6.0, 0.0]]
    G = deployment_graph(agents, [[0.0, 2.0]], radius=3.7)
    assert sorted(G.edges) == [(0, 1), (0, 3), (1, 2), (1, 3)]
    H = deployment_graph(agents, [[0.0, 2.0]], radius=3.7, agent_edges=[(0, 2)])
    assert sorted(H.edges) == [(0, 2), (0, 3), (1, 3)]
    T = deployment_graph([[0.5, 0.5], [9.5, 0.5]], None, radius=1.5, torus=10.0)
    assert list(T.edges) == [(0, 1)] and T.graph["torus"] == 10.0
    with pytest.raises(InvalidParameterError, match=r"agent_edges must index agents 0\.\.2"):
        deployment_graph(agents, None, radius=3.5, agent_edges=[(0, 5)])


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"budget": 0}, r"budget must be in 1\.\.4"),
        ({"budget": 5}, r"budget must be in 1\.\.4"),
        ({"budget": 1.5}, "budget must be an integer"),
        ({"objective": "median"}, "objective must be one of"),
        ({"radius": -1.0}, "radius must be a positive"),
    ],
)
def test_greedy_bad_inputs(kwargs, match):
    args = {"budget": 2, "radius": 5.0}
    args.update(kwargs)
    budget = args.pop("budget")
    with pytest.raises(InvalidParameterError, match=match):
        greedy_placement(
            [[0.0, 0.0], [1.0, 1.0]], [[0, 1.0], [1, 2.0], [2, 0.0], [3, 3.0]], budget, **args
        )


def test_placement_compares_hashes_and_stays_read_only():
    agents, sites, anchors = tiny_case(7)
    p = greedy_placement(agents, sites, 2, radius=7.0, anchors=anchors)
    assert p == p and hash(p) == hash(p)
    with pytest.raises(ValueError, match="read-only"):
        p.objective[0] = 0.0
    with pytest.raises(ValueError, match="read-only"):
        p.bounds.rmse[0] = 0.0


def test_singular_start_is_scored_exactly_without_a_ridge():
    """No anchors: the first pick minimizes the nullity left, then the agents left not
    localizable, exactly as refactoring each candidate with position_bounds says."""
    from crlb.linalg import nullity

    agents, sites, _ = tiny_case(21, n_agents=6, n_sites=10, existing=0)
    R = 6.0
    keys = []
    for s in range(len(sites)):
        F = geometry_matrix(deployment_graph(agents, sites[[s]], R))
        b = position_bounds(F, allow_singular=True)
        keys.append(
            (nullity(F), int((~b.localizable).sum()), float((b.rmse[b.localizable] ** 2).sum()))
        )
    p = greedy_placement(agents, sites, 1, radius=R)
    assert keys[p.chosen[0]] == min(keys)
