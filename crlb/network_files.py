"""Network files: networkx node-link JSON, checked part by part before the graph is built.

The rules are those of :mod:`crlb._lib.nodelink` (unique node ids, edges
between known nodes, no pair linked twice in a simple graph, the attribute
types of :mod:`crlb.network`); :func:`read_network` and
:func:`write_network` are exported at the top level and by
:mod:`crlb.network`.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from pathlib import Path

import networkx as nx

from crlb._lib.files import MAX_DATA_BYTES, read_json
from crlb._lib.jsonio import numpy_default
from crlb._lib.nodelink import graph_from_node_link

from .errors import InvalidNetworkError
from .measurements import default_modalities

__all__ = ["network_from_data", "read_network", "write_network"]


def write_network(G: nx.Graph, path: str | Path) -> None:
    """Write ``G`` as networkx node-link JSON (positions become lists).

    ``G`` may be a :class:`crlb.ArrayNetwork`: it is written as its
    :meth:`~crlb.ArrayNetwork.to_networkx` graph (priors and list parameters
    included), which :func:`read_network` and
    :meth:`~crlb.ArrayNetwork.from_networkx` read back.
    """
    from .arrays import ArrayNetwork  # the array network builds on this module's users

    if isinstance(G, ArrayNetwork):
        G = G.to_networkx()
    data = nx.node_link_data(G, edges="edges")
    Path(path).write_text(json.dumps(data, indent=1, default=numpy_default))


def read_network(path: str | Path) -> nx.Graph:
    """Read a networkx node-link JSON file (``"edges"`` or the older ``"links"`` key).

    Every part is checked before the graph is built (see "Files" in
    :mod:`crlb.network`); the file may be at most 512 MiB.

    Parameters
    ----------
    path : str or Path
        The file, UTF-8 JSON as :func:`write_network` writes it.

    Returns
    -------
    networkx.Graph
        Or ``DiGraph``, ``MultiGraph``, ``MultiDiGraph`` as the file says;
        ``pos`` as tuples of floats.

    Raises
    ------
    InvalidNetworkError
        The file cannot be read or decoded, is not valid JSON (``exc.line``
        and ``exc.column`` set) or breaks a rule of the node-link format or
        of the attributes: the message names the file, the key path and the
        node or edge, and so do the fields ``path``, ``param``, ``node`` and
        ``edge``.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "net.json"
    >>> _ = p.write_text('{"nodes": [{"id": 0, "pos": [0, 0]}, {"id": 0, "pos": [5, 5]}], '
    ...                  '"edges": []}')
    >>> try:
    ...     read_network(p)
    ... except InvalidNetworkError as exc:
    ...     print(exc.param, exc.node, "|", str(exc).split(": ", 2)[2])
    nodes[1].id 0 | a second node with the id 0 (the first is nodes[0]); node ids must be unique
    """
    data = read_json(path, error=InvalidNetworkError, limit=MAX_DATA_BYTES, what="network file")
    return network_from_data(data, source=str(path))


def network_from_data(data: Mapping, source: str = "<data>", *, prefix: str = "") -> nx.Graph:
    """Build a graph from a node-link mapping, checking every part of it (as :func:`read_network`).

    Parameters
    ----------
    data : mapping
        A node-link document (``networkx.node_link_data`` output).
    source : str, optional
        The file it was read from, for messages and ``exc.path``; ``"<data>"``
        for data given in Python.
    prefix : str, optional
        Key path of the document within that file (``"graphs[2]"``).

    Returns
    -------
    networkx.Graph

    Raises
    ------
    InvalidNetworkError
        See :func:`read_network`.
    """
    return graph_from_node_link(
        data,
        path=None if source == "<data>" else source,
        prefix=prefix,
        numeric_edge_keys=_NUMERIC_EDGE_KEYS,
    )


#: Edge attributes that the default measurement models read as numbers.
_NUMERIC_EDGE_KEYS = tuple(
    sorted({k for model in default_modalities().values() for k in model.edge_params})
)
