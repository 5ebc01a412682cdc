"""Per-agent bounds: closed forms, dense linear algebra, singular networks and
properties (invariance under rigid motions and scaling, Loewner monotonicity)."""

import networkx as nx
import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from crlb import (
    Gaussian,
    InvalidParameterError,
    NotLocalizableError,
    geometry_matrix,
    network_bounds,
    position_bounds,
    random_network,
)

PROPS = settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@pytest.mark.parametrize("M", [3, 5, 8])
@pytest.mark.parametrize("sigma", [0.01, 2.0, 300.0])
def test_equal_angle_anchors_rmse_is_2sigma_over_sqrtM(M, sigma):
    G = nx.Graph()
    G.add_node("u", pos=(10.0, -4.0))
    for i in range(M):
        a = 2 * np.pi * i / M
        G.add_node(i, pos=(10 + 50 * np.cos(a), -4 + 50 * np.sin(a)), anchor=True)
        G.add_edge("u", i)
    b = network_bounds(G, Gaussian(sigma))
    assert b.agents == ("u",)
    assert b.rmse[0] == pytest.approx(2 * sigma / np.sqrt(M), rel=1e-12)


def test_blocks_equal_dense_inverse():
    G = random_network(40, 8, radius=0.35, size=1.0, rng=21)
    F = geometry_matrix(G)
    inv = np.linalg.inv(F)
    b = position_bounds(F)
    N = 40
    for k in range(N):
        idx = [k, N + k]
        np.testing.assert_allclose(b.covariance[k], inv[np.ix_(idx, idx)], rtol=1e-10)
    assert b.trace == pytest.approx(np.trace(inv), rel=1e-10)


def test_three_d_blocks():
    G = random_network(20, 8, radius=0.8, size=1.0, dim=3, rng=2)
    F = geometry_matrix(G)
    inv = np.linalg.inv(F)
    b = position_bounds(F, dim=3)
    N = 20
    for k in (0, 7, 19):
        idx = [k, N + k, 2 * N + k]
        np.testing.assert_allclose(b.covariance[k], inv[np.ix_(idx, idx)], rtol=1e-10)


def anchored_pair_plus_orphans():
    """Agents 0, 1 localizable by 3 anchors; agents 'p', 'q' form a component without anchors;
    agent 'r' has a single range link to an anchor (it can rotate around it)."""
    G = nx.Graph()
    for i, p in enumerate([(0, 0), (10, 0), (0, 10)]):
        G.add_node(f"A{i}", pos=p, anchor=True)
    G.add_node(0, pos=(3.0, 4.0))
    G.add_node(1, pos=(6.0, 2.0))
    G.add_node("p", pos=(50.0, 50.0))
    G.add_node("q", pos=(52.0, 51.0))
    G.add_node("r", pos=(-5.0, -5.0))
    G.add_edges_from([(0, "A0"), (0, "A1"), (0, "A2"), (1, "A0"), (1, "A1"), (1, "A2"), (0, 1)])
    G.add_edges_from([("p", "q"), ("r", "A0")])
    return G


def test_singular_network_names_the_agents():
    G = anchored_pair_plus_orphans()
    with pytest.raises(
        NotLocalizableError, match=r"3 agent\(s\) cannot be localized.*'p', 'q', 'r'"
    ) as exc:
        network_bounds(G, Gaussian(1.0))
    assert set(exc.value.agents) == {"p", "q", "r"}
    assert "no path to any anchor" in str(exc.value)


def test_allow_singular_gives_inf_and_exact_values_for_the_rest():
    G = anchored_pair_plus_orphans()
    b = network_bounds(G, Gaussian(1.0), allow_singular=True)
    assert b.localizable.tolist() == [True, True, False, False, False]
    assert np.all(np.isinf(b.rmse[2:])) and np.isinf(b.trace)
    # the localizable agents' bounds only depend on their own subnetwork
    H = G.subgraph(["A0", "A1", "A2", 0, 1])
    ref = network_bounds(H, Gaussian(1.0))
    np.testing.assert_allclose(b.covariance[:2], ref.covariance, rtol=1e-10)


def test_collinear_anchors_are_not_localizable():
    G = nx.Graph()
    for i in range(4):
        G.add_node(f"A{i}", pos=(float(i), 0.0), anchor=True)
    G.add_node("u", pos=(1.5, 0.0))
    G.add_edges_from(("u", f"A{i}") for i in range(4))
    with pytest.raises(NotLocalizableError, match="degenerate"):
        network_bounds(G, Gaussian(1.0))


def test_never_a_number_from_a_singular_matrix():
    """A naive inverse of a singular F returns huge garbage; we must not."""
    G = random_network(12, 0, radius=2.0, size=1.0, rng=0)  # no anchors at all
    F = geometry_matrix(G)
    with pytest.raises(NotLocalizableError):
        position_bounds(F)
    assert not position_bounds(F, allow_singular=True).localizable.any()


@pytest.mark.parametrize(
    "F, match",
    [
        (np.ones((2, 3)), "square"),
        (np.array([[1.0, 2.0], [0.0, 1.0]]), "symmetric"),
        (np.array([[np.nan, 0.0], [0.0, 1.0]]), "non-finite"),
        (np.array([[1.0, 0.0], [0.0, -1.0]]), "positive semidefinite"),
        (np.eye(3), "multiple of dim=2"),
    ],
)
def test_bad_matrices(F, match):
    with pytest.raises(InvalidParameterError, match=match):
        position_bounds(F)


def test_label_count_and_rtol_checked():
    with pytest.raises(InvalidParameterError, match="agent labels"):
        position_bounds(np.eye(4), agents=["a"])
    with pytest.raises(InvalidParameterError, match="rtol"):
        position_bounds(np.eye(4), rtol=0)


def _network(seed, n=12, m=5):
    G = random_network(n, m, radius=0.55, size=1.0, rng=seed)
    try:
        b = network_bounds(G, Gaussian(1.0))
    except NotLocalizableError:
        return None, None
    return G, b


def _transform(G, fn):
    H = G.copy()
    for _, d in H.nodes(data=True):
        d["pos"] = tuple(fn(np.array(d["pos"])))
    return H


@PROPS
@given(
    seed=st.integers(0, 10_000),
    angle=st.floats(0, 2 * np.pi),
    shift=st.tuples(st.floats(-1e3, 1e3), st.floats(-1e3, 1e3)),
    scale=st.floats(0.01, 100.0),
)
def test_rigid_motion_and_scale_invariance(seed, angle, shift, scale):
    G, b = _network(seed)
    assume(G is not None)
    c, s = np.cos(angle), np.sin(angle)
    R = np.array([[c, -s], [s, c]])
    moved = network_bounds(_transform(G, lambda p: R @ p + np.array(shift)), Gaussian(1.0))
    np.testing.assert_allclose(moved.rmse, b.rmse, rtol=1e-7)
    # the covariance rotates with the deployment
    np.testing.assert_allclose(
        moved.covariance, R @ b.covariance @ R.T, rtol=1e-6, atol=1e-9 * b.covariance.max()
    )
    scaled = network_bounds(_transform(G, lambda p: scale * p), Gaussian(1.0))
    np.testing.assert_allclose(scaled.rmse, b.rmse, rtol=1e-7)  # range F_G uses unit vectors only


@PROPS
@given(seed=st.integers(0, 10_000), extra=st.integers(0, 10**6))
def test_more_links_or_anchors_never_increase_a_bound(seed, extra):
    G, b = _network(seed)
    assume(G is not None)
    rng = np.random.default_rng(extra)
    H = G.copy()
    pairs = [(i, j) for i in range(12) for j in range(i + 1, 12) if not H.has_edge(i, j)]
    assume(pairs)
    H.add_edge(*pairs[rng.integers(len(pairs))])
    H.add_node("new", pos=tuple(rng.uniform(0, 1, 2)), anchor=True)
    H.add_edge("new", int(rng.integers(12)))
    more = network_bounds(H, Gaussian(1.0))
    # Loewner order: cov_H <= cov_G, so every diagonal block difference is PSD
    diff = b.covariance - more.covariance
    tol = 1e-10 * b.covariance.max()
    assert np.all(np.linalg.eigvalsh(diff) >= -tol)
    assert np.all(more.rmse <= b.rmse * (1 + 1e-12))


@PROPS
@given(seed=st.integers(0, 10_000))
def test_fisher_matrix_is_symmetric_psd(seed):
    G = random_network(10, 3, radius=0.5, size=1.0, rng=seed)
    F = geometry_matrix(G)
    np.testing.assert_array_equal(F, F.T)
    assert np.linalg.eigvalsh(F).min() >= -1e-12 * max(1.0, np.abs(F).max())


def test_to_dict_is_json_ready():
    import json

    b = network_bounds(anchored_pair_plus_orphans(), Gaussian(1.0), allow_singular=True)
    d = json.loads(json.dumps(b.to_dict()))
    assert d["rmse"][2] is None and d["trace"] is None and d["agents"] == [0, 1, "p", "q", "r"]


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_dense_and_sparse_paths_agree(seed):
    """Two independent routes (dense Cholesky/eigh vs sparse LDL^T + Takahashi) to 1e-9,
    including the mask of non-localizable agents of a sparse random network."""
    G = random_network(300, 15, radius=0.09, size=1.0, rng=seed)
    dense = network_bounds(G, Gaussian(0.5), sparse=False, allow_singular=True)
    sparse = network_bounds(G, Gaussian(0.5), sparse=True, allow_singular=True)
    np.testing.assert_array_equal(dense.localizable, sparse.localizable)
    ok = dense.localizable
    assert ok.sum() > 250  # the comparison covers most agents
    # 1e-9 relative: both routes are backward stable; these networks have cond(F) ~ 1e4-1e6
    np.testing.assert_allclose(sparse.covariance[ok], dense.covariance[ok], rtol=1e-9, atol=1e-12)


def test_position_bounds_compare_hash_and_stay_read_only():
    b = network_bounds(anchored_pair_plus_orphans(), Gaussian(1.0), allow_singular=True)
    c = network_bounds(anchored_pair_plus_orphans(), Gaussian(1.0), allow_singular=True)
    assert b == b and b != c  # identity equality: no elementwise array comparison
    assert hash(b) == hash(b) and len({b, c}) == 2
    for field in (b.rmse, b.covariance, b.localizable):
        with pytest.raises(ValueError, match="read-only"):
            field[0] = 0


# ----------------------------------------------- extreme magnitudes (issue 11, class 4)


@pytest.mark.parametrize("k", [-500, -300, -25, 25, 300, 500])
@pytest.mark.parametrize("sparse", [False, True])
def test_bounds_are_scale_free(k, sparse):
    """F 4^k times larger (entries from 1e-301 to 1e301) gives covariances 4^-k times
    smaller, bit for bit: F is scaled to unit diagonal by powers of two first; other
    factors agree to rounding. F ~ 1e-300 used to overflow the dense path (RuntimeWarning)
    and made the sparse one call every agent not localizable."""
    import scipy.sparse as sp

    F0 = geometry_matrix(random_network(12, 4, radius=0.6, size=1.0, rng=2))

    def run(M):
        return position_bounds(sp.csr_array(M) if sparse else M, allow_singular=True)

    ref = run(F0)
    b = run(np.ldexp(F0, 2 * k))
    np.testing.assert_array_equal(b.localizable, ref.localizable)
    np.testing.assert_array_equal(b.covariance, np.ldexp(ref.covariance, -2 * k))
    c = 10.0 ** (0.6 * k)
    np.testing.assert_allclose(run(c * F0).covariance * c, ref.covariance, rtol=1e-13)


def test_bounds_beyond_the_float_range_are_refused():
    """F ~ 1e-307 [1/m^2]: covariances above 1.8e308 m^2 (inf in the dense path with a
    RuntimeWarning, 'not localizable' in the sparse one) are refused as such."""
    import scipy.sparse as sp

    F = 1e-307 * geometry_matrix(random_network(12, 4, radius=0.6, size=1.0, rng=2))
    for M in (F, sp.csr_array(F)):
        with pytest.raises(InvalidParameterError, match="exceeds the float range"):
            position_bounds(M)


@pytest.mark.parametrize(
    ("F", "kwargs", "match"),
    [
        ("abc", {}, "real numbers"),
        ([[1.0, 0.0], [0.0]], {}, "real numbers"),
        (np.eye(2, dtype=complex), {}, "real numbers"),
        (np.eye(2, dtype=bool), {}, "real numbers"),
        (None, {}, "square"),
        (np.eye(2), {"dim": True}, "dim must be an integer"),
        (np.eye(2), {"dim": 2.0}, "dim must be an integer"),
        (np.eye(2), {"dim": 4}, "dim must be 1, 2 or 3"),
        (np.eye(2), {"agents": 5}, "agents must be a sequence"),
        (np.eye(2), {"agents": "a"}, "agents must be a sequence"),
        (np.array([[1.0, 1e308], [-1e308, 1.0]]), {"dim": 1}, "symmetric"),
    ],
)
def test_position_bounds_refuses_what_is_not_a_real_matrix(F, kwargs, match):
    with pytest.raises(InvalidParameterError, match=match):
        position_bounds(F, **kwargs)


# ----------------------------------------------- one summary rule (issue 11, class 6)


def _summary_cases():
    """All localizable, one of three not, none: the text, JSON and properties agree."""
    yield np.diag([1.0, 4.0, 9.0, 1.0, 4.0, 9.0]), 3, 3
    yield np.diag([1.0, 4.0, 9.0, 1.0, 4.0, 0.0]), 3, 2
    yield np.zeros((4, 4)), 2, 0


@pytest.mark.parametrize(("F", "n", "k"), list(_summary_cases()))
def test_one_summary_rule_for_properties_json_and_text(F, n, k):
    import json

    from crlb.cli._common import bounds_text

    b = position_bounds(F, allow_singular=True)
    finite = b.rmse[b.localizable]
    d = json.loads(json.dumps(b.to_dict(), allow_nan=False))
    assert (b.n_localizable, d["n_localizable"], d["n_agents"]) == (k, k, n)
    if k == n:
        assert b.mean_rmse == d["mean_rmse"] == pytest.approx(np.mean(b.rmse), rel=1e-15)
        assert b.max_rmse == d["max_rmse"] == np.max(b.rmse)
    else:  # over every agent: inf (JSON null), like the trace
        assert b.mean_rmse == b.max_rmse == b.trace == np.inf
        assert d["mean_rmse"] is d["max_rmse"] is d["trace"] is None
    if k:
        assert b.mean_rmse_localizable == d["mean_rmse_localizable"] == np.mean(finite)
        assert b.max_rmse_localizable == d["max_rmse_localizable"] == np.max(finite)
    else:
        assert b.mean_rmse_localizable is d["mean_rmse_localizable"] is None
    text = bounds_text(b).splitlines()[-1]
    assert "nan" not in text and f"{n} agents, {n - k} not localizable" in text
    assert ("mean RMSE bound inf m" in text) == (k < n)
    if 0 < k < n:
        assert f"over the {k} localizable: mean {np.mean(finite):.6g} m" in text
    else:
        assert "localizable:" not in text


def test_summary_of_no_agents():
    b = position_bounds(np.zeros((0, 0)))
    assert b.mean_rmse is None and b.n_localizable == 0 and b.to_dict()["mean_rmse"] is None
