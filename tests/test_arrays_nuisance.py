"""Array networks with node priors, pseudoranges and quantized RSS: the graph's bounds and errors.

The independent route is the networkx graph of the same network (its own
reader of the node and edge attributes, :func:`crlb.network.extract_links`).
"""

import networkx as nx
import numpy as np
import pytest

import crlb
from crlb import ArrayNetwork, array_network, radius_network
from crlb.errors import InvalidNetworkError
from crlb.network import extract_links
from crlb.nuisance import links_joint_fisher
from tests.test_nuisance import _mixed_network
from tests.test_quantized_network import mixed_network as _quantized_network
from tests.test_quantized_network import quantized

# The same link and prior terms, summed in another order: a few ulps of the largest entry.
RTOL = 1e-12


def _close(a, b):
    scale = np.max(np.abs(b), initial=0.0, where=np.isfinite(b))
    np.testing.assert_allclose(a, b, rtol=RTOL, atol=RTOL * scale)


def _covariance(value):
    """A node's pos_sigma / prior_sigma as a covariance (a deviation s is s^2 I)."""
    return None if value is None else np.eye(2) * value**2 if np.ndim(value) == 0 else value


def _same_bounds(A, G, noise, **kw):
    a = crlb.network_bounds(A, noise, allow_singular=True, **kw)
    g = crlb.network_bounds(G, noise, allow_singular=True, **kw)
    assert a.agents == g.agents and a.uncertain_anchors == g.uncertain_anchors
    np.testing.assert_array_equal(a.localizable, g.localizable)
    ok = g.localizable
    _close(a.covariance[ok], g.covariance[ok])
    _close(a.rmse[ok], g.rmse[ok])
    np.testing.assert_array_equal(np.isnan(a.clock_rmse), np.isnan(g.clock_rmse))
    _close(a.clock_rmse[ok], g.clock_rmse[ok])
    _close(a.anchor_covariance, g.anchor_covariance)


# ------------------------------------------------------------ the same bounds as the graph


@pytest.mark.parametrize("seed", range(3))
@pytest.mark.parametrize("sparse", [False, True])
@pytest.mark.parametrize("matrix_prior", [False, True])
def test_priors_and_pseudoranges_give_the_graph_bounds(seed, sparse, matrix_prior):
    G = _mixed_network(seed, matrix_prior=matrix_prior)
    A = ArrayNetwork.from_networkx(G)
    assert A.pos_sigma is not None and A.prior_sigma is not None
    _same_bounds(A, G, crlb.Gaussian(0.1), sparse=sparse)
    Fa, la = links_joint_fisher(extract_links(A, nuisance=True), crlb.Gaussian(0.1))
    Fg, lg = links_joint_fisher(extract_links(G, nuisance=True), crlb.Gaussian(0.1))
    _close(Fa, Fg)
    np.testing.assert_array_equal(la.clock_index, lg.clock_index)


def test_without_nuisance_the_priors_are_ignored_as_for_the_graph():
    G = _mixed_network(0)
    A = ArrayNetwork.from_networkx(G)
    la, lg = extract_links(A), extract_links(G)
    assert la.n_uncertain == lg.n_uncertain == 0 and la.prior is None and lg.prior is None
    _close(crlb.fisher_matrix(A, crlb.Gaussian(0.1)), crlb.fisher_matrix(G, crlb.Gaussian(0.1)))


def test_quantized_links_with_threshold_lists_give_the_graph_fisher_matrix():
    # moved from tests/test_quantized_network.py, where arrays could not hold the lists
    P = quantized(kind="proximity")
    A = ArrayNetwork.from_networkx(P)
    np.testing.assert_array_equal(crlb.fisher_matrix(A, None), crlb.fisher_matrix(P, None))
    for G in (quantized(), _quantized_network()):  # one list length; several, with parameters
        A = ArrayNetwork.from_networkx(G)
        np.testing.assert_array_equal(crlb.fisher_matrix(A, None), crlb.fisher_matrix(G, None))
    assert A.params["thresholds"].shape[1] == 5  # the longest list; the others NaN-padded


def _by_hand():
    """Two anchors (one uncertain), three agents (one with a prior); each modality once."""
    pos = np.array([[0.0, 0.0], [40.0, 0.0], [10.0, 5.0], [20.0, 25.0], [30.0, 10.0]])
    anchor = np.array([True, True, False, False, False])
    edges = np.array([[2, 0], [2, 1], [3, 0], [3, 2], [4, 1], [4, 3], [4, 0], [3, 1]])
    modality = ["pseudorange", "pseudorange", "qrss", "range", "proximity", "qrss", "pseudorange",
                "range"]  # fmt: skip
    thresholds = [[], [], [-35.0, -28.0], [], [], [-40.0, -33.0, -25.0], [], []]
    threshold = [np.nan] * 4 + [-30.0] + [np.nan] * 3
    return pos, anchor, edges, modality, thresholds, threshold


def test_arrays_built_by_hand_equal_the_graph_built_by_hand():
    pos, anchor, edges, modality, thresholds, threshold = _by_hand()
    cov = [[4.0, 1.0], [1.0, 3.0]]
    A = array_network(
        pos,
        edges,
        anchor=anchor,
        modality=modality,
        params={"thresholds": thresholds, "threshold": threshold, "sigma_db": 5.0},
        pos_sigma=[0.0, 2.0, np.nan, np.nan, np.nan],
        prior_sigma=np.array([np.nan, np.nan, np.nan, np.nan, 7.0]),
        labels=["a", "b", "u", "v", "w"],
    )
    G = nx.Graph()
    names = ["a", "b", "u", "v", "w"]
    for i, n in enumerate(names):
        G.add_node(n, pos=tuple(pos[i]), **({"anchor": True} if anchor[i] else {}))
    G.nodes["b"]["pos_sigma"] = 2.0
    G.nodes["w"]["prior_sigma"] = 7.0
    for j, (u, v) in enumerate(edges):
        data = {"modality": modality[j], "sigma_db": 5.0}
        if thresholds[j]:
            data["thresholds"] = thresholds[j]
        if not np.isnan(threshold[j]):
            data["threshold"] = threshold[j]
        G.add_edge(names[u], names[v], **data)
    noise = crlb.Gaussian(0.5)
    _same_bounds(A, G, noise, sparse=False)
    _same_bounds(A, G, noise, sparse=True)
    # a covariance for the uncertain anchor, as (n, d, d) with NaN blocks where not given
    C = np.full((5, 2, 2), np.nan)
    C[1] = cov
    G.nodes["b"]["pos_sigma"] = cov
    B = array_network(pos, edges, anchor=anchor, modality=modality, labels=names,
                      params=dict(A.params), pos_sigma=C, prior_sigma=A.prior_sigma)  # fmt: skip
    _same_bounds(B, G, noise)


def test_one_shared_threshold_list_for_every_link():
    pos = np.array([[0.0, 0.0], [30.0, 0.0], [0.0, 30.0], [12.0, 9.0]])
    anchor = np.array([True, True, True, False])
    edges = [[3, 0], [3, 1], [3, 2]]
    shared = array_network(pos, edges, anchor=anchor, modality="qrss",
                           params={"thresholds": (-40.0, -30.0)})  # fmt: skip
    rows = array_network(pos, edges, anchor=anchor, modality="qrss",
                         params={"thresholds": [[-40.0, -30.0]] * 3})  # fmt: skip
    assert shared.params["thresholds"].shape == (3, 2)
    G = shared.to_networkx()
    assert G.edges[3, 0]["thresholds"] == [-40.0, -30.0]
    for net in (shared, rows, G):
        np.testing.assert_array_equal(
            crlb.fisher_matrix(net, None), crlb.fisher_matrix(shared, None)
        )


def test_round_trip_keeps_priors_and_lists():
    G = _mixed_network(1)
    for (u, v), t in zip(list(G.edges)[:3], ([-40.0], [-45.0, -30.0], [-50.0, -42.0, -35.0])):
        G.edges[u, v].update(modality="qrss", thresholds=t)
    A = ArrayNetwork.from_networkx(G)
    H = A.to_networkx()
    for n, data in G.nodes(data=True):
        for key in ("pos_sigma", "prior_sigma"):
            got, want = (_covariance(x.get(key)) for x in (H.nodes[n], data))
            np.testing.assert_array_equal(got, want)
    for u, v, data in G.edges(data=True):
        assert H.edges[u, v].get("thresholds") == data.get("thresholds")
    again = ArrayNetwork.from_networkx(H)
    np.testing.assert_array_equal(again.pos_sigma, A.pos_sigma)
    np.testing.assert_array_equal(again.params["thresholds"], A.params["thresholds"])
    _same_bounds(again, G, crlb.Gaussian(0.1))


def test_node_link_file_of_an_array_network_keeps_priors_and_lists(tmp_path):
    G = _mixed_network(2)
    u, v = next(iter(G.edges))
    G.edges[u, v].update(modality="qrss", thresholds=[-45.0, -30.0])
    A = ArrayNetwork.from_networkx(G)
    crlb.write_network(A, tmp_path / "net.json")
    again = ArrayNetwork.from_networkx(crlb.read_network(tmp_path / "net.json"))
    np.testing.assert_array_equal(again.pos_sigma, A.pos_sigma)
    np.testing.assert_array_equal(again.prior_sigma, A.prior_sigma)
    np.testing.assert_array_equal(again.params["thresholds"], A.params["thresholds"])
    _same_bounds(again, G, crlb.Gaussian(0.1))


def test_one_number_for_every_node_of_its_kind():
    pos = [[0.0, 0.0], [10.0, 0.0], [0.0, 10.0], [3.0, 4.0]]
    anchor = np.array([True, True, True, False])
    net = array_network(pos, [[3, 0], [3, 1], [3, 2]], anchor=anchor, pos_sigma=0.5,
                        prior_sigma=2.0)  # fmt: skip
    np.testing.assert_array_equal(net.pos_sigma, [0.5, 0.5, 0.5, np.nan])
    np.testing.assert_array_equal(net.prior_sigma, [np.nan, np.nan, np.nan, 2.0])
    _same_bounds(net, net.to_networkx(), crlb.Gaussian(1.0))


def test_radius_network_links_uncertain_anchors_to_anchors():
    P = np.array([[0.0, 0.0], [1.0, 0.0], [0.5, 0.5], [0.0, 1.0]])
    anchor = np.array([True, True, False, True])
    net = radius_network(P, 2.0, anchor=anchor, pos_sigma=[0.0, 0.1, np.nan, 0.0])
    pairs = sorted(map(tuple, net.edges.tolist()))
    assert pairs == [(0, 1), (0, 2), (1, 2), (1, 3), (2, 3)]  # not (0, 3): both exact
    assert extract_links(net, nuisance=True).n_uncertain == 1


def test_priors_at_scale_are_vectorized():
    n = 20_000
    net = crlb.random_network(n, n // 20, radius=0.02, size=1.0, rng=3, as_arrays=True)
    anchor = net.anchor
    sig = np.where(anchor, 0.001, np.nan)
    net = array_network(net.pos, net.edges, anchor=anchor, pos_sigma=sig, prior_sigma=0.5)
    links = extract_links(net, nuisance=True)
    assert links.n_uncertain == int(anchor.sum())
    np.testing.assert_allclose(links.prior[:n, 0, 0], 4.0, rtol=1e-15)


# ------------------------------------------------------------------------- errors


def _net(**kw):
    args = dict(pos=[[0.0, 0.0], [10.0, 0.0], [3.0, 4.0]], edges=[[2, 0], [2, 1]],
                anchor=[True, True, False], labels=["a", "b", "u"])  # fmt: skip
    args.update(kw)
    pos, edges = args.pop("pos"), args.pop("edges")
    return array_network(pos, edges, **args)


def _first(block):
    """A (3, 2, 2) covariance array: ``block`` for the first node, NaN (not given) after."""
    C = np.full((3, 2, 2), np.nan)
    C[0] = block
    return C


@pytest.mark.parametrize(
    "kwargs, match, node, param",
    [
        (dict(pos_sigma=[-1.0, 0.0, np.nan]), r"pos_sigma\[0\].*node 'a'.*>= 0", "a", "pos_sigma"),
        (dict(pos_sigma=[0.0, np.inf, np.nan]), r"pos_sigma\[1\].*finite", "b", "pos_sigma"),
        (dict(pos_sigma=[0.0, 0.0, 1.0]), r"pos_sigma\[2\].*'u'.*an agent.*prior_sigma", "u",
         "pos_sigma"),
        (dict(prior_sigma=[2.0, np.nan, 1.0]), r"prior_sigma\[0\].*an anchor.*pos_sigma", "a",
         "prior_sigma"),
        (dict(prior_sigma=[np.nan, np.nan, 0.0]), r"prior_sigma\[2\].*> 0.*anchor=True",
         "u", "prior_sigma"),
        (dict(pos_sigma=[[1.0, 2.0], [2.0, 1.0]] * 3), r"shape \(3,\).*\(3, 2, 2\)", None,
         "pos_sigma"),
        (dict(pos_sigma=_first([[1.0, 0.5], [0.0, 1.0]])), r"pos_sigma\[0\].*symmetric", "a",
         "pos_sigma"),
        (dict(pos_sigma=_first([[1.0, 2.0], [2.0, 1.0]])), r"pos_sigma\[0\].*semidefinite", "a",
         "pos_sigma"),
        (dict(pos_sigma=_first([[1.0, np.nan], [0.0, 1.0]])), r"pos_sigma\[0\].*NaN in part",
         "a", "pos_sigma"),
        (dict(prior_sigma=np.zeros((3, 2, 2))), r"prior_sigma\[2\].*zero.*anchor=True", "u",
         "prior_sigma"),
        (dict(pos_sigma=["x", "y", "z"]), "array of numbers", None, "pos_sigma"),
        (dict(params={"thresholds": [[-40.0, np.inf], [-30.0]]}), r"params\['thresholds'\]\[0\]",
         None, "thresholds"),
        (dict(params={"thresholds": [[np.nan, -40.0], [-30.0]]}), "padding after the last", None,
         "thresholds"),
        (dict(params={"thresholds": [[-40.0], [-30.0], [-20.0]]}), "one list or 2 lists", None,
         "thresholds"),
        (dict(params={"thresholds": [["x"], ["y"]]}), "one list of numbers or one", None,
         "thresholds"),
        (dict(params={"sigma_db": "six"}), "array of 2 numbers", None, "sigma_db"),
    ],
)  # fmt: skip
def test_bad_node_and_parameter_arrays_name_the_array_and_index(kwargs, match, node, param):
    with pytest.raises(InvalidNetworkError, match=match) as info:
        _net(**kwargs)
    assert info.value.node == node and info.value.param == param


def test_a_singular_anchor_covariance_is_refused_when_read():
    C = np.full((3, 2, 2), np.nan)
    C[1] = [[1.0, 1.0], [1.0, 1.0]]  # semidefinite: a direction known exactly
    net = _net(pos_sigma=C)
    with pytest.raises(InvalidNetworkError, match=r"pos_sigma\[1\].*'b'.*singular") as info:
        crlb.network_bounds(net, crlb.Gaussian(1.0))
    assert info.value.node == "b"
    extract_links(net)  # without nuisance the anchor is exact, as for a graph


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(pos_sigma=[1e200, 0.0, np.nan]), r"pos_sigma\[0\].*exceeds the float range"),
        (dict(prior_sigma=[np.nan, np.nan, 1e200]), r"prior_sigma\[2\].*exceeds the float"),
        (dict(pos_sigma=[1e-160, 0.0, np.nan]), r"pos_sigma\[0\].*too small to invert"),
        (dict(prior_sigma=[np.nan, np.nan, 1e-200]), r"prior_sigma\[2\].*too small to invert"),
    ],
)
def test_extreme_deviations_are_refused_without_warnings(kwargs, match):
    with pytest.raises(InvalidNetworkError, match=match):
        crlb.network_bounds(_net(**kwargs), crlb.Gaussian(1.0))


def test_a_covariance_at_the_float_limit_is_an_anchor_almost_unknown():
    # 1e308 m^2 is a float: the anchor is then nearly a free agent, so u slides along its link
    net = _net(pos_sigma=_first([[1e308, 0.0], [0.0, 1e308]]))
    b = crlb.network_bounds(net, crlb.Gaussian(1.0), allow_singular=True)
    assert not b.localizable[0] and b.uncertain_anchors == ("a",)


def test_bad_quantizer_values_name_the_edge_and_the_row():
    base = dict(modality="qrss", params={"thresholds": [[-40.0, -30.0], [-30.0, -30.0]]})
    with pytest.raises(InvalidNetworkError, match=r"level that can never occur.*edges\[1\], "
                       r"params\['thresholds'\]\[1\]") as info:  # fmt: skip
        crlb.fisher_matrix(_net(**base), None)
    assert info.value.edge == ("u", "b")
    with pytest.raises(InvalidNetworkError, match=r"needs the list attribute 'thresholds'"):
        crlb.fisher_matrix(_net(modality="qrss"), None)
    with pytest.raises(InvalidNetworkError, match=r"at least one threshold.*params\['thresh"):
        crlb.fisher_matrix(_net(modality="qrss", params={"thresholds": [[-40.0], []]}), None)
    with pytest.raises(InvalidNetworkError, match=r"needs a 'threshold'.*edges\[0\]"):
        crlb.fisher_matrix(_net(modality="proximity"), None)
    bad_sigma = dict(modality="qrss", params={"thresholds": (-40.0,), "sigma_db": [4.0, 0.0]})
    with pytest.raises(InvalidNetworkError, match=r"sigma_db must be > 0.*params\['sigma_db'\]\[1"):
        crlb.fisher_matrix(_net(**bad_sigma), None)


def test_pseudorange_errors_are_the_graphs():
    with pytest.raises(InvalidNetworkError, match=r"\(edges\[0\]\).*joins two anchors") as info:
        crlb.network_bounds(
            _net(edges=[[0, 1], [2, 1]], modality=["pseudorange", "range"]), crlb.Gaussian(1.0)
        )
    assert info.value.edge == ("a", "b")
    two_agents = _net(anchor=[True, False, False], modality="pseudorange")
    with pytest.raises(InvalidNetworkError, match="joins two agents"):
        crlb.network_bounds(two_agents, crlb.Gaussian(1.0))


def test_an_uncertain_3d_anchor_with_2d_agents_is_refused():
    net = _net(pos=[[0.0, 0.0, 5.0], [10.0, 0.0, 0.0], [3.0, 4.0, 0.0]], dim=2,
               pos_sigma=[1.0, 0.0, np.nan])  # fmt: skip
    with pytest.raises(InvalidNetworkError, match=r"pos_sigma\[0\].*'a'.*3-D anchor"):
        crlb.network_bounds(net, crlb.Gaussian(1.0))


def test_mobile_bounds_read_the_priors_of_array_steps_as_of_graphs():
    steps = []
    for t in range(3):
        G = crlb.random_network(6, 3, radius=0.5, size=1.0, rng=t)
        if t == 0:
            G.nodes[0]["prior_sigma"] = 0.05  # a first fix
        steps.append(G)
    arrays = [ArrayNetwork.from_networkx(G) for G in steps]
    a = crlb.mobile_bounds(arrays, crlb.Gaussian(0.1), sigma_displacement=0.02)
    g = crlb.mobile_bounds(steps, crlb.Gaussian(0.1), sigma_displacement=0.02)
    _close(a.full_rmse, g.full_rmse)
    _close(a.causal_rmse, g.causal_rmse)
    plain = [ArrayNetwork.from_networkx(crlb.random_network(6, 3, radius=0.5, size=1.0, rng=t))
             for t in range(3)]  # fmt: skip
    b = crlb.mobile_bounds(plain, crlb.Gaussian(0.1), sigma_displacement=0.02)
    assert np.all(a.full_rmse <= b.full_rmse) and np.any(a.full_rmse < b.full_rmse)  # it is read
    uncertain = ArrayNetwork.from_networkx(_mixed_network(0, matrix_prior=False))
    with pytest.raises(InvalidNetworkError, match="uncertain anchors"):
        crlb.mobile_bounds([uncertain] * 2, crlb.Gaussian(0.1), sigma_displacement=0.02)
