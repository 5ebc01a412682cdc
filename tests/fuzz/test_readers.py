"""Fuzz every file reader: any bytes, any JSON value in any position of a node-link document.

The property (see :func:`tests.fuzz._readers.outcome`): a reader returns a
valid result or raises a :class:`crlb.errors.CrlbError` subclass; never another
exception, never a warning. A valid result is one the next step accepts the
same way: a graph that :func:`crlb.network.extract_links` validates (or
refuses with a CrlbError), an almanac whose satellites can be placed.
"""

from __future__ import annotations

import json
from pathlib import Path

import networkx as nx
import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from crlb import read_mobile, read_network
from crlb.cli._design import _points
from crlb.gnss import Almanac, positions, read_yuma
from crlb.network import extract_links
from crlb.network_files import network_from_data
from crlb.noise import NoiseModel, load_noise_file, read_errors
from crlb.vehicular import RunConfig, load_config

from . import _samples
from ._profile import fuzz_settings
from ._readers import JSON_VALUES, dumps, file_bytes, node_link_documents, outcome


def _graph_is_valid(G) -> None:
    assert isinstance(G, nx.Graph)
    outcome(lambda: extract_links(G))


def _almanac_is_valid(alm) -> None:
    assert isinstance(alm, Almanac) and len(alm) > 0
    p = outcome(lambda: positions(alm, int(alm.week[0]), 0.0))
    assert p is None or np.all(np.isfinite(p))


def _check_network(G):
    _graph_is_valid(G)


def _check_mobile(result):
    graphs, ins = result
    assert isinstance(ins, dict)
    for G in graphs:
        _graph_is_valid(G)


def _check_noise(models):
    assert models and all(isinstance(m, NoiseModel) for m in models.values())


def _check_config(cfg):
    assert isinstance(cfg, RunConfig)


def _check_points(P):
    assert P.ndim == 2 and P.shape[1] == 2 and np.all(np.isfinite(P))


ERRORS_CSV = b"error_m,los\n0.12,1\n3.80,0\n-0.4,los\n2.2,nlos\n"


def _check_errors(result) -> None:
    errors, labels = result
    assert errors.ndim == 1 and errors.size >= 1 and np.isfinite(errors).all()
    assert labels is None or (labels.dtype == bool and labels.shape == errors.shape)


READERS = {
    "network": (".json", _samples.NETWORK, read_network, _check_network),
    "mobile": (".json", _samples.MOBILE, read_mobile, _check_mobile),
    "noise-toml": (".toml", _samples.NOISE_TOML, load_noise_file, _check_noise),
    "noise-json": (".json", _samples.NOISE_JSON, load_noise_file, _check_noise),
    "config-toml": (".toml", _samples.CONFIG_TOML, load_config, _check_config),
    "config-json": (".json", _samples.CONFIG_JSON, load_config, _check_config),
    "config-yaml": (".yaml", _samples.CONFIG_YAML, load_config, _check_config),
    "yuma": (".alm", _samples.YUMA, read_yuma, _almanac_is_valid),
    "points": (".json", _samples.POINTS, lambda p: _points(str(p), "--anchors"), _check_points),
    "errors-csv": (".csv", ERRORS_CSV, read_errors, _check_errors),
}


@pytest.fixture(scope="module")
def folder(tmp_path_factory) -> Path:
    return tmp_path_factory.mktemp("fuzz_readers")


@pytest.mark.parametrize("name", sorted(READERS))
def test_the_samples_are_valid(name, folder):
    suffix, sample, read, check = READERS[name]
    path = folder / f"sample{suffix}"
    path.write_bytes(sample)
    check(read(path))


@pytest.mark.parametrize("name", sorted(READERS))
@fuzz_settings(max_examples=40)
@given(data=st.data())
def test_any_bytes_as_a_file(name, folder, data):
    suffix, sample, read, check = READERS[name]
    path = folder / f"{name}{suffix}"
    path.write_bytes(data.draw(file_bytes(sample), label="bytes"))
    result = outcome(lambda: read(path))
    if result is not None:
        check(result)


@fuzz_settings(max_examples=200)
@given(doc=node_link_documents())
def test_any_value_in_any_position_of_a_node_link_document(doc):
    G = outcome(lambda: network_from_data(doc))
    if G is not None:
        _graph_is_valid(G)
        assert all(isinstance(p, tuple) for _, p in G.nodes(data="pos"))


@fuzz_settings(max_examples=60)
@given(doc=node_link_documents())
def test_node_link_documents_read_from_a_file(folder, doc):
    path = folder / "net.json"
    path.write_text(dumps(doc))
    G = outcome(lambda: read_network(path))
    if G is not None:
        _graph_is_valid(G)


INS = st.fixed_dictionaries(
    {},
    optional={
        "sigma_ins": JSON_VALUES | st.floats(0.1, 2.0),
        "dt": JSON_VALUES | st.floats(0.01, 1.0),
        "sigma_displacement": JSON_VALUES | st.floats(0.01, 1.0),
    },
)


@fuzz_settings(max_examples=80)
@given(
    graphs=st.one_of(st.lists(node_link_documents(), max_size=3), JSON_VALUES),
    ins=INS,
    extra=st.one_of(st.none(), st.dictionaries(st.text(max_size=5), JSON_VALUES, max_size=1)),
)
def test_mobile_files(folder, graphs, ins, extra):
    doc = {"graphs": graphs, **ins, **(extra or {})}
    path = folder / "mobile.json"
    path.write_text(dumps(doc))
    result = outcome(lambda: read_mobile(path))
    if result is not None:
        _check_mobile(result)


NOT_PATHS = st.one_of(
    st.none(),
    st.integers(-5, 5),
    st.floats(),
    st.binary(max_size=10),
    st.lists(st.text(max_size=3), max_size=2),
    st.text(max_size=40),
    st.sampled_from(["", ".", "/", "/dev/null", "/proc", "a\x00b", "x" * 5000, "/nonexistent/a"]),
)


@pytest.mark.parametrize("name", sorted(READERS))
@fuzz_settings(max_examples=15)
@given(path=NOT_PATHS)
def test_anything_as_the_path(name, path):
    _, _, read, check = READERS[name]
    if name == "yuma" and isinstance(path, str) and "\n" in path:
        path = path.replace("\n", "")  # a str with a newline is almanac text, tested elsewhere
    result = outcome(lambda: read(path), echo=3 * len(str(path)))
    if result is not None:
        check(result)


def test_a_network_file_round_trips_through_the_checks(folder):
    """What write_network writes, read_network reads back unchanged (the checks accept it)."""
    from crlb import random_network, write_network

    G = random_network(30, 4, radius=0.4, size=1.0, torus=True, rng=3)
    path = folder / "round.json"
    write_network(G, path)
    H = read_network(path)
    assert list(H.nodes(data=True)) == list(G.nodes(data=True))
    assert sorted(H.edges) == sorted(G.edges) and H.graph == G.graph
    M = nx.MultiDiGraph(H)
    M.add_edge(0, 1)
    M.add_edge(0, 1)
    write_network(M, path)
    back = read_network(path)
    assert back.is_multigraph() and back.is_directed()
    assert back.number_of_edges() == M.number_of_edges()
    assert json.loads(path.read_text())["multigraph"] is True
