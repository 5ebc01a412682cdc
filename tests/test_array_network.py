"""Networks as arrays: the same links, Fisher matrices and errors as the networkx graph."""

import itertools

import networkx as nx
import numpy as np
import pytest
import scipy.sparse as sp

import crlb
from crlb import ArrayNetwork, array_network, network_from_adjacency, radius_network
from crlb.errors import InvalidNetworkError, InvalidParameterError
from crlb.network import extract_links

# Reordered sums of the same link terms: agreement to a few ulps of the largest entry.
RTOL = 1e-12


def _brute_pairs(P, R, box=None):
    out = set()
    for i, j in itertools.combinations(range(len(P)), 2):
        d = P[i] - P[j]
        if box is not None:
            periodic = np.isfinite(box)
            d[periodic] -= box[periodic] * np.round(d[periodic] / box[periodic])
        if np.sqrt(d @ d) <= R:
            out.add((i, j))
    return out


@pytest.mark.parametrize(
    "dim, torus",
    [(2, None), (3, None), (2, 10.0), (3, 10.0), (2, (10.0, np.inf)), (2, (10.0, 7.0))],
)
def test_kdtree_links_equal_brute_force(dim, torus):
    rng = np.random.default_rng(5)
    P = rng.uniform(0, 10, size=(60, dim))
    if torus is not None and np.ndim(torus):
        P[:, 1] *= 0.7  # inside the 7 m side (and fine for the open axis)
    net = radius_network(P, 2.5, torus=torus)
    box = None if torus is None else np.broadcast_to(np.asarray(torus, float), (dim,))
    assert {tuple(e) for e in net.edges.tolist()} == _brute_pairs(P, 2.5, box)


def test_kdtree_wraps_positions_outside_the_box():
    P = np.array([[-0.5, 0.0], [10.2, 0.0], [25.0, 5.0]])  # -0.5 ~ 9.5, 10.2 ~ 0.2, 25 ~ 5
    net = radius_network(P, 1.0, torus=10.0)
    assert net.edges.tolist() == [[0, 1]]


def test_no_anchor_anchor_links():
    P = np.array([[0.0, 0.0], [1.0, 0.0], [0.5, 0.5]])
    net = radius_network(P, 2.0, anchor=np.array([True, True, False]))
    assert sorted(map(tuple, net.edges.tolist())) == [(0, 2), (1, 2)]


@pytest.mark.parametrize("torus", [False, True])
@pytest.mark.parametrize("dim", [2, 3])
def test_random_network_arrays_and_graph_give_the_same_bounds(dim, torus):
    kw = dict(radius=0.35, size=1.0, dim=dim, torus=torus, rng=11)
    G = crlb.random_network(40, 8, **kw)
    net = crlb.random_network(40, 8, as_arrays=True, **kw)
    assert isinstance(net, ArrayNetwork)
    assert sorted(map(sorted, G.edges())) == sorted(map(sorted, net.edges.tolist()))
    noise = crlb.Gaussian(0.1)
    for sparse in (False, True):
        a = crlb.network_bounds(G, noise, sparse=sparse, allow_singular=True)
        b = crlb.network_bounds(net, noise, sparse=sparse, allow_singular=True)
        np.testing.assert_array_equal(a.localizable, b.localizable)
        np.testing.assert_allclose(b.rmse, a.rmse, rtol=RTOL)
    Fa = crlb.fisher_matrix(G, noise, sparse=True)
    Fb = crlb.fisher_matrix(net, noise, sparse=True)
    assert abs(Fa - Fb).max() <= RTOL * abs(Fa).max()


def test_attributes_classes_modalities_and_satellites():
    """Link classes, RSS with per-edge exponents, and 3-D anchors seen by 2-D agents."""
    G = nx.Graph()
    G.add_node("car1", pos=(0.0, 0.0))
    G.add_node("car2", pos=(5.0, 1.0))
    G.add_node("sat", pos=(1e3, 2e3, 2e4), anchor=True)
    G.add_node("mast", pos=(2.0, -3.0), anchor=True)
    G.add_node("mast2", pos=(-2.0, 4.0), anchor=True)
    G.add_edge("car1", "car2", link_class="veh")
    G.add_edge("car1", "sat", link_class="sat")
    G.add_edge("car2", "sat", link_class="sat")
    G.add_edge("car1", "mast", modality="rss", path_loss_exponent=3.0)
    G.add_edge("car2", "mast2", modality="bearing")
    G.add_edge("car2", "mast", modality="rss")
    noise = {"veh": crlb.Gaussian(0.5), "sat": crlb.Gaussian(3.0), "default": crlb.Gaussian(1.0)}
    net = ArrayNetwork.from_networkx(G)
    assert net.dim == 2 and net.pos.shape == (5, 3)
    np.testing.assert_allclose(
        crlb.fisher_matrix(net, noise), crlb.fisher_matrix(G, noise), rtol=RTOL
    )
    back = net.to_networkx()
    assert list(back.nodes) == list(G.nodes)
    assert back.nodes["car1"]["pos"] == (0.0, 0.0) and back.nodes["sat"]["anchor"] is True
    assert back.edges["car1", "mast"] == {"modality": "rss", "path_loss_exponent": 3.0}
    assert back.edges["car1", "sat"] == {"link_class": "sat"}
    np.testing.assert_allclose(
        crlb.fisher_matrix(back, noise), crlb.fisher_matrix(G, noise), rtol=RTOL
    )
    again = ArrayNetwork.from_networkx(back)
    for name in ("pos", "anchor", "edges", "class_code", "modality_code"):
        np.testing.assert_array_equal(getattr(again, name), getattr(net, name))
    assert again.labels == net.labels and again.link_class == net.link_class


def test_round_trip_through_networkx_keeps_everything_crlb_reads():
    net = radius_network(
        np.random.default_rng(2).uniform(0, 10, (30, 2)),
        3.0,
        anchor=np.arange(30) < 5,
        torus=(10.0, np.inf),
    )
    G = net.to_networkx()
    assert G.graph["torus"] == (10.0, np.inf)
    again = ArrayNetwork.from_networkx(G)
    np.testing.assert_array_equal(again.pos, net.pos)
    np.testing.assert_array_equal(again.anchor, net.anchor)
    assert {tuple(e) for e in again.edges.tolist()} == {tuple(e) for e in net.edges.tolist()}
    np.testing.assert_array_equal(again.torus, net.torus)
    assert crlb.agents(net) == crlb.agents(G) and crlb.anchors(net) == crlb.anchors(G)


def test_multigraph_repeated_measurements():
    P = [[0.0, 0.0], [3.0, 4.0], [6.0, 0.0]]
    E = [[1, 0], [1, 0], [1, 2]]
    with pytest.raises(InvalidNetworkError, match="appears twice") as info:
        array_network(P, E, anchor=[True, False, True])
    assert info.value.edge == (0, 1)
    net = array_network(P, E, anchor=[True, False, True], multigraph=True)
    G = net.to_networkx()
    assert G.is_multigraph() and G.number_of_edges() == 3
    np.testing.assert_allclose(
        crlb.fisher_matrix(net, crlb.Gaussian(1.0)), crlb.fisher_matrix(G, crlb.Gaussian(1.0))
    )


def test_adjacency_gives_the_radius_links():
    rng = np.random.default_rng(4)
    P = rng.uniform(0, 10, (50, 2))
    net = radius_network(P, 2.0)
    n = len(P)
    i, j = net.edges.T
    A = sp.csr_array((np.ones(2 * len(i)), (np.r_[i, j], np.r_[j, i])), shape=(n, n))
    adj = network_from_adjacency(P, A)
    assert {tuple(e) for e in adj.edges.tolist()} == {tuple(e) for e in net.edges.tolist()}


def test_labels_name_nodes_in_results_and_errors():
    P = [[0.0, 0.0], [1.0, 0.0], [1.0, 0.0]]
    net = array_network(P, [[0, 1], [0, 2]], anchor=[True, False, False], labels=["a", "u", "v"])
    assert crlb.agents(net) == ["u", "v"]
    net2 = array_network(P, [[0, 1], [1, 2]], anchor=[True, False, False], labels=["a", "u", "v"])
    with pytest.raises(InvalidNetworkError, match="same position") as info:
        extract_links(net2)
    assert info.value.edge == ("u", "v")


@pytest.mark.parametrize(
    "kwargs, match, field",
    [
        (dict(pos=[[0, 0], [1, np.nan]]), "node 1", ("node", 1)),
        (dict(pos=[[0, 0], [1, 2e15]]), "at most 1e\\+15", ("node", 1)),
        (dict(pos=[["a", "b"], ["c", "d"]]), "array of numbers", ("param", "pos")),
        (dict(pos=[[0, 0, 0, 0], [1, 1, 1, 1]]), "shape", ("param", "pos")),
        (dict(anchor=[1, 0]), "booleans", ("param", "anchor")),
        (dict(anchor=[True]), "shape", ("param", "anchor")),
        (dict(edges=[[0, 2]]), "in \\[0, 2\\)", ("param", "edges")),
        (dict(edges=[[0.0, 1.0]]), "integers", ("param", "edges")),
        (dict(edges=[[1, 1]]), "self-loop", ("node", 1)),
        (dict(labels=["x", "x"]), "appears twice", ("node", "x")),
        (dict(labels=["x"]), "1 labels for 2 nodes", ("param", "labels")),
        (dict(link_class=["a", "b"]), "2 values for 1 links", ("param", "link_class")),
        (dict(link_class=[3]), "must be a string", ("param", "link_class")),
        (dict(params={"path_loss_exponent": [np.inf]}), "finite", ("param", "path_loss_exponent")),
        (dict(params={"path_loss_exponent": [1, 2]}), "1 numbers", ("param", "path_loss_exponent")),
        (dict(torus="big"), "torus", None),
        (dict(dim=2, pos=[[0, 0, 0], [1, 1, 5]]), "has a height", ("node", 1)),
        (dict(dim=3), "dim must be", ("param", "dim")),
    ],
)
def test_bad_arrays_are_refused_naming_what(kwargs, match, field):
    args = dict(pos=[[0.0, 0.0], [1.0, 1.0]], edges=[[0, 1]], anchor=[True, False])
    args.update(kwargs)
    pos, edges = args.pop("pos"), args.pop("edges")
    with pytest.raises((InvalidNetworkError, InvalidParameterError), match=match) as info:
        array_network(pos, edges, **args)
    if field is not None:
        assert getattr(info.value, field[0]) == field[1]


def test_errors_of_the_links_stage_match_the_graph():
    net = array_network([[0.0, 0.0], [1.0, 1.0]], [[0, 1]], anchor=[True, False], modality="sonar")
    with pytest.raises(InvalidNetworkError, match="unknown modality 'sonar'"):
        crlb.fisher_matrix(net, crlb.Gaussian(1.0))
    only_anchors = array_network([[0.0, 0.0], [1.0, 1.0]], [[0, 1]], anchor=[True, True])
    with pytest.raises(InvalidNetworkError, match="no agents"):
        crlb.network_bounds(only_anchors, crlb.Gaussian(1.0))


def test_results_are_read_only():
    net = radius_network([[0.0, 0.0], [1.0, 0.0]], 2.0)
    with pytest.raises(ValueError, match="read-only"):
        net.pos[0, 0] = 5.0


def test_radius_and_flags_are_checked():
    with pytest.raises(InvalidParameterError, match="radius"):
        radius_network([[0.0, 0.0]], -1.0)
    with pytest.raises(InvalidParameterError, match="as_arrays"):
        crlb.random_network(5, 1, radius=0.3, size=1.0, as_arrays="yes")
    with pytest.raises(InvalidNetworkError, match="expected a networkx graph or a crlb"):
        extract_links([1, 2])


def test_mobile_bounds_take_array_networks():
    rng = np.random.default_rng(8)
    base = rng.uniform(0, 1, (12, 2))
    steps = []
    for t in range(3):
        P = base + 0.01 * t
        steps.append(radius_network(P, 0.6, anchor=np.arange(12) >= 9))
    graphs = [s.to_networkx() for s in steps]
    kw = dict(sigma_displacement=0.05)
    a = crlb.mobile_bounds(graphs, crlb.Gaussian(0.1), **kw)
    b = crlb.mobile_bounds(steps, crlb.Gaussian(0.1), **kw)
    np.testing.assert_allclose(b.full_rmse, a.full_rmse, rtol=RTOL)
    np.testing.assert_allclose(b.causal_rmse, a.causal_rmse, rtol=RTOL)
