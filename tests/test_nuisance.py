"""Clock biases, uncertain anchors and priors (issue 12): the joint F, the EFIM and the bounds.

Independent routes: the GNSS dilution of precision (crlb.gnss.dop), a dense
Schur complement, finite differences of a measurement function written here
from the edges, TDOA built as explicit differences with their correlated
noise, and a Monte Carlo of the score from finite differences of the
log-likelihood.
"""

import os

import networkx as nx
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from crlb import ExGaussian, Gaussian, NotLocalizableError, network_bounds, random_network
from crlb.errors import InvalidNetworkError
from crlb.fisher import fisher_matrix
from crlb.gnss import dop
from crlb.nuisance import efim, joint_fisher_matrix

PROPS = settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
FULL = os.environ.get("CRLB_FULL") == "1"


def _receiver(az, el, *, origin=(0.0, 0.0, 0.0), R=2.0e7) -> nx.Graph:
    """One receiver and satellites at (az, el) [rad] (east, north, up), all pseudoranges."""
    G = nx.Graph()
    G.add_node("rx", pos=tuple(origin))
    for i, (a, e) in enumerate(zip(az, el)):
        u = np.array([np.cos(e) * np.sin(a), np.cos(e) * np.cos(a), np.sin(e)])
        G.add_node(f"sat{i}", pos=tuple(np.asarray(origin) + R * u), anchor=True)
        G.add_edge("rx", f"sat{i}", modality="pseudorange")
    return G


def _mixed_network(rng, n_agents=12, n_anchors=8, *, matrix_prior=True) -> nx.Graph:
    """Agents with ranges, some with pseudoranges to anchors, two uncertain anchors, a prior."""
    G = random_network(n_agents, n_anchors, radius=0.6, size=1.0, rng=rng)
    gen = np.random.default_rng(rng)
    anchors = [n for n, a in G.nodes(data="anchor") if a]
    G.nodes[anchors[0]]["pos_sigma"] = 0.05
    if matrix_prior:
        G.nodes[anchors[1]]["pos_sigma"] = [[0.01, 0.004], [0.004, 0.02]]
        G.nodes[0]["prior_sigma"] = [[0.3, -0.1], [-0.1, 0.2]]
    G.nodes[1]["prior_sigma"] = 0.5
    for k in range(0, n_agents, 2):  # every second agent gets pseudoranges to 4 anchors
        for a in gen.choice(anchors, 4, replace=False):
            G.remove_edges_from([(k, a)])
            G.add_edge(k, int(a), modality="pseudorange")
    return G


# ------------------------------------------------------------------ GNSS: the DOP identity


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("sparse", [False, True])
def test_single_receiver_bounds_are_sigma_times_dop(seed, sparse):
    rng = np.random.default_rng(seed)
    K = int(rng.integers(4, 10))
    az = rng.uniform(0, 2 * np.pi, K)
    el = rng.uniform(np.radians(10), np.radians(85), K)
    sigma = float(rng.uniform(0.5, 5.0))
    G = _receiver(az, el, origin=rng.uniform(-1e3, 1e3, 3))
    b = network_bounds(G, Gaussian(sigma), sparse=sparse)
    D = dop(az, el)
    # both are exact formulas of the same 4 x 4 matrix, through two factorizations
    assert b.rmse[0] == pytest.approx(sigma * D.pdop, rel=1e-10)
    assert b.clock_rmse[0] == pytest.approx(sigma * D.tdop, rel=1e-10)
    assert b.covariance[0, 2, 2] == pytest.approx((sigma * D.vdop) ** 2, rel=1e-10)


def test_receiver_without_clock_is_pdop_without_clock():
    az, el = np.radians([0.0, 90.0, 200.0, 300.0]), np.radians([80.0, 30.0, 40.0, 20.0])
    G = _receiver(az, el)
    for e in G.edges:
        G.edges[e]["modality"] = "range"
    b = network_bounds(G, Gaussian(2.0))
    assert b.rmse[0] == pytest.approx(2.0 * dop(az, el, clock=False).pdop, rel=1e-10)
    assert np.isnan(b.clock_rmse[0])


def test_three_satellites_do_not_localize_a_receiver_with_a_clock():
    G = _receiver(np.radians([0.0, 120.0, 240.0]), np.radians([40.0, 40.0, 40.0]))
    with pytest.raises(NotLocalizableError, match="clock bias is not identifiable"):
        network_bounds(G, Gaussian(1.0))
    b = network_bounds(G, Gaussian(1.0), allow_singular=True)
    assert not b.localizable[0] and b.rmse[0] == np.inf and b.clock_rmse[0] == np.inf


# ------------------------------------------------------------------ the joint F and the EFIM


def test_no_nuisance_gives_the_paper_F_bit_for_bit():
    G = random_network(30, 6, radius=0.4, size=1.0, rng=3)
    for n in [30, 31]:
        G.nodes[n]["pos_sigma"] = 0.0  # exact anchors, written out
    G.nodes[32]["pos_sigma"] = [[0.0, 0.0], [0.0, 0.0]]
    for sparse in (False, True):
        F, layout = joint_fisher_matrix(G, Gaussian(0.1), sparse=sparse)
        F0 = fisher_matrix(G, Gaussian(0.1), sparse=sparse)
        if sparse:
            F, F0 = F.toarray(), F0.toarray()
        assert np.array_equal(F, F0) and layout.n_clocks == 0 and layout.n_uncertain == 0
    b0 = network_bounds(random_network(30, 6, radius=0.4, size=1.0, rng=3), Gaussian(0.1))
    b = network_bounds(G, Gaussian(0.1))
    assert np.array_equal(b.covariance, b0.covariance)


@pytest.mark.parametrize("sparse", [False, True])
def test_pos_sigma_to_zero_gives_the_exact_anchor_bound(sparse):
    G = random_network(40, 8, radius=0.35, size=1.0, rng=7)
    b0 = network_bounds(G, Gaussian(0.05), sparse=sparse)
    for a in range(40, 48):
        G.nodes[a]["pos_sigma"] = 1e-7  # 1e-7 m against 5 cm ranging: a change of ~1e-12
    b = network_bounds(G, Gaussian(0.05), sparse=sparse)
    np.testing.assert_allclose(b.covariance, b0.covariance, rtol=1e-9, atol=0)
    assert b.uncertain_anchors == tuple(range(40, 48))
    assert np.all(b.anchor_rmse <= np.sqrt(2) * 1e-7 * (1 + 1e-12))


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_bounds_equal_the_dense_schur_complement(seed):
    G = _mixed_network(seed)
    J = efim(G, Gaussian(0.02))
    inv = np.linalg.inv(J)
    N = 12
    ref = np.array([inv[np.ix_([k, N + k], [k, N + k])] for k in range(N)])
    F, layout = joint_fisher_matrix(G, Gaussian(0.02))
    Finv = np.linalg.inv(F)
    for sparse in (False, True):
        b = network_bounds(G, Gaussian(0.02), sparse=sparse)
        assert b.localizable.all()
        # the two routes differ by round-off of condition numbers ~1e4
        np.testing.assert_allclose(b.covariance, ref, rtol=1e-9, atol=1e-15)
        clock = layout.clock_index
        has = clock >= 0
        np.testing.assert_allclose(b.clock_rmse[has], np.sqrt(Finv[clock[has], clock[has]]))
        assert np.all(np.isnan(b.clock_rmse[~has]))
        P = layout.n_positions
        for a in range(layout.n_uncertain):
            i = [N + a, P + N + a]
            np.testing.assert_allclose(b.anchor_covariance[a], Finv[np.ix_(i, i)], rtol=1e-9)


def _measurement_function(G: nx.Graph):
    """h(theta) of every edge, written from the edges: ||x_u - x_v|| (+ b_agent)."""
    agents = [n for n, a in G.nodes(data="anchor") if not a]
    unc = [n for n, d in G.nodes(data=True) if d.get("anchor") and _uncertain(d)]
    params = agents + unc
    P = len(params)
    clocks = sorted(
        {u if u in agents else v for u, v, m in G.edges(data="modality") if m == "pseudorange"},
        key=agents.index,
    )
    where = {n: i for i, n in enumerate(params)}
    edges = list(G.edges(data="modality"))

    def pos(theta, n):
        if n in where:
            return np.array([theta[where[n]], theta[P + where[n]]])
        return np.asarray(G.nodes[n]["pos"], dtype=float)

    def h(theta):
        out = []
        for u, v, m in edges:
            r = np.linalg.norm(pos(theta, u) - pos(theta, v))
            if m == "pseudorange":
                r += theta[2 * P + clocks.index(u if u in agents else v)]
            out.append(r)
        return np.array(out)

    theta0 = np.concatenate(
        [
            [G.nodes[n]["pos"][0] for n in params],
            [G.nodes[n]["pos"][1] for n in params],
            np.full(len(clocks), 3.0),
        ]
    )
    return h, theta0, params, len(agents)


def _uncertain(d) -> bool:
    s = d.get("pos_sigma", 0.0)
    return bool(np.any(np.asarray(s) != 0))


def _prior_information(G, params):
    P = len(params)
    info = np.zeros((2 * P, 2 * P))
    for i, n in enumerate(params):
        d = G.nodes[n]
        s = d.get("pos_sigma", d.get("prior_sigma"))
        if s is None:
            continue
        C = np.eye(2) * s * s if np.isscalar(s) else np.array(s)
        idx = [i, P + i]
        info[np.ix_(idx, idx)] += np.linalg.inv(C)
    return info


def test_joint_F_matches_finite_differences_of_the_measurements():
    G = _mixed_network(4)
    h, theta0, params, _ = _measurement_function(G)
    n = theta0.size
    step = 1e-6  # central differences: truncation ~1e-12, round-off ~1e-10 [m/m]
    J = np.empty((len(h(theta0)), n))
    for j in range(n):
        e = np.zeros(n)
        e[j] = step
        J[:, j] = (h(theta0 + e) - h(theta0 - e)) / (2 * step)
    g = 1 / 0.02**2
    ref = g * J.T @ J
    ref[: 2 * len(params), : 2 * len(params)] += _prior_information(G, params)
    F, _ = joint_fisher_matrix(G, Gaussian(0.02))
    assert F.shape == ref.shape
    np.testing.assert_allclose(F, ref, rtol=1e-6, atol=1e-6 * np.abs(ref).max())


def test_score_of_the_clock_column_monte_carlo():
    """E[s s^T] = F for the score s from finite differences of the log-likelihood.

    Non-Gaussian noise (ex-Gaussian, NLOS-like): the clock column is ``g`` times
    the gradient 1, as Theorem 1 says. Each entry within 4 standard errors.
    """
    G = _mixed_network(5, n_agents=6, n_anchors=6, matrix_prior=False)
    G.nodes[1].pop("prior_sigma")  # the likelihood alone (no prior term in the score)
    for a in [n for n, a in G.nodes(data="anchor") if a]:
        G.nodes[a].pop("pos_sigma", None)
    noise = ExGaussian(0.5, tau=1.0, loc=0.0)
    h, theta0, params, _ = _measurement_function(G)
    M = 40000 if FULL else 4000
    rng = np.random.default_rng(11)
    noise_draws = noise.sample((M, len(h(theta0))), rng=rng)
    rho = h(theta0)[None, :] + noise_draws
    step = 1e-5
    n = theta0.size
    S = np.empty((M, n))
    for j in range(n):
        e = np.zeros(n)
        e[j] = step
        lp = noise.logpdf(rho - h(theta0 + e)[None, :]).sum(axis=1)
        lm = noise.logpdf(rho - h(theta0 - e)[None, :]).sum(axis=1)
        S[:, j] = (lp - lm) / (2 * step)
    F, layout = joint_fisher_matrix(G, noise)
    clocks = np.flatnonzero(np.arange(n) >= 2 * len(params))
    assert clocks.size == layout.n_clocks > 0
    prod = S[:, :, None] * S[:, None, clocks]
    est = prod.mean(axis=0)
    se = prod.std(axis=0) / np.sqrt(M)
    assert np.all(np.abs(est - F[:, clocks]) <= 4 * se + 1e-6)


# ------------------------------------------------------------------ TDOA


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_tdoa_as_explicit_differences_gives_the_efim(seed):
    rng = np.random.default_rng(seed)
    K, sigma = int(rng.integers(4, 8)), float(rng.uniform(0.1, 3.0))
    x = rng.uniform(-10, 10, 2)
    anchors = rng.uniform(-100, 100, (K, 2))
    G = nx.Graph()
    G.add_node("u", pos=tuple(x))
    for i, a in enumerate(anchors):
        G.add_node(i, pos=tuple(a), anchor=True)
        G.add_edge("u", i, modality="pseudorange")
    u = (x - anchors) / np.linalg.norm(x - anchors, axis=1)[:, None]
    D = u[1:] - u[0]  # gradient of rho_i - rho_0, i = 1..K-1
    C = sigma**2 * (np.eye(K - 1) + np.ones((K - 1, K - 1)))  # the differences' noise
    ref = D.T @ np.linalg.solve(C, D)
    # two dense solves of well-conditioned 2 x 2 and (K-1) x (K-1) systems
    np.testing.assert_allclose(efim(G, Gaussian(sigma)), ref, rtol=1e-10, atol=1e-14)
    b = network_bounds(G, Gaussian(sigma))
    np.testing.assert_allclose(b.covariance[0], np.linalg.inv(ref), rtol=1e-10)


# ------------------------------------------------------------------ identifiability


def test_one_pseudorange_with_ranges_fixing_the_position_is_localizable():
    G = nx.Graph()
    G.add_node("u", pos=(0.0, 0.0))
    for i, p in enumerate([(1.0, 0.0), (0.0, 1.0), (-1.0, 0.0)]):
        G.add_node(i, pos=p, anchor=True)
        G.add_edge("u", i, modality="pseudorange" if i == 0 else "range")
    b = network_bounds(G, Gaussian(1.0))
    # y: 1 link (var 1); x: range from -x, pseudorange from +x goes into the clock
    np.testing.assert_allclose(b.covariance[0], np.diag([1.0, 1.0]), atol=1e-12)
    assert b.clock_rmse[0] == pytest.approx(np.sqrt(2.0), rel=1e-12)


def test_all_pseudoranges_to_one_anchor_are_not_localizable():
    G = nx.MultiGraph()
    G.add_node("u", pos=(0.0, 0.0))
    G.add_node("a", pos=(5.0, 0.0), anchor=True)
    G.add_node("b", pos=(0.0, 5.0), anchor=True)
    G.add_edge("u", "a", modality="pseudorange")
    G.add_edge("u", "a", modality="pseudorange")
    G.add_edge("u", "b")
    for sparse in (False, True):
        with pytest.raises(NotLocalizableError, match="'u'"):
            network_bounds(G, Gaussian(1.0), sparse=sparse)


def test_prior_alone_localizes_an_isolated_agent():
    G = nx.Graph()
    G.add_node("u", pos=(0.0, 0.0), prior_sigma=[[4.0, 1.0], [1.0, 2.0]])
    G.add_node("v", pos=(1.0, 0.0), prior_sigma=3.0)
    b = network_bounds(G, Gaussian(1.0))
    np.testing.assert_allclose(b.covariance[0], [[4.0, 1.0], [1.0, 2.0]], rtol=1e-12)
    np.testing.assert_allclose(b.covariance[1], 9.0 * np.eye(2), rtol=1e-12)


def test_huge_pos_sigma_tends_to_an_agent():
    G = random_network(15, 5, radius=0.5, size=1.0, rng=9)
    G.nodes[15]["pos_sigma"] = 1e6
    H = G.copy()
    H.nodes[15]["anchor"] = False
    H.nodes[15].pop("pos_sigma")
    H.nodes[15]["prior_sigma"] = 1e6
    b, c = network_bounds(G, Gaussian(0.1)), network_bounds(H, Gaussian(0.1))
    np.testing.assert_allclose(b.covariance, c.covariance[[i for i in range(16) if i != 15]])


# ------------------------------------------------------------------ properties


def _spd(draw, scale):
    a, b, c = (draw(st.floats(-1, 1)) for _ in range(3))
    L = np.array([[1 + abs(a), 0.0], [b, 1 + abs(c)]])
    return (scale * L @ L.T).tolist()


@PROPS
@given(seed=st.integers(0, 10**6), data=st.data())
def test_a_prior_or_a_smaller_anchor_sigma_never_increases_a_bound(seed, data):
    G = _mixed_network(seed % 1000, n_agents=8, n_anchors=6)
    b0 = network_bounds(G, Gaussian(0.05), allow_singular=True)
    H = G.copy()
    k = data.draw(st.integers(2, 7))
    H.nodes[k]["prior_sigma"] = _spd(data.draw, data.draw(st.floats(1e-3, 1.0)))
    anchors = [n for n, a in G.nodes(data="anchor") if a]
    H.nodes[anchors[0]]["pos_sigma"] = data.draw(st.floats(1e-4, 0.05))  # was 0.05
    b1 = network_bounds(H, Gaussian(0.05), allow_singular=True)
    assert np.all(b1.localizable >= b0.localizable)
    for i in np.flatnonzero(b0.localizable):
        diff = b0.covariance[i] - b1.covariance[i]
        assert np.linalg.eigvalsh(diff).min() >= -1e-9 * np.abs(b0.covariance[i]).max()


@PROPS
@given(seed=st.integers(0, 10**6), angle=st.floats(0, 2 * np.pi), shift=st.floats(-50, 50))
def test_invariant_under_rigid_motions(seed, angle, shift):
    G = _mixed_network(seed % 1000, n_agents=8, n_anchors=6)
    c, s = np.cos(angle), np.sin(angle)
    R = np.array([[c, -s], [s, c]])
    H = G.copy()
    for _, d in H.nodes(data=True):
        d["pos"] = tuple(R @ np.asarray(d["pos"]) + shift)
        for key in ("pos_sigma", "prior_sigma"):
            if key in d and not np.isscalar(d[key]):
                d[key] = (R @ np.array(d[key]) @ R.T).tolist()
    b = network_bounds(G, Gaussian(0.05), allow_singular=True)
    r = network_bounds(H, Gaussian(0.05), allow_singular=True)
    assert np.array_equal(b.localizable, r.localizable)
    ok = b.localizable
    rotated = R @ b.covariance[ok] @ R.T
    tol = 1e-8 * np.abs(b.covariance[ok]).max()  # round-off of rotating positions ~100 m
    np.testing.assert_allclose(r.covariance[ok], rotated, rtol=1e-6, atol=tol)
    np.testing.assert_allclose(r.clock_rmse[ok], b.clock_rmse[ok], rtol=1e-6)
    np.testing.assert_allclose(
        r.anchor_covariance, R @ b.anchor_covariance @ R.T, rtol=1e-6, atol=1e-12
    )


# ------------------------------------------------------------------ results and bad input


def test_to_dict_shows_clocks_and_anchors():
    import json

    G = _mixed_network(1)
    b = network_bounds(G, Gaussian(0.02))
    d = json.loads(json.dumps(b.to_dict(), allow_nan=False))
    assert d["clock_rmse"][1] is None and d["clock_rmse"][0] == pytest.approx(b.clock_rmse[0])
    assert len(d["uncertain_anchors"]) == 2 and len(d["anchor_rmse"]) == 2
    assert b.clock_rmse.flags.writeable is False and b.anchor_covariance.flags.writeable is False


def _agent_and_anchors() -> nx.Graph:
    G = nx.Graph()
    G.add_node("u", pos=(0.0, 0.0))
    G.add_node("v", pos=(1.0, 1.0))
    G.add_node("a", pos=(1.0, 0.0), anchor=True)
    G.add_node("b", pos=(0.0, 1.0), anchor=True)
    G.add_edges_from([("u", "a"), ("u", "b"), ("v", "a"), ("v", "b")])
    return G


@pytest.mark.parametrize(
    ("edit", "match"),
    [
        (lambda G: G.add_edge("u", "v", modality="pseudorange"), r"\('u', 'v'\).*two agents"),
        (lambda G: G.add_edge("a", "b", modality="pseudorange"), r"\('a', 'b'\).*two anchors"),
        (lambda G: G.nodes["a"].update(pos_sigma=-1.0), r"node 'a'.*>= 0"),
        (lambda G: G.nodes["a"].update(pos_sigma="0.5"), r"node 'a'.*pos_sigma"),
        (lambda G: G.nodes["a"].update(pos_sigma=True), r"node 'a'.*pos_sigma"),
        (lambda G: G.nodes["a"].update(pos_sigma=float("nan")), r"node 'a'.*finite"),
        (lambda G: G.nodes["a"].update(pos_sigma=[[1, 2], [2, 1]]), r"'a'.*semidefinite"),
        (lambda G: G.nodes["a"].update(pos_sigma=[[1, 0.5], [0, 1]]), r"'a'.*not symmetric"),
        (lambda G: G.nodes["a"].update(pos_sigma=[[1, 0], [0, 0]]), r"'a'.*singular"),
        (lambda G: G.nodes["a"].update(pos_sigma=np.eye(3).tolist()), r"'a'.*3 x 3.*2-D"),
        (lambda G: G.nodes["a"].update(pos_sigma=[1.0, 2.0]), r"'a'.*covariance"),
        (lambda G: G.nodes["u"].update(pos_sigma=1.0), r"node 'u'.*prior_sigma"),
        (lambda G: G.nodes["a"].update(prior_sigma=1.0), r"node 'a'.*pos_sigma"),
        (lambda G: G.nodes["u"].update(prior_sigma=0.0), r"node 'u'.*anchor=True"),
    ],
)
def test_bad_input_names_the_node_or_edge(edit, match):
    G = _agent_and_anchors()
    edit(G)
    with pytest.raises(InvalidNetworkError, match=match):
        network_bounds(G, Gaussian(1.0))


def test_pseudorange_between_exact_anchors_is_refused_even_though_dropped():
    G = _agent_and_anchors()
    G.add_edge("a", "b", modality="pseudorange")
    with pytest.raises(InvalidNetworkError, match="two anchors"):
        fisher_matrix(G, Gaussian(1.0))


@pytest.mark.parametrize(
    ("value", "match"),
    [(1e200, "exceeds the float range"), (1e-160, "too small to invert")],
)
def test_graph_pos_sigma_beyond_the_float_range_is_refused_without_warnings(value, match):
    # the variance 1e400 overflows and 1e-320 has no finite inverse: both must be refused
    # with the reason (RuntimeWarnings are errors in the suite), as the array route does
    G = nx.Graph()
    G.add_node("a", pos=(0.0, 0.0), anchor=True, pos_sigma=value)
    G.add_node("b", pos=(0.0, 50.0), anchor=True)
    G.add_node("c", pos=(50.0, 0.0), anchor=True)
    G.add_node("u", pos=(20.0, 20.0))
    G.add_edges_from([("u", "a"), ("u", "b"), ("u", "c")], link_class="r")
    with pytest.raises(InvalidNetworkError, match=match) as err:
        network_bounds(G, {"r": Gaussian(1.0)})
    assert err.value.node == "a"
    assert err.value.param == "pos_sigma"
