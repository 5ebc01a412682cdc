"""Mobile scenario files (crlb.mobile_files.read_mobile): read and checked as network files are."""

from __future__ import annotations

import json

import networkx as nx
import pytest

from crlb import InvalidNetworkError, InvalidParameterError, read_mobile, write_mobile


def step() -> dict:
    G = nx.Graph()
    G.add_node("car", pos=(0.0, 0.0))
    G.add_node("m", pos=(10.0, 0.0), anchor=True)
    G.add_edge("car", "m")
    return nx.node_link_data(G, edges="edges")


def write(tmp_path, doc) -> str:
    path = tmp_path / "road.json"
    path.write_text(doc if isinstance(doc, str) else json.dumps(doc))
    return str(path)


def test_a_round_trip(tmp_path):
    path = tmp_path / "road.json"
    G = nx.node_link_graph(step(), edges="edges")
    write_mobile(path, [G, G], sigma_ins=1.0, dt=0.1)
    graphs, ins = read_mobile(path)
    assert len(graphs) == 2 and ins == {"sigma_ins": 1.0, "dt": 0.1}
    assert graphs[1].nodes["car"]["pos"] == (0.0, 0.0)


def test_a_bad_graph_is_named_by_its_key_path(tmp_path):
    bad = step()
    bad["nodes"][1]["anchor"] = "false"
    path = write(tmp_path, {"sigma_displacement": 0.5, "graphs": [step(), bad]})
    where = r"road\.json: graphs\[1\]\.nodes\[1\] \(id 'm'\): "
    with pytest.raises(InvalidNetworkError, match=where + "'anchor' must be true or false") as e:
        read_mobile(path)
    assert (e.value.path, e.value.param, e.value.node) == (path, "graphs[1].nodes[1].anchor", "m")


@pytest.mark.parametrize(
    "doc, match",
    [
        ([1, 2], "a mobile scenario is a JSON object with a 'graphs' list"),
        ({"graphs": {"a": 1}}, "a 'graphs' list"),
        ({"graphs": [], "sigma_INS": 1.0}, r"unknown key 'sigma_INS' \(a mobile scenario has"),
        ({"graphs": [1]}, r"graphs\[0\]: a node-link document is a JSON object, got 1"),
    ],
)
def test_malformed_documents(tmp_path, doc, match):
    path = write(tmp_path, doc)
    with pytest.raises(InvalidNetworkError, match=match) as e:
        read_mobile(path)
    assert e.value.path == path


@pytest.mark.parametrize(
    "ins, match",
    [
        ({"sigma_ins": "1.0", "dt": 0.1}, "sigma_ins must be a number"),
        ({"sigma_ins": True, "dt": 0.1}, "sigma_ins must be a number"),
        ({"sigma_ins": None, "dt": 0.1}, "needs sigma_ins"),
        ({"sigma_displacement": -1.0}, "sigma_displacement must be"),
        ({"sigma_displacement": 0.5, "dt": 0.1}, "not both"),
    ],
)
def test_ins_values_are_numbers_checked_at_read(tmp_path, ins, match):
    path = write(tmp_path, {"graphs": [step()], **ins})
    with pytest.raises(InvalidParameterError, match=f"^{path}: .*{match}") as e:
        read_mobile(path)
    assert e.value.path == path


def test_unreadable_files(tmp_path):
    p = tmp_path / "road.json"
    p.write_bytes(b"\xff\xfe{}")
    with pytest.raises(InvalidNetworkError, match="not UTF-8 text") as e:
        read_mobile(p)
    assert (e.value.line, e.value.column) == (1, 1)
    p.write_text('{"graphs": ' + "[" * 50_000 + "]" * 50_000 + "}")
    with pytest.raises(InvalidNetworkError, match="nested too deeply"):
        read_mobile(p)
    with pytest.raises(InvalidNetworkError, match="is a directory"):
        read_mobile(tmp_path)


def test_a_scenario_file_with_pseudoranges_and_its_clock_noise(tmp_path):
    import numpy as np

    import crlb
    from crlb.mobile_files import run_mobile

    G = nx.Graph()
    G.add_node("car", pos=(0.0, 0.0), prior_sigma=5.0)
    for i, p in enumerate([(2e7, 0, 2e7), (-2e7, 0, 2e7), (0, 2e7, 2e7), (0, -2e7, 2e7)]):
        G.add_node(i, pos=p, anchor=True)
        G.add_edge("car", i, modality="pseudorange")
    path = tmp_path / "clock.json"
    crlb.write_mobile(path, [G, G, G], sigma_displacement=0.5, clock_drift_sigma=0.1)
    graphs, ins = crlb.read_mobile(path)
    assert ins == {"sigma_displacement": 0.5, "clock_drift_sigma": 0.1}
    assert graphs[0].nodes["car"]["prior_sigma"] == 5.0
    out = run_mobile(path, crlb.Gaussian(1.0))
    ref = crlb.mobile_bounds([G, G, G], crlb.Gaussian(1.0), **ins)
    np.testing.assert_array_equal(out["full"]["clock_rmse"], ref.full_clock_rmse.tolist())
    other = run_mobile(path, crlb.Gaussian(1.0), clock_drift_sigma=2.0)  # the override wins
    assert other["full"]["clock_rmse"] != out["full"]["clock_rmse"]
    crlb.write_mobile(path, [G, G], sigma_displacement=0.5)
    with pytest.raises(InvalidParameterError, match="give clock_drift_sigma"):
        run_mobile(path, crlb.Gaussian(1.0))
    text = path.read_text().replace(
        '"sigma_displacement"', '"clock_drift_sigma": -1, "sigma_displacement"'
    )
    path.write_text(text)
    with pytest.raises(InvalidParameterError, match="clock_drift_sigma"):
        crlb.read_mobile(path)
