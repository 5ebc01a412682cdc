"""F_G and F = g F_G: the paper's entries, closed forms, heterogeneous links, and
the separation principle (Theorem 1) checked by Monte Carlo of the score."""

import networkx as nx
import numpy as np
import pytest

from crlb import (
    ExGaussian,
    Exponential,
    Gaussian,
    InvalidNetworkError,
    IrregularDensityError,
    fisher_information,
    fisher_matrix,
    geometry_matrix,
    los_nlos,
    random_network,
)
from crlb.measurements import default_modalities


def ring(M, sigma_radius=3.0, center=(1.0, 2.0)):
    G = nx.Graph()
    G.add_node("u", pos=center)
    for i in range(M):
        a = 2 * np.pi * i / M + 0.3
        G.add_node(
            i,
            pos=(center[0] + sigma_radius * np.cos(a), center[1] + sigma_radius * np.sin(a)),
            anchor=True,
        )
        G.add_edge("u", i)
    return G


@pytest.mark.parametrize("M", [3, 4, 7, 12])
def test_equal_angle_anchors_give_M_over_2_identity(M):
    F = fisher_matrix(ring(M), Gaussian(2.0))
    np.testing.assert_allclose(F, np.eye(2) * M / 2 / 4.0, atol=1e-14)


def test_paper_entries_cos_squared():
    """Section V, proof of Theorem 1: diag sum cos^2, off-diagonal -cos^2 for neighbours."""
    G = nx.Graph()
    G.add_node("A", pos=(0.0, 0.0), anchor=True)
    G.add_node(0, pos=(2.0, 1.0))
    G.add_node(1, pos=(5.0, 5.0))
    G.add_node(2, pos=(-1.0, 4.0))
    G.add_edges_from([("A", 0), (0, 1), (1, 2), ("A", 2)])
    F = geometry_matrix(G)
    pos = {n: np.array(d["pos"]) for n, d in G.nodes(data=True)}

    def phi(k, m):
        d = pos[k] - pos[m]
        return np.arctan2(d[1], d[0])

    nbrs = {0: ["A", 1], 1: [0, 2], 2: [1, "A"]}
    for k in range(3):
        c2 = sum(np.cos(phi(k, i)) ** 2 for i in nbrs[k])
        s2 = sum(np.sin(phi(k, i)) ** 2 for i in nbrs[k])
        cs = sum(np.sin(phi(k, i)) * np.cos(phi(k, i)) for i in nbrs[k])
        assert F[k, k] == pytest.approx(c2, rel=1e-14)
        assert F[3 + k, 3 + k] == pytest.approx(s2, rel=1e-14)
        assert F[k, 3 + k] == pytest.approx(cs, rel=1e-14)
    assert F[0, 1] == pytest.approx(-(np.cos(phi(0, 1)) ** 2), rel=1e-14)
    assert F[3, 4] == pytest.approx(-(np.sin(phi(0, 1)) ** 2), rel=1e-14)
    assert F[0, 4] == pytest.approx(-np.sin(phi(0, 1)) * np.cos(phi(0, 1)), rel=1e-14)
    assert F[0, 2] == 0.0 and F[0, 5] == 0.0  # agents 0 and 2 are not neighbours


def test_heterogeneous_links_sum_per_class():
    G = random_network(15, 0, radius=0.6, size=1.0, rng=4)
    rng = np.random.default_rng(0)
    for i in range(4):
        G.add_node(f"sat{i}", pos=(*rng.uniform(-1, 2, 2), 3.0), anchor=True)
        for k in range(15):
            if rng.random() < 0.5:
                G.add_edge(k, f"sat{i}", link_class="sat")
    for *_, d in G.edges(data=True):
        d.setdefault("link_class", "veh")
    veh = los_nlos(0.6, Gaussian(1.0), ExGaussian(1.0, tau=4.0))
    sat = los_nlos(0.8, Gaussian(10.0), ExGaussian(10.0, tau=5.0))
    F = fisher_matrix(G, {"veh": veh, "sat": sat})
    expected = fisher_information(veh) * geometry_matrix(G, link_class="veh") + fisher_information(
        sat
    ) * geometry_matrix(G, link_class="sat")
    np.testing.assert_allclose(F, expected, rtol=1e-13, atol=1e-15)
    with pytest.raises(InvalidNetworkError, match=r"link_class 'sat'.*no noise model"):
        fisher_matrix(G, {"veh": veh})


def test_satellite_contributes_its_horizontal_gradient():
    """GNSS.md: the Jacobian row of a satellite is -cos(el) (sin az, cos az) in (east, north)."""
    el, az, r = np.radians(62.0), np.radians(130.0), 2.2e7
    sat = r * np.array([np.cos(el) * np.sin(az), np.cos(el) * np.cos(az), np.sin(el)])
    G = nx.Graph()
    G.add_node("car", pos=(0.0, 0.0))
    G.add_node("sv", pos=tuple(sat), anchor=True)
    G.add_edge("car", "sv")
    row = -np.cos(el) * np.array([np.sin(az), np.cos(az)])
    np.testing.assert_allclose(geometry_matrix(G), np.outer(row, row), rtol=1e-12)


def test_multigraph_repeats_add_information_and_sparse_matches_dense():
    G = random_network(25, 5, radius=0.5, size=1.0, rng=9)
    M = nx.MultiGraph(G)
    M.add_edges_from(list(G.edges()))
    np.testing.assert_allclose(geometry_matrix(M), 2 * geometry_matrix(G), rtol=1e-14)
    np.testing.assert_allclose(
        geometry_matrix(M, sparse=True).toarray(), geometry_matrix(M), rtol=1e-14, atol=1e-15
    )


def test_irregular_noise_is_refused():
    with pytest.raises(IrregularDensityError):
        fisher_matrix(ring(4), los_nlos(0.5, Gaussian(1.0), Exponential(3.0)))


def _mixed_modality_network():
    G = nx.MultiGraph()
    pts = {0: (0.3, 0.2), 1: (4.1, 1.0), 2: (2.2, 3.9)}
    anc = {"A": (-3.0, -1.0), "B": (6.0, -2.0), "C": (1.0, 7.0)}
    for k, p in pts.items():
        G.add_node(k, pos=p)
    for k, p in anc.items():
        G.add_node(k, pos=p, anchor=True)
    G.add_edge(0, "A", modality="range", link_class="rng")
    G.add_edge(0, 1, modality="range", link_class="rng")
    G.add_edge(1, "B", modality="bearing", link_class="aoa")
    G.add_edge(1, 2, modality="bearing", link_class="aoa")
    G.add_edge(2, "C", modality="rss", link_class="rss", path_loss_exponent=3.0)
    G.add_edge(0, 2, modality="rss", link_class="rss", path_loss_exponent=2.5)
    G.add_edge(2, "A", modality="range", link_class="rng")
    G.add_edge(1, "C", modality="range", link_class="rng")
    return G


@pytest.mark.slow
def test_separation_principle_by_monte_carlo_of_the_score():
    """Theorem 1 for range, bearing and RSS links with mixture noise.

    The score is computed by central finite differences of the simulated
    log-likelihood (only f values and log-densities: independent of the
    analytic gradients), and E[score score^T] is compared with
    sum_c g_c F_G^c entry by entry within 5 Monte Carlo standard errors.
    """
    G = _mixed_modality_network()
    noise = {
        "rng": los_nlos(0.5, Gaussian(0.5), ExGaussian(0.5, tau=2.0)),
        "aoa": los_nlos(0.7, Gaussian(0.02), ExGaussian(0.02, tau=0.05)),
        "rss": los_nlos(0.6, Gaussian(2.0), ExGaussian(2.0, tau=4.0)),
    }
    F = fisher_matrix(G, noise)
    reg = default_modalities()
    nodes = dict(G.nodes(data=True))
    agents_ = [0, 1, 2]
    edges = list(G.edges(data=True))
    x0 = np.array([nodes[k]["pos"] for k in agents_], dtype=float)  # (3, 2)

    def f_values(x):
        out = []
        for u, v, d in edges:
            pu = x[agents_.index(u)] if u in agents_ else np.array(nodes[u]["pos"])
            pv = x[agents_.index(v)] if v in agents_ else np.array(nodes[v]["pos"])
            kw = {"path_loss_exponent": d["path_loss_exponent"]} if d["modality"] == "rss" else {}
            out.append(float(reg[d["modality"]].value((pu - pv)[None], **kw)[0]))
        return np.array(out)

    S = 20000 if __import__("os").environ.get("CRLB_FULL") else 6000
    rng = np.random.default_rng(123)
    child = rng.spawn(len(edges))
    f0 = f_values(x0)
    theta = np.stack(
        [
            f0[i] + noise[d["link_class"]].sample(S, rng=child[i])
            for i, (_, _, d) in enumerate(edges)
        ]
    )  # (L, S)

    def loglik(x):
        f = f_values(x)
        res = theta - f[:, None]
        for i, (_, _, d) in enumerate(edges):
            if d["modality"] == "bearing":
                res[i] = np.angle(np.exp(1j * res[i]))
        return sum(noise[d["link_class"]].logpdf(res[i]) for i, (_, _, d) in enumerate(edges))

    h = 1e-5
    n_par = 6
    score = np.empty((n_par, S))
    for j in range(n_par):  # parameter j = coordinate c of agent k, paper ordering
        c, k = divmod(j, 3)
        e = np.zeros_like(x0)
        e[k, c] = h
        score[j] = (loglik(x0 + e) - loglik(x0 - e)) / (2 * h)
    prod = score[:, None, :] * score[None, :, :]
    est = prod.mean(axis=2)
    se = prod.std(axis=2, ddof=1) / np.sqrt(S)
    z = np.abs(est - F) / se
    assert z.max() < 5.0, (z.max(), est, F)
    # and the estimate is not trivially loose: relative error on the diagonal is small
    np.testing.assert_allclose(np.diag(est), np.diag(F), rtol=0.15)


# ----------------------------------------------- extreme magnitudes (issue 11, class 4)


def _scaled_network(scale, modality="range"):
    G = random_network(15, 5, radius=0.6, size=1.0, rng=4)
    for _, d in G.nodes(data=True):
        d["pos"] = tuple(scale * np.asarray(d["pos"]))
    for *_, d in G.edges(data=True):
        d["modality"] = modality
    return G


@pytest.mark.parametrize("k", [-1000, -500, -100, 40])
def test_range_network_is_scale_free(k):
    """Positions 2^k times farther apart (1e-301 m to 1e12 m; node-link positions stop at
    1e15 m) give the same F for range links bit for bit (unit-vector gradients), and so the
    same bounds up to the factor: 1e-200 m apart used to count as coincident."""
    from crlb import network_bounds

    s = 2.0**k
    np.testing.assert_array_equal(
        fisher_matrix(_scaled_network(s), Gaussian(1.0)),
        fisher_matrix(_scaled_network(1.0), Gaussian(1.0)),
    )
    for sparse in (False, True):
        ref = network_bounds(_scaled_network(1.0), Gaussian(1.0), sparse=sparse)
        b = network_bounds(_scaled_network(s), Gaussian(1.0), sparse=sparse)
        np.testing.assert_array_equal(b.rmse, ref.rmse)
        if abs(k) <= 500:  # g = 4^-k is a normal float: noise in the same units
            b = network_bounds(_scaled_network(s), Gaussian(s), sparse=sparse)
            np.testing.assert_array_equal(b.rmse, s * ref.rmse)


@pytest.mark.parametrize(
    ("scale", "modality", "match"),
    [
        (1e-200, "bearing", r"is about 1e40\d, outside the float range"),
        (1e-200, "rss", r"is about 1e40\d, outside the float range"),
        (1e-300, "bearing", r"overflows the float range|is about 1e60\d"),
    ],
)
def test_link_information_outside_the_float_range_is_refused(scale, modality, match):
    """A bearing link 1e-200 m long has information ~1e400 [1/(rad^2 m^2)]: it overflowed to
    a non-finite F (a RuntimeWarning); now the edge is named. (1e200 m links, whose 1e-400
    used to round to 0, are refused the same way, or earlier by the 1e15 m limit of
    positions.)"""
    with pytest.raises(InvalidNetworkError, match=match) as exc:
        fisher_matrix(_scaled_network(scale, modality), Gaussian(1.0))
    assert exc.value.edge is not None


def test_endpoints_beyond_the_float_range_and_overflowing_F_are_refused():
    G = nx.Graph()
    G.add_node(0, pos=(1e308, 0.0))
    G.add_node(1, pos=(-1e308, 0.0), anchor=True)
    G.add_edge(0, 1)
    far = r"more than 1\.8e308 m apart|beyond 1e\+15 m"  # (the node-link position limit)
    with pytest.raises(InvalidNetworkError, match=far) as exc:
        fisher_matrix(G, Gaussian(1.0))
    assert exc.value.edge == (0, 1) or exc.value.node == 0
    # every link carries g = 1.7e308: fine alone, but F sums them and overflows
    with pytest.raises(InvalidNetworkError, match="overflows the float range"):
        fisher_matrix(ring(8), Gaussian(7.7e-155))


def test_an_anchor_straight_above_adds_exactly_nothing():
    """A 3-D anchor above a 2-D agent: the horizontal gradient is exactly 0, which is no
    information, not an underflow to refuse."""
    G = nx.Graph()
    G.add_node("u", pos=(0.0, 0.0))
    for i, p in enumerate([(5.0, 0.0, 0.0), (0.0, 5.0, 0.0), (0.0, 0.0, 7.0)]):
        G.add_node(i, pos=p, anchor=True)
        G.add_edge("u", i)
    np.testing.assert_allclose(fisher_matrix(G, Gaussian(1.0)), np.eye(2), atol=1e-15)
