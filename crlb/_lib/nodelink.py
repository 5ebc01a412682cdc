"""Node-link documents (networkx's JSON form of a graph), checked before a graph is built.

:func:`networkx.node_link_graph` trusts its input: ``"nodes": [1, 2]`` or an
edge whose source is null end in a traceback, a second node with the same id
silently replaces the first, and a pair linked twice in a simple graph keeps
only the last edge's attributes. :func:`graph_from_node_link` checks the raw
document first and names the part at fault: the file, the key path
(``nodes[3].anchor``), the node id and the edge.

The rules (the attribute rules are also those of a graph built in Python,
checked by :func:`crlb.network.extract_links`):

- the document is an object with ``"nodes"`` and one of ``"edges"`` or
  ``"links"`` (lists), and optionally ``"directed"`` and ``"multigraph"``
  (booleans) and ``"graph"`` (an object); no other key.
- a node is an object with an ``"id"``: a string, an integer, or an array of
  them (read as a tuple, as networkx does); null, booleans, floats and
  objects are not ids, and two nodes with one id are an error.
- ``pos`` (required): 2 or 3 numbers (JSON numbers, not booleans, not
  numeric strings such as ``"1.5"``), finite, at most :data:`MAX_COORDINATE`
  in magnitude. ``anchor``: ``true`` or ``false`` (not ``"false"``, not 0 or 1).
- an edge is an object whose ``"source"`` and ``"target"`` are ids of nodes
  of the document, not equal (no self-loop). In a simple graph one pair is
  linked at most once (in an undirected graph ``(u, v)`` and ``(v, u)`` are
  the same pair): a repeated measurement needs ``"multigraph": true``, where
  each edge is one measurement and only a repeated ``(source, target, key)``
  is an error. ``key`` (multigraphs): a string or an integer, or absent.
- ``link_class`` and ``modality``: strings; the numeric edge parameters the
  caller names (``path_loss_exponent``): finite numbers.
- graph attribute ``torus``: absent, null or false (no torus), or a positive
  side length or an array of 1 to 3 of them (``Infinity`` for an axis that
  does not wrap), each at most :data:`MAX_COORDINATE` and at least
  :data:`MIN_TORUS_SIDE`.

Other attributes are kept as they are. The attribute checks (:func:`anchor_flag`,
:func:`position`, :func:`link_name`, :func:`edge_number`, :func:`torus_sides`)
raise an :class:`~crlb.errors.InvalidNetworkError` whose message is the bare
problem; their callers re-raise it with where it is.

>>> G = graph_from_node_link({"nodes": [{"id": "a", "pos": [0, 0], "anchor": True},
...                                     {"id": "car", "pos": [3, 4]}],
...                           "edges": [{"source": "car", "target": "a"}]})
>>> dict(G.nodes(data="pos")), list(G.edges)
({'a': (0.0, 0.0), 'car': (3.0, 4.0)}, [('a', 'car')])
>>> graph_from_node_link({"nodes": [{"id": 0, "pos": [0, 0], "anchor": "false"}], "edges": []},
...                      path="net.json")
Traceback (most recent call last):
...
crlb.errors.InvalidNetworkError: net.json: nodes[0] (id 0): 'anchor' must be true or false \
(a JSON boolean), got 'false'
"""

from __future__ import annotations

import gc
import math
from collections.abc import Hashable, Iterable, Mapping
from contextlib import contextmanager
from typing import Any

import networkx as nx
import numpy as np

from crlb.errors import InvalidNetworkError

from .quote import quote
from .validate import is_real

__all__ = [
    "MAX_COORDINATE",
    "MIN_TORUS_SIDE",
    "anchor_flag",
    "edge_number",
    "graph_from_node_link",
    "link_name",
    "position",
    "torus_sides",
]

#: Largest coordinate magnitude of a node position, and largest torus side [m]
#: (1e15 m, 6700 astronomical units): beyond it the squared distances of the
#: measurement models would approach floating-point overflow.
MAX_COORDINATE = 1e15
#: Smallest torus side [m]: below it the minimum image of far-apart positions
#: would overflow.
MIN_TORUS_SIDE = 1e-15

_TOP_KEYS = ("directed", "multigraph", "graph", "nodes", "edges", "links")
_ID_DEPTH = 8


def anchor_flag(value: Any) -> bool:
    """``value`` of an ``anchor`` attribute as a bool: only ``True`` and ``False`` are flags.

    Raises
    ------
    InvalidNetworkError
        ``value`` is not a Python or numpy bool (``"false"``, 0, 1, None).

    Examples
    --------
    >>> anchor_flag(np.True_), anchor_flag(False)
    (True, False)
    """
    if type(value) is bool or isinstance(value, np.bool_):
        return bool(value)
    raise InvalidNetworkError(
        f"'anchor' must be true or false (a JSON boolean), got {quote(value)}"
    )


def _coordinates(value: Any) -> list:
    if isinstance(value, np.ndarray):
        if value.ndim != 1:
            raise InvalidNetworkError(
                f"'pos' must be 2 or 3 numbers, got an array of shape {value.shape}"
            )
        return value.tolist()
    if isinstance(value, (list, tuple)):
        return list(value)
    raise InvalidNetworkError(f"'pos' must be 2 or 3 numbers, got {quote(value)}")


def position(value: Any) -> tuple[float, ...]:
    """A ``pos`` attribute as a tuple of 2 or 3 floats, by the rule for numbers.

    Raises
    ------
    InvalidNetworkError
        Not a sequence of 2 or 3 numbers (a bool or a numeric string is not
        a number), not finite, or beyond :data:`MAX_COORDINATE`.

    Examples
    --------
    >>> position([1, 2.5])
    (1.0, 2.5)
    >>> position([True, False])
    Traceback (most recent call last):
    ...
    crlb.errors.InvalidNetworkError: 'pos' must hold numbers, got True (a bool)
    """
    items = _coordinates(value)
    if len(items) not in (2, 3):
        raise InvalidNetworkError(f"'pos' must have 2 or 3 coordinates, got {len(items)}")
    for x in items:
        if not is_real(x):
            what = "a string: numbers are not quoted"
            if not isinstance(x, str):
                what = f"a {type(x).__name__}"
            raise InvalidNetworkError(f"'pos' must hold numbers, got {quote(x)} ({what})")
    try:
        coords = tuple(float(x) for x in items)
    except OverflowError:  # an integer beyond the float range
        coords = (math.inf,)
    if not all(math.isfinite(c) for c in coords):
        raise InvalidNetworkError(f"'pos' is not finite: {quote(value)}")
    if max(abs(c) for c in coords) > MAX_COORDINATE:
        raise InvalidNetworkError(
            f"'pos' is beyond {MAX_COORDINATE:g} m from the origin: {quote(value)}"
        )
    return coords


def link_name(key: str, value: Any) -> str:
    """A ``link_class`` or ``modality`` edge attribute: a string.

    Raises
    ------
    InvalidNetworkError
        ``value`` is not a str.
    """
    if isinstance(value, str):
        return value
    raise InvalidNetworkError(f"{key} must be a string, got {quote(value)}")


def edge_number(key: str, value: Any) -> float:
    """A numeric edge attribute (``path_loss_exponent``): a finite number."""
    if not is_real(value):
        raise InvalidNetworkError(f"{key} must be a number, got {quote(value)}")
    try:
        x = float(value)
    except OverflowError:
        x = math.inf
    if not math.isfinite(x):
        raise InvalidNetworkError(f"{key} must be finite, got {quote(value)}")
    return x


def torus_sides(value: Any) -> float | tuple[float, ...] | None:
    """A ``torus`` graph attribute: None (no torus) or its side length(s) [m].

    Raises
    ------
    InvalidNetworkError
        ``True``, a string, a side that is not a number in
        [:data:`MIN_TORUS_SIDE`, :data:`MAX_COORDINATE`] or infinite, or more
        than 3 sides.

    Examples
    --------
    >>> torus_sides(None), torus_sides(100), torus_sides([100, float("inf")])
    (None, 100.0, (100.0, inf))
    """
    if value is None or value is False or (isinstance(value, np.bool_) and not value):
        return None
    many = isinstance(value, (list, tuple, np.ndarray))
    if isinstance(value, np.ndarray):
        items = value.ravel().tolist() if value.ndim <= 1 else [None]
    else:
        items = list(value) if many else [value]
    good = 1 <= len(items) <= 3 and all(is_real(x) for x in items)
    sides = [float(x) for x in items] if good else []
    if not good or not all(MIN_TORUS_SIDE <= s <= MAX_COORDINATE or s == math.inf for s in sides):
        raise InvalidNetworkError(
            f"graph attribute 'torus' must be positive side length(s) [m] between "
            f"{MIN_TORUS_SIDE:g} and {MAX_COORDINATE:g} (inf: an axis that does not wrap), "
            f"got {quote(value)}"
        )
    return tuple(sides) if many else sides[0]


# --------------------------------------------------------------------------- documents


class _Where:
    """Where a document came from, for messages: the file and the key path of the document."""

    def __init__(self, path: str | None, prefix: str) -> None:
        self.path, self.prefix = path, prefix

    def error(self, place: str, problem: str, *, param: str | None = None, **fields):
        key = ".".join(p for p in (self.prefix, place) if p)
        head = ": ".join(p for p in (self.path, key) if p)
        message = f"{head}: {problem}" if head else problem
        full = None if param is None else ".".join(p for p in (self.prefix, param) if p)
        return InvalidNetworkError(message, path=self.path, param=full or key or None, **fields)


def _node_id(value: Any, depth: int = 0) -> Hashable:
    if isinstance(value, str) or (isinstance(value, int) and not isinstance(value, bool)):
        return value
    if isinstance(value, list) and depth < _ID_DEPTH:
        return tuple(_node_id(v, depth + 1) for v in value)
    raise InvalidNetworkError(
        f"a node id must be a string, an integer or an array of them, got {quote(value)}"
    )


def _flag(where: _Where, data: Mapping, key: str) -> bool:
    value = data.get(key, False)
    if type(value) is not bool:
        raise where.error(key, f"must be true or false (a JSON boolean), got {quote(value)}")
    return value


def graph_from_node_link(
    data: Any,
    *,
    path: str | None = None,
    prefix: str = "",
    numeric_edge_keys: Iterable[str] = (),
) -> nx.Graph:
    """The graph of a node-link document, after checking every part of it (the module rules).

    Parameters
    ----------
    data : object
        The parsed document.
    path : str, optional
        The file it was read from, for messages and ``exc.path``.
    prefix : str, optional
        Key path of the document in that file (``"graphs[2]"`` in a mobile
        scenario), prepended to the key paths of messages and ``exc.param``.
    numeric_edge_keys : iterable of str, optional
        Edge attributes that must be finite numbers where given.

    Returns
    -------
    networkx.Graph
        A ``Graph``, ``DiGraph``, ``MultiGraph`` or ``MultiDiGraph``; ``pos``
        as tuples of floats, a ``torus`` list as a tuple.

    Raises
    ------
    InvalidNetworkError
        The first part that breaks a rule: the message names the file, the
        key path (``nodes[3].pos``), the node id or the edge; so do the
        fields ``path``, ``param``, ``node`` and ``edge``.
    """
    where = _Where(path, prefix)
    if not isinstance(data, Mapping):
        raise where.error("", f"a node-link document is a JSON object, got {quote(data)}")
    unknown = [k for k in data if k not in _TOP_KEYS]
    if unknown or "nodes" not in data:
        problem = (
            f"unknown key {quote(unknown[0])}" if unknown else "no 'nodes' key"
        ) + f" (a node-link document has the keys {', '.join(_TOP_KEYS)})"
        raise where.error("", f"not a networkx node-link document: {problem}")
    if ("edges" in data) == ("links" in data):
        both = "both 'edges' and 'links'" if "edges" in data else "neither 'edges' nor 'links'"
        raise where.error("", f"a node-link document has {both}; give one list of edges")
    edges_key = "edges" if "edges" in data else "links"
    directed, multigraph = _flag(where, data, "directed"), _flag(where, data, "multigraph")
    if multigraph:
        G = nx.MultiDiGraph() if directed else nx.MultiGraph()
    else:
        G = nx.DiGraph() if directed else nx.Graph()
    G.graph.update(_graph_attributes(where, data.get("graph", {})))
    nodes, edges = _list(where, data["nodes"], "nodes"), _list(where, data[edges_key], edges_key)
    with _collector_paused():
        index = _add_nodes(G, where, nodes)
        _add_edges(G, where, edges, edges_key, tuple(numeric_edge_keys), index)
    return G


@contextmanager
def _collector_paused():
    """Pause the cyclic garbage collector while the graph is built.

    Building allocates a few containers per node and edge and creates no
    cycles; each collection it triggers scans the whole parsed document
    (millions of objects for a large network), which made building 1.7 times
    slower. The collector is restored as it was, also on error.
    """
    was_enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if was_enabled:
            gc.enable()


def _list(where: _Where, value: Any, key: str) -> list:
    if not isinstance(value, list):
        raise where.error(key, f"must be a list, got {quote(value)}")
    return value


def _graph_attributes(where: _Where, attrs: Any) -> dict:
    if not isinstance(attrs, Mapping):
        raise where.error("graph", f"graph attributes must be an object, got {quote(attrs)}")
    out = dict(attrs)
    if "torus" in out:
        try:
            out["torus"] = torus_sides(out["torus"])
        except InvalidNetworkError as exc:
            raise where.error("graph.torus", str(exc)) from None
        if out["torus"] is None:
            del out["torus"]
    return out


_MISSING = object()


def _add_nodes(G: nx.Graph, where: _Where, nodes: list) -> dict[Hashable, int]:
    """Check and add the nodes; returns ``{id: index}``.

    The loop takes the common case (an int or str id, ``pos`` two finite
    floats) at little more than the cost of copying the attributes; anything
    else goes through the full checks, which also build the messages.
    """
    index: dict[Hashable, int] = {}
    checked = []
    for i, d in enumerate(nodes):
        if type(d) is not dict and not isinstance(d, Mapping):
            raise where.error(f"nodes[{i}]", f"a node is an object with an 'id', got {quote(d)}")
        n = d.get("id", _MISSING)
        if type(n) is not int and type(n) is not str:
            n = _checked_id(where, f"nodes[{i}]", d)
        if n in index:
            raise where.error(
                f"nodes[{i}].id",
                f"a second node with the id {quote(n)} (the first is nodes[{index[n]}]); "
                "node ids must be unique",
                node=n,
            )
        index[n] = i
        attrs = dict(d)
        del attrs["id"]
        pos = attrs.get("pos", _MISSING)
        if (
            type(pos) is list
            and len(pos) == 2
            and type(pos[0]) is float
            and type(pos[1]) is float
            and -MAX_COORDINATE <= pos[0] <= MAX_COORDINATE  # False for NaN
            and -MAX_COORDINATE <= pos[1] <= MAX_COORDINATE
        ):
            attrs["pos"] = (pos[0], pos[1])
        else:
            attrs["pos"] = _checked_attribute(where, i, n, "pos", pos, position)
        if "anchor" in attrs and type(attrs["anchor"]) is not bool:
            _checked_attribute(where, i, n, "anchor", attrs["anchor"], anchor_flag)
        checked.append((n, attrs))
    G.add_nodes_from(checked)
    return index


def _checked_id(where: _Where, place: str, d: Mapping) -> Hashable:
    if "id" not in d:
        raise where.error(place, "a node needs an 'id'")
    try:
        return _node_id(d["id"])
    except InvalidNetworkError:
        raise where.error(
            f"{place}.id",
            f"a node id must be a string, an integer or an array of them, got {quote(d['id'])}",
        ) from None


def _checked_attribute(where: _Where, i: int, n: Hashable, key: str, value: Any, check) -> Any:
    label = f"nodes[{i}] (id {quote(n)})"
    if value is _MISSING:
        raise where.error(label, f"has no '{key}' attribute", param=f"nodes[{i}].{key}", node=n)
    try:
        return check(value)
    except InvalidNetworkError as exc:
        raise where.error(label, str(exc), param=f"nodes[{i}].{key}", node=n) from None


_CHUNK = 65536  # edges handed to networkx at a time: the checked copies never pile up


def _add_edges(
    G: nx.Graph,
    where: _Where,
    edges: list,
    edges_key: str,
    numeric: tuple[str, ...],
    index: dict[Hashable, int],
) -> None:
    """Check and add the edges; a pair linked twice is found by the count (see _repeated_edge)."""
    multi = G.is_multigraph()
    checked_keys = ("link_class", "modality", *numeric)
    for start in range(0, len(edges), _CHUNK):
        checked = [
            _checked_edge(where, edges_key, i, edges[i], index, multi, checked_keys)
            for i in range(start, min(start + _CHUNK, len(edges)))
        ]
        G.add_edges_from(checked)
    if _edge_count(G) != len(edges):  # networkx merged a repeated pair (or key)
        raise _repeated_edge(where, edges_key, edges, multi, G.is_directed())


def _checked_edge(
    where: _Where,
    edges_key: str,
    i: int,
    d: Any,
    index: dict[Hashable, int],
    multi: bool,
    checked_keys: tuple[str, ...],
) -> tuple:
    """Edge ``i`` as networkx's ``(u, v, attrs)`` or ``(u, v, key, attrs)``, checked."""
    if type(d) is not dict and not isinstance(d, Mapping):
        raise where.error(
            f"{edges_key}[{i}]",
            f"an edge is an object with 'source' and 'target', got {quote(d)}",
        )
    u, v = d.get("source", _MISSING), d.get("target", _MISSING)
    if (type(u) is not int and type(u) is not str) or u not in index:
        u = _endpoint(where, f"{edges_key}[{i}]", d, "source", index)
    if (type(v) is not int and type(v) is not str) or v not in index:
        v = _endpoint(where, f"{edges_key}[{i}]", d, "target", index)
    if u == v:
        raise _edge_error(where, edges_key, i, u, v, "a self-loop: a node cannot measure itself")
    if len(d) == 2:  # only source and target: the common case
        return (u, v, {})
    attrs = dict(d)
    del attrs["source"], attrs["target"]
    key = attrs.pop("key", None) if multi else None
    if key is not None and not _is_key(key):
        raise where.error(
            f"{edges_key}[{i}].key",
            f"an edge key must be a string or an integer, got {quote(key)}",
            edge=(u, v),
        )
    if attrs:
        for name in checked_keys:
            if name in attrs:
                attrs[name] = _checked_edge_attribute(where, edges_key, i, (u, v), name, attrs)
    return (u, v, attrs) if key is None else (u, v, key, attrs)


def _edge_count(G: nx.Graph) -> int:
    """Number of edges, from the adjacency (``G.number_of_edges()`` builds a degree view)."""
    nbrs = G._adj.values()
    if G.is_multigraph():
        total = sum(len(keys) for nb in nbrs for keys in nb.values())
    else:
        total = sum(map(len, nbrs))
    return total if G.is_directed() else total // 2  # no self-loops here


def _is_key(key: Any) -> bool:
    return isinstance(key, str) or (isinstance(key, int) and not isinstance(key, bool))


def _repeated_edge(where: _Where, edges_key: str, edges: list, multi: bool, directed: bool):
    """The error for the first edge that repeats an earlier one (the edges are known valid)."""
    keys_of: dict[tuple, dict] = {}  # (u, v) -> {key: edge index}, one entry per pair
    for i, d in enumerate(edges):
        u, v = _node_id(d["source"]), _node_id(d["target"])
        pair = (v, u) if not directed and (v, u) in keys_of else (u, v)
        keys = keys_of.setdefault(pair, {})
        key = d.get("key") if multi else 0
        if key is None:  # networkx's choice: the first free integer from the number of keys
            key = len(keys)
            while key in keys:
                key += 1
        if key in keys:
            if multi:
                problem = f"the pair (key {quote(key)}) is linked twice, also by "
                problem += f"{edges_key}[{keys[key]}]"
            else:
                problem = (
                    f"the pair is linked twice, also by {edges_key}[{keys[key]}] "
                    '(a repeated measurement needs "multigraph": true)'
                )
            return _edge_error(where, edges_key, i, u, v, problem)
        keys[key] = i
    raise AssertionError("no repeated edge found")  # unreachable: the count said there is one


def _edge_error(where: _Where, edges_key: str, i: int, u, v, problem: str, param: str = ""):
    place = f"{edges_key}[{i}]"
    return where.error(
        f"{place} ({quote(u)}, {quote(v)})",
        problem,
        param=f"{place}{param}",
        edge=(u, v),
        **({"node": u} if u == v else {}),
    )


def _endpoint(where: _Where, place: str, d: Mapping, end: str, index: dict) -> Hashable:
    if end not in d:
        raise where.error(place, f"an edge needs a '{end}'")
    try:
        n = _node_id(d[end])
    except InvalidNetworkError:
        raise where.error(
            f"{place}.{end}", f"must be the id of a node, got {quote(d[end])}"
        ) from None
    if n not in index:
        raise where.error(f"{place}.{end}", f"{quote(n)} is not the id of any node", node=n)
    return n


def _checked_edge_attribute(
    where: _Where, edges_key: str, i: int, edge: tuple, name: str, attrs: dict
) -> Any:
    value = attrs[name]
    if name in ("link_class", "modality") and type(value) is str:
        return value
    try:
        return (
            link_name(name, value)
            if name in ("link_class", "modality")
            else edge_number(name, value)
        )
    except InvalidNetworkError as exc:
        raise _edge_error(where, edges_key, i, *edge, str(exc), param=f".{name}") from None
