r"""The geometry matrix F_G and the Fisher matrix F = g F_G (Theorem 1).

For independent link noise with density p, the score of a link (k, m) is
``s(n) grad f``, so the Fisher matrix is a sum of rank-one terms over the
links, each scaled by the scalar ``g(p) = E[s(n)^2]`` of its noise model:

.. math::

    F = \sum_{\text{classes } c} g(p_c) F_G^c, \qquad
    F_G^c = \sum_{(k,m) \in c} J_{km}^T J_{km},

where ``J_km`` is the gradient of ``f(x_k - x_m)`` placed into agent k's and
m's columns (an anchor has no columns). For range links in 2-D, the entries
are the paper's ``sum_i cos^2 phi_ki`` on the diagonal and ``-cos^2 phi_km``
off it (proof of Theorem 1).

Assembly is vectorized over links. Every dense ``F_G`` in crlb (this module's,
the batched Monte Carlo stacks of :mod:`crlb.scaling`, the placement updates
of :mod:`crlb.design`) is built by one kernel, :func:`geometry_from_pairs`:
the ``d x d`` outer products of the links between agents ``i`` and ``j``,
laid out as ``d x d`` arrays of shape ``(..., N, N)`` (batched over any
leading axes), become the off-diagonal blocks with a minus sign and, summed
over ``j``, the diagonal blocks, to which :func:`add_diagonal_blocks` adds the
terms of the links to anchors. The sparse path scatters the same products
straight into CSR arrays.

Quantized RSS and proximity links (:mod:`crlb.quantized`) are the exception
to ``F = g F_G``: their scalar information ``I(d)`` depends on the link's
length, and :func:`link_weights` puts it where ``g`` would be.

Range: before assembly, every link's information ``w |grad f|^2`` must be 0
or a normal float (in ``[2.2e-308, 1.8e308]``), and after it every entry of
``F`` finite; otherwise :class:`~crlb.errors.InvalidNetworkError` names the
edge (a bearing link 1e200 m long, whose information 1e-400 would silently
round to 0) or the overflow, instead of a matrix that has lost links.

Examples
--------
Four anchors at equal angles around one agent, Gaussian ranging with
sigma = 2 m: ``F = g * (M/2) I`` with ``g = 1/sigma^2``.

>>> import networkx as nx
>>> from crlb import Gaussian
>>> G = nx.Graph()
>>> G.add_node("u", pos=(0.0, 0.0))
>>> for i, (x, y) in enumerate([(1, 0), (0, 1), (-1, 0), (0, -1)]):
...     G.add_node(i, pos=(x, y), anchor=True)
...     G.add_edge("u", i)
>>> fisher_matrix(G, Gaussian(2.0))
array([[0.5, 0. ],
       [0. , 0.5]])
"""

from __future__ import annotations

import sys
from collections.abc import Mapping, Sequence

import networkx as nx
import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray

from .errors import InvalidNetworkError
from .measurements import Modality, default_modalities, norm
from .network import Links, extract_links

__all__ = [
    "add_diagonal_blocks",
    "assemble",
    "fisher_matrix",
    "geometry_from_pairs",
    "geometry_matrix",
    "link_gradients",
    "link_weights",
    "links_fisher",
]


def link_gradients(
    links: Links, modalities: Mapping[str, Modality] | None = None
) -> NDArray[np.float64]:
    """Gradient of each link's measurement w.r.t. its first (agent) endpoint, shape (L, d).

    For a 3-D anchor linked to a 2-D agent this is the horizontal part of the
    3-D gradient (the agent at height 0).
    """
    registry = (
        default_modalities() if modalities is None else {**default_modalities(), **modalities}
    )
    grad = np.empty((len(links.k), links.diff.shape[1]))
    for j, name in enumerate(links.modality_names):
        sel = links.modality_code == j
        model = registry[name]
        kwargs = {p: links.params[p][sel] for p in model.edge_params}
        grad[sel] = model.gradient(links.diff[sel], **kwargs)
    return grad[:, : links.dim]


def add_diagonal_blocks(
    F: NDArray[np.float64],
    blocks: NDArray[np.float64],
    *,
    out: NDArray[np.float64] | None = None,
) -> NDArray[np.float64]:
    """``F`` plus per-agent ``d x d`` blocks on its diagonal blocks, in the paper's ordering.

    Parameters
    ----------
    F : ndarray, shape (..., d N, d N)
        Fisher or geometry matrices, ordering ``[x_1..x_N, y_1..y_N(, z..)]``.
    blocks : ndarray, shape (..., N, d, d)
        Block ``k`` is added to agent ``k``'s diagonal block (the links of
        agent ``k`` to anchors, a prior, ...).
    out : ndarray, optional
        Where to write (``out=F`` adds in place, without copying the stack).

    Returns
    -------
    ndarray, shape (..., d N, d N)

    Examples
    --------
    >>> add_diagonal_blocks(np.zeros((2, 2)), np.array([[[1.0, 2.0], [2.0, 5.0]]]))
    array([[1., 2.],
           [2., 5.]])
    """
    N, d = blocks.shape[-3], blocks.shape[-1]
    if out is None:
        out = F.copy()
    elif out is not F:
        out[...] = F
    view = out.reshape(*out.shape[:-2], d, N, d, N)
    ii = np.arange(N)
    for p in range(d):
        for q in range(d):
            view[..., p, ii, q, ii] += blocks[..., :, p, q]
    return out


def geometry_from_pairs(
    pairs: Sequence[Sequence[NDArray[np.float64]]],
    known: NDArray[np.float64] | None = None,
) -> NDArray[np.float64]:
    r"""Dense ``F_G`` from the links' outer products between agents (the one dense assembly).

    Parameters
    ----------
    pairs : d x d nested sequence of ndarray, each of shape (..., N, N)
        ``pairs[p][q][..., i, j]``: the sum, over the links between agents
        ``i`` and ``j``, of ``w u_p u_q`` (weight times the gradient's
        components); symmetric in ``(i, j)``, zero on the diagonal.
        ``pairs[q][p]`` may be the same array as ``pairs[p][q]`` (it is read,
        never written).
    known : ndarray, shape (..., N, d, d), optional
        Per-agent sums of ``w u u^T`` over the links to anchors (known nodes).

    Returns
    -------
    ndarray, shape (..., d N, d N)
        ``-pairs`` on the off-diagonal blocks and ``sum_j pairs[..., i, j]``
        plus ``known`` on the diagonal blocks: the proof of Theorem 1 (the
        diagonal ``sum_i cos^2 phi_ki``, off it ``-cos^2 phi_km``).

    Examples
    --------
    Two agents linked along x, the first also to an anchor along y:

    >>> xx = np.array([[0.0, 1.0], [1.0, 0.0]]); zero = np.zeros((2, 2))
    >>> known = np.zeros((2, 2, 2)); known[0, 1, 1] = 1.0
    >>> geometry_from_pairs([[xx, zero], [zero, zero]], known)
    array([[ 1., -1.,  0.,  0.],
           [-1.,  1.,  0.,  0.],
           [ 0.,  0.,  1.,  0.],
           [ 0.,  0.,  0.,  0.]])
    """
    d = len(pairs)
    lead, N = pairs[0][0].shape[:-2], pairs[0][0].shape[-1]
    F = np.empty((*lead, d, N, d, N))
    ii = np.arange(N)
    sums: dict[int, NDArray[np.float64]] = {}
    for p in range(d):
        for q in range(d):
            P = pairs[p][q]
            np.subtract(0.0, P, out=F[..., p, :, q, :])  # +0.0 where no link, not -0.0
            if id(P) not in sums:
                sums[id(P)] = P.sum(axis=-1)
            F[..., p, ii, q, ii] = sums[id(P)] if known is None else sums[id(P)] + known[..., p, q]
    return F.reshape(*lead, d * N, d * N)


def assemble(
    links: Links,
    gradients: NDArray[np.float64],
    weights: NDArray[np.float64],
    *,
    sparse: bool = False,
) -> NDArray[np.float64] | sp.csr_array:
    """Scatter ``sum_l w_l J_l^T J_l`` into a (dN, dN) matrix in the paper's ordering.

    Each coordinate pair (p, q) gives an N x N block with the pattern of the
    agents' graph Laplacian (plus the anchors' diagonal terms), so the sparse
    path sorts that pattern once and fills the d^2 blocks' values by
    ``bincount`` into it, building the CSR arrays directly.
    """
    _check_information(links, gradients, weights)
    with np.errstate(under="ignore"):  # a tiny cross term next to a normal diagonal
        outer = weights[:, None, None] * gradients[:, :, None] * gradients[:, None, :]
    F = _scatter(links, outer, sparse)
    values = F.data if sparse else F
    if not np.all(np.isfinite(values)):
        raise InvalidNetworkError(
            "the Fisher matrix overflows the float range (an entry above 1.8e308): the links' "
            "information is too large in these units; express lengths in a smaller unit"
        )
    return F


# A link's information w |grad|^2 must be 0 or lie within (log of) the normal float range.
_LOG_RANGE = (np.log(sys.float_info.min), np.log(sys.float_info.max))


def _check_information(links: Links, gradients, weights) -> None:
    """Refuse a link whose information ``w |grad|^2`` is not finite or not a normal float."""
    size = norm(gradients)
    used = (weights > 0) & (size != 0)  # exact zeros: no information (an anchor overhead)
    with np.errstate(divide="ignore", invalid="ignore"):
        log_info = np.log(weights) + 2.0 * np.log(size)
    bad = used & ~((log_info >= _LOG_RANGE[0]) & (log_info <= _LOG_RANGE[1]))
    if not bad.any():
        return
    i = int(np.flatnonzero(bad)[0])
    e = links.edges[i]
    modality = links.modality_names[links.modality_code[i]]
    if np.isnan(log_info[i]):
        what = "is not a number, outside the float range"
    elif np.isinf(log_info[i]):
        what = "overflows the float range"
    else:
        what = f"is about 1e{log_info[i] / np.log(10.0):.0f}, outside the float range"
    raise InvalidNetworkError(
        f"edge {e!r}: the Fisher information of its {modality} measurement "
        f"(g |grad f|^2, with |d| = {norm(links.diff[i]):.3g} m between the endpoints) {what} "
        f"[{sys.float_info.min:.3g}, {sys.float_info.max:.3g}]; express positions in another unit",
        edge=e,
    )


def _scatter(
    links: Links, outer: NDArray[np.float64], sparse: bool
) -> NDArray[np.float64] | sp.csr_array:
    """The links' ``d x d`` outer products ``(L, d, d)`` summed into F (dense or CSR)."""
    N, d = links.n_agents, links.dim
    k, both = links.k, links.m >= 0
    kb, mb = k[both], links.m[both]
    if not sparse:
        pair = np.concatenate([kb * N + mb, mb * N + kb])
        ka = k[~both]
        pairs = [
            [
                np.bincount(pair, np.tile(outer[both, p, q], 2), N * N).reshape(N, N)
                for q in range(d)
            ]
            for p in range(d)
        ]
        known = np.empty((N, d, d))  # the links to anchors
        for p in range(d):
            for q in range(d):
                known[:, p, q] = np.bincount(ka, outer[~both, p, q], N)
        return geometry_from_pairs(pairs, known)
    diag = np.stack(
        [
            [
                np.bincount(k, outer[:, p, q], N) + np.bincount(mb, outer[both, p, q], N)
                for q in range(d)
            ]
            for p in range(d)
        ]
    )  # (d, d, N): the d x d diagonal block of every agent
    ii = np.arange(N)
    key = np.concatenate([kb * N + mb, mb * N + kb, ii * N + ii])
    uniq, slot = np.unique(key, return_inverse=True)  # the pattern, row-major, duplicates merged
    prow, pcol = uniq // N, uniq % N
    E = uniq.size
    count = np.bincount(prow, minlength=N)
    start = np.concatenate([[0], np.cumsum(count)[:-1]])
    # position of pattern entry j, coordinate column block q, inside a big row block p
    local = np.arange(E) - start[prow]
    dest = d * start[prow][None, :] + np.arange(d)[:, None] * count[prow][None, :] + local[None, :]
    cols = np.empty(d * E, dtype=np.intp)
    cols[dest] = np.arange(d)[:, None] * N + pcol[None, :]
    data = np.empty((d, d * E))
    ob = outer[both]
    for p in range(d):
        for q in range(d):
            vals = np.concatenate([-ob[:, p, q], -ob[:, p, q], diag[p, q]])
            data[p, dest[q]] = np.bincount(slot, vals, E)
    indptr = np.concatenate([p * d * E + d * start for p in range(d)] + [[d * d * E]])
    return sp.csr_array((data.ravel(), np.tile(cols, d), indptr), shape=(d * N, d * N))


def geometry_matrix(
    G: nx.Graph,
    *,
    link_class: str | None = None,
    modalities: Mapping[str, Modality] | None = None,
    sparse: bool = False,
) -> NDArray[np.float64] | sp.csr_array:
    """The geometry matrix F_G: the Fisher matrix of unit-information links.

    Parameters
    ----------
    G : networkx.Graph
        The network (conventions in :mod:`crlb.network`).
    link_class : str, optional
        Use only the links of this class (``F_G^veh``, ``F_G^sat``, ...).
    modalities : dict, optional
        Extra or replacement measurement models, name -> :class:`~crlb.measurements.Modality`.
    sparse : bool
        Return a ``scipy.sparse.csr_array`` instead of a dense ndarray.

    Returns
    -------
    ndarray or csr_array, shape (d N, d N)
        In the ordering ``[x_1..x_N, y_1..y_N(, z_1..z_N)]`` [1/m^2 for range].
        For quantized-RSS and proximity links this is the geometry of their
        mean power (unit information per link): their Fisher matrix is not a
        multiple of it (:mod:`crlb.quantized`).

    Examples
    --------
    >>> import networkx as nx
    >>> G = nx.Graph()
    >>> G.add_node(0, pos=(0.0, 0.0), anchor=True)
    >>> G.add_node(1, pos=(1.0, 0.0))
    >>> G.add_node(2, pos=(1.0, 1.0))
    >>> G.add_edges_from([(0, 1), (1, 2)])
    >>> geometry_matrix(G)  # agents 1, 2: [x_1, x_2, y_1, y_2]
    array([[ 1.,  0.,  0.,  0.],
           [ 0.,  0.,  0.,  0.],
           [ 0.,  0.,  1., -1.],
           [ 0.,  0., -1.,  1.]])
    """
    links = extract_links(G, modalities)
    grads = link_gradients(links, modalities)
    if link_class is None:
        weights = np.ones(len(links.k))
    else:
        weights = np.zeros(len(links.k))
        if link_class in links.class_names:
            weights[links.class_code == links.class_names.index(link_class)] = 1.0
    return assemble(links, grads, weights, sparse=sparse)


def link_weights(
    links: Links, noise, modalities: Mapping[str, Modality] | None = None
) -> NDArray[np.float64]:
    """Each link's scalar information: g of its noise model (one model, or {link_class: model}).

    Links of a non-separable modality (``Modality.separable`` False:
    ``"qrss"``, ``"proximity"``) get their model's own information instead
    (:meth:`~crlb.measurements.Modality.information`, which depends on the
    link's length); no noise model is applied to them, and a link class with
    only such links needs none.
    """
    from .information import fisher_information

    registry = (
        default_modalities() if modalities is None else {**default_modalities(), **modalities}
    )
    own = [j for j, name in enumerate(links.modality_names) if not registry[name].separable]
    quantized = np.isin(links.modality_code, own) if own else None
    if isinstance(noise, Mapping):
        g_class = []
        for j, name in enumerate(links.class_names):
            members = links.class_code == j
            if quantized is not None and not np.any(members & ~quantized):
                g_class.append(np.nan)  # no link of the class uses a noise model
                continue
            if name not in noise:
                e = links.edges[int(np.flatnonzero(members)[0])]
                raise InvalidNetworkError(
                    f"link_class {name!r} (e.g. edge {e!r}) has no noise model; "
                    f"noise models are given for: {', '.join(map(repr, noise))}"
                )
            g_class.append(fisher_information(noise[name]))
        weights = np.asarray(g_class, dtype=float)[links.class_code]
    elif quantized is not None and quantized.all():
        weights = np.full(len(links.k), np.nan)
    else:
        weights = np.full(len(links.k), fisher_information(noise))
    for j in own:
        sel = links.modality_code == j
        model = registry[links.modality_names[j]]
        kwargs = {p: links.params[p][sel] for p in (*model.edge_params, *model.edge_lists)}
        weights[sel] = model.information(links.diff[sel], **kwargs)
    return weights


def fisher_matrix(
    G: nx.Graph,
    noise,
    *,
    modalities: Mapping[str, Modality] | None = None,
    sparse: bool = False,
) -> NDArray[np.float64] | sp.csr_array:
    """Fisher matrix ``F = sum_c g(p_c) F_G^c`` of the agents' positions.

    Parameters
    ----------
    G : networkx.Graph
        The network (conventions in :mod:`crlb.network`).
    noise : noise model or dict
        One model for every link, or ``{link_class: model}`` (the paper's
        ``F = g_veh F_G^veh + g_sat F_G^sat``). Models are those of
        :mod:`crlb.noise`; ``g`` comes from :func:`crlb.fisher_information`.
        Not applied to quantized-RSS and proximity links, whose information
        is their own (:mod:`crlb.quantized`; ``F = g F_G`` does not hold for
        them): a class with only such links needs no model, and ``noise``
        may be None when every link is one.
    modalities : dict, optional
        Extra or replacement measurement models.
    sparse : bool
        Return a ``scipy.sparse.csr_array`` (for large networks; the
        selected inversion of :mod:`crlb.linalg` takes it as it is).

    Returns
    -------
    ndarray or csr_array, shape (d N, d N)
        ``F`` [1/m^2 for range links] in the ordering
        ``[x_1..x_N, y_1..y_N(, z_1..z_N)]`` of the agents (in the graph's
        node order); symmetric positive semidefinite.

    Raises
    ------
    InvalidNetworkError
        The graph breaks the conventions of :mod:`crlb.network`, or a link
        class has no noise model (names the class and an edge).
    IrregularDensityError
        A noise model has no finite Fisher information.

    Examples
    --------
    One agent, anchors along x and y; the y link is NLOS (sigma = 2 m):

    >>> import networkx as nx
    >>> from crlb import Gaussian
    >>> G = nx.Graph()
    >>> G.add_node("u", pos=(0.0, 0.0))
    >>> G.add_node("a", pos=(1.0, 0.0), anchor=True)
    >>> G.add_node("b", pos=(0.0, 1.0), anchor=True)
    >>> G.add_edge("u", "a", link_class="los")
    >>> G.add_edge("u", "b", link_class="nlos")
    >>> fisher_matrix(G, {"los": Gaussian(1.0), "nlos": Gaussian(2.0)})
    array([[1.  , 0.  ],
           [0.  , 0.25]])
    >>> fisher_matrix(G, {"los": Gaussian(1.0), "nlos": Gaussian(2.0)}, sparse=True).shape
    (2, 2)
    """
    return links_fisher(extract_links(G, modalities), noise, modalities, sparse=sparse)


def links_fisher(
    links: Links,
    noise,
    modalities: Mapping[str, Modality] | None = None,
    *,
    sparse: bool = False,
) -> NDArray[np.float64] | sp.csr_array:
    """:func:`fisher_matrix` of already extracted links (for callers that also need the links)."""
    return assemble(
        links,
        link_gradients(links, modalities),
        link_weights(links, noise, modalities),
        sparse=sparse,
    )
