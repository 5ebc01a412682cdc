"""Networks as networkx graphs: conventions, validation, random deployments, I/O.

A network is an :class:`networkx.Graph` (or ``MultiGraph``: one edge per
repeated measurement of a pair; directed graphs are accepted too, one
measurement per directed edge).

Node attributes
    ``pos``
        Position, a tuple of 2 or 3 finite numbers [m], each at most
        ``1e15`` in magnitude (numbers only: not booleans, not numeric
        strings such as ``"1.5"``). All agents share one
        dimension ``d`` (2 or 3), which is the estimation dimension. An anchor
        has dimension ``d``, or 3 when ``d == 2``: a satellite or a mast seen
        from a road. The agent is then taken at height 0 and the link
        contributes its horizontal gradient.
    ``anchor``
        ``True`` for a node with a known position (default ``False``); a flag
        is a bool (Python's or numpy's), never ``"false"``, 0 or 1.
    ``pos_sigma`` (anchors)
        The anchor's position is known up to a Gaussian error: a standard
        deviation [m] (isotropic) or a ``d x d`` covariance [m^2] (positive
        definite; all zeros, or 0, the default: an exact anchor). The anchor
        becomes a parameter with that prior and is eliminated
        (:mod:`crlb.nuisance`).
    ``prior_sigma`` (agents)
        Prior information on the agent's position, in the same form (a
        positive standard deviation [m] or a positive definite covariance
        [m^2]): its inverse is added to the agent's block of ``F``.

Edge attributes
    ``link_class``
        Key of the link's noise model, a string (default ``"default"``), e.g. ``"veh"``
        and ``"sat"`` for the paper's ``F = g_veh F_G^veh + g_sat F_G^sat``.
    ``modality``
        ``"range"`` (default), ``"bearing"``, ``"elevation"``, ``"rss"``,
        ``"qrss"``, ``"proximity"`` or ``"pseudorange"`` (see
        :mod:`crlb.measurements`); ``path_loss_exponent`` (a finite number)
        for RSS. Quantized RSS and proximity also read ``sigma_db``, ``p0``
        and ``thresholds`` (a list) or ``threshold`` [dB]
        (:class:`~crlb.measurements.QuantizedRSS`). A pseudorange link joins
        one agent (whose clock bias it holds) to an anchor.

Graph attribute
    ``torus``
        Side length [m] (a float, or one per axis, ``inf`` for an axis that
        is not periodic, e.g. ``(100.0, inf)`` for a ring road) when positions
        live on a torus; differences then use the minimum image, which removes
        the boundary effects the paper's scaling laws ignore. Only in-plane
        links wrap: a 3-D anchor linked to 2-D agents (a satellite) does not.
        ``None`` or ``False``: no torus.

Files
    :func:`read_network` reads networkx's node-link JSON and checks every
    part before building the graph (the rules of :mod:`crlb._lib.nodelink`):
    unique node ids, edges between known nodes, no pair linked twice in a
    simple graph (a repeated measurement needs ``"multigraph": true``), and
    the attribute types above. Every problem is an :class:`InvalidNetworkError`
    naming the file, the key path (``nodes[3].anchor``), the node and the
    edge, as fields too.

Ordering
    Agents are the graph's nodes in node order with the anchors removed
    (:func:`agents`); matrices use the paper's ordering
    ``[x_1..x_N, y_1..y_N(, z_1..z_N)]``, so agent ``k``'s coordinates are the
    rows ``k, N + k (, 2N + k)``.

Examples
--------
>>> import networkx as nx
>>> G = nx.Graph()
>>> G.add_node("a1", pos=(0.0, 0.0), anchor=True)
>>> G.add_node("car", pos=(3.0, 4.0))
>>> G.add_edge("a1", "car")
>>> agents(G), anchors(G)
(['car'], ['a1'])
"""

from __future__ import annotations

from collections.abc import Hashable, Mapping
from dataclasses import dataclass
from itertools import chain
from typing import TYPE_CHECKING

import networkx as nx
import numpy as np
from numpy.typing import NDArray

from crlb._lib.nodelink import (
    MAX_COORDINATE,
    anchor_flag,
    edge_number,
    position,
    sigma_attribute,
    torus_sides,
)
from crlb._lib.quote import quote
from crlb._lib.torus import min_image
from crlb._lib.validate import integer, positive

from .array_priors import covariance_information
from .errors import InvalidNetworkError, InvalidParameterError
from .measurements import Modality, default_modalities
from .network_files import read_network, write_network

if TYPE_CHECKING:
    from .arrays import ArrayNetwork

__all__ = [
    "Links",
    "agents",
    "anchors",
    "extract_links",
    "random_network",
    "read_network",
    "write_network",
]


def _anchor_mask(G: nx.Graph) -> NDArray[np.bool_]:
    """Which nodes are anchors, in node order; a non-bool ``anchor`` is an error naming the node."""
    flags = [d.get("anchor", False) for d in G._node.values()]
    if all(type(f) is bool for f in flags):  # the common case, at C speed
        return np.array(flags, dtype=bool).reshape(len(flags))
    for n, f in zip(G._node, flags):
        try:
            anchor_flag(f)
        except InvalidNetworkError as exc:
            raise InvalidNetworkError(f"node {n!r}: {exc}", node=n, param="anchor") from None
    return np.array([bool(f) for f in flags], dtype=bool).reshape(len(flags))


def agents(G: nx.Graph) -> list[Hashable]:
    """Agent labels in the order used by every matrix and result (node order, anchors removed).

    Raises
    ------
    InvalidNetworkError
        A node's ``anchor`` attribute is not a bool.
    """
    from .arrays import ArrayNetwork

    if isinstance(G, ArrayNetwork):
        return G.agents()
    return [n for n, a in zip(G._node, _anchor_mask(G)) if not a]


def anchors(G: nx.Graph) -> list[Hashable]:
    """Anchor labels in node order.

    Raises
    ------
    InvalidNetworkError
        A node's ``anchor`` attribute is not a bool.
    """
    from .arrays import ArrayNetwork

    if isinstance(G, ArrayNetwork):
        return G.anchors()
    return [n for n, a in zip(G._node, _anchor_mask(G)) if a]


@dataclass(frozen=True)
class Links:
    """Vectorized view of a network's measurements (one row per link).

    Attributes
    ----------
    agents : tuple
        Agent labels, in matrix order.
    dim : int
        Estimation dimension ``d``.
    agent_pos : ndarray, shape (N, d)
        Agent positions [m].
    k : ndarray of int, shape (L,)
        Agent index of the first endpoint of each link.
    m : ndarray of int, shape (L,)
        Agent index of the second endpoint, or -1 when it is an anchor.
    diff : ndarray, shape (L, D)
        ``x_k - x_m`` in the embedding dimension ``D >= d`` [m] (minimum image
        on a torus).
    class_names, modality_names : tuple of str
        Distinct link classes and modalities; ``class_code`` and
        ``modality_code`` index them per link.
    params : dict of str to ndarray
        Per-link model parameters (NaN where the modality does not use one).
    edges : sequence
        Edge labels ``(u, v)`` (agent first) for error messages.
    n_uncertain : int
        With ``nuisance=True``: the last ``n_uncertain`` of ``agents`` are
        anchors with a ``pos_sigma`` (parameters with a prior), the others
        are the agents.
    prior : ndarray, shape (N, d, d), or None
        Prior information ``Sigma^{-1}`` [1/m^2] on each position parameter
        (``prior_sigma`` of agents, ``pos_sigma`` of uncertain anchors; zero
        blocks where there is none); None when no node has one.
    """

    agents: tuple
    dim: int
    agent_pos: NDArray[np.float64]
    k: NDArray[np.intp]
    m: NDArray[np.intp]
    diff: NDArray[np.float64]
    class_code: NDArray[np.intp]
    class_names: tuple
    modality_code: NDArray[np.intp]
    modality_names: tuple
    params: dict
    edges: object
    n_uncertain: int = 0
    prior: NDArray[np.float64] | None = None

    @property
    def n_agents(self) -> int:
        """Number of position parameters (agents, then uncertain anchors)."""
        return len(self.agents)


def _positions(G: nx.Graph, nodes: list, anchor_mask: NDArray[np.bool_]):
    """Validated positions padded to the embedding dimension, and the agent dimension."""
    raw = [data.get("pos") for data in G._node.values()]
    P = _uniform_positions(raw)
    if P is not None:
        bad = np.flatnonzero(~(np.abs(P) <= MAX_COORDINATE).all(axis=1))  # NaN and inf too
        if bad.size:
            _one_position(nodes[bad[0]], raw[bad[0]])  # raises, with the reason
        return P, P.shape[1]
    arrays = [_one_position(n, p) for n, p in zip(nodes, raw)]
    dims = np.array([a.size for a in arrays])
    agent_dims = dims[~anchor_mask]
    dim = int(agent_dims[0])
    bad = np.flatnonzero(agent_dims != dim)
    if bad.size:
        agent_nodes = [n for n, a in zip(nodes, anchor_mask) if not a]
        raise InvalidNetworkError(
            f"agents must all have the same dimension: {agent_nodes[0]!r} is {dim}-D "
            f"but {agent_nodes[bad[0]]!r} is {agent_dims[bad[0]]}-D",
            node=agent_nodes[bad[0]],
        )
    bad_anchor = np.flatnonzero(anchor_mask & (dims < dim))
    if bad_anchor.size:
        n = nodes[bad_anchor[0]]
        raise InvalidNetworkError(
            f"anchor {n!r} is {dims[bad_anchor[0]]}-D but the agents are {dim}-D", node=n
        )
    P = np.zeros((len(nodes), int(dims.max())))
    for i, arr in enumerate(arrays):
        P[i, : arr.size] = arr
    return P, dim


def _uniform_positions(raw: list) -> NDArray[np.float64] | None:
    """The positions as one (n, 2|3) array when all are sequences of numbers of one length.

    None otherwise (then each is checked on its own). The types are checked
    before numpy converts: ``np.array([[True, "1.5"]], dtype=float)`` would
    give ``[[1.0, 1.5]]``.
    """
    try:
        kinds = set(map(type, chain.from_iterable(raw)))
    except TypeError:  # a missing pos (None), or one that is not a sequence
        return None
    if not all(k in _NUMBER_TYPES or _is_number_type(k) for k in kinds):
        return None
    try:
        P = np.array(raw, dtype=float)
    except (TypeError, ValueError, OverflowError):
        return None
    return P if P.ndim == 2 and P.shape[1] in (2, 3) else None


_NUMBER_TYPES = {float, int, np.float64, np.int64}


def _is_number_type(kind: type) -> bool:
    return issubclass(kind, (int, float, np.integer, np.floating)) and not issubclass(
        kind, (bool, np.bool_)
    )


def _one_position(n: Hashable, p) -> NDArray[np.float64]:
    if p is None:
        raise InvalidNetworkError(f"node {n!r} has no 'pos' attribute", node=n, param="pos")
    try:
        return np.array(position(p))
    except InvalidNetworkError as exc:
        raise InvalidNetworkError(f"node {n!r}: {exc}", node=n, param="pos") from None


def _torus_box(value, emb: int) -> NDArray[np.float64] | None:
    """The torus sides per embedding axis (``inf`` where not periodic), or None."""
    try:
        sides = torus_sides(value)
    except InvalidNetworkError as exc:
        raise InvalidNetworkError(str(exc), param="torus") from None
    if sides is None:
        return None
    box = np.atleast_1d(np.asarray(sides, dtype=float))
    if box.size == 1:
        box = np.repeat(box, emb)
    if box.size not in (emb, 2):
        raise InvalidNetworkError(
            f"graph attribute 'torus' has {box.size} side lengths but the positions have "
            f"{emb} coordinates (give one side, or one per axis)",
            param="torus",
        )
    return box


def extract_links(
    G: nx.Graph, modalities: Mapping[str, Modality] | None = None, *, nuisance: bool = False
) -> Links:
    """Validate ``G`` and return its measurements as arrays (see :class:`Links`).

    ``G`` is a networkx graph or a :class:`crlb.ArrayNetwork` (the same
    validation, from arrays).

    Parameters
    ----------
    G : networkx.Graph or crlb.ArrayNetwork
        The network (conventions in the module notes).
    modalities : dict, optional
        Extra or replacement measurement models.
    nuisance : bool
        Read ``pos_sigma`` and ``prior_sigma``: anchors with a
        ``pos_sigma`` become position parameters after the agents
        (``Links.n_uncertain``), and ``Links.prior`` holds the priors'
        information. False (default): every anchor is exact and priors are
        ignored (the paper's ``F``).

    Raises
    ------
    InvalidNetworkError
        Missing or non-finite ``pos``, mixed dimensions, a self-loop, linked
        nodes at the same position (the direction is undefined), an unknown
        modality, a pseudorange link that does not join one agent to an
        anchor, a bad ``pos_sigma`` or ``prior_sigma``, or a graph without
        agents. The message names the node or edge.
    """
    from .arrays import ArrayNetwork  # the array network builds on this module

    if isinstance(G, ArrayNetwork):
        return G.links(modalities, nuisance=nuisance)
    if not isinstance(G, nx.Graph):
        raise InvalidNetworkError(
            f"expected a networkx graph or a crlb.ArrayNetwork, got {type(G).__name__}"
        )
    nodes = list(G.nodes)
    anchor_mask = _anchor_mask(G)
    _require_agents(anchor_mask)
    P, dim = _positions(G, nodes, anchor_mask)
    uncertain, prior = np.zeros(len(nodes), dtype=bool), None
    if nuisance:
        uncertain, prior = _node_priors(G, nodes, anchor_mask, P, dim)
    exact = anchor_mask & ~uncertain  # uncertain anchors are parameters, like agents
    iu, iv, datas = _edge_arrays(G, index={n: i for i, n in enumerate(nodes)})
    first, second, kept, labels = _orient_links(nodes, exact, iu, iv)
    if kept.size < len(datas):
        dropped = np.ones(len(datas), dtype=bool)
        dropped[kept] = False
        _check_dropped(modalities, nodes, iu, iv, datas, dropped)
        datas = [datas[i] for i in kept]

    if any(datas):
        classes = [d.get("link_class", "default") for d in datas]
        mods = [d.get("modality", "range") for d in datas]
        class_names, class_code = _codes(classes, "link_class", labels)
        modality_names, modality_code = _codes(mods, "modality", labels)
    else:  # no edge attributes at all: every link is a default range link
        class_names, modality_names = ("default",), ("range",)
        class_code = modality_code = np.zeros(len(first), dtype=np.intp)

    def read_param(name: str, default: float | None, sel: NDArray[np.intp]) -> NDArray[np.float64]:
        values = [datas[i].get(name, default) for i in sel]
        arr = _plain_numbers(values, set(map(type, values)))
        if arr is not None:  # the common case, without a check per value
            return arr
        return np.array(
            [
                np.nan
                if default is None and name not in datas[i]  # required: the model says so
                else _edge_float(datas[i], name, default, labels[i])
                for i in sel
            ]
        )

    def read_list(name: str, modality: str, sel: NDArray[np.intp]) -> NDArray[np.float64]:
        values = [datas[i].get(name) for i in sel]
        if set(map(type, values)) <= {list, tuple} and len(set(map(len, values))) == 1:
            arr = _plain_numbers(values, set(map(type, chain.from_iterable(values))))
            if arr is not None and arr.ndim == 2 and arr.shape[1] > 0:
                return arr
        rows = [_edge_list(datas[i], name, modality, labels[i]) for i in sel]
        arr = np.full((len(rows), max(map(len, rows), default=0)), np.nan)
        for r, row in enumerate(rows):
            arr[r, : len(row)] = row
        return arr

    return _finish_links(
        nodes,
        P,
        dim,
        exact,
        (first, second, labels),
        (class_names, class_code, modality_names, modality_code),
        read_param,
        _torus_box(G.graph.get("torus"), P.shape[1]),
        modalities,
        read_list=read_list,
        agent_mask=~anchor_mask,
        prior=prior,
    )


def _require_agents(anchor_mask: NDArray[np.bool_]) -> None:
    """A network needs at least one agent."""
    if anchor_mask.all():
        raise InvalidNetworkError(
            "the graph has no agents (every node is an anchor, or it is empty)"
        )


def _orient_links(nodes, anchor_mask: NDArray[np.bool_], iu, iv):
    """Refuse self-loops, drop anchor-anchor links, put the agent endpoint first.

    Returns ``(first, second, kept, labels)``: node indices of the kept links'
    endpoints, the indices of the kept links among the given ones, and their
    lazy ``(u, v)`` labels for error messages.
    """
    loops = np.flatnonzero(iu == iv)
    if loops.size:
        n = nodes[iu[loops[0]]]
        raise InvalidNetworkError(
            f"self-loop at node {n!r}: a node cannot measure itself", node=n, edge=(n, n)
        )
    keep = ~(anchor_mask[iu] & anchor_mask[iv])  # anchor-anchor links carry no information
    swap = anchor_mask[iu] & keep
    kept = np.flatnonzero(keep)
    first = np.where(swap, iv, iu)[kept]
    second = np.where(swap, iu, iv)[kept]
    return first, second, kept, _EdgeLabels(nodes, first, second)


def _finish_links(
    nodes,
    P: NDArray[np.float64],
    dim: int,
    anchor_mask: NDArray[np.bool_],
    ends: tuple,
    codes: tuple,
    read_param,
    box: NDArray[np.float64] | None,
    modalities: Mapping[str, Modality] | None,
    *,
    read_list=None,
    agent_mask: NDArray[np.bool_] | None = None,
    prior: NDArray[np.float64] | None = None,
) -> Links:
    """The validation and arrays shared by graphs and array networks.

    ``ends`` is ``(first, second, labels)`` from :func:`_orient_links`;
    ``codes`` is ``(class_names, class_code, modality_names, modality_code)``
    over the kept links; ``read_param(name, default, sel)`` gives a per-edge
    model parameter on the kept links ``sel`` (validated, naming the edge;
    NaN where a required one, ``default=None``, is missing), and
    ``read_list(name, modality, sel)`` a list-valued one (``thresholds``) as a
    NaN-padded array (None: the network cannot hold lists).
    ``anchor_mask`` marks the exact anchors; ``agent_mask`` the agents
    (default: the others), the rest being uncertain anchors, which follow
    the agents as parameters with their ``prior`` (see :class:`Links`).
    """
    first, second, labels = ends
    class_names, class_code, modality_names, modality_code = codes
    registry = (
        default_modalities() if modalities is None else {**default_modalities(), **modalities}
    )
    is_agent = ~anchor_mask if agent_mask is None else agent_mask
    uncertain = ~anchor_mask & ~is_agent
    n_true = int(is_agent.sum())
    agent_index = np.full(len(anchor_mask), -1, dtype=np.intp)
    agent_index[is_agent] = np.arange(n_true)
    agent_index[uncertain] = n_true + np.arange(int(uncertain.sum()))
    for j, name in enumerate(modality_names):
        if name not in registry:
            e = labels[int(np.flatnonzero(modality_code == j)[0])]
            raise InvalidNetworkError(
                f"edge {e!r}: unknown modality {name!r} (known: {', '.join(sorted(registry))})",
                edge=e,
                param="modality",
            )
        if registry[name].clock_bias:
            sel = np.flatnonzero(modality_code == j)
            _check_clock_links(sel, is_agent[first[sel]], is_agent[second[sel]], labels, name)

    with np.errstate(over="ignore"):  # refused just below: endpoints beyond 1.8e308 m apart
        diff = P[first] - P[second]
    far = np.flatnonzero(~np.isfinite(diff).all(axis=1))
    if far.size:
        e = labels[int(far[0])]
        raise InvalidNetworkError(
            f"edge {e!r}: the endpoints are more than 1.8e308 m apart (their difference "
            "overflows); express positions in another unit",
            edge=e,
        )
    if box is not None:
        in_plane = agent_index[second] >= 0
        if P.shape[1] > dim:  # anchors of the agents' dimension (height 0) are in the plane too
            in_plane |= np.abs(P[second, dim:]).max(axis=1) == 0
        else:
            in_plane[:] = True
        axes = np.flatnonzero(np.isfinite(box))
        sub = diff[np.ix_(in_plane, axes)]
        diff[np.ix_(in_plane, axes)] = min_image(sub, box[axes])

    params: dict[str, NDArray[np.float64]] = {}
    for j, name in enumerate(modality_names):
        model = registry[name]
        sel = np.flatnonzero(modality_code == j)
        bad = sel[model.degenerate(diff[sel])]
        if bad.size:
            raise InvalidNetworkError(
                f"edge {labels[bad[0]]!r}: the endpoints are at the same position, so the "
                f"{name} measurement's direction is undefined",
                edge=labels[bad[0]],
            )
        values = model.edge_values(read_param, read_list or _no_lists(labels), sel, labels)
        for pname, column in values.items():
            params[pname] = _put_rows(params.get(pname), sel, column, len(labels))

    params_order = np.concatenate([np.flatnonzero(is_agent), np.flatnonzero(uncertain)])
    return Links(
        agents=tuple(nodes[i] for i in params_order),
        dim=dim,
        agent_pos=P[params_order, :dim].copy(),
        k=agent_index[first],
        m=agent_index[second],
        diff=diff,
        class_code=class_code,
        class_names=class_names,
        modality_code=modality_code,
        modality_names=modality_names,
        params=params,
        edges=labels,
        n_uncertain=int(uncertain.sum()),
        prior=prior,
    )


def _check_clock_links(sel, first_agent, second_agent, labels, name: str) -> None:
    """A clock-bias link joins exactly one agent (the clock's owner) to an anchor."""
    bad = np.flatnonzero(first_agent == second_agent)
    if not bad.size:
        return
    i = int(sel[bad[0]])
    e = labels[i]
    if first_agent[bad[0]]:
        why = "joins two agents: whose clock bias would it hold? (an agent measures it to anchors)"
    else:
        why = "joins two anchors: there is no agent clock bias to hold"
    raise InvalidNetworkError(f"edge {e!r}: the {name} link {why}", edge=e, param="modality")


def _check_dropped(modalities, nodes, iu, iv, datas, dropped) -> None:
    """The links between exact anchors are dropped; a clock-bias link there is an error."""
    registry = (
        default_modalities() if modalities is None else {**default_modalities(), **modalities}
    )
    for i in np.flatnonzero(dropped):
        name = datas[i].get("modality", "range") if datas[i] else "range"
        if isinstance(name, str) and name in registry and registry[name].clock_bias:
            _check_clock_links(
                np.array([0]),
                np.array([False]),
                np.array([False]),
                [(nodes[iu[i]], nodes[iv[i]])],
                name,
            )


def _node_priors(G: nx.Graph, nodes: list, anchor_mask, P, dim: int):
    """Uncertain anchors (``pos_sigma`` > 0) and the prior information of every parameter.

    Returns the mask of uncertain anchors (node order) and the ``(N, d, d)``
    information ``Sigma^{-1}`` in parameter order (agents, then uncertain
    anchors), or None when no node has a prior.
    """
    infos: dict[int, NDArray[np.float64]] = {}
    uncertain = np.zeros(len(nodes), dtype=bool)
    for i, (n, data) in enumerate(G._node.items()):
        if not data or ("pos_sigma" not in data and "prior_sigma" not in data):
            continue
        anchor = bool(anchor_mask[i])
        key, wrong = ("pos_sigma", "prior_sigma") if anchor else ("prior_sigma", "pos_sigma")
        if wrong in data:
            other = "an anchor" if anchor else "an agent"
            use = "pos_sigma (anchors)" if anchor else "prior_sigma (agents)"
            raise InvalidNetworkError(
                f"node {n!r}: {other} takes {use}, not {wrong!r}", node=n, param=wrong
            )
        if key not in data:
            continue
        info = _information(n, key, data[key], dim, anchor)
        if info is None:  # an exact anchor
            continue
        if anchor and P.shape[1] > dim and np.any(P[i, dim:] != 0):
            raise InvalidNetworkError(
                f"node {n!r}: an uncertain anchor (pos_sigma) must lie in the agents' "
                f"{dim}-D space; a {P.shape[1]}-D anchor with {dim}-D agents is not supported",
                node=n,
                param=key,
            )
        uncertain[i] = anchor
        infos[i] = info
    if not infos:
        return uncertain, None
    order = np.concatenate([np.flatnonzero(~anchor_mask), np.flatnonzero(uncertain)])
    where = {int(i): r for r, i in enumerate(order)}
    prior = np.zeros((order.size, dim, dim))
    for i, info in infos.items():
        prior[where[i]] = info
    return uncertain, prior


def _information(n, key: str, value, dim: int, anchor: bool) -> NDArray[np.float64] | None:
    """``Sigma^{-1}`` of a ``pos_sigma``/``prior_sigma`` value; None for an exact anchor."""
    try:
        v = sigma_attribute(key, value)
    except InvalidNetworkError as exc:
        raise InvalidNetworkError(f"node {n!r}: {exc}", node=n, param=key) from None
    if isinstance(v, float):
        C = np.diag(np.full(dim, v * v))  # an overflow to inf is refused below with the reason
        if v == 0.0 and anchor:
            return None
    else:
        C = np.array(v)
        if C.shape != (dim, dim):
            raise InvalidNetworkError(
                f"node {n!r}: {key!r} is a {C.shape[0]} x {C.shape[0]} covariance but the "
                f"agents are {dim}-D",
                node=n,
                param=key,
            )
        if anchor and not C.any():
            return None
    what = "an exact anchor" if anchor else "anchor=True for a known position"
    info, huge, ok = covariance_information(C[None])
    if huge[0]:
        raise InvalidNetworkError(
            f"node {n!r}: {key!r} = {value!r:.80}: its variance exceeds the float range "
            f"(1.8e308 m^2): express lengths in a larger unit",
            node=n,
            param=key,
        )
    if not ok[0]:
        raise InvalidNetworkError(
            f"node {n!r}: {key!r} = {value!r:.80} is singular (or too small to invert): a "
            f"direction known exactly is not supported; give it a small variance, or use "
            f"{'0 for ' if anchor else ''}{what}",
            node=n,
            param=key,
        )
    return info[0]


def _edge_arrays(G: nx.Graph, index: dict):
    """Endpoint indices and data dicts of every edge (each undirected edge once).

    Iterates the adjacency dict-of-dicts with C-level ``chain``/``map`` instead
    of a Python loop per edge: the public edge views cost microseconds per
    edge, which dominates assembly at 1e5 agents.
    """
    adj = G._adj
    nbr_dicts = list(adj.values())
    deg = np.fromiter(map(len, nbr_dicts), np.intp, len(nbr_dicts))
    n = len(nbr_dicts)
    identity = all(type(u) is int for u in adj) and list(adj) == list(range(n))
    lookup = (lambda it: it) if identity else (lambda it: map(index.__getitem__, it))
    heads = np.repeat(np.fromiter(lookup(adj), np.intp, n), deg)
    tails = np.fromiter(lookup(chain.from_iterable(nbr_dicts)), np.intp, int(deg.sum()))
    datas = list(chain.from_iterable(d.values() for d in nbr_dicts))
    if G.is_multigraph():  # each value is a {key: data} dict: one measurement per key
        mult = np.fromiter(map(len, datas), np.intp, len(datas))
        heads, tails = np.repeat(heads, mult), np.repeat(tails, mult)
        datas = list(chain.from_iterable(d.values() for d in datas))
    if not G.is_directed():  # each undirected edge appears from both ends
        once = np.flatnonzero(tails >= heads)
        heads, tails = heads[once], tails[once]
        datas = [datas[i] for i in once]
    return heads, tails, datas


class _EdgeLabels:
    """Lazy ``(u, v)`` labels of the kept links, for error messages."""

    def __init__(self, nodes: list, first: NDArray[np.intp], second: NDArray[np.intp]) -> None:
        self._nodes, self._first, self._second = nodes, first, second

    def __len__(self) -> int:
        return len(self._first)

    def __getitem__(self, i):
        return (self._nodes[self._first[i]], self._nodes[self._second[i]])

    def __iter__(self):
        return (self[i] for i in range(len(self)))


def _codes(values: list, what: str, labels) -> tuple[tuple, NDArray[np.intp]]:
    try:
        names = tuple(dict.fromkeys(values))
    except TypeError:  # an unhashable value: not a string
        names = (None,)
    if not all(isinstance(n, str) for n in names):
        i = next(i for i, v in enumerate(values) if not isinstance(v, str))
        raise InvalidNetworkError(
            f"edge {labels[i]!r}: {what} must be a string, got {quote(values[i])}",
            edge=labels[i],
            param=what,
        )
    if len(names) <= 1:
        return names, np.zeros(len(values), dtype=np.intp)
    lookup = {n: i for i, n in enumerate(names)}
    return names, np.fromiter(map(lookup.__getitem__, values), np.intp, len(values))


def _edge_float(data: Mapping, name: str, default: float, label) -> float:
    try:
        return edge_number(name, data.get(name, default))
    except InvalidNetworkError as exc:
        raise InvalidNetworkError(f"edge {label!r}: {exc}", edge=label, param=name) from None


_PLAIN = {float, int, np.float64}  # numbers by the type rule, without a per-value check


def _plain_numbers(values: list, kinds: set) -> NDArray[np.float64] | None:
    """``values`` as a finite float array when every (nested) value is a plain number; else None.

    The fast path of the edge readers: bools, strings, None and non-finite
    values fall through to the checks that name the edge.
    """
    if not kinds <= _PLAIN:
        return None
    try:
        arr = np.array(values, dtype=float)
    except (OverflowError, ValueError):  # an int beyond the float range; ragged lists
        return None
    return arr if np.all(np.isfinite(arr)) else None


def _edge_list(data: Mapping, name: str, modality: str, label) -> list[float]:
    """A list-valued edge attribute (``thresholds``): finite numbers by the type rule."""
    value = data.get(name)
    if value is None:
        raise InvalidNetworkError(
            f"edge {label!r}: a {modality} link needs a {name!r} attribute (a list of numbers)",
            edge=label,
            param=name,
        )
    items = value.tolist() if isinstance(value, np.ndarray) and value.ndim == 1 else value
    if not isinstance(items, (list, tuple)):
        raise InvalidNetworkError(
            f"edge {label!r}: {name} must be a list of numbers, got {quote(value)}",
            edge=label,
            param=name,
        )
    try:
        return [edge_number(name, x) for x in items]
    except InvalidNetworkError as exc:
        raise InvalidNetworkError(
            f"edge {label!r}: {exc} (in {quote(value)})", edge=label, param=name
        ) from None


def _no_lists(labels):
    """The list reader of a network that holds one number per link and parameter (arrays)."""

    def read_list(name: str, modality: str, sel: NDArray[np.intp]) -> NDArray[np.float64]:
        e = labels[int(sel[0])]
        raise InvalidNetworkError(
            f"edge {e!r}: a {modality} link needs the list attribute {name!r}, which an "
            "ArrayNetwork cannot hold (one number per link): use a networkx graph",
            edge=e,
            param=name,
        )

    return read_list


def _put_rows(arr, sel: NDArray[np.intp], values: NDArray[np.float64], n: int):
    """``values`` put into rows ``sel`` of an (n, ...) array (NaN elsewhere), widened if needed."""
    shape = (n, *values.shape[1:])
    if arr is None:
        arr = np.full(shape, np.nan)
    elif arr.shape[1:] != values.shape[1:]:  # lists of two lengths: pad both with NaN
        width = max(arr.shape[1], values.shape[1])
        arr = np.pad(arr, ((0, 0), (0, width - arr.shape[1])), constant_values=np.nan)
        values = np.pad(values, ((0, 0), (0, width - values.shape[1])), constant_values=np.nan)
    arr[sel] = values
    return arr


def random_network(
    n_agents: int,
    n_anchors: int,
    radius: float,
    size: float,
    *,
    dim: int = 2,
    torus: bool = False,
    rng=None,
    as_arrays: bool = False,
) -> nx.Graph | ArrayNetwork:
    """Uniform random deployment with links between nodes within ``radius``.

    Parameters
    ----------
    n_agents, n_anchors : int
        Numbers of agents (nodes ``0..n_agents-1``) and anchors (the next
        ``n_anchors`` labels, with ``anchor=True``).
    radius : float
        Communication radius R [m]; pairs at distance <= R are linked
        (anchor-anchor pairs are not, as they carry no information).
    size : float
        Side of the square (cube for ``dim=3``) field [m].
    dim : {2, 3}
        Dimension of the deployment.
    torus : bool
        Wrap the field into a torus (periodic boundary, minimum-image
        distances; recorded as the graph attribute ``torus``).
    rng : seed or numpy Generator
        Anything :func:`numpy.random.default_rng` accepts.
    as_arrays : bool
        Return a :class:`crlb.ArrayNetwork` (the same deployment and links)
        instead of a networkx graph: at a million nodes the graph costs far
        more than the deployment.

    Returns
    -------
    networkx.Graph or ArrayNetwork
        Graph attributes ``size`` and ``radius`` (and ``torus`` if set).

    Examples
    --------
    >>> G = random_network(20, 4, radius=0.5, size=1.0, rng=1)
    >>> len(agents(G)), len(anchors(G))
    (20, 4)
    """
    integer("dim", dim)  # an int (not an array, a float or a bool), checked against 2, 3 below
    for flag, value in (("torus", torus), ("as_arrays", as_arrays)):
        if not isinstance(value, (bool, np.bool_)):
            raise InvalidParameterError(f"{flag} must be true or false, got {value!r}", param=flag)
    n_agents = integer("n_agents", n_agents, minimum=1)
    n_anchors = integer("n_anchors", n_anchors, minimum=0)
    if dim not in (2, 3):
        raise InvalidParameterError(f"dim must be 2 or 3, got {dim!r}", param="dim")
    for name, value in (("radius", radius), ("size", size)):
        if positive(name, value, unit="m") > MAX_COORDINATE:
            raise InvalidParameterError(
                f"{name} must be at most {MAX_COORDINATE:g} [m] (the largest coordinate of a "
                f"network), got {value!r}",
                param=name,
            )
    from .arrays import radius_network  # builds on this module

    gen = np.random.default_rng(rng)
    n = n_agents + n_anchors
    pos = gen.uniform(0.0, size, size=(n, dim))
    anchor = np.arange(n) >= n_agents
    net = radius_network(pos, radius, anchor=anchor, torus=float(size) if torus else None)
    if as_arrays:
        return net
    G = nx.Graph(size=float(size), radius=float(radius))
    if torus:
        G.graph["torus"] = float(size)
    G.add_nodes_from((i, {"pos": tuple(pos[i].tolist())}) for i in range(n_agents))
    G.add_nodes_from(
        (i, {"pos": tuple(pos[i].tolist()), "anchor": True}) for i in range(n_agents, n)
    )
    G.add_edges_from(net.edges.tolist())
    return G
