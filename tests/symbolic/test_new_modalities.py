"""crlb.symbolic refuses the modalities that F_G cannot express, naming the modality and why."""

import networkx as nx
import pytest

from crlb.errors import InvalidNetworkError, InvalidParameterError
from crlb.symbolic.geometry import geometry_matrix, link_functions


def _graph(**edge) -> nx.Graph:
    G = nx.Graph()
    G.add_node(1, pos=(0.3, 0.2))
    G.add_node("a", pos=(0.0, 0.0), anchor=True)
    G.add_node("b", pos=(1.0, 0.0), anchor=True)
    G.add_edge(1, "a")
    G.add_edge(1, "b", **edge)
    return G


@pytest.mark.parametrize(
    "edge, why",
    [
        (dict(modality="pseudorange"), "clock bias is a parameter.*crlb.nuisance"),
        (dict(modality="qrss", thresholds=[-30.0]), "quantizer.*not g times"),
        (dict(modality="proximity", threshold=-30.0), "threshold.*not g times"),
    ],
)
@pytest.mark.parametrize("fn", [geometry_matrix, link_functions])
def test_new_modalities_are_refused_naming_the_modality(fn, edge, why):
    name = edge["modality"]
    with pytest.raises(InvalidNetworkError, match=f"no symbolic model for the {name} .*{why}") as e:
        fn(_graph(**edge))
    assert e.value.edge == (1, "b") and e.value.param == "modality"
    with pytest.raises(InvalidParameterError, match=f"no symbolic model for '{name}'.*{why}"):
        fn(_graph(), modalities=("range", name))
