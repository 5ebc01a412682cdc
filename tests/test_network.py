"""Graph conventions, validation errors, random deployments and node-link I/O."""

import json

import networkx as nx
import numpy as np
import pytest

from crlb import InvalidNetworkError, InvalidParameterError, agents, anchors, random_network
from crlb.network import extract_links, read_network, write_network


def small():
    G = nx.Graph()
    G.add_node("a", pos=(0.0, 0.0), anchor=True)
    G.add_node("b", pos=(10.0, 0.0), anchor=True)
    G.add_node(1, pos=(3.0, 4.0))
    G.add_node(2, pos=(6.0, 1.0))
    G.add_edges_from([("a", 1), (1, 2), (2, "b"), ("a", "b")])
    return G


def test_agents_keep_node_order_without_anchors():
    G = small()
    assert agents(G) == [1, 2]
    assert anchors(G) == ["a", "b"]
    links = extract_links(G)
    assert links.agents == (1, 2)
    assert len(links.k) == 3  # the anchor-anchor edge carries no information


def test_anchor_endpoint_goes_second():
    links = extract_links(small())
    assert np.all(links.k >= 0)
    assert (links.m == -1).sum() == 2


@pytest.mark.parametrize(
    "mutate, match",
    [
        (lambda G: G.nodes[1].pop("pos"), "node 1 has no 'pos'"),
        (lambda G: G.nodes[1].update(pos=(np.nan, 0.0)), "node 1: 'pos' is not finite"),
        (lambda G: G.nodes[1].update(pos=(1.0,)), "node 1: 'pos' must have 2 or 3"),
        (lambda G: G.nodes[1].update(pos="xy"), "node 1: 'pos' must be 2 or 3 numbers"),
        (lambda G: G.nodes[2].update(pos=(1.0, 2.0, 3.0)), "same dimension: 1 is 2-D but 2 is 3-D"),
        (lambda G: G.add_edge(1, 1), "self-loop at node 1"),
        (
            lambda G: G.nodes[2].update(pos=(3.0, 4.0)),
            r"edge \(1, 2\): the endpoints are at the same position",
        ),
        (
            lambda G: G.edges[1, 2].update(modality="lidar"),
            r"edge \(1, 2\): unknown modality 'lidar'",
        ),
        (lambda G: G.edges[1, 2].update(link_class=["x"]), r"link_class must be a string"),
        (
            lambda G: G.edges[1, 2].update(modality="rss", path_loss_exponent="big"),
            "path_loss_exponent must be a number",
        ),
    ],
)
def test_bad_networks_name_the_culprit(mutate, match):
    G = small()
    mutate(G)
    with pytest.raises(InvalidNetworkError, match=match):
        extract_links(G)


def test_no_agents():
    G = nx.Graph()
    G.add_node(0, pos=(0, 0), anchor=True)
    with pytest.raises(InvalidNetworkError, match="no agents"):
        extract_links(G)
    with pytest.raises(InvalidNetworkError, match="no agents"):
        extract_links(nx.Graph())


def test_anchor_dimension_rules():
    G = nx.Graph()
    G.add_node("sat", pos=(0.0, 0.0, 2e7), anchor=True)  # 3-D anchor, 2-D agent: allowed
    G.add_node(0, pos=(1.0, 2.0))
    G.add_edge("sat", 0)
    links = extract_links(G)
    assert links.dim == 2 and links.diff.shape == (1, 3)
    np.testing.assert_allclose(links.diff[0], [1.0, 2.0, -2e7])
    H = nx.Graph()
    H.add_node("a", pos=(0.0, 0.0), anchor=True)
    H.add_node(0, pos=(1.0, 2.0, 3.0))
    with pytest.raises(InvalidNetworkError, match="anchor 'a' is 2-D but the agents are 3-D"):
        extract_links(H)


def test_multigraph_keeps_repeated_measurements_and_digraph_each_direction():
    M = nx.MultiGraph(small())
    M.add_edge(1, 2)
    assert len(extract_links(M).k) == 4
    D = nx.DiGraph()
    D.add_node(0, pos=(0.0, 0.0))
    D.add_node(1, pos=(1.0, 0.0))
    D.add_edges_from([(0, 1), (1, 0)])
    assert len(extract_links(D).k) == 2


def test_torus_minimum_image():
    G = nx.Graph(torus=10.0)
    G.add_node(0, pos=(0.5, 5.0))
    G.add_node(1, pos=(9.5, 5.0))
    G.add_edge(0, 1)
    np.testing.assert_allclose(extract_links(G).diff, [[1.0, 0.0]])
    G.graph["torus"] = -1
    with pytest.raises(InvalidNetworkError, match="torus"):
        extract_links(G)


def test_random_network_counts_and_radius():
    G = random_network(50, 10, radius=0.3, size=1.0, rng=5)
    assert agents(G) == list(range(50)) and anchors(G) == list(range(50, 60))
    pos = {n: np.array(d["pos"]) for n, d in G.nodes(data=True)}
    for u, v in G.edges():
        assert np.linalg.norm(pos[u] - pos[v]) <= 0.3
        assert not (G.nodes[u].get("anchor") and G.nodes[v].get("anchor"))
    # every agent pair within the radius is linked
    ag = np.array([pos[i] for i in range(50)])
    d = np.linalg.norm(ag[:, None] - ag[None], axis=-1)
    assert sum(G.has_edge(i, j) for i in range(50) for j in range(i + 1, 50)) == int(
        (np.triu(d <= 0.3, 1)).sum()
    )


def test_random_network_is_reproducible_and_torus_wraps():
    a = random_network(30, 3, radius=0.2, size=1.0, rng=11)
    b = random_network(30, 3, radius=0.2, size=1.0, rng=11)
    assert list(a.edges) == list(b.edges)
    T = random_network(200, 0, radius=0.1, size=1.0, torus=True, rng=2)
    S = random_network(200, 0, radius=0.1, size=1.0, torus=False, rng=2)
    assert T.graph["torus"] == 1.0 and T.number_of_edges() > S.number_of_edges()
    assert np.all(np.linalg.norm(extract_links(T).diff, axis=1) <= 0.1 + 1e-12)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"n_agents": 0}, "n_agents must be an integer >= 1"),
        ({"n_anchors": -1}, "n_anchors must be an integer >= 0"),
        ({"radius": 0.0}, "radius must be a positive"),
        ({"size": float("inf")}, "size must be a positive"),
        ({"dim": 4}, "dim must be 2 or 3"),
    ],
)
def test_random_network_rejects_bad_parameters(kwargs, match):
    args = {"n_agents": 5, "n_anchors": 2, "radius": 1.0, "size": 2.0, **kwargs}
    with pytest.raises(InvalidParameterError, match=match):
        random_network(**args)


def test_node_link_round_trip(tmp_path):
    G = small()
    G.edges[1, 2]["link_class"] = "veh"
    path = tmp_path / "net.json"
    write_network(G, path)
    H = read_network(path)
    assert list(H.nodes) == list(G.nodes) and H.nodes[1]["pos"] == (3.0, 4.0)
    assert H.edges[1, 2]["link_class"] == "veh"


def test_read_accepts_links_key_and_reports_bad_json(tmp_path):
    G = small()
    data = nx.node_link_data(G, edges="links")
    p = tmp_path / "old.json"
    p.write_text(json.dumps(data))
    assert read_network(p).number_of_edges() == 4
    bad = tmp_path / "bad.json"
    bad.write_text('{"nodes": [\n  {"id": 1,}\n]}')
    with pytest.raises(InvalidNetworkError, match="line 2"):
        read_network(bad)
    other = tmp_path / "other.json"
    other.write_text('{"a": 1}')
    with pytest.raises(InvalidNetworkError, match="not a networkx node-link"):
        read_network(other)


def test_ring_road_wraps_in_plane_links_only():
    inf = float("inf")
    G = nx.Graph(torus=(100.0, inf))
    G.add_node(0, pos=(1.0, 0.0))
    G.add_node(1, pos=(99.0, 4.0))
    G.add_node("sat", pos=(-2e6, 1e6, 2e7), anchor=True)
    G.add_node("mast", pos=(97.0, 8.0), anchor=True)
    G.add_edges_from([(0, 1), (0, "sat"), (0, "mast")])
    links = extract_links(G)
    np.testing.assert_allclose(links.diff[0], [2.0, -4.0, 0.0])  # wrapped along the road only
    np.testing.assert_allclose(links.diff[1], [1.0 + 2e6, -1e6, -2e7])  # satellite: not wrapped
    np.testing.assert_allclose(links.diff[2], [4.0, -8.0, 0.0])  # in-plane anchor: wrapped


def test_missing_file_is_a_clear_error(tmp_path):
    with pytest.raises(InvalidNetworkError, match=r"nope\.json: no such file"):
        read_network(tmp_path / "nope.json")


def _set_fields(exc) -> dict:
    return {k: v for k, v in exc.fields.items() if v is not None}


@pytest.mark.parametrize(
    "mutate, fields",
    [
        (lambda G: G.nodes[1].pop("pos"), {"node": 1, "param": "pos"}),
        (lambda G: G.nodes[1].update(pos=(np.nan, 0.0)), {"node": 1, "param": "pos"}),
        (lambda G: G.nodes[1].update(pos=(0.0, np.inf, 0.0)), {"node": 1, "param": "pos"}),
        (lambda G: G.nodes[1].update(pos=(1.0,)), {"node": 1, "param": "pos"}),
        (lambda G: G.nodes[1].update(pos="xy"), {"node": 1, "param": "pos"}),
        (lambda G: G.nodes[2].update(pos=(1.0, 2.0, 3.0)), {"node": 2}),
        (lambda G: G.add_edge(1, 1), {"node": 1, "edge": (1, 1)}),
        (lambda G: G.nodes[2].update(pos=(3.0, 4.0)), {"edge": (1, 2)}),
        (lambda G: G.edges[1, 2].update(modality="lidar"), {"edge": (1, 2), "param": "modality"}),
        (
            lambda G: G.edges[1, 2].update(link_class=["x"]),
            {"edge": (1, 2), "param": "link_class"},
        ),
        (
            lambda G: G.edges[1, 2].update(modality="rss", path_loss_exponent="big"),
            {"edge": (1, 2), "param": "path_loss_exponent"},
        ),
        (
            lambda G: G.edges[1, 2].update(modality="rss", path_loss_exponent=np.inf),
            {"edge": (1, 2), "param": "path_loss_exponent"},
        ),
        (lambda G: G.graph.update(torus=-1.0), {"param": "torus"}),
    ],
)
def test_bad_networks_carry_the_culprit_as_fields(mutate, fields):
    G = small()
    mutate(G)
    with pytest.raises(InvalidNetworkError) as exc:
        extract_links(G)
    assert _set_fields(exc.value) == fields


def test_the_node_field_is_the_label_in_the_graph():
    G = nx.Graph()
    G.add_node("a", pos=(0.0, 0.0), anchor=True)
    G.add_node("car")
    G.add_edge("a", "car")
    with pytest.raises(InvalidNetworkError, match="node 'car' has no 'pos'") as exc:
        extract_links(G)
    assert exc.value.node == "car"
    H = nx.Graph()
    H.add_node("a", pos=(0.0, 0.0), anchor=True)
    H.add_node(0, pos=(1.0, 2.0, 3.0))
    with pytest.raises(InvalidNetworkError) as exc:
        extract_links(H)
    assert exc.value.node == "a"


def test_read_network_errors_carry_path_line_and_column(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text('{"nodes": [\n  {"id": 1,}\n]}')
    with pytest.raises(InvalidNetworkError, match=r"line 2 column 12") as exc:
        read_network(bad)
    assert _set_fields(exc.value) == {"path": str(bad), "line": 2, "column": 12}
    other = tmp_path / "other.json"
    other.write_text('{"a": 1}')
    with pytest.raises(InvalidNetworkError) as exc:
        read_network(other)
    assert _set_fields(exc.value) == {"path": str(other)}
    with pytest.raises(InvalidNetworkError) as exc:
        read_network(tmp_path / "nope.json")
    assert _set_fields(exc.value) == {"path": str(tmp_path / "nope.json")}


def test_random_network_dim_error_names_the_parameter():
    with pytest.raises(InvalidParameterError, match="dim must be 2 or 3") as exc:
        random_network(5, 2, radius=1.0, size=2.0, dim=4)
    assert exc.value.param == "dim"


# ------------------------------------------------------------------ node-link files (issue 11)


def doc(**over) -> dict:
    """A valid node-link document of small() (anchors a, b; agents 1, 2)."""
    data = nx.node_link_data(small(), edges="edges")
    data.update(over)
    return data


def read_doc(tmp_path, data, name="net.json"):
    path = tmp_path / name
    path.write_text(data if isinstance(data, str) else json.dumps(data))
    return path, read_network(path)


def refused(tmp_path, data, match) -> InvalidNetworkError:
    path = tmp_path / "net.json"
    path.write_text(data if isinstance(data, str) else json.dumps(data))
    with pytest.raises(InvalidNetworkError, match=match) as exc:
        read_network(path)
    assert exc.value.path == str(path) and str(exc.value).startswith(str(path))
    return exc.value


@pytest.mark.parametrize(
    "over, match, param",
    [
        ({"nodes": [1, 2]}, r"nodes\[0\]: a node is an object with an 'id', got 1", "nodes[0]"),
        ({"graph": [1, 2]}, r"graph: graph attributes must be an object, got \[1, 2\]", "graph"),
        ({"graph": {"torus": "abc"}}, r"graph\.torus: .*must be positive side", "graph.torus"),
        ({"graph": {"torus": True}}, r"graph\.torus: .*got True", "graph.torus"),
        ({"graph": {"torus": [1, 2, 3, 4]}}, r"graph\.torus", "graph.torus"),
        ({"edges": {"source": 1}}, r"edges: must be a list", "edges"),
        ({"nodes": "a,b"}, r"nodes: must be a list", "nodes"),
        ({"directed": "yes"}, r"directed: must be true or false", "directed"),
        ({"multigraph": 1}, r"multigraph: must be true or false", "multigraph"),
        ({"links": []}, r"both 'edges' and 'links'", None),
        ({"Nodes": []}, r"unknown key 'Nodes'", None),
    ],
)
def test_parts_of_the_wrong_type_name_the_file_and_the_key(tmp_path, over, match, param):
    exc = refused(tmp_path, doc(**over), match)
    assert exc.param == param


@pytest.mark.parametrize(
    "edge, match, param",
    [
        ({"source": None, "target": 1}, r"edges\[0\]\.source: must be the id of a node, got None",
         "edges[0].source"),
        ({"target": 1}, r"edges\[0\]: an edge needs a 'source'", "edges[0]"),
        ({"source": 1, "target": 99}, r"edges\[0\]\.target: 99 is not the id of any node",
         "edges[0].target"),
        ({"source": 1, "target": {"id": 2}}, r"edges\[0\]\.target: must be the id",
         "edges[0].target"),
        ({"source": 1, "target": 1}, r"edges\[0\] \(1, 1\): a self-loop", "edges[0]"),
        ({"source": 1, "target": 2, "link_class": 3}, r"link_class must be a string, got 3",
         "edges[0].link_class"),
        ({"source": 1, "target": 2, "modality": ["rss"]}, r"modality must be a string",
         "edges[0].modality"),
        ({"source": 1, "target": 2, "path_loss_exponent": "2"}, "path_loss_exponent must be a num",
         "edges[0].path_loss_exponent"),
        ({"source": 1, "target": 2, "path_loss_exponent": True}, "path_loss_exponent must be a num",
         "edges[0].path_loss_exponent"),
    ],
)  # fmt: skip
def test_bad_edges_name_the_edge_index_and_key(tmp_path, edge, match, param):
    exc = refused(tmp_path, doc(edges=[edge]), match)
    assert exc.param == param


@pytest.mark.parametrize(
    "attrs, match",
    [
        ({"anchor": "false"}, r"'anchor' must be true or false \(a JSON boolean\), got 'false'"),
        ({"anchor": 0}, r"'anchor' must be true or false .*got 0"),
        ({"anchor": 1}, r"'anchor' must be true or false .*got 1"),
        ({"anchor": None}, r"'anchor' must be true or false .*got None"),
        ({"pos": [True, False]}, r"'pos' must hold numbers, got True \(a bool\)"),
        ({"pos": ["1.5", 2.0]}, r"'pos' must hold numbers, got '1\.5' \(a string: numbers are"),
        ({"pos": [1.0, None]}, r"'pos' must hold numbers, got None"),
        ({"pos": [1e16, 0.0]}, r"'pos' is beyond 1e\+15 m"),
        ({"pos": [10**400, 0]}, r"'pos' is not finite"),
        ({"pos": [float("nan"), 0.0]}, r"'pos' is not finite"),
        ({"pos": 3.0}, r"'pos' must be 2 or 3 numbers, got 3\.0"),
        ({"pos": [1.0]}, r"'pos' must have 2 or 3 coordinates, got 1"),
    ],
)
def test_node_attributes_follow_the_rule_for_types(tmp_path, attrs, match):
    data = doc()
    data["nodes"][2].update(attrs)  # node 1 (an agent)
    exc = refused(tmp_path, data, r"nodes\[2\] \(id 1\): " + match)
    assert exc.node == 1 and exc.param == f"nodes[2].{next(iter(attrs))}"


def test_the_silent_garbage_of_issue_11_is_refused(tmp_path):
    """Each was accepted: "anchor": "false" an anchor, pos [true, false] (1, 0), an id replaced."""
    data = doc()
    data["nodes"][2]["anchor"] = "false"
    refused(tmp_path, data, "'anchor' must be true or false")
    data = doc()
    data["nodes"][2]["pos"] = [True, False]
    refused(tmp_path, data, "'pos' must hold numbers")
    data = doc()
    data["nodes"].append({"id": 1, "pos": [50.0, 50.0]})
    exc = refused(tmp_path, data, r"nodes\[4\]\.id: a second node with the id 1 \(the first is "
                  r"nodes\[2\]\); node ids must be unique")  # fmt: skip
    assert exc.node == 1 and exc.param == "nodes[4].id"


@pytest.mark.parametrize("bad", [None, True, 1.5, {"a": 1}, [[[[[[[[[1]]]]]]]]]])
def test_node_ids_are_strings_integers_or_arrays_of_them(tmp_path, bad):
    data = doc()
    data["nodes"][0]["id"] = bad
    refused(tmp_path, data, r"nodes\[0\]\.id: a node id must be a string, an integer or an array")


def test_tuple_ids_round_trip(tmp_path):
    G = nx.Graph()
    G.add_node((0, 0), pos=(0.0, 0.0), anchor=True)
    G.add_node((0, 1), pos=(0.0, 1.0))
    G.add_edge((0, 1), (0, 0))
    path = tmp_path / "grid.json"
    write_network(G, path)
    H = read_network(path)
    assert list(H.nodes) == [(0, 0), (0, 1)] and H.has_edge((0, 0), (0, 1))


def test_a_pair_linked_twice_needs_a_multigraph(tmp_path):
    edges = [{"source": 1, "target": 2}, {"source": 2, "target": 1, "link_class": "veh"}]
    twice = r"edges\[1\] \(2, 1\): the pair is linked twice, also by edges\[0\] "
    exc = refused(
        tmp_path, doc(edges=edges), twice + r"\(a repeated measurement needs \"multigraph"
    )
    assert exc.edge == (2, 1) and exc.param == "edges[1]"
    _, D = read_doc(tmp_path, doc(edges=edges, directed=True))  # directed: two measurements
    assert D.number_of_edges() == 2
    _, M = read_doc(tmp_path, doc(edges=edges, multigraph=True))
    assert M.number_of_edges() == 2 and len(extract_links(M).k) == 2
    keyed = [{"source": 1, "target": 2, "key": "a"}, {"source": 2, "target": 1, "key": "a"}]
    refused(tmp_path, doc(edges=keyed, multigraph=True), r"the pair \(key 'a'\) is linked twice")
    mixed = [{"source": 1, "target": 2}, {"source": 1, "target": 2, "key": 0}]
    refused(tmp_path, doc(edges=mixed, multigraph=True), r"\(key 0\) is linked twice")


def test_the_old_links_key_and_the_multigraph_keys_of_networkx_are_read(tmp_path):
    M = nx.MultiGraph(small())
    M.add_edge(1, 2)
    M.add_edge(1, 2, key="x", modality="range")
    path = tmp_path / "multi.json"
    path.write_text(json.dumps(nx.node_link_data(M, edges="links")))
    H = read_network(path)
    assert sorted(H.edges(keys=True), key=str) == sorted(M.edges(keys=True), key=str)


def test_a_mistyped_graph_from_python_is_refused_too():
    G = small()
    G.nodes[1]["anchor"] = "false"
    with pytest.raises(InvalidNetworkError, match=r"node 1: 'anchor' must be true or false") as e:
        extract_links(G)
    assert (e.value.node, e.value.param) == (1, "anchor")
    with pytest.raises(InvalidNetworkError, match="'anchor' must be true or false"):
        agents(G)
    G.nodes[1]["anchor"] = 1
    with pytest.raises(InvalidNetworkError, match="'anchor' must be true or false"):
        anchors(G)
    G.nodes[1]["anchor"] = np.False_  # numpy booleans are booleans
    assert agents(G) == [1, 2]
    for pos, match in (
        ((True, False), "'pos' must hold numbers"),
        (("1.5", 2.0), "'pos' must hold numbers"),
        (np.array(["1", "2"]), "'pos' must hold numbers"),
        (np.array([True, False]), "'pos' must hold numbers"),
        ((2e15, 0.0), "beyond 1e"),
    ):
        H = small()
        H.nodes[2]["pos"] = pos
        with pytest.raises(InvalidNetworkError, match=match):
            extract_links(H)
    H = small()
    H.nodes[2]["pos"] = np.array([6, 1])  # numpy numbers are numbers
    assert extract_links(H).agent_pos.tolist() == [[3.0, 4.0], [6.0, 1.0]]


@pytest.mark.parametrize("torus", [True, "abc", [10.0, "x"], 0.0, 1e300, 1e-300, [1.0] * 4])
def test_a_torus_from_python_follows_the_rule(torus):
    G = small()
    G.graph["torus"] = torus
    with pytest.raises(InvalidNetworkError, match="torus") as e:
        extract_links(G)
    assert e.value.param == "torus"


def test_a_link_class_is_a_string():
    G = small()
    G.edges[1, 2]["link_class"] = 1
    with pytest.raises(InvalidNetworkError, match=r"edge \(1, 2\): link_class must be a string"):
        extract_links(G)


def test_random_network_sizes_stay_within_the_coordinate_range():
    with pytest.raises(InvalidParameterError, match=r"size must be at most 1e\+15") as e:
        random_network(5, 2, radius=1.0, size=1e300)
    assert e.value.param == "size"


@pytest.mark.parametrize(
    "content, match",
    [
        (b"\x89PNG\r\n\x1a\n\x00\x00", r"line 1 column 1: not UTF-8 text: byte 0x89 at offset 0"),
        ('{"nodes": [{"id": "caf\xe9"}]}'.encode("latin-1"), r"line 1 column 23: not UTF-8 text"),
        (("[" * 100_000 + "]" * 100_000).encode(), "nested too deeply to parse"),
        (b'{"nodes": [], "edges": [], "edges": []}', "the key 'edges' appears twice"),
    ],
)
def test_malformed_files_give_one_line_errors_on_the_command_line(tmp_path, capsys, content, match):
    from crlb.cli import main

    path = tmp_path / "net.json"
    path.write_bytes(content)
    assert main(["bound", str(path), "--alpha", "0.5", "--sigma", "1", "--tau", "5"]) == 1
    err = capsys.readouterr().err
    assert err.startswith(f"crlb bound: error: {path}: ") and len(err.splitlines()) == 1
    with pytest.raises(InvalidNetworkError, match=match):
        read_network(path)


def test_a_directory_or_a_missing_file(tmp_path):
    with pytest.raises(InvalidNetworkError, match="is a directory, not a file") as e:
        read_network(tmp_path)
    assert e.value.path == str(tmp_path)
    with pytest.raises(InvalidNetworkError, match=r"nope\.json: no such file"):
        read_network(tmp_path / "nope.json")


def test_a_huge_value_is_not_echoed_whole(tmp_path):
    data = doc()
    data["nodes"][2]["pos"] = "x" * 5_000_000
    exc = refused(tmp_path, data, r"'pos' must be 2 or 3 numbers, got 'xxx.*' \(5000000 char")
    assert len(str(exc)) < 300


def test_the_garbage_collector_is_restored_after_reading(tmp_path):
    import gc

    data = doc()
    data["nodes"][2]["pos"] = [True, False]
    refused(tmp_path, data, "'pos' must hold numbers")
    assert gc.isenabled()
    read_doc(tmp_path, doc())
    assert gc.isenabled()
    gc.disable()
    try:
        read_doc(tmp_path, doc())
        assert not gc.isenabled()  # left as the caller had it
    finally:
        gc.enable()
