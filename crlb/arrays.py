"""Networks as arrays: positions, anchor mask, edge list and per-edge attributes.

A simulator of a city-wide V2X or IoT deployment has positions and neighbour
lists as arrays, not a networkx graph of a million nodes (building one costs
about 10 s per 3e5 nodes). :class:`~crlb.ArrayNetwork` holds the same information
as a graph that follows the conventions of :mod:`crlb.network` and is
accepted wherever a graph is (:func:`crlb.fisher_matrix`,
:func:`crlb.network_bounds`, :func:`crlb.agents`, ...), with the same
validation and the same errors naming nodes and edges. It converts to and
from networkx losslessly for every attribute crlb reads (:meth:`~crlb.ArrayNetwork.to_networkx`,
:meth:`~crlb.ArrayNetwork.from_networkx`); networkx stays the format for files.

Build one from arrays (:func:`~crlb.array_network`), from a scipy.sparse adjacency
(:func:`~crlb.network_from_adjacency`) or by a radius rule with a KD-tree
(:func:`~crlb.radius_network`, periodic boxes included).

Examples
--------
>>> import numpy as np
>>> import crlb
>>> pos = np.array([[0.0, 0.0], [10.0, 0.0], [0.0, 10.0], [4.0, 3.0]])
>>> net = crlb.array_network(pos, [[3, 0], [3, 1], [3, 2]], anchor=[True, True, True, False])
>>> net.n_nodes, net.n_edges, crlb.agents(net)
(4, 3, [3])
>>> b = crlb.network_bounds(net, crlb.Gaussian(1.0))
>>> bool(np.allclose(b.rmse, crlb.network_bounds(net.to_networkx(), crlb.Gaussian(1.0)).rmse))
True
"""

from __future__ import annotations

from collections.abc import Hashable, Mapping, Sequence
from dataclasses import dataclass, field

import networkx as nx
import numpy as np
import scipy.sparse as sp
from numpy.typing import ArrayLike, NDArray

from crlb._lib.frozen import freeze_arrays, readonly
from crlb._lib.nodelink import MAX_COORDINATE
from crlb._lib.validate import positive

from .array_priors import (
    graph_sigmas,
    node_sigmas,
    prior_information,
    sigma_value,
    uncertain_anchors,
)
from .errors import InvalidNetworkError, InvalidParameterError
from .measurements import Modality, default_modalities
from .network import (
    Links,
    _finish_links,
    _orient_links,
    _require_agents,
    _torus_box,
    extract_links,
)

__all__ = [
    "ArrayNetwork",
    "array_network",
    "network_from_adjacency",
    "radius_network",
]


@dataclass(frozen=True, eq=False)
class ArrayNetwork:
    """A network as arrays (build it with :func:`~crlb.array_network`, which validates).

    Attributes
    ----------
    pos : ndarray, shape (n, D)
        Node positions [m]; ``D`` is 2 or 3.
    anchor : ndarray of bool, shape (n,)
        Which nodes have a known position.
    edges : ndarray of int, shape (L, 2)
        Node indices of each link's endpoints (one row per measurement).
    link_class, modality : tuple of str
        Distinct names; ``class_code`` and ``modality_code`` index them per link.
    class_code, modality_code : ndarray of int, shape (L,)
    params : dict of str to ndarray, shape (L,) or (L, K)
        Per-link model parameters (``path_loss_exponent``, ``sigma_db``, ...;
        NaN takes the model's default) and list-valued ones (``thresholds``:
        one row per link, NaN-padded; a shared list is a broadcast view).
    dim : int
        The agents' (estimation) dimension: ``D``, or 2 for 2-D agents with
        3-D anchors (agents at height 0, as in a graph).
    torus : ndarray or None
        Torus side per axis (``inf`` where not periodic), as the graph attribute.
    labels : tuple or None
        Node labels (None: ``0..n-1``).
    multigraph : bool
        Whether a pair may be linked more than once.
    pos_sigma, prior_sigma : ndarray or None
        Node priors, shape ``(n,)`` (standard deviations [m]) or ``(n, d, d)``
        (covariances [m^2]), NaN where not given:
        ``pos_sigma`` of the uncertain anchors, ``prior_sigma`` of the agents
        with a prior; None when no node has one. Read with ``nuisance=True``
        (:func:`crlb.network_bounds` does), as the graph's node attributes.
    """

    pos: NDArray[np.float64]
    anchor: NDArray[np.bool_]
    edges: NDArray[np.intp]
    link_class: tuple = ("default",)
    class_code: NDArray[np.intp] = field(default_factory=lambda: np.zeros(0, np.intp))
    modality: tuple = ("range",)
    modality_code: NDArray[np.intp] = field(default_factory=lambda: np.zeros(0, np.intp))
    params: dict = field(default_factory=dict)
    dim: int = 2
    torus: NDArray[np.float64] | None = None
    labels: tuple | None = None
    multigraph: bool = False
    pos_sigma: NDArray[np.float64] | None = None
    prior_sigma: NDArray[np.float64] | None = None

    def __post_init__(self) -> None:
        freeze_arrays(self)
        for name, value in self.params.items():
            self.params[name] = readonly(value)

    @property
    def n_nodes(self) -> int:
        return int(self.pos.shape[0])

    @property
    def n_edges(self) -> int:
        return int(self.edges.shape[0])

    @property
    def nodes(self) -> Sequence[Hashable]:
        """Node labels in order (a ``range`` when the nodes are unlabelled)."""
        return range(self.n_nodes) if self.labels is None else self.labels

    def agents(self) -> list[Hashable]:
        """Agent labels in matrix order (as :func:`crlb.agents` of the graph)."""
        return [self.nodes[i] for i in np.flatnonzero(~self.anchor)]

    def anchors(self) -> list[Hashable]:
        """Anchor labels in node order."""
        return [self.nodes[i] for i in np.flatnonzero(self.anchor)]

    def links(
        self, modalities: Mapping[str, Modality] | None = None, *, nuisance: bool = False
    ) -> Links:
        """The measurements as :class:`crlb.network.Links`, as for a graph.

        ``nuisance=True`` reads ``pos_sigma`` and ``prior_sigma`` (uncertain
        anchors become parameters after the agents, with the priors), as
        :func:`crlb.network.extract_links` does for a graph.
        """
        nodes = self.nodes
        _require_agents(self.anchor)
        exact, prior = self.anchor, None
        if nuisance:
            uncertain, prior = prior_information(
                self.pos_sigma, self.prior_sigma, self.anchor, self.pos, self.dim, nodes
            )
            exact = self.anchor & ~uncertain  # uncertain anchors are parameters, like agents
        first, second, kept, labels = _orient_links(
            nodes, exact, self.edges[:, 0], self.edges[:, 1]
        )
        if kept.size < self.n_edges:
            self._refuse_dropped_clock_links(kept, modalities)
        codes = (
            self.link_class,
            self.class_code[kept],
            self.modality,
            self.modality_code[kept],
        )

        def read_param(name: str, default, sel: NDArray[np.intp]) -> NDArray[np.float64]:
            fill = np.nan if default is None else default  # NaN: a required one is missing
            if name not in self.params or self.params[name].ndim != 1:
                return np.full(sel.size, fill)
            values = self.params[name][kept[sel]]
            return np.where(np.isnan(values), fill, values)

        def read_list(name: str, modality: str, sel: NDArray[np.intp]) -> NDArray[np.float64]:
            if name not in self.params or self.params[name].ndim != 2:
                e = labels[int(sel[0])]
                raise InvalidNetworkError(
                    f"edge {e!r}: a {modality} link needs the list attribute {name!r}: give "
                    f"params[{name!r}] as one shared list or an (L, K) array (NaN-padded)",
                    edge=e,
                    param=name,
                )
            values = np.asarray(self.params[name][kept[sel]])
            used = ~np.isnan(values).all(axis=0)  # drop the columns that only pad
            return values[:, : int(np.flatnonzero(used)[-1]) + 1] if used.any() else values[:, :0]

        try:
            return _finish_links(
                nodes,
                self.pos,
                self.dim,
                exact,
                (first, second, labels),
                codes,
                read_param,
                self.torus,
                modalities,
                read_list=read_list,
                agent_mask=~self.anchor,
                prior=prior,
            )
        except InvalidNetworkError as exc:
            raise self._located(exc) from None

    def _refuse_dropped_clock_links(self, kept: NDArray[np.intp], modalities) -> None:
        """A clock-bias link between exact anchors is an error (as for a graph), not dropped."""
        registry = (
            default_modalities() if modalities is None else {**default_modalities(), **modalities}
        )
        dropped = np.ones(self.n_edges, dtype=bool)
        dropped[kept] = False
        for j, name in enumerate(self.modality):
            if name in registry and registry[name].clock_bias:
                bad = np.flatnonzero(dropped & (self.modality_code == j))
                if bad.size:
                    u, v = (self.nodes[i] for i in self.edges[bad[0]])
                    raise InvalidNetworkError(
                        f"edge {(u, v)!r} (edges[{int(bad[0])}]): the {name} link joins two "
                        "anchors: there is no agent clock bias to hold",
                        edge=(u, v),
                        param="modality",
                    )

    def _located(self, exc: InvalidNetworkError) -> InvalidNetworkError:
        """``exc`` with the row of the edge (and of its parameter array) it names, if unique."""
        if exc.edge is None or exc.edge[0] == exc.edge[1]:
            return exc
        index = {n: i for i, n in enumerate(self.nodes)} if self.labels is not None else None
        try:
            u, v = (x if index is None else index[x] for x in exc.edge)
        except (KeyError, TypeError):
            return exc
        E = self.edges
        rows = np.flatnonzero(((E[:, 0] == u) & (E[:, 1] == v)) | ((E[:, 0] == v) & (E[:, 1] == u)))
        if rows.size != 1:
            return exc
        j = int(rows[0])
        where = f"edges[{j}]"
        if exc.param in self.params:
            where += f", params[{exc.param!r}][{j}]"
        return InvalidNetworkError(
            f"{exc} ({where})", node=exc.node, edge=exc.edge, param=exc.param
        )

    def to_networkx(self) -> nx.Graph:
        """The same network as a networkx graph (``MultiGraph`` if ``multigraph``).

        Attributes at their default (``anchor=False``, ``link_class="default"``,
        ``modality="range"``, an unset parameter) are not written, so
        ``ArrayNetwork.from_networkx(net.to_networkx())`` gives the same arrays.
        """
        G = nx.MultiGraph() if self.multigraph else nx.Graph()
        if self.torus is not None:
            G.graph["torus"] = _torus_attribute(self.torus)
        nodes = self.nodes
        G.add_nodes_from(
            (nodes[i], {"pos": tuple(p), "anchor": True} if a else {"pos": tuple(p[: self.dim])})
            for i, (p, a) in enumerate(zip(self.pos.tolist(), self.anchor))
        )
        for name, arr in (("pos_sigma", self.pos_sigma), ("prior_sigma", self.prior_sigma)):
            if arr is None:
                continue
            for i in np.flatnonzero(~np.isnan(arr.reshape(self.n_nodes, -1)).all(axis=1)):
                if arr is self.prior_sigma or np.any(arr[i] != 0):  # 0: an exact anchor
                    G.nodes[nodes[i]][name] = sigma_value(arr, int(i))
        G.add_edges_from(
            (nodes[u], nodes[v], self._edge_data(j)) for j, (u, v) in enumerate(self.edges.tolist())
        )
        return G

    def _edge_data(self, j: int) -> dict:
        data = {}
        if self.link_class[self.class_code[j]] != "default":
            data["link_class"] = self.link_class[self.class_code[j]]
        if self.modality[self.modality_code[j]] != "range":
            data["modality"] = self.modality[self.modality_code[j]]
        for name, values in self.params.items():
            if values.ndim == 2:  # a list attribute: its numbers, without the padding
                row = values[j][~np.isnan(values[j])]
                if row.size:
                    data[name] = row.tolist()
            elif not np.isnan(values[j]):
                data[name] = float(values[j])
        return data

    @classmethod
    def from_networkx(cls, G: nx.Graph) -> ArrayNetwork:
        """The arrays of a graph that follows crlb's conventions (validated as for the graph).

        Node labels, positions (agents and anchors), anchor flags, ``pos_sigma``
        and ``prior_sigma``, link classes, modalities, per-edge model
        parameters (numbers and lists, such as ``thresholds``) and the torus
        are kept; other attributes are not.
        """
        if isinstance(G, ArrayNetwork):
            return G
        if G.is_directed():
            raise InvalidNetworkError(
                "an ArrayNetwork holds undirected links; convert the directed graph first"
            )
        extract_links(G, nuisance=True)  # the graph's own validation, with its messages
        nodes = list(G.nodes)
        index = {n: i for i, n in enumerate(nodes)}
        pos = [G.nodes[n]["pos"] for n in nodes]
        width = max(len(p) for p in pos)
        P = np.zeros((len(nodes), width))
        for i, p in enumerate(pos):
            P[i, : len(p)] = p
        anchor = np.array([G.nodes[n].get("anchor", False) for n in nodes], dtype=bool)
        rows = list(G.edges(data=True))
        edges = np.array([[index[u], index[v]] for u, v, _ in rows], dtype=np.intp).reshape(-1, 2)
        datas = [d for _, _, d in rows]
        present = {k for d in datas for k in d}
        params = {k: np.array([float(d.get(k, np.nan)) for d in datas]) for k in present & _NUMBERS}
        for k in sorted(present & _LISTS):
            params[k] = _padded([d.get(k, ()) for d in datas])
        agent_dims = {len(p) for p, a in zip(pos, anchor) if not a}
        dim = next(iter(agent_dims))
        sigmas = {
            name: graph_sigmas([G.nodes[n].get(name) for n in nodes], dim)
            for name in ("pos_sigma", "prior_sigma")
        }
        torus = G.graph.get("torus")
        return array_network(
            P,
            edges,
            anchor=anchor,
            link_class=[d.get("link_class", "default") for d in datas],
            modality=[d.get("modality", "range") for d in datas],
            params=params,
            dim=dim,
            torus=None if torus in (None, False) else torus,
            labels=None if nodes == list(range(len(nodes))) else nodes,
            multigraph=G.is_multigraph(),
            **sigmas,
        )


# the per-edge attributes of the built-in models: numbers, and lists of numbers
_NUMBERS = {k for m in default_modalities().values() for k in m.edge_params}
_LISTS = {k for m in default_modalities().values() for k in m.edge_lists}


def _padded(rows: list) -> NDArray[np.float64]:
    """Lists of numbers of several lengths as one NaN-padded ``(L, K)`` array."""
    out = np.full((len(rows), max(map(len, rows), default=0)), np.nan)
    for r, row in enumerate(rows):
        out[r, : len(row)] = row
    return out


def _torus_attribute(box: NDArray[np.float64]):
    return float(box[0]) if np.all(box == box[0]) else tuple(box.tolist())


def array_network(
    pos: ArrayLike,
    edges: ArrayLike,
    *,
    anchor: ArrayLike | None = None,
    link_class: str | Sequence[str] = "default",
    modality: str | Sequence[str] = "range",
    params: Mapping[str, ArrayLike] | None = None,
    dim: int | None = None,
    torus: float | Sequence[float] | None = None,
    labels: Sequence[Hashable] | None = None,
    multigraph: bool = False,
    pos_sigma: ArrayLike | None = None,
    prior_sigma: ArrayLike | None = None,
) -> ArrayNetwork:
    """A validated :class:`~crlb.ArrayNetwork` from arrays.

    Parameters
    ----------
    pos : array_like, shape (n, 2) or (n, 3)
        Node positions [m], finite, each coordinate at most 1e15 in magnitude.
    edges : array_like of int, shape (L, 2)
        Endpoint node indices per link.
    anchor : array_like of bool, shape (n,), optional
        Anchor mask (default: no anchors). Booleans only.
    link_class, modality : str or sequence of str
        One name for every link, or one per link.
    params : mapping of str to array_like, optional
        Per-link model parameters of :mod:`crlb.measurements`: numbers
        (``path_loss_exponent``, ``sigma_db``, ``p0``, ``threshold``), shape
        (L,) or one number for every link (NaN: the model's default; a
        required one, such as ``threshold``, NaN where not used); lists
        (``thresholds``), one shared sequence of K numbers, or per link an
        (L, K) array or a list of L sequences of several lengths (NaN pads a
        row at its end).
    dim : int, optional
        The agents' dimension (default: the positions' ``D``; 2 with 3-D
        positions means 2-D agents at height 0 seeing 3-D anchors, whose
        agents' third coordinate must be 0).
    torus : float or sequence of float, optional
        Torus side(s) [m] (``inf`` for an axis that is not periodic).
    labels : sequence, optional
        Node labels (unique, hashable), used in results and error messages.
    multigraph : bool
        Allow a pair to be linked more than once (repeated measurements).
    pos_sigma : array_like, optional
        Anchors known up to a Gaussian error: shape (n,) standard deviations
        [m] or (n, d, d) covariances [m^2], or one number for every anchor;
        0 or NaN: an exact anchor (and at the agents).
    prior_sigma : array_like, optional
        Priors on agents' positions, in the same forms (positive definite);
        NaN: no prior (NaN or 0 at the anchors).

    Returns
    -------
    ArrayNetwork

    Raises
    ------
    InvalidNetworkError
        Wrong shapes or types, a non-finite or too large coordinate (naming
        the node), an endpoint index out of range, a self-loop or a pair linked
        twice in a simple network (naming the edge), repeated labels, a bad
        parameter value or list (naming the array and the index), a negative,
        non-symmetric or indefinite ``pos_sigma``/``prior_sigma``, or one on a
        node of the other kind (naming the array, the index and the node).

    Examples
    --------
    >>> net = array_network([[0.0, 0.0], [3.0, 4.0]], [[0, 1]], anchor=[True, False])
    >>> net.links().diff.tolist()
    [[3.0, 4.0]]

    An anchor known to 0.5 m, and an agent with a prior of 10 m:

    >>> net = array_network([[0.0, 0.0], [3.0, 4.0]], [[0, 1]], anchor=[True, False],
    ...                     pos_sigma=[0.5, np.nan], prior_sigma=10.0)
    >>> net.links(nuisance=True).n_uncertain
    1
    """
    return _network(
        _positions(pos),
        edges,
        anchor,
        link_class,
        modality,
        params,
        dim,
        torus,
        labels,
        multigraph,
        sigmas=(pos_sigma, prior_sigma),
    )


def _network(
    P,
    edges,
    anchor,
    link_class,
    modality,
    params,
    dim,
    torus,
    labels,
    multigraph,
    *,
    known=False,
    sigmas=(None, None),
) -> ArrayNetwork:
    """`array_network` on validated positions; ``known``: the edges are unique valid pairs."""
    n = P.shape[0]
    names = _labels(labels, n)
    nodes = range(n) if names is None else names
    mask = _anchor(anchor, n)
    E = edges if known else _edges(edges, n, nodes)
    agent_dim = _dim(dim, P, mask, nodes)
    box = None if torus is None else _torus_box(torus, P.shape[1])
    if not isinstance(multigraph, (bool, np.bool_)):
        raise InvalidParameterError(
            f"multigraph must be true or false, got {multigraph!r}", param="multigraph"
        )
    if not (multigraph or known):
        _refuse_repeated(E, nodes)
    class_names, class_code = _names("link_class", link_class, E.shape[0])
    modality_names, modality_code = _names("modality", modality, E.shape[0])
    pos_sigma, prior_sigma = (
        node_sigmas(name, value, mask, agent_dim, nodes)
        for name, value in zip(("pos_sigma", "prior_sigma"), sigmas)
    )
    return ArrayNetwork(
        pos=P,
        anchor=mask,
        edges=E,
        link_class=class_names,
        class_code=class_code,
        modality=modality_names,
        modality_code=modality_code,
        params=_params(params, E.shape[0]),
        dim=agent_dim,
        torus=box,
        labels=names,
        multigraph=bool(multigraph),
        pos_sigma=pos_sigma,
        prior_sigma=prior_sigma,
    )


def network_from_adjacency(pos: ArrayLike, adjacency, **kwargs) -> ArrayNetwork:
    """An :class:`~crlb.ArrayNetwork` whose links are the nonzeros of a symmetric adjacency matrix.

    Each unordered pair ``i < j`` with ``A[i, j] != 0`` (or ``A[j, i] != 0``)
    is one link; the values are not used. Keyword arguments as for
    :func:`~crlb.array_network` (per-link arrays in the order of the pairs
    ``(i, j)``, sorted by ``i`` then ``j``).

    Examples
    --------
    >>> import scipy.sparse as sp
    >>> A = sp.csr_array(([1, 1], ([0, 1], [1, 2])), shape=(3, 3))
    >>> net = network_from_adjacency([[0, 0], [1, 0], [2, 0.5]], A, anchor=[True, False, True])
    >>> net.edges.tolist()
    [[0, 1], [1, 2]]
    """
    try:
        A = sp.coo_array(adjacency)
    except (TypeError, ValueError) as exc:
        raise InvalidNetworkError(f"adjacency: not a matrix ({exc})", param="adjacency") from None
    n = np.shape(pos)[0] if np.ndim(pos) == 2 else -1
    if A.ndim != 2 or A.shape[0] != A.shape[1] or A.shape[0] != n:
        raise InvalidNetworkError(
            f"adjacency must be square with one row per node ({n}), got shape {A.shape}",
            param="adjacency",
        )
    nz = A.data != 0
    i, j = A.row[nz].astype(np.intp), A.col[nz].astype(np.intp)
    lo, hi = np.minimum(i, j), np.maximum(i, j)
    pairs = np.unique(np.stack([lo, hi], axis=1), axis=0)
    return array_network(pos, pairs, **kwargs)


def radius_network(
    pos: ArrayLike,
    radius: float,
    *,
    anchor: ArrayLike | None = None,
    torus: float | Sequence[float] | None = None,
    labels: Sequence[Hashable] | None = None,
    link_class: str = "default",
    modality: str = "range",
    pos_sigma: ArrayLike | None = None,
    prior_sigma: ArrayLike | None = None,
) -> ArrayNetwork:
    """Link every pair of nodes within ``radius`` (KD-tree; minimum image on a torus).

    Pairs of exact anchors are not linked (they carry no information); a pair
    with an uncertain anchor (``pos_sigma``) is. On a torus
    the positions may lie anywhere; distances use the minimum image, as the
    Fisher assembly does.

    Parameters
    ----------
    pos : array_like, shape (n, 2) or (n, 3)
        Positions [m].
    radius : float
        Link radius R [m]: pairs at distance <= R are linked.
    anchor, labels, link_class, modality, pos_sigma, prior_sigma
        As for :func:`~crlb.array_network`.
    torus : float or sequence of float, optional
        Torus side(s) [m], ``inf`` for an axis that is not periodic.

    Examples
    --------
    >>> net = radius_network([[0.5, 0.5], [9.5, 0.5], [5.0, 5.0]], 1.5, torus=10.0)
    >>> net.edges.tolist()  # 0 and 1 are 1 m apart across the boundary
    [[0, 1]]
    """
    P = _positions(pos)
    R = positive("radius", radius, unit="m")
    if R > MAX_COORDINATE:
        raise InvalidParameterError(f"radius must be at most {MAX_COORDINATE:g} m", param="radius")
    mask = _anchor(anchor, P.shape[0])
    box = None if torus is None else _torus_box(torus, P.shape[1])
    pairs = _pairs_within(P, R, box)
    nodes = _labels(labels, P.shape[0]) or range(P.shape[0])
    sig = node_sigmas("pos_sigma", pos_sigma, mask, P.shape[1], nodes)
    exact = mask & ~uncertain_anchors(sig, mask.size)
    pairs = pairs[~(exact[pairs[:, 0]] & exact[pairs[:, 1]])]
    # the tree's pairs i < j are unique and in range: no need to check them again
    return _network(
        P,
        pairs,
        mask,
        link_class,
        modality,
        None,
        None,
        torus,
        labels,
        False,
        known=True,
        sigmas=(sig, prior_sigma),
    )


def _pairs_within(P: NDArray[np.float64], R: float, box: NDArray[np.float64] | None):
    """Pairs ``i < j`` with (minimum-image) distance <= R."""
    from scipy.spatial import cKDTree  # not at import: reading a network does not need it

    if box is None:
        tree = cKDTree(P)
    else:
        # periodic axes: wrap into [0, side); the others: a box wider than the
        # data by more than 2R, so the tree's wrap never joins two nodes
        X = P.copy()
        sides = box.copy()
        for a in range(P.shape[1]):
            if np.isfinite(box[a]):
                X[:, a] = np.mod(X[:, a], box[a])
                X[X[:, a] >= box[a], a] = 0.0  # mod rounding up to the side
            else:
                X[:, a] -= X[:, a].min()
                sides[a] = X[:, a].max() + 2.0 * R + 1.0
        tree = cKDTree(X, boxsize=sides)
    # query_pairs' own (deterministic) order, so random_network's graphs keep their edge order
    return tree.query_pairs(R, output_type="ndarray").astype(np.intp).reshape(-1, 2)


def _positions(pos: ArrayLike) -> NDArray[np.float64]:
    arr = np.asarray(pos)
    if arr.dtype == object or arr.dtype.kind not in "iuf":
        raise InvalidNetworkError(
            f"pos must be an array of numbers (got dtype {arr.dtype})", param="pos"
        )
    if arr.ndim != 2 or arr.shape[1] not in (2, 3):
        raise InvalidNetworkError(
            f"pos must have shape (n, 2) or (n, 3), got {arr.shape}", param="pos"
        )
    P = arr.astype(float)
    bad = np.flatnonzero(~(np.abs(P) <= MAX_COORDINATE).all(axis=1))
    if bad.size:
        raise InvalidNetworkError(
            f"node {int(bad[0])}: position {P[bad[0]].tolist()} must be finite and at most "
            f"{MAX_COORDINATE:g} m per coordinate",
            node=int(bad[0]),
            param="pos",
        )
    return P


def _labels(labels, n: int) -> tuple | None:
    if labels is None:
        return None
    names = tuple(labels)
    if len(names) != n:
        raise InvalidNetworkError(f"labels: {len(names)} labels for {n} nodes", param="labels")
    try:
        unique = len(set(names))
    except TypeError:
        raise InvalidNetworkError("labels must be hashable", param="labels") from None
    if unique != n:
        seen: set = set()
        dup = next(x for x in names if x in seen or seen.add(x))
        raise InvalidNetworkError(
            f"labels: node id {dup!r} appears twice", node=dup, param="labels"
        )
    return names


def _anchor(anchor, n: int) -> NDArray[np.bool_]:
    if anchor is None:
        return np.zeros(n, dtype=bool)
    arr = np.asarray(anchor)
    if arr.dtype != bool:
        raise InvalidNetworkError(
            f"anchor must be an array of booleans (a flag is a bool), got dtype {arr.dtype}",
            param="anchor",
        )
    if arr.shape != (n,):
        raise InvalidNetworkError(f"anchor must have shape ({n},), got {arr.shape}", param="anchor")
    return arr.copy()


def _edges(edges, n: int, nodes) -> NDArray[np.intp]:
    arr = np.asarray(edges)
    if arr.size == 0:
        return np.zeros((0, 2), dtype=np.intp)
    if arr.dtype.kind not in "iu":
        raise InvalidNetworkError(
            f"edges must be an array of node indices (integers), got dtype {arr.dtype}",
            param="edges",
        )
    if arr.ndim != 2 or arr.shape[1] != 2:
        raise InvalidNetworkError(f"edges must have shape (L, 2), got {arr.shape}", param="edges")
    bad = np.flatnonzero(((arr < 0) | (arr >= n)).any(axis=1))
    if bad.size:
        raise InvalidNetworkError(
            f"edges[{int(bad[0])}] = {arr[bad[0]].tolist()}: node indices must be in [0, {n})",
            param="edges",
        )
    E = arr.astype(np.intp)
    loops = np.flatnonzero(E[:, 0] == E[:, 1])
    if loops.size:
        u = nodes[E[loops[0], 0]]
        raise InvalidNetworkError(
            f"self-loop at node {u!r}: a node cannot measure itself", node=u, edge=(u, u)
        )
    return E


def _refuse_repeated(E: NDArray[np.intp], nodes) -> None:
    """A pair linked twice (in either direction) is an error naming it."""
    n = len(nodes)
    key = np.sort(np.minimum(E[:, 0], E[:, 1]) * n + np.maximum(E[:, 0], E[:, 1]))
    same = np.flatnonzero(key[1:] == key[:-1])
    if same.size:
        u, v = nodes[int(key[same[0]] // n)], nodes[int(key[same[0]] % n)]
        raise InvalidNetworkError(
            f"edge {(u, v)!r} appears twice: a repeated measurement needs multigraph=True",
            edge=(u, v),
        )


def _dim(dim, P: NDArray[np.float64], anchor: NDArray[np.bool_], nodes) -> int:
    D = P.shape[1]
    if dim is None:
        return D
    if type(dim) is not int or dim not in (2, 3) or dim > D:
        raise InvalidParameterError(
            f"dim must be 2 or 3 and at most the positions' {D} coordinates, got {dim!r}",
            param="dim",
        )
    if dim < D:
        lifted = np.flatnonzero(~anchor & (P[:, dim:] != 0).any(axis=1))
        if lifted.size:
            n = nodes[lifted[0]]
            raise InvalidNetworkError(
                f"agent {n!r} has a height but the agents are {dim}-D (their third "
                "coordinate must be 0)",
                node=n,
                param="pos",
            )
    return dim


def _names(what: str, value, L: int) -> tuple[tuple, NDArray[np.intp]]:
    if isinstance(value, str):
        return (value,), np.zeros(L, dtype=np.intp)
    values = list(value)
    if len(values) != L:
        raise InvalidNetworkError(f"{what}: {len(values)} values for {L} links", param=what)
    bad = next((i for i, v in enumerate(values) if not isinstance(v, str)), None)
    if bad is not None:
        raise InvalidNetworkError(
            f"{what}[{bad}] must be a string, got {values[bad]!r}", param=what
        )
    names = tuple(dict.fromkeys(values)) or (("default",) if what == "link_class" else ("range",))
    lookup = {n: i for i, n in enumerate(names)}
    return names, np.fromiter(map(lookup.__getitem__, values), np.intp, L)


def _params(params, L: int) -> dict[str, NDArray[np.float64]]:
    """Per-link numbers ``(L,)`` and lists ``(L, K)`` (a shared list: a broadcast view)."""
    out = {}
    for name, values in (params or {}).items():
        if not isinstance(name, str):
            raise InvalidNetworkError(f"params: the key {name!r} is not a string", param=str(name))
        is_list = name in _LISTS
        arr = _padded_list(name, values, L) if is_list else np.asarray(values)
        if arr.dtype == object or arr.dtype.kind not in "iuf":
            what = "lists of numbers" if is_list else f"an array of {L} numbers (one per link)"
            raise InvalidNetworkError(f"params[{name!r}] must be {what}", param=name)
        arr = arr.astype(float)
        if arr.ndim == 0:
            arr = np.full(L, float(arr))
        elif is_list and arr.ndim == 1:  # one list shared by every link
            arr = np.broadcast_to(arr, (L, arr.size))
        if arr.shape[:1] != (L,) or arr.ndim not in ((2,) if is_list else (1, 2)):
            what = f"one list or {L} lists" if is_list else f"an array of {L} numbers"
            raise InvalidNetworkError(
                f"params[{name!r}] must be {what} (one per link), got shape {arr.shape}",
                param=name,
            )
        _check_finite(name, arr)
        out[name] = arr
    return out


def _padded_list(name: str, values, L: int):
    """A list attribute as an array: as given, or ragged rows padded with NaN."""
    if isinstance(values, np.ndarray):
        return values
    try:
        return np.asarray(values, dtype=float)
    except (TypeError, ValueError):
        pass
    try:
        rows = [np.asarray(v, dtype=float).reshape(-1) for v in values]
    except (TypeError, ValueError):
        raise InvalidNetworkError(
            f"params[{name!r}] must be one list of numbers or one per link", param=name
        ) from None
    return _padded(rows)


def _check_finite(name: str, arr: NDArray[np.float64]) -> None:
    """Finite numbers; NaN is "not given" (in a list: padding after its last number)."""
    bad = np.isinf(arr)
    if arr.ndim == 2:  # padding only at the end of a row: no number after a NaN
        bad |= ~np.isnan(arr) & (np.cumsum(np.isnan(arr), axis=1) > 0)
    rows = np.flatnonzero(bad if arr.ndim == 1 else bad.any(axis=1))
    if rows.size:
        j = int(rows[0])
        raise InvalidNetworkError(
            f"params[{name!r}][{j}] = {np.asarray(arr[j]).tolist()}: must be finite "
            + (
                "(NaN only as padding after the last number)"
                if arr.ndim == 2
                else "(NaN: the default)"
            ),
            param=name,
        )
