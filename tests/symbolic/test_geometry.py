"""Symbolic F_G (crlb.symbolic.geometry): agreement with the numeric core, the paper's
angle form of the proof of Theorem 1, lambdified batches, and input errors."""

import networkx as nx
import numpy as np
import pytest
import sympy as sp

import crlb
from crlb.errors import InvalidNetworkError, InvalidParameterError
from crlb.symbolic.geometry import (
    angle_symbols,
    geometry_matrix,
    lambdify_geometry,
    link_functions,
    paper_geometry_matrix,
    position_symbols,
)

# Both sides evaluate the same closed forms in float64 (different formulas, a few
# roundings each), so 1e-12 relative to the largest entry is far above rounding and
# far below any modelling difference.
RTOL = 1e-12


def _close(a, b):
    scale = max(np.abs(b).max(), 1.0)
    np.testing.assert_allclose(a, b, rtol=0, atol=RTOL * scale)


def mixed_network(rng, n_agents=4, dim=2):
    """Agents and anchors with range, bearing and RSS links (bearing only in 2-D/3-D xy)."""
    gen = np.random.default_rng(rng)
    G = nx.Graph()
    for k in range(n_agents):
        G.add_node(k, pos=tuple(gen.uniform(-5, 5, dim)))
    for i in range(3):
        G.add_node(f"a{i}", pos=tuple(gen.uniform(-5, 5, dim)), anchor=True)
    mods = ["range", "bearing", "rss"]
    nodes = list(G)
    for u in range(n_agents):
        for v in nodes[u + 1 :]:
            if gen.random() < 0.7:
                m = mods[int(gen.integers(3))]
                G.add_edge(u, v, modality=m, path_loss_exponent=float(gen.uniform(2, 4)))
    return G


def _positions(G):
    return np.array([G.nodes[a]["pos"] for a in crlb.agents(G)])


def _moved(G, P):
    H = G.copy()
    for a, p in zip(crlb.agents(G), P):
        H.nodes[a]["pos"] = tuple(p)
    return H


@pytest.mark.parametrize("seed", range(5))
@pytest.mark.parametrize("dim", [2, 3])
def test_lambdified_matches_numeric_core_on_random_deployments(seed, dim):
    G = mixed_network(seed, dim=dim)
    f = lambdify_geometry(G)
    gen = np.random.default_rng(100 + seed)
    for _ in range(3):
        P = gen.uniform(-5, 5, (4, dim))
        _close(f(P), crlb.geometry_matrix(_moved(G, P)))


def test_batch_evaluation_equals_one_by_one():
    G = mixed_network(7)
    f = lambdify_geometry(G)
    P = np.random.default_rng(3).uniform(-5, 5, (6, 4, 2))
    batch = f(P)
    assert batch.shape == (6, 8, 8)
    for b in range(6):
        _close(batch[b], f(P[b]))


def test_symbolic_matrix_at_graph_positions_matches_core():
    G = mixed_network(11)
    F = geometry_matrix(G)
    pos = position_symbols(G)
    subs = {s: v for a in crlb.agents(G) for s, v in zip(pos[a], G.nodes[a]["pos"])}
    _close(np.array(F.subs(subs).evalf(), dtype=float), crlb.geometry_matrix(G))


def test_two_dimensional_agents_with_three_dimensional_anchor():
    G = nx.Graph()
    G.add_node("car", pos=(1.0, 2.0))
    G.add_node("car2", pos=(-3.0, 0.5))
    G.add_node("sat", pos=(2e3, -1e3, 2e4), anchor=True)
    G.add_node("mast", pos=(0.0, 0.0, 30.0), anchor=True)
    G.add_edges_from([("car", "sat"), ("car", "mast"), ("car2", "sat"), ("car", "car2")])
    _close(lambdify_geometry(G)(_positions(G)), crlb.geometry_matrix(G))


def test_torus_keeps_the_minimum_image():
    G = nx.Graph(torus=10.0)
    G.add_node(0, pos=(0.5, 5.0))
    G.add_node(1, pos=(9.5, 5.2))
    G.add_node("a", pos=(9.0, 9.5), anchor=True)
    G.add_edges_from([(0, 1), (0, "a")])
    _close(lambdify_geometry(G)(_positions(G)), crlb.geometry_matrix(G))


def test_multigraph_and_directed_graph():
    M = nx.MultiGraph()
    M.add_node(0, pos=(0.0, 0.0))
    M.add_node(1, pos=(2.0, 1.0))
    M.add_node("a", pos=(1.0, 3.0), anchor=True)
    M.add_edge(0, 1)
    M.add_edge(0, 1, modality="bearing")
    M.add_edge(0, "a")
    M.add_edge(1, "a", modality="rss")
    _close(lambdify_geometry(M)(_positions(M)), crlb.geometry_matrix(M))
    D = nx.DiGraph()
    D.add_nodes_from(M.nodes(data=True))
    D.add_edges_from([(0, 1), (1, 0), ("a", 1)])
    _close(lambdify_geometry(D)(_positions(D)), crlb.geometry_matrix(D))


def test_link_class_restriction_matches_core():
    G = mixed_network(5)
    for i, (u, v) in enumerate(G.edges):
        G.edges[u, v]["link_class"] = "veh" if i % 2 else "sat"
    for c in ("veh", "sat", "absent"):
        f = lambdify_geometry(G, link_class=c)
        _close(f(_positions(G)), crlb.geometry_matrix(G, link_class=c))


def small_range_network():
    G = nx.Graph()
    G.add_nodes_from(
        [(1, {"pos": (0.0, 0.0)}), (2, {"pos": (2.0, 1.0)}), (3, {"pos": (1.0, -2.0)})]
    )
    G.add_node("a", pos=(0.0, 3.0), anchor=True)
    G.add_node("b", pos=(3.0, -1.0), anchor=True)
    G.add_edges_from([(1, 2), (2, 3), (1, "a"), (2, "a"), (3, "b"), (1, 3)])
    return G


def test_angle_form_equals_paper_entries_exactly():
    G = small_range_network()
    Fa = geometry_matrix(G, form="angles")
    Fp = paper_geometry_matrix(G)
    assert all(sp.simplify(e) == 0 for e in Fa - Fp)
    # the paper's three cases, spelled out for agent 1 (neighbours 2, 3, a)
    c = {k: sp.cos(angle_symbols(1, k)[1]) for k in (2, 3, "a")}
    s = {k: sp.sin(angle_symbols(1, k)[1]) for k in (2, 3, "a")}
    assert sp.simplify(Fa[0, 0] - sum(v**2 for v in c.values())) == 0
    assert sp.simplify(Fa[0, 1] + c[2] ** 2) == 0
    assert sp.simplify(Fa[3, 3] - sum(v**2 for v in s.values())) == 0
    assert sp.simplify(Fa[0, 3] - sum(c[k] * s[k] for k in c)) == 0
    assert sp.simplify(Fa[0, 4] + c[2] * s[2]) == 0


def test_position_form_becomes_angle_form_under_the_paper_substitution():
    """A tree rooted at an anchor: x_k = x_parent + d cos(phi), y_k = y_parent + d sin(phi)."""
    G = nx.Graph()
    G.add_node("a", pos=(0.0, 0.0), anchor=True)
    G.add_nodes_from([(1, {"pos": (1.0, 1.0)}), (2, {"pos": (2.0, 0.0)}), (3, {"pos": (0.0, 2.0)})])
    G.add_edges_from([(1, "a"), (2, 1), (3, 1)])
    pos = position_symbols(G)
    subs = {}
    # (pair, sign): the angle symbol of pair (u, v) describes x_u - x_v = d (cos phi, sin phi)
    for child, parent, pair, sign in (
        (1, "a", (1, "a"), 1),
        (2, 1, (1, 2), -1),
        (3, 1, (1, 3), -1),
    ):
        d, phi = angle_symbols(*pair)
        px, py = (sp.Integer(0), sp.Integer(0)) if parent == "a" else pos[parent]
        subs[pos[child][0]] = px.subs(subs) + sign * d * sp.cos(phi)
        subs[pos[child][1]] = py.subs(subs) + sign * d * sp.sin(phi)
    F = geometry_matrix(G)
    Fa = geometry_matrix(G, form="angles")
    for e, ea in zip(F, Fa):
        diff = sp.trigsimp(sp.expand(e.subs(subs)) - ea)
        assert diff == 0


def test_angle_form_evaluates_to_numeric_core_for_bearing_and_rss():
    G = nx.Graph()
    G.add_nodes_from([(0, {"pos": (0.0, 0.0)}), (1, {"pos": (2.0, 1.0)})])
    G.add_node("a", pos=(-1.0, 2.0), anchor=True)
    G.add_edge(0, 1, modality="bearing")
    G.add_edge(0, "a", modality="rss", path_loss_exponent=3.0)
    G.add_edge(1, "a")
    Fa = geometry_matrix(G, form="angles")
    subs = {}
    for u, v in (((0, 1)), (0, "a"), (1, "a")):
        d, phi = angle_symbols(u, v)
        diff = np.subtract(G.nodes[u]["pos"], G.nodes[v]["pos"])
        subs[d], subs[phi] = float(np.hypot(*diff)), float(np.arctan2(diff[1], diff[0]))
    _close(np.array(Fa.subs(subs).evalf(), dtype=float), crlb.geometry_matrix(G))


def test_fixed_positions_and_symbolic_anchors():
    G = small_range_network()
    t = sp.Symbol("t", real=True)
    F = geometry_matrix(G, fixed={2: (2.0, t)})
    assert F.free_symbols >= {t}
    assert not any(s.name in ("x_2", "y_2") for s in F.free_symbols)
    full = geometry_matrix(G, fixed={1: (0, 0), 2: (2, 1), 3: (1, -2)})
    assert full.free_symbols == set()
    _close(np.array(full.evalf(), dtype=float), crlb.geometry_matrix(G))
    sym = geometry_matrix(G, symbolic_anchors=True)
    pos = position_symbols(G, symbolic_anchors=True)
    back = {pos[a][i]: G.nodes[a]["pos"][i] for a in ("a", "b") for i in range(2)}
    assert all(sp.simplify(e) == 0 for e in sym.subs(back) - geometry_matrix(G))


def test_link_functions_are_the_measurement_models():
    G = mixed_network(2)
    links = crlb.network.extract_links(G)
    pos = position_symbols(G)
    subs = {s: v for a in crlb.agents(G) for s, v in zip(pos[a], G.nodes[a]["pos"])}
    registry = crlb.measurements.default_modalities()
    for i, ((u, v), _, f) in enumerate(link_functions(G)):
        name = links.modality_names[links.modality_code[i]]
        kw = {p: links.params[p][i : i + 1] for p in registry[name].edge_params}
        expected = registry[name].value(links.diff[i : i + 1], **kw)[0]
        assert (u, v) == links.edges[i]
        assert float(f.subs(subs)) == pytest.approx(expected, rel=1e-12)


def test_too_many_agents_is_refused_with_a_pointer_to_the_numeric_core():
    G = crlb.random_network(9, 2, radius=0.5, size=1.0, rng=0)
    with pytest.raises(
        InvalidParameterError, match=r"9 agents.*max_agents=8.*crlb.geometry_matrix"
    ):
        geometry_matrix(G)
    assert geometry_matrix(G, max_agents=9).shape == (18, 18)


def test_input_errors():
    G = small_range_network()
    with pytest.raises(InvalidParameterError, match="no symbolic model for 'tdoa'"):
        geometry_matrix(G, modalities=("range", "tdoa"))
    G.add_edge(3, "a", modality="bearing")
    with pytest.raises(InvalidNetworkError, match=r"edge \(3, 'a'\): modality 'bearing' is not in"):
        geometry_matrix(G, modalities=("range",))
    with pytest.raises(InvalidNetworkError, match="not in modalities"):
        paper_geometry_matrix(G)
    with pytest.raises(InvalidParameterError, match="fixed: node 'zz' is not in the graph"):
        geometry_matrix(G, fixed={"zz": (0, 0)})
    with pytest.raises(InvalidParameterError, match=r"fixed\[1\] must have 2 coordinates"):
        geometry_matrix(G, fixed={1: (0, 0, 0)})
    with pytest.raises(InvalidParameterError, match="numbers or sympy expressions, got 't'"):
        geometry_matrix(G, fixed={1: (0, "t")})
    with pytest.raises(InvalidParameterError, match="form must be"):
        geometry_matrix(G, form="polar")
    with pytest.raises(InvalidParameterError, match="fixed and symbolic_anchors"):
        geometry_matrix(G, form="angles", fixed={1: (0, 0)})
    G3 = mixed_network(1, dim=3)
    with pytest.raises(InvalidParameterError, match="2-D network"):
        geometry_matrix(G3, form="angles")
    f = lambdify_geometry(small_range_network())
    with pytest.raises(InvalidParameterError, match=r"positions must have shape \(\.\.\., 3, 2\)"):
        f(np.zeros((3, 3)))


def test_labels_with_equal_string_forms_are_refused():
    G = nx.Graph()
    G.add_node(1, pos=(0.0, 0.0))
    G.add_node("1", pos=(1.0, 0.0), anchor=True)
    G.add_edge(1, "1")
    with pytest.raises(InvalidNetworkError, match="distinct string forms"):
        geometry_matrix(G)
