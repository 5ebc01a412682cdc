r"""The geometry matrix F_G as a sympy Matrix, from a networkx graph.

:func:`geometry_matrix` builds the same ``F_G`` as :func:`crlb.geometry_matrix`
(same graph conventions, same agent order, same ``[x_1..x_N, y_1..y_N]``
ordering) but with the agents' coordinates as symbols ``x_k, y_k (, z_k)``.
Each link's gradient comes from ``sympy.diff`` of its measurement function
(range ``||d||``, bearing ``atan2``, elevation, RSS ``P0 - 10 n_p log10 ||d||``),
an independent route from the numeric core's hand-written gradients.

>>> import networkx as nx
>>> G = nx.Graph()
>>> G.add_node(1, pos=(0.3, 0.2))
>>> G.add_node("a", pos=(0.0, 0.0), anchor=True)
>>> G.add_edge(1, "a")
>>> geometry_matrix(G)
Matrix([
[ x_1**2/(x_1**2 + y_1**2), x_1*y_1/(x_1**2 + y_1**2)],
[x_1*y_1/(x_1**2 + y_1**2),  y_1**2/(x_1**2 + y_1**2)]])

In the paper's notation (proof of Theorem 1) the entries are functions of the
link angles: ``form="angles"`` writes each link's difference as
``d_km (cos phi_km, sin phi_km)`` and :func:`paper_geometry_matrix` writes the
paper's case formulas straight from the neighbourhoods; the two agree exactly.

>>> geometry_matrix(G, form="angles")
Matrix([
[         cos(phi_1a)**2, sin(phi_1a)*cos(phi_1a)],
[sin(phi_1a)*cos(phi_1a),          sin(phi_1a)**2]])

:func:`lambdify_geometry` compiles the symbolic matrix into a numpy function
of the agent positions, vectorized over a batch of deployments. Symbolic work
is for small graphs: more than ``max_agents`` agents is refused (use the
numeric :func:`crlb.geometry_matrix`).
"""

from __future__ import annotations

import functools
from collections.abc import Hashable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import networkx as nx
import numpy as np
import sympy as sp
from numpy.typing import ArrayLike, NDArray

from crlb._lib.validate import integer
from crlb.errors import InvalidNetworkError, InvalidParameterError
from crlb.network import Links, agents, extract_links

__all__ = [
    "DEFAULT_MODALITIES",
    "GeometryFunction",
    "angle_symbols",
    "geometry_matrix",
    "lambdify_geometry",
    "link_functions",
    "paper_geometry_matrix",
    "position_symbols",
]

DEFAULT_MODALITIES = ("range", "bearing", "rss", "elevation")
"""Modalities with a symbolic measurement function."""

_AXES = ("x", "y", "z")
_DELTA = sp.symbols("delta_1:4", real=True)  # template difference x_k - x_m
_NP = sp.Symbol("n_p", positive=True)  # path-loss exponent in the RSS template


def _measurement(name: str, D: int) -> sp.Expr:
    """Symbolic f(delta) of a modality in embedding dimension D (P0 omitted)."""
    d = _DELTA[:D]
    if name == "range":
        return sp.sqrt(sum(c**2 for c in d))
    if name == "bearing":
        return sp.atan2(d[1], d[0])
    if name == "elevation":
        if D != 3:
            raise InvalidNetworkError(
                f"the elevation modality needs 3-D positions, got {D}-D differences"
            )
        return sp.atan2(d[2], sp.sqrt(d[0] ** 2 + d[1] ** 2))
    if name == "rss":
        return -10 * _NP * sp.log(sp.sqrt(sum(c**2 for c in d))) / sp.log(10)
    raise InvalidNetworkError(  # pragma: no cover - filtered by the caller
        f"no symbolic measurement function for modality {name!r}"
    )


@functools.cache
def _gradient_template(name: str, D: int) -> tuple[sp.Expr, ...]:
    f = _measurement(name, D)
    return tuple(sp.simplify(sp.diff(f, c)) for c in _DELTA[:D])


def _exact(v: Any) -> sp.Expr:
    """A float as the exact rational of its shortest decimal repr (0.1 -> 1/10)."""
    if isinstance(v, sp.Basic):
        return v
    if isinstance(v, (int, np.integer)):
        return sp.Integer(int(v))
    return sp.Rational(repr(float(v)))


def _coordinate(node: Hashable, v: Any) -> sp.Expr:
    if isinstance(v, (sp.Basic, int, float, np.integer, np.floating)) and not isinstance(v, bool):
        return _exact(v)
    raise InvalidParameterError(
        f"fixed[{node!r}]: coordinates must be numbers or sympy expressions, got {v!r}"
    )


def _name(label: Hashable) -> str:
    return str(label)


def position_symbols(
    G: nx.Graph,
    *,
    fixed: Mapping[Hashable, Sequence[Any]] | None = None,
    symbolic_anchors: bool = False,
) -> dict[Hashable, tuple[sp.Expr, ...]]:
    """Symbolic position of every node: agents ``(x_k, y_k(, z_k))``, anchors numeric.

    Parameters
    ----------
    G : networkx.Graph
        The network (conventions in :mod:`crlb.network`).
    fixed : dict, optional
        ``{node: (x, y(, z))}``: numbers or sympy expressions replacing the
        symbols of these nodes (agents or anchors).
    symbolic_anchors : bool
        Give anchors symbols too (``x_a, y_a``) instead of their ``pos``.

    Returns
    -------
    dict
        Node -> tuple of sympy expressions, of the node's own dimension.
        Floats become the exact rationals of their decimal representation.

    Raises
    ------
    InvalidParameterError
        ``fixed`` names a node not in ``G`` or gives the wrong number of
        coordinates.
    """
    fixed = {} if fixed is None else dict(fixed)
    for node in fixed:
        if node not in G:
            raise InvalidParameterError(f"fixed: node {node!r} is not in the graph")
    agent_set = set(agents(G))
    names = [_name(n) for n in G.nodes]
    if len(set(names)) != len(names):
        raise InvalidNetworkError(
            "node labels must have distinct string forms to name their symbols "
            f"(got {sorted(names)!r})"
        )
    out = {}
    for node, data in G.nodes(data=True):
        pos = tuple(data.get("pos", ()))
        if node in fixed:
            value = tuple(fixed[node])
            if len(value) != len(pos):
                raise InvalidParameterError(
                    f"fixed[{node!r}] must have {len(pos)} coordinates like its 'pos', "
                    f"got {len(value)}"
                )
            out[node] = tuple(_coordinate(node, v) for v in value)
        elif node in agent_set or symbolic_anchors:
            out[node] = tuple(
                sp.Symbol(f"{_AXES[i]}_{_name(node)}", real=True) for i in range(len(pos))
            )
        else:
            out[node] = tuple(_exact(v) for v in pos)
    return out


def _pair(G: nx.Graph, order: Mapping, u: Hashable, v: Hashable) -> tuple[Hashable, Hashable]:
    """Canonical orientation of a pair: the agent first, else the earlier node."""
    au, av = bool(G.nodes[u].get("anchor", False)), bool(G.nodes[v].get("anchor", False))
    if au and not av:
        return v, u
    if av and not au:
        return u, v
    return (u, v) if order[u] <= order[v] else (v, u)


def _pair_label(u: Hashable, v: Hashable) -> str:
    a, b = _name(u), _name(v)
    return f"{a}{b}" if len(a) == 1 and len(b) == 1 else f"{a},{b}"


def angle_symbols(u: Hashable, v: Hashable) -> tuple[sp.Symbol, sp.Symbol]:
    """``(d_uv, phi_uv)``: the length [m] and angle [rad] of the link difference ``x_u - x_v``."""
    label = _pair_label(u, v)
    return sp.Symbol(f"d_{label}", positive=True), sp.Symbol(f"phi_{label}", real=True)


def _checked_links(G: nx.Graph, modalities: Iterable[str], max_agents: int) -> Links:
    integer("max_agents", max_agents)
    if isinstance(G, nx.Graph):
        n_agents = len(agents(G))
        if n_agents > max_agents:
            raise InvalidParameterError(
                f"the graph has {n_agents} agents, more than max_agents={max_agents}: symbolic "
                "F_G is for small graphs; use the numeric crlb.geometry_matrix(G) (or raise "
                "max_agents)"
            )
    links = extract_links(G)
    allowed = tuple(modalities)
    for name in allowed:
        if name not in DEFAULT_MODALITIES:
            raise InvalidParameterError(
                f"modalities: no symbolic model for {name!r} "
                f"(known: {', '.join(DEFAULT_MODALITIES)}){_WHY_NOT.get(name, '')}",
                param="modalities",
            )
    for j, name in enumerate(links.modality_names):
        if name in _WHY_NOT:
            e = links.edges[int(np.flatnonzero(links.modality_code == j)[0])]
            raise InvalidNetworkError(
                f"edge {e!r}: no symbolic model for the {name} modality{_WHY_NOT[name]}",
                edge=e,
                param="modality",
            )
        if name not in allowed:
            e = links.edges[int(np.flatnonzero(links.modality_code == j)[0])]
            raise InvalidNetworkError(
                f"edge {e!r}: modality {name!r} is not in modalities={allowed!r}",
                edge=e,
                param="modality",
            )
    return links


# The numeric core's modalities that F_G here cannot express, and why.
_WHY_NOT = {
    "pseudorange": (
        ": its clock bias is a parameter besides the positions, which F_G does not hold; "
        "use the numeric crlb.nuisance.joint_fisher_matrix or crlb.nuisance.efim"
    ),
    "qrss": (
        ": its information depends on the distance through the quantizer, so it is not "
        "g times a geometry term; use the numeric crlb.fisher_matrix"
    ),
    "proximity": (
        ": its information depends on the distance through the threshold, so it is not "
        "g times a geometry term; use the numeric crlb.fisher_matrix"
    ),
}


def _link_differences(
    G: nx.Graph, links: Links, pos: Mapping[Hashable, tuple[sp.Expr, ...]]
) -> list[tuple[sp.Expr, ...]]:
    """Symbolic ``x_k - x_m`` per link in the embedding dimension (torus wrap kept)."""
    D = links.diff.shape[1]
    out = []
    for i, (u, v) in enumerate(links.edges):
        pu = tuple(pos[u]) + (0,) * (D - len(pos[u]))
        pv = tuple(pos[v]) + (0,) * (D - len(pos[v]))
        raw_u = np.zeros(D)
        raw_v = np.zeros(D)
        raw_u[: len(G.nodes[u]["pos"])] = G.nodes[u]["pos"]
        raw_v[: len(G.nodes[v]["pos"])] = G.nodes[v]["pos"]
        shift = links.diff[i] - (raw_u - raw_v)  # minimum-image wrap: a multiple of the box
        out.append(tuple(a - b + (_exact(s) if s != 0 else 0) for a, b, s in zip(pu, pv, shift)))
    return out


def _gradient(name: str, diff: Sequence[sp.Expr], n_p: float, dim: int) -> list[sp.Expr]:
    template = _gradient_template(name, len(diff))
    subs = dict(zip(_DELTA, diff))
    if name == "rss":
        subs[_NP] = _exact(n_p)
    return [template[p].subs(subs) for p in range(dim)]


_D = sp.Symbol("d", positive=True)
_PHI = sp.Symbol("phi", real=True)


@functools.cache
def _angle_template(name: str) -> tuple[sp.Expr, ...]:
    diff = (_D * sp.cos(_PHI), _D * sp.sin(_PHI))
    return tuple(sp.trigsimp(g) for g in _gradient(name, diff, _NP, 2))


def _angle_gradient(name: str, d: sp.Symbol, phi: sp.Symbol) -> list[sp.Expr]:
    return [g.subs({_D: d, _PHI: phi}) for g in _angle_template(name)]


def geometry_matrix(
    G: nx.Graph,
    *,
    fixed: Mapping[Hashable, Sequence[Any]] | None = None,
    modalities: Iterable[str] = DEFAULT_MODALITIES,
    max_agents: int = 8,
    link_class: str | None = None,
    symbolic_anchors: bool = False,
    form: str = "positions",
) -> sp.Matrix:
    r"""The geometry matrix F_G as a sympy Matrix.

    Parameters
    ----------
    G : networkx.Graph
        The network (conventions in :mod:`crlb.network`; the numeric ``pos``
        of agents is only used to validate the graph and pick torus images).
    fixed : dict, optional
        ``{node: (x, y(, z))}`` numbers or sympy expressions replacing the
        symbols of these nodes (see :func:`position_symbols`).
    modalities : iterable of str
        Modalities allowed in ``G`` (edge attribute ``modality``); an edge of
        another modality raises.
    max_agents : int
        Refuse graphs with more agents than this.
    link_class : str, optional
        Use only the links of this class (``F_G^c``).
    symbolic_anchors : bool
        Anchors' coordinates as symbols too.
    form : {"positions", "angles"}
        ``"positions"``: entries in the coordinates. ``"angles"`` (2-D only):
        each link difference written as ``d_km (cos phi_km, sin phi_km)``
        (symbols from :func:`angle_symbols`), so range entries are the
        paper's ``cos^2 phi_km``, ``sin phi_km cos phi_km``, ...

    Returns
    -------
    sympy.Matrix, shape (d N, d N)
        Ordering ``[x_1..x_N, y_1..y_N(, z_1..z_N)]`` over :func:`crlb.agents`.

    Raises
    ------
    InvalidParameterError
        More than ``max_agents`` agents, an unknown name in ``modalities``,
        a bad ``fixed``, an unknown ``form``, or ``form="angles"`` on a 3-D
        network.
    InvalidNetworkError
        As :func:`crlb.network.extract_links`; or an edge whose modality is
        not in ``modalities``.

    Notes
    -----
    :math:`F_G = \sum_l J_l^T J_l` with :math:`J_l` the gradient of the link's
    :math:`f(x_k - x_m)`: :math:`+\nabla f` in agent k's columns and
    :math:`-\nabla f` in agent m's (Theorem 1 of the paper). On a torus the
    minimum image chosen at the graph's ``pos`` is kept, so the matrix is
    exact near those positions.

    Examples
    --------
    The paper's entries for two agents and an anchor (proof of Theorem 1):

    >>> import networkx as nx
    >>> G = nx.Graph()
    >>> G.add_nodes_from([(1, {"pos": (0.0, 0.0)}), (2, {"pos": (1.0, 0.0)})])
    >>> G.add_node("a", pos=(0.0, 1.0), anchor=True)
    >>> G.add_edges_from([(1, 2), (1, "a")])
    >>> F = geometry_matrix(G, form="angles")
    >>> F[0, 0], F[0, 1], F[0, 3]
    (cos(phi_12)**2 + cos(phi_1a)**2, -cos(phi_12)**2, -sin(phi_12)*cos(phi_12))
    """
    if form not in ("positions", "angles"):
        raise InvalidParameterError(f"form must be 'positions' or 'angles', got {form!r}")
    links = _checked_links(G, modalities, max_agents)
    N, d = links.n_agents, links.dim
    if form == "angles":
        if links.diff.shape[1] != 2:
            raise InvalidParameterError("form='angles' needs a 2-D network (agents and anchors)")
        if fixed is not None or symbolic_anchors:
            raise InvalidParameterError("fixed and symbolic_anchors apply to form='positions' only")
        order = {n: i for i, n in enumerate(G.nodes)}
        grads = []
        for i, (u, v) in enumerate(links.edges):
            name = links.modality_names[links.modality_code[i]]
            ds, phi = angle_symbols(*_pair(G, order, u, v))
            g = _angle_gradient(name, ds, phi)
            if _pair(G, order, u, v) != (u, v):  # the difference runs the other way
                g = [-c for c in g]
            if name == "rss":
                g = [c.subs(_NP, _exact(links.params["path_loss_exponent"][i])) for c in g]
            grads.append(g)
    else:
        pos = position_symbols(G, fixed=fixed, symbolic_anchors=symbolic_anchors)
        diffs = _link_differences(G, links, pos)
        n_p = links.params.get("path_loss_exponent")
        grads = [
            _gradient(
                links.modality_names[links.modality_code[i]],
                diffs[i],
                float(n_p[i]) if n_p is not None and np.isfinite(n_p[i]) else 2.0,
                d,
            )
            for i in range(len(diffs))
        ]
    keep = _class_mask(links, link_class)
    F = sp.zeros(d * N, d * N)
    for i, g in enumerate(grads):
        if not keep[i]:
            continue
        k, m = int(links.k[i]), int(links.m[i])
        for p in range(d):
            for q in range(d):
                t = g[p] * g[q]
                F[p * N + k, q * N + k] += t
                if m >= 0:
                    F[p * N + m, q * N + m] += t
                    F[p * N + k, q * N + m] -= t
                    F[p * N + m, q * N + k] -= t
    return F


def _class_mask(links: Links, link_class: str | None) -> NDArray[np.bool_]:
    if link_class is None:
        return np.ones(len(links.k), dtype=bool)
    if link_class not in links.class_names:
        return np.zeros(len(links.k), dtype=bool)
    return links.class_code == links.class_names.index(link_class)


def link_functions(
    G: nx.Graph,
    *,
    fixed: Mapping[Hashable, Sequence[Any]] | None = None,
    modalities: Iterable[str] = DEFAULT_MODALITIES,
    max_agents: int = 8,
) -> list[tuple[tuple[Hashable, Hashable], str, sp.Expr]]:
    """Each link's measurement function ``f_l`` of the positions (``P0`` omitted).

    Returns
    -------
    list of ((u, v), link_class, f_l)
        In the numeric core's link order, agent endpoint first.

    Examples
    --------
    >>> import networkx as nx
    >>> G = nx.Graph()
    >>> G.add_node(1, pos=(1.0, 0.0))
    >>> G.add_node("a", pos=(0.0, 0.0), anchor=True)
    >>> G.add_edge(1, "a")
    >>> link_functions(G)
    [((1, 'a'), 'default', sqrt(x_1**2 + y_1**2))]
    """
    links = _checked_links(G, modalities, max_agents)
    pos = position_symbols(G, fixed=fixed)
    diffs = _link_differences(G, links, pos)
    out = []
    for i, diff in enumerate(diffs):
        name = links.modality_names[links.modality_code[i]]
        f = _measurement(name, len(diff))
        subs = dict(zip(_DELTA, diff))
        if name == "rss":
            subs[_NP] = _exact(links.params["path_loss_exponent"][i])
        out.append((links.edges[i], links.class_names[links.class_code[i]], f.subs(subs)))
    return out


def paper_geometry_matrix(G: nx.Graph, *, max_agents: int = 8) -> sp.Matrix:
    r"""The paper's case formulas for F_G of 2-D range links (proof of Theorem 1).

    Written straight from the neighbourhoods, not from gradients:

    .. math::

        (F_G)_{x_k x_m} = \begin{cases} \sum_{i \in \mathcal N(k)} \cos^2\phi_{ki}
        & k = m \\ -\cos^2 \phi_{km} & m \in \mathcal N(k) \\ 0 & \text{otherwise}
        \end{cases}

    and likewise with :math:`\sin^2` for the ``y`` block and
    :math:`\sin\phi\cos\phi` for the cross block. One term per edge (a
    multigraph's repeated measurements add up). The angle symbols are those of
    :func:`angle_symbols` (squares and ``sin cos`` do not change under
    :math:`\phi \to \phi + \pi`, so one symbol per pair serves both ends).

    Raises
    ------
    InvalidParameterError
        More than ``max_agents`` agents, or a 3-D network.
    InvalidNetworkError
        A link that is not a range link (the formulas are for ranges).

    Examples
    --------
    >>> import networkx as nx
    >>> G = nx.Graph()
    >>> G.add_nodes_from([(1, {"pos": (0.0, 0.0)}), (2, {"pos": (1.0, 0.0)})])
    >>> G.add_edge(1, 2)
    >>> paper_geometry_matrix(G)[:, :2]
    Matrix([
    [          cos(phi_12)**2,          -cos(phi_12)**2],
    [         -cos(phi_12)**2,           cos(phi_12)**2],
    [ sin(phi_12)*cos(phi_12), -sin(phi_12)*cos(phi_12)],
    [-sin(phi_12)*cos(phi_12),  sin(phi_12)*cos(phi_12)]])
    """
    links = _checked_links(G, ("range",), max_agents)
    if links.diff.shape[1] != 2:
        raise InvalidParameterError("the paper's angle formulas are for 2-D networks")
    ag = agents(G)
    N = len(ag)
    index = {a: i for i, a in enumerate(ag)}
    order = {n: i for i, n in enumerate(G.nodes)}
    F = sp.zeros(2 * N, 2 * N)
    blocks = (
        (0, 0, lambda c, s: c**2),
        (1, 1, lambda c, s: s**2),
        (0, 1, lambda c, s: s * c),
        (1, 0, lambda c, s: s * c),
    )
    for k in ag:
        for i, multiplicity in _neighbours(G, k):
            _, phi = angle_symbols(*_pair(G, order, k, i))
            c, s = sp.cos(phi), sp.sin(phi)
            for p, q, term in blocks:
                F[p * N + index[k], q * N + index[k]] += multiplicity * term(c, s)
                if i in index:
                    F[p * N + index[k], q * N + index[i]] -= multiplicity * term(c, s)
    return F


def _neighbours(G: nx.Graph, k: Hashable) -> list[tuple[Hashable, int]]:
    """Neighbours of k with the number of measurements on each pair."""
    counts: dict[Hashable, int] = {}
    views = [G.adj[k]]
    if G.is_directed():
        views.append(G.pred[k])
    for view in views:
        for i, data in view.items():
            counts[i] = counts.get(i, 0) + (len(data) if G.is_multigraph() else 1)
    return list(counts.items())


@dataclass(frozen=True)
class GeometryFunction:
    """A compiled F_G: call it with agent positions to get the numeric matrix.

    Attributes
    ----------
    agents : tuple
        Agent labels (the rows of ``positions``).
    dim : int
        Coordinates per agent.
    symbols : tuple of sympy.Symbol
        The coordinate symbols, in matrix order ``[x_1..x_N, y_1..y_N]``.
    matrix : sympy.Matrix
        The symbolic F_G it was compiled from.
    """

    agents: tuple
    dim: int
    symbols: tuple
    matrix: sp.Matrix
    _rows: NDArray[np.intp]
    _cols: NDArray[np.intp]
    _func: Any

    def __call__(self, positions: ArrayLike) -> NDArray[np.float64]:
        """F_G at ``positions`` of shape ``(..., N, d)`` [m]; returns ``(..., dN, dN)``."""
        P = np.asarray(positions, dtype=float)
        N, d = len(self.agents), self.dim
        if P.ndim < 2 or P.shape[-2:] != (N, d):
            raise InvalidParameterError(
                f"positions must have shape (..., {N}, {d}) (agents {self.agents!r}), got {P.shape}"
            )
        batch = P.shape[:-2]
        cols = np.swapaxes(P, -1, -2).reshape(*batch, d * N)
        values = self._func(*np.moveaxis(cols, -1, 0))
        out = np.zeros((*batch, d * N, d * N))
        if len(values):
            vals = np.stack([np.broadcast_to(np.asarray(v, float), batch) for v in values], -1)
            out[..., self._rows, self._cols] = vals
            out[..., self._cols, self._rows] = vals
        return out


def lambdify_geometry(
    G: nx.Graph,
    *,
    modalities: Iterable[str] = DEFAULT_MODALITIES,
    max_agents: int = 8,
    link_class: str | None = None,
) -> GeometryFunction:
    """Compile the symbolic F_G of ``G`` into a vectorized numpy function of the positions.

    Parameters
    ----------
    G : networkx.Graph
        The network; its links and anchors are fixed, the agents move.
    modalities, max_agents, link_class
        As :func:`geometry_matrix`.

    Returns
    -------
    GeometryFunction
        ``f(positions)`` with ``positions`` of shape ``(..., N, d)`` in agent
        order returns F_G of shape ``(..., dN, dN)``: one call evaluates a
        whole batch of deployments of the same graph.

    Examples
    --------
    >>> import networkx as nx
    >>> import numpy as np
    >>> G = nx.Graph()
    >>> G.add_node(0, pos=(0.0, 0.0))
    >>> G.add_node("a", pos=(1.0, 0.0), anchor=True)
    >>> G.add_edge(0, "a")
    >>> f = lambdify_geometry(G)
    >>> f(np.array([[[2.0, 0.0]], [[1.0, 1.0]]]))  # two deployments of agent 0
    array([[[1., 0.],
            [0., 0.]],
    <BLANKLINE>
           [[0., 0.],
            [0., 1.]]])
    """
    F = geometry_matrix(G, modalities=modalities, max_agents=max_agents, link_class=link_class)
    ag = tuple(agents(G))
    pos = position_symbols(G)
    d = len(pos[ag[0]])
    symbols = tuple(pos[a][p] for p in range(d) for a in ag)
    rows, cols, exprs = [], [], []
    for i in range(F.rows):
        for j in range(i, F.cols):
            if F[i, j] != 0:
                rows.append(i)
                cols.append(j)
                exprs.append(F[i, j])
    func = sp.lambdify(symbols, exprs, modules="numpy", cse=True)
    return GeometryFunction(
        ag, d, symbols, F, np.asarray(rows, dtype=np.intp), np.asarray(cols, dtype=np.intp), func
    )
