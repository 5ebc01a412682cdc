r"""Nuisance parameters and priors: clock biases, uncertain anchors, the equivalent Fisher matrix.

Real systems measure more than the agents' positions. The parameters of
:func:`joint_fisher_matrix` are, in this order,

1. the positions of the agents and then of the *uncertain anchors* (anchors
   with a node attribute ``pos_sigma``), in the paper's ordering
   ``[x_1..x_P, y_1..y_P(, z_1..z_P)]`` over these ``P`` nodes;
2. one clock bias [m] per agent with at least one ``modality="pseudorange"``
   link, in agent order.

A pseudorange ``rho = ||x_k - x_m|| + b_k + n`` has the range gradient in the
positions and gradient 1 in the clock ``b_k`` of its agent, scaled by the
same ``g`` of its noise (the separation principle, Theorem 1, holds for the
joint parameter). A prior (``prior_sigma`` of an agent, ``pos_sigma`` of an
anchor, covariance ``Sigma``) adds ``Sigma^{-1}`` to the node's block: the
hybrid information ``F + Sigma^{-1}``.

The bound on the agents' positions is the inverse of the *equivalent Fisher
information matrix* (EFIM), the Schur complement of the joint ``F`` onto the
agents' positions, ``J_e = F_pp - F_pn F_nn^{-1} F_np`` (nuisance ``n``):
``J_e^{-1}`` is the ``(p, p)`` block of ``F^{-1}``. So
:func:`crlb.network_bounds` never forms ``J_e``: it reads each agent's
``(d + 1) x (d + 1)`` block (position, then clock) off ``F^{-1}`` by the
selected inversion of :mod:`crlb.linalg` (or a dense Cholesky), which keeps
each agent's clock in the agent's block so the elimination order and the fill
are those of the positions alone. :func:`efim` forms ``J_e`` densely, for
small networks and as the independent route of the tests.

TOA with an unknown transmit time of the agent and TDOA against a reference
anchor are this model: the differences ``rho_i - rho_ref`` of pseudoranges
with i.i.d. Gaussian noise are Gaussian with covariance
``sigma^2 (I + 1 1^T)``, and their Fisher information on the positions is the
EFIM of the pseudoranges (the bias cancels in the differences exactly as the
Schur complement removes it).

An agent whose block is not identifiable (the one rule of
:mod:`crlb.linalg`, applied to the clock too) is not localizable: a clock
seen through one pseudorange, or through pseudoranges to one anchor only,
cannot be told apart from the position along that line.

Examples
--------
A receiver at the origin and four satellites: the clock bias is estimated
with the position, so the bound is ``sigma * PDOP`` (see :mod:`crlb.gnss`).

>>> import networkx as nx
>>> from crlb import Gaussian
>>> G = nx.Graph()
>>> G.add_node("rx", pos=(0.0, 0.0, 0.0))
>>> for i, p in enumerate([(0, 0, 2e7), (2e7, 0, 1e7), (0, 2e7, 1e7), (-2e7, -2e7, 1e7)]):
...     G.add_node(i, pos=p, anchor=True)
...     G.add_edge("rx", i, modality="pseudorange")
>>> F, layout = joint_fisher_matrix(G, Gaussian(1.0))
>>> F.shape, layout.clock_index.tolist()
((4, 4), [3])
>>> J = efim(G, Gaussian(1.0))
>>> bool(np.allclose(np.linalg.inv(J), np.linalg.inv(F)[:3, :3]))
True
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import networkx as nx
import numpy as np
import scipy.linalg as la
import scipy.sparse as sp
from numpy.typing import NDArray

from crlb._lib.frozen import freeze_arrays

from .errors import InvalidNetworkError
from .fisher import add_diagonal_blocks, assemble, link_gradients, link_weights
from .measurements import Modality, default_modalities
from .network import Links, extract_links

__all__ = ["JointLayout", "efim", "joint_fisher_matrix", "links_joint_fisher"]


@dataclass(frozen=True, eq=False)
class JointLayout:
    """Where each parameter of the joint Fisher matrix sits.

    Attributes
    ----------
    dim : int
        Coordinates per position ``d``.
    n_agents : int
        Agents ``N`` (the first ``N`` position parameters).
    n_uncertain : int
        Uncertain anchors (position parameters ``N .. N + n_uncertain - 1``).
    clock_index : ndarray of int, shape (N,)
        Row of each agent's clock bias in ``F`` (``-1``: no pseudorange link).
    """

    dim: int
    n_agents: int
    n_uncertain: int
    clock_index: NDArray[np.intp]

    def __post_init__(self) -> None:
        freeze_arrays(self)

    @property
    def n_positions(self) -> int:
        """Number of position parameters ``P = N + n_uncertain``."""
        return self.n_agents + self.n_uncertain

    @property
    def n_clocks(self) -> int:
        return int(np.count_nonzero(self.clock_index >= 0))

    @property
    def size(self) -> int:
        """Rows of the joint ``F``: ``d P`` positions and the clocks."""
        return self.dim * self.n_positions + self.n_clocks

    def blocks(self) -> NDArray[np.intp]:
        """Each position parameter's rows (agents, then uncertain anchors), then its clock.

        Shape ``(P, d)``, or ``(P, d + 1)`` when there are clocks, with ``-1``
        padding (no clock): the blocks :func:`crlb.linalg.inverse_diagonal_blocks` reads.
        """
        P, d = self.n_positions, self.dim
        pos = np.arange(P)[:, None] + P * np.arange(d)[None, :]
        if not self.n_clocks:
            return pos
        clock = np.full((P, 1), -1, dtype=np.intp)
        clock[: self.n_agents, 0] = self.clock_index
        return np.hstack([pos, clock])

    def agent_positions(self) -> NDArray[np.intp]:
        """Rows of the agents' positions in the paper's ordering ``[x_1..x_N, y_1..y_N..]``."""
        P = self.n_positions
        return (np.arange(self.dim)[:, None] * P + np.arange(self.n_agents)[None, :]).ravel()


def has_nuisance(links: Links, modalities: Mapping[str, Modality] | None = None) -> bool:
    """Whether ``links`` have a clock bias, an uncertain anchor or a prior."""
    if links.n_uncertain or links.prior is not None:
        return True
    return bool(_clock_links(links, modalities).any())


def _clock_links(links: Links, modalities) -> NDArray[np.bool_]:
    registry = (
        default_modalities() if modalities is None else {**default_modalities(), **modalities}
    )
    clock = np.zeros(len(links.k), dtype=bool)
    for j, name in enumerate(links.modality_names):
        if registry[name].clock_bias:
            clock |= links.modality_code == j
    return clock


def links_joint_fisher(
    links: Links,
    noise,
    modalities: Mapping[str, Modality] | None = None,
    *,
    sparse: bool = False,
) -> tuple[NDArray[np.float64] | sp.csr_array, JointLayout]:
    """:func:`joint_fisher_matrix` of links extracted with ``nuisance=True``."""
    grads = link_gradients(links, modalities)
    w = link_weights(links, noise, modalities)
    F = assemble(links, grads, w, sparse=sparse)  # the positions: the paper's F over P nodes
    P, d, N = links.n_agents, links.dim, links.n_agents - links.n_uncertain
    has = clock_owners(links, modalities)
    clock_index = np.full(N, -1, dtype=np.intp)
    clock_index[has] = d * P + np.arange(int(has.sum()))
    layout = JointLayout(dim=d, n_agents=N, n_uncertain=links.n_uncertain, clock_index=clock_index)
    if links.prior is None and not has.any():
        return F, layout
    rows, cols, vals = clock_entries(links, grads, w, clock_index, modalities)
    if not sparse:
        out = np.zeros((layout.size, layout.size))
        out[: d * P, : d * P] = F
        if links.prior is not None:
            add_diagonal_blocks(out[: d * P, : d * P], links.prior, out=out[: d * P, : d * P])
        np.add.at(out, (rows, cols), vals)
        return out, layout
    if links.prior is not None:  # on the diagonal blocks, inside F's pattern
        F = _add_prior(F, links.prior)
    if not has.any():
        return F, layout
    return _append_clock_entries(F, rows, cols, vals, layout.size), layout


def _csr_slots(F: sp.csr_array, rows, cols) -> NDArray[np.intp] | None:
    """Positions in ``F.data`` of the entries ``(rows, cols)``; None if one is not in F's pattern.

    A binary search per entry over the row-major keys of ``F`` (sorted indices).
    """
    n = F.shape[1]
    counts = np.diff(F.indptr)
    keys = np.repeat(np.arange(F.shape[0], dtype=np.int64), counts) * n + F.indices
    want = np.asarray(rows, dtype=np.int64) * n + np.asarray(cols, dtype=np.int64)
    slot = np.searchsorted(keys, want)
    found = slot < keys.size
    found[found] = keys[slot[found]] == want[found]
    return slot if found.all() else None


def _add_prior(F: sp.csr_array, prior: NDArray[np.float64]) -> sp.csr_array:
    """``F`` plus each position parameter's ``d x d`` prior information on its diagonal block.

    In place where the blocks are in F's pattern (:func:`crlb.fisher.assemble`
    keeps every diagonal block), else a sparse sum.
    """
    if not F.has_sorted_indices:
        F.sort_indices()
    r, c, v = _prior_entries(prior, prior.shape[0])
    slot = _csr_slots(F, r, c)
    if slot is None:
        return sp.csr_array(F + sp.csr_array((v, (r, c)), shape=F.shape))
    F.data[slot] += v  # one entry per (p, q, node): no repeats
    return F


def _append_clock_entries(F: sp.csr_array, rows, cols, vals, size: int) -> sp.csr_array:
    """The joint CSR: ``F`` (positions) with the clocks' rows and columns after it.

    Every clock entry lies in a column ``>= n`` (the clocks) of a position
    row, or in a clock row, so each merged row is F's row followed by the
    row's clock entries in column order: the CSR is written in place, with
    no sort or sparse sum over the whole matrix.
    """
    n = F.shape[0]
    key = np.asarray(rows, dtype=np.int64) * size + cols
    uniq, inverse = np.unique(key, return_inverse=True)  # sorted by (row, col); repeats summed
    er, ec = uniq // size, uniq % size
    ev = np.bincount(inverse.ravel(), vals, uniq.size)
    extra = np.bincount(er, minlength=size)
    fcount = np.zeros(size, dtype=np.int64)
    fcount[:n] = np.diff(F.indptr)
    indptr = np.concatenate([[0], np.cumsum(fcount + extra)])
    indices = np.empty(indptr[-1], dtype=np.int64)
    data = np.empty(indptr[-1])
    # F's entry i of row r moves by the clock entries of the rows before r
    shift = np.repeat(indptr[:n] - F.indptr[:n], fcount[:n])
    dest = np.arange(F.indptr[-1]) + shift
    indices[dest], data[dest] = F.indices, F.data
    first = np.concatenate([[0], np.cumsum(extra)[:-1]])  # first clock entry of each row
    edest = indptr[er] + fcount[er] + (np.arange(uniq.size) - first[er])
    indices[edest], data[edest] = ec, ev
    return sp.csr_array((data, indices, indptr), shape=(size, size))


def clock_owners(links: Links, modalities=None) -> NDArray[np.bool_]:
    """Which agents (the first ``N - n_uncertain`` of ``links.agents``) have a clock-bias link."""
    N = links.n_agents - links.n_uncertain
    clock = _clock_links(links, modalities)
    k, m = links.k[clock], links.m[clock]
    has = np.zeros(N, dtype=bool)
    has[np.where(k < N, k, m)] = True  # the agent endpoint (extract_links checked there is one)
    return has


def clock_entries(links: Links, gradients, weights, clock_index, modalities=None):
    """COO entries (both triangles) that the clock biases add to the joint Fisher matrix.

    Parameters
    ----------
    links : Links
        From :func:`crlb.network.extract_links` (``nuisance=True`` or not).
    gradients, weights : ndarray
        Per link, :func:`crlb.fisher.link_gradients` and :func:`crlb.fisher.link_weights`.
    clock_index : ndarray of int, shape (N,)
        Row of each agent's clock in the joint matrix (every agent with a
        clock-bias link needs one).

    Returns
    -------
    rows, cols, vals : ndarray
        ``w [u; 1][u; 1]^T`` of every clock-bias link, minus the
        position-position part (already in :func:`crlb.fisher.assemble`).
    """
    N = links.n_agents - links.n_uncertain
    clock = _clock_links(links, modalities)
    k, m = links.k[clock], links.m[clock]
    col = np.asarray(clock_index)[np.where(k < N, k, m)]
    return _clock_entries(k, m, gradients[clock], weights[clock], col, links.n_agents)


def _clock_entries(k, m, grads, w, col, P: int):
    """COO entries (both triangles) of the clock columns: ``w [u; 1][u; 1]^T`` per link.

    ``u`` is the range gradient with respect to ``x_k``; ``x_m`` (an agent
    or an uncertain anchor, ``m >= 0``) has ``-u``; the clock has 1.
    """
    d = grads.shape[1]
    wu = w[:, None] * grads  # (L, d)
    rk = np.arange(d)[None, :] * P + k[:, None]
    both = m >= 0
    rm = np.arange(d)[None, :] * P + m[both][:, None]
    ck = np.broadcast_to(col[:, None], rk.shape)
    cm = np.broadcast_to(col[both][:, None], rm.shape)
    rows = np.concatenate([col, rk.ravel(), ck.ravel(), rm.ravel(), cm.ravel()])
    cols = np.concatenate([col, ck.ravel(), rk.ravel(), cm.ravel(), rm.ravel()])
    off_k, off_m = wu.ravel(), -wu[both].ravel()
    vals = np.concatenate([w, off_k, off_k, off_m, off_m])
    return rows, cols, vals


def _prior_entries(prior: NDArray[np.float64], P: int):
    """COO entries of the priors' ``d x d`` blocks in the paper's ordering."""
    d = prior.shape[-1]
    node = np.arange(P)
    r = (np.arange(d)[:, None, None] * P + node[None, None, :]) * np.ones((1, d, 1), dtype=np.intp)
    c = (np.arange(d)[None, :, None] * P + node[None, None, :]) * np.ones((d, 1, 1), dtype=np.intp)
    v = np.moveaxis(prior, 0, -1)  # (d, d, P)
    keep = v != 0
    return r[keep], c[keep], v[keep]


def joint_fisher_matrix(
    G: nx.Graph,
    noise,
    *,
    modalities: Mapping[str, Modality] | None = None,
    sparse: bool = False,
) -> tuple[NDArray[np.float64] | sp.csr_array, JointLayout]:
    """Fisher matrix of positions, uncertain anchors and clock biases, with the priors.

    Parameters
    ----------
    G : networkx.Graph
        The network (conventions in :mod:`crlb.network`, including
        ``pos_sigma``, ``prior_sigma`` and ``modality="pseudorange"``).
    noise : noise model or dict
        As :func:`crlb.fisher_matrix`.
    modalities : dict, optional
        Extra or replacement measurement models.
    sparse : bool
        Return a ``scipy.sparse.csr_array``.

    Returns
    -------
    F : ndarray or csr_array, shape (layout.size, layout.size)
        The joint Fisher matrix (parameter order in the module notes) [1/m^2];
        without nuisance parameters or priors, exactly :func:`crlb.fisher_matrix`.
    layout : JointLayout

    Raises
    ------
    InvalidNetworkError
        As :func:`crlb.network.extract_links` with ``nuisance=True``.
    IrregularDensityError
        A noise model has no finite Fisher information.

    Examples
    --------
    One agent, an exact anchor and an anchor known to 2 m:

    >>> import networkx as nx
    >>> from crlb import Gaussian
    >>> G = nx.Graph()
    >>> G.add_node("u", pos=(0.0, 0.0))
    >>> G.add_node("a", pos=(1.0, 0.0), anchor=True)
    >>> G.add_node("b", pos=(0.0, 1.0), anchor=True, pos_sigma=2.0)
    >>> G.add_edges_from([("u", "a"), ("u", "b")])
    >>> F, layout = joint_fisher_matrix(G, Gaussian(1.0))
    >>> F  # [x_u, x_b, y_u, y_b]
    array([[ 1.  ,  0.  ,  0.  ,  0.  ],
           [ 0.  ,  0.25,  0.  ,  0.  ],
           [ 0.  ,  0.  ,  1.  , -1.  ],
           [ 0.  ,  0.  , -1.  ,  1.25]])
    """
    links = extract_links(G, modalities, nuisance=True)
    return links_joint_fisher(links, noise, modalities, sparse=sparse)


def efim(
    G: nx.Graph,
    noise,
    *,
    modalities: Mapping[str, Modality] | None = None,
) -> NDArray[np.float64]:
    r"""The equivalent Fisher matrix of the agents' positions (dense Schur complement).

    ``J_e = F_pp - F_pn F_nn^{-1} F_np`` of :func:`joint_fisher_matrix`,
    eliminating the clock biases and the uncertain anchors (``n``); its
    inverse is the agents' block of ``F^{-1}``. For small networks and tests:
    :func:`crlb.network_bounds` gets the same bounds without forming it.

    Parameters
    ----------
    G, noise, modalities
        As :func:`joint_fisher_matrix`.

    Returns
    -------
    ndarray, shape (d N, d N)
        ``J_e`` [1/m^2] in the paper's ordering of the agents.

    Raises
    ------
    InvalidNetworkError
        As :func:`joint_fisher_matrix`; or the nuisance block ``F_nn`` is
        singular (cannot happen for valid priors: every clock has a link and
        every uncertain anchor a positive definite prior).

    Examples
    --------
    Two pseudoranges from the same side along x and one range along y: the
    clock takes the x information away, so only y is left; from opposite
    sides they would fix both x and the clock.

    >>> import networkx as nx
    >>> from crlb import Gaussian
    >>> G = nx.Graph()
    >>> G.add_node("u", pos=(0.0, 0.0))
    >>> G.add_node(1, pos=(1.0, 0.0), anchor=True)
    >>> G.add_node(2, pos=(2.0, 0.0), anchor=True)
    >>> G.add_node(3, pos=(0.0, 1.0), anchor=True)
    >>> G.add_edge("u", 1, modality="pseudorange")
    >>> G.add_edge("u", 2, modality="pseudorange")
    >>> G.add_edge("u", 3)
    >>> efim(G, Gaussian(1.0)).round(12)
    array([[0., 0.],
           [0., 1.]])
    """
    F, layout = joint_fisher_matrix(G, noise, modalities=modalities)
    p = layout.agent_positions()
    n = np.setdiff1d(np.arange(layout.size), p)
    if n.size == 0:
        return F[np.ix_(p, p)]
    try:
        c = la.cho_factor(F[np.ix_(n, n)], lower=True)
    except la.LinAlgError:
        raise InvalidNetworkError(
            "the nuisance parameters' block of F is singular, so they cannot be eliminated"
        ) from None
    Fpn = F[np.ix_(p, n)]
    J = F[np.ix_(p, p)] - Fpn @ la.cho_solve(c, Fpn.T)
    return 0.5 * (J + J.T)
