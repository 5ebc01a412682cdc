"""``crlb bound`` with clock biases, uncertain anchors and priors read from node-link JSON."""

import json

import networkx as nx
import pytest

from crlb import Gaussian, network_bounds, write_network

from . import run


def _network() -> nx.Graph:
    G = nx.Graph()
    G.add_node("u", pos=(0.0, 0.0), prior_sigma=[[4.0, 0.0], [0.0, 9.0]])
    G.add_node("v", pos=(3.0, 1.0))
    for i, p in enumerate([(10.0, 0.0), (0.0, 10.0), (-10.0, 0.0), (0.0, -10.0)]):
        G.add_node(f"a{i}", pos=p, anchor=True)
        G.add_edge("u", f"a{i}", modality="pseudorange")
        G.add_edge("v", f"a{i}")
    G.nodes["a1"]["pos_sigma"] = [[0.25, 0.1], [0.1, 0.5]]
    G.nodes["a3"]["pos_sigma"] = 0.3
    return G


def test_bound_reads_the_new_attributes(tmp_path, capsys):
    G = _network()
    path = tmp_path / "net.json"
    write_network(G, path)
    noise = tmp_path / "noise.toml"
    noise.write_text('[default]\ntype = "gaussian"\nsigma = 0.5\n')
    code, out, _ = run(capsys, "bound", str(path), "--noise-file", str(noise), "--json")
    assert code == 0
    data = json.loads(out)
    ref = network_bounds(G, Gaussian(0.5))
    assert data["rmse"] == pytest.approx(ref.rmse.tolist(), rel=1e-12)
    assert data["clock_rmse"][0] == pytest.approx(ref.clock_rmse[0], rel=1e-12)
    assert data["clock_rmse"][1] is None
    assert data["uncertain_anchors"] == ["a1", "a3"]
    assert data["anchor_rmse"] == pytest.approx(ref.anchor_rmse.tolist(), rel=1e-12)
    code, out, _ = run(capsys, "bound", str(path), "--noise-file", str(noise))
    assert code == 0 and "clock RMSE bound" in out and "uncertain anchor" in out


def test_bound_names_a_bad_covariance_in_the_file(tmp_path, capsys):
    data = nx.node_link_data(_network(), edges="edges")
    data["nodes"][3]["pos_sigma"] = [[1.0, 2.0], [2.0, 1.0]]
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(data))
    code, _, err = run(capsys, "bound", str(path))
    assert code == 1 and "nodes[3]" in err and "semidefinite" in err and "Traceback" not in err
