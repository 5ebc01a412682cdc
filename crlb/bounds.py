r"""Per-agent position bounds: the d x d diagonal blocks of F^{-1}.

The CRLB of agent k is the block ``[F^{-1}]_{kk}``; its RMSE bound is
``sqrt(trace)`` and the network total is ``trace(F^{-1})``. Nothing here forms
a dense inverse: the dense path factors ``F`` once (Cholesky, after scaling to
a unit diagonal) and solves for the agents' columns only; the sparse path uses
the selected inversion of :mod:`crlb.linalg`.

A singular F is normal for an under-anchored network. What is localizable is
decided by the one rule of :mod:`crlb.linalg` (``rtol``, the same in every
path): after scaling ``F`` to unit diagonal, coordinate ``k`` is identifiable
iff ``F_kk [F^{-1}]_kk <= 1/rtol``, i.e. iff its information once the other
coordinates are eliminated is at least ``rtol`` times its own diagonal; a
coordinate moved by a null vector of ``F`` never is. An agent is localizable
iff all its coordinates are. :func:`position_bounds` then raises
:class:`~crlb.errors.NotLocalizableError` naming the others, or, with
``allow_singular=True``, reports ``inf`` for them and the exact bound for the
localizable ones (the blocks of a generalized inverse, exact for them).

Summaries follow one rule (:func:`rmse_summary`), in the properties, in
``to_dict``, in the command line's text and JSON and in the per-step
summaries of :mod:`crlb.mobile`: ``mean_rmse`` and ``max_rmse`` are over
every agent, so, like ``trace(F^{-1})``, they are ``inf`` (JSON ``null``) as
soon as one agent is not localizable; ``n_localizable`` counts the
localizable agents, and ``mean_rmse_localizable`` / ``max_rmse_localizable``
are the same statistics over those alone. A summary over no agent at all is
None; none is ever nan.

Examples
--------
>>> import numpy as np
>>> b = position_bounds(np.diag([4.0, 1.0]), dim=2)
>>> b.covariance[0]
array([[0.25, 0.  ],
       [0.  , 1.  ]])
>>> float(b.rmse[0])  # sqrt(0.25 + 1)
1.118033988749895
"""

from __future__ import annotations

from collections.abc import Hashable, Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import networkx as nx
import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray

from crlb._lib.frozen import freeze_arrays
from crlb._lib.jsonio import json_label, json_ready
from crlb._lib.validate import integer
from crlb.linalg import DEFAULT_RTOL, check_rtol, dense_inverse_blocks

from .errors import InvalidParameterError, NotLocalizableError

if TYPE_CHECKING:
    from .network import Links

__all__ = ["PositionBounds", "network_bounds", "position_bounds", "rmse_summary"]


@dataclass(frozen=True, eq=False)
class PositionBounds:
    """Per-agent CRLB.

    Compares and hashes by identity; the array fields are read-only.

    Attributes
    ----------
    agents : tuple
        Agent labels (matrix order).
    covariance : ndarray, shape (N, d, d)
        Diagonal blocks of F^{-1} [m^2]; ``inf`` for non-localizable agents.
    rmse : ndarray, shape (N,)
        ``sqrt(trace(covariance[k]))`` [m], the RMSE bound of each agent.
    localizable : ndarray of bool, shape (N,)
    clock_rmse : ndarray, shape (N,)
        Bound on the RMSE of each agent's clock bias [m] (its diagonal entry
        of ``F^{-1}``, :mod:`crlb.nuisance`); NaN for an agent without
        pseudorange links, ``inf`` for one that is not localizable.
    uncertain_anchors : tuple
        Labels of the anchors with a ``pos_sigma`` (node order).
    anchor_covariance : ndarray, shape (A, d, d)
        Posterior bound on each uncertain anchor's position [m^2] (its block
        of ``F^{-1}``, after the measurements), at most its prior covariance.

    Examples
    --------
    Agent 1 slides along y, so the summaries over every agent are inf:

    >>> b = position_bounds(np.diag([1.0, 4.0, 1.0, 0.0]), allow_singular=True)
    >>> b.n_localizable, b.mean_rmse, b.trace, b.mean_rmse_localizable
    (1, inf, inf, 1.4142135623730951)
    >>> d = b.to_dict()
    >>> d["mean_rmse"], d["n_localizable"], d["mean_rmse_localizable"]
    (None, 1, 1.4142135623730951)
    """

    agents: tuple
    covariance: NDArray[np.float64]
    rmse: NDArray[np.float64]
    localizable: NDArray[np.bool_]
    clock_rmse: NDArray[np.float64] | None = None
    uncertain_anchors: tuple = ()
    anchor_covariance: NDArray[np.float64] | None = None

    def __post_init__(self) -> None:
        if self.clock_rmse is None:
            object.__setattr__(self, "clock_rmse", np.full(len(self.rmse), np.nan))
        if self.anchor_covariance is None:
            d = self.covariance.shape[-1] if self.covariance.ndim == 3 else 0
            object.__setattr__(self, "anchor_covariance", np.zeros((0, d, d)))
        freeze_arrays(self)

    @property
    def anchor_rmse(self) -> NDArray[np.float64]:
        """``sqrt(trace(anchor_covariance[a]))`` [m]: the RMSE bound of each uncertain anchor."""
        return np.sqrt(np.trace(self.anchor_covariance, axis1=1, axis2=2))

    @property
    def trace(self) -> float:
        """``trace(F^{-1})`` [m^2]: the bound on the sum of squared errors (inf if any agent is
        not localizable)."""
        return float(np.sum(np.trace(self.covariance, axis1=1, axis2=2)))

    @property
    def dim(self) -> int:
        return int(self.covariance.shape[-1])

    @property
    def n_localizable(self) -> int:
        """Number of localizable agents."""
        return int(np.count_nonzero(self.localizable))

    @property
    def mean_rmse(self) -> float | None:
        """Mean RMSE bound over every agent [m]: inf if one is not localizable (None if N = 0)."""
        return self.summary()["mean_rmse"]

    @property
    def max_rmse(self) -> float | None:
        """Largest RMSE bound [m]: inf if some agent is not localizable (None if N = 0)."""
        return self.summary()["max_rmse"]

    @property
    def mean_rmse_localizable(self) -> float | None:
        """Mean RMSE bound over the localizable agents [m] (None if there is none)."""
        return self.summary()["mean_rmse_localizable"]

    @property
    def max_rmse_localizable(self) -> float | None:
        """Largest RMSE bound of a localizable agent [m] (None if there is none)."""
        return self.summary()["max_rmse_localizable"]

    def summary(self) -> dict:
        """:func:`rmse_summary` of these bounds (Python floats: inf where a bound is)."""
        return rmse_summary(self.rmse, self.localizable)

    def to_dict(self) -> dict:
        """JSON-ready result: the per-agent fields and the :meth:`summary` (inf becomes None)."""
        return {
            "agents": [json_label(a) for a in self.agents],
            "rmse": json_ready(self.rmse),
            "localizable": json_ready(self.localizable),
            "covariance": json_ready(self.covariance),
            "trace": json_ready(self.trace),
            **json_ready(self.summary()),
            "clock_rmse": _nan_none(self.clock_rmse),
            "uncertain_anchors": [json_label(a) for a in self.uncertain_anchors],
            "anchor_rmse": json_ready(self.anchor_rmse),
            "anchor_covariance": json_ready(self.anchor_covariance),
        }


def _nan_none(x: NDArray[np.float64]) -> list:
    """Per-agent values for JSON: NaN (no such parameter) and inf (not localizable) are None."""
    return [float(v) if np.isfinite(v) else None for v in x.tolist()]


def rmse_summary(rmse: NDArray[np.float64], localizable: NDArray[np.bool_]) -> dict:
    """The one summary rule of crlb's bounds (module docstring).

    Parameters
    ----------
    rmse : ndarray, shape (N,)
        RMSE bounds [m] (inf where not localizable).
    localizable : ndarray of bool, shape (N,)

    Returns
    -------
    dict
        ``n_agents``; ``n_localizable``; ``mean_rmse`` and ``max_rmse`` [m]
        over every agent (inf as soon as one is not localizable);
        ``mean_rmse_localizable`` and ``max_rmse_localizable`` [m] over the
        localizable agents. A statistic over no agent is None, never nan.

    Examples
    --------
    >>> s = rmse_summary(np.array([1.0, 3.0, np.inf]), np.array([True, True, False]))
    >>> s["n_localizable"], s["mean_rmse"], s["mean_rmse_localizable"], s["max_rmse_localizable"]
    (2, inf, 2.0, 3.0)
    >>> rmse_summary(np.array([np.inf]), np.array([False]))["mean_rmse_localizable"] is None
    True
    """
    ok = np.asarray(localizable, dtype=bool)
    r = np.where(ok, np.asarray(rmse, dtype=float), np.inf)
    good = r[ok]

    def stat(f, x):
        return float(f(x)) if x.size else None

    return {
        "n_agents": int(ok.size),
        "n_localizable": int(good.size),
        "mean_rmse": stat(np.mean, r),
        "max_rmse": stat(np.max, r),
        "mean_rmse_localizable": stat(np.mean, good),
        "max_rmse_localizable": stat(np.max, good),
    }


def _blocks(n: int, dim: int) -> NDArray[np.intp]:
    if n % dim:
        raise InvalidParameterError(f"F has {n} rows, which is not a multiple of dim={dim}")
    N = n // dim
    return np.arange(N)[:, None] + N * np.arange(dim)[None, :]


def _check_square(F, n: int) -> None:
    if F.ndim != 2 or F.shape[0] != F.shape[1]:
        raise InvalidParameterError(f"F must be a square matrix, got shape {F.shape}")


def _as_matrix(F) -> NDArray[np.float64] | sp.csr_array:
    """``F`` as a real float matrix (dense or CSR); numbers only (no bools, strings, complex)."""
    if sp.issparse(F):
        if F.dtype.kind not in "iuf":
            raise InvalidParameterError(f"F must have real entries, got dtype {F.dtype}")
        return sp.csr_array(F, dtype=float)
    try:
        A = np.asarray(F)
        if A.dtype.kind == "O":
            A = np.asarray(F, dtype=float)
    except (TypeError, ValueError):
        raise InvalidParameterError(
            f"F must be a square matrix of real numbers, got {F!r:.80}"
        ) from None
    if A.dtype.kind not in "iuf":
        raise InvalidParameterError(f"F must be a matrix of real numbers, got dtype {A.dtype}")
    A = np.asarray(A, dtype=float)
    _check_square(A, 0)
    return A


def _binary_scales(F) -> NDArray[np.int64]:
    """``e_k`` with ``F_kk 4**-e_k`` in [0.25, 1): the power-of-two scaling to unit diagonal.

    Scaling by powers of two is exact, so the bounds are unchanged bit for bit
    where nothing over- or underflows, and no intermediate can over- or
    underflow where the bounds themselves do not (0 for a zero, negative or
    non-finite diagonal entry, which the checks of :mod:`crlb.linalg` refuse).
    """
    diag = np.asarray(F.diagonal(), dtype=float)
    ok = np.isfinite(diag) & (diag > 0)
    e = np.zeros(diag.shape, dtype=np.int64)
    e[ok] = np.frexp(diag[ok])[1] // 2
    return e


def _scaled(F, e: NDArray[np.int64]):
    """``F_ij 2**-(e_i + e_j)`` (exact, unless an entry underflows next to a normal diagonal)."""
    with np.errstate(under="ignore", over="ignore"):
        if sp.issparse(F):
            F = F.tocoo()
            data = np.ldexp(F.data, -(e[F.row] + e[F.col]))
            return sp.csr_array((data, (F.row, F.col)), shape=F.shape)
        return np.ldexp(F, -(e[:, None] + e[None, :]))


def position_bounds(
    F,
    *,
    dim: int = 2,
    agents: Sequence[Hashable] | None = None,
    allow_singular: bool = False,
    rtol: float = DEFAULT_RTOL,
) -> PositionBounds:
    """Per-agent CRLB from a Fisher matrix in the paper's ordering.

    Parameters
    ----------
    F : ndarray or scipy.sparse matrix, shape (d N, d N)
        Fisher matrix, ordering ``[x_1..x_N, y_1..y_N(, z_1..z_N)]``. Dense
        input uses a dense Cholesky; sparse input the selected inversion.
    dim : int
        Coordinates per agent ``d`` (2 in the paper).
    agents : sequence, optional
        Agent labels (default ``0..N-1``).
    allow_singular : bool
        Return ``inf`` for non-localizable agents instead of raising.
    rtol : float
        Identifiability tolerance in ``(0, 1)`` (the rule of the module
        docstring): coordinate ``k`` counts as identifiable iff
        ``F_kk [F^{-1}]_kk <= 1/rtol``.

    Returns
    -------
    PositionBounds

    Raises
    ------
    NotLocalizableError
        Some agents' bound is infinite and ``allow_singular`` is False.
    InvalidParameterError
        F is not a square matrix of real numbers, not symmetric, finite, or
        positive semidefinite, ``dim`` is not 1, 2 or 3, ``rtol`` is outside
        ``(0, 1)``, or the bound of a localizable agent (its covariance,
        RMSE, or the trace) exceeds the float range (1.8e308).

    Notes
    -----
    ``F`` is first scaled by powers of two to unit diagonal (exactly), so
    the bounds are scale-free: ``F`` with entries of 1e-300 or 1e300 [1/m^2]
    (positions 1e150 m or 1e-150 m apart) gives the bounds of ``F`` times
    that factor, and a bound is refused only where it is not a float.

    Examples
    --------
    Agent 0 is fixed by two anchors; agent 1 can slide along y:

    >>> F = np.diag([1.0, 1.0, 1.0, 0.0])  # [x_0, x_1, y_0, y_1]
    >>> b = position_bounds(F, allow_singular=True)
    >>> b.localizable.tolist(), b.rmse.tolist()
    ([True, False], [1.4142135623730951, inf])
    """
    check_rtol(rtol)
    if integer("dim", dim) not in (1, 2, 3):
        raise InvalidParameterError(f"dim must be 1, 2 or 3, got {dim!r}", param="dim")
    F = _as_matrix(F)
    _check_square(F, F.shape[0])
    blocks = _blocks(F.shape[0], dim)
    N = blocks.shape[0]
    labels = agent_labels(agents, N)
    cov, ok = _block_inverse(F, blocks, rtol)
    if not ok.all() and not allow_singular:
        raise NotLocalizableError([labels[i] for i in np.flatnonzero(~ok)])
    with np.errstate(over="ignore"):  # checked below: a bound beyond the float range
        cov[~ok] = np.inf
        rmse = np.sqrt(np.trace(cov, axis1=1, axis2=2))
        total = float(np.sum(rmse[ok] ** 2))
    _check_representable(labels, cov, rmse, ok, total)
    return PositionBounds(agents=labels, covariance=cov, rmse=rmse, localizable=ok)


def _block_inverse(F, blocks: NDArray[np.intp], rtol: float):
    """Blocks of ``F^{-1}`` (``-1`` padding allowed) and which are identifiable, scale-free.

    ``F`` is scaled to unit diagonal by powers of two (exact), inverted by
    the dense or the selected inversion, and the blocks scaled back.
    """
    e = _binary_scales(F)
    if sp.issparse(F):
        from crlb.linalg import inverse_diagonal_blocks

        cov, ok = inverse_diagonal_blocks(_scaled(F, e), blocks, rtol=rtol)
    else:
        cov, ok = dense_inverse_blocks(_scaled(F, e), blocks, rtol)
    eb = np.where(blocks >= 0, e[np.maximum(blocks, 0)], 0)
    with np.errstate(over="ignore"):  # the callers check: a bound beyond the float range
        cov = np.ldexp(np.asarray(cov, dtype=float), -(eb[:, :, None] + eb[:, None, :]))
    return cov, ok


def agent_labels(agents: Sequence[Hashable] | None, N: int) -> tuple:
    """``agents`` as a tuple of ``N`` labels (``0..N-1`` if None).

    Raises
    ------
    InvalidParameterError
        ``agents`` is not a sequence (a string is not), or not of length ``N``.

    Examples
    --------
    >>> agent_labels(None, 3), agent_labels(["a", "b"], 2)
    ((0, 1, 2), ('a', 'b'))
    """
    if agents is None:
        return tuple(range(N))
    if isinstance(agents, str):
        raise InvalidParameterError(f"agents must be a sequence of labels, got {agents!r:.80}")
    try:
        labels = tuple(agents)
    except TypeError:
        raise InvalidParameterError(
            f"agents must be a sequence of labels, got {agents!r:.80}"
        ) from None
    if len(labels) != N:
        raise InvalidParameterError(f"got {len(labels)} agent labels for {N} agents")
    return labels


def _check_representable(labels, cov, rmse, ok, total: float) -> None:
    bad = ok & ~(np.isfinite(cov).all(axis=(1, 2)) & np.isfinite(rmse))
    if bad.any() or not np.isfinite(total):
        who = f"agent {labels[int(np.flatnonzero(bad)[0])]!r}" if bad.any() else "the trace"
        raise InvalidParameterError(
            f"the bound of {who} exceeds the float range (a covariance above 1.8e308 m^2): "
            "F is too small in these units; express lengths in a larger unit",
            param="F",
        )


def network_bounds(
    G: nx.Graph,
    noise,
    *,
    sparse: bool | None = None,
    allow_singular: bool = False,
    modalities: Mapping | None = None,
    rtol: float = DEFAULT_RTOL,
) -> PositionBounds:
    """Per-agent CRLB of a network: :func:`~crlb.fisher.fisher_matrix` then :func:`position_bounds`.

    Parameters
    ----------
    G : networkx.Graph
        The network (conventions in :mod:`crlb.network`: node attribute
        ``pos`` [m], ``anchor=True`` for anchors, edge attributes
        ``link_class`` and ``modality``). Pseudorange links (a clock bias
        per agent), anchors with ``pos_sigma`` and agents with
        ``prior_sigma`` add nuisance parameters and priors, eliminated
        exactly (:mod:`crlb.nuisance`).
    noise : noise model or dict
        One model of :mod:`crlb.noise` for every link, or
        ``{link_class: model}``.
    sparse : bool, optional
        Assemble ``F`` as a sparse matrix and use the selected inversion of
        :mod:`crlb.linalg` (True), or a dense Cholesky (False). None (default)
        takes the sparse path above 500 agents. Both apply the same
        identifiability rule and agree to round-off.
    allow_singular : bool
        Return ``inf`` for the agents that are not localizable instead of
        raising.
    modalities : dict, optional
        Extra or replacement measurement models, name ->
        :class:`~crlb.measurements.Modality`.
    rtol : float
        Identifiability tolerance in ``(0, 1)`` (see :func:`position_bounds`).

    Returns
    -------
    PositionBounds
        Per-agent covariance blocks [m^2], RMSE bounds [m] and localizability,
        in the graph's node order of the agents; with nuisance parameters
        also ``clock_rmse`` [m] and the posterior ``anchor_covariance``
        [m^2] of the uncertain anchors. An agent is localizable iff its
        position and its clock are identifiable.

    Raises
    ------
    NotLocalizableError
        Some agents are not localizable and ``allow_singular`` is False; the
        message explains which components have no anchor or are degenerate.
    InvalidNetworkError
        The graph breaks the conventions of :mod:`crlb.network`, or a link
        class has no noise model.
    IrregularDensityError
        A noise model has no finite Fisher information.
    InvalidParameterError
        ``rtol`` outside ``(0, 1)``.

    Examples
    --------
    >>> from crlb import Gaussian, random_network
    >>> G = random_network(30, 6, radius=0.4, size=1.0, rng=3)
    >>> b = network_bounds(G, Gaussian(0.01))
    >>> b.rmse.shape
    (30,)
    >>> c = network_bounds(G, Gaussian(0.01), sparse=True)  # the same bounds
    >>> bool(np.allclose(b.rmse, c.rmse, rtol=1e-9))
    True
    """
    from .fisher import links_fisher
    from .network import extract_links
    from .nuisance import has_nuisance, links_joint_fisher

    check_rtol(rtol)
    links = extract_links(G, modalities, nuisance=True)
    if sparse is None:
        sparse = links.n_agents > 500
    if has_nuisance(links, modalities):
        F, layout = links_joint_fisher(links, noise, modalities, sparse=sparse)
        return _joint_bounds(F, layout, links, allow_singular, rtol)
    F = links_fisher(links, noise, modalities, sparse=sparse)
    try:
        return position_bounds(
            F, dim=links.dim, agents=links.agents, allow_singular=allow_singular, rtol=rtol
        )
    except NotLocalizableError as exc:
        raise NotLocalizableError(exc.agents, component_report(links)) from None


def _joint_bounds(F, layout, links, allow_singular: bool, rtol: float) -> PositionBounds:
    """Bounds from the joint ``F`` of :mod:`crlb.nuisance`: one block per position parameter.

    Each agent's block holds its coordinates and its clock, so its block of
    ``F^{-1}`` gives the position bound (the inverse of the EFIM's block) and
    the clock bound at once; an agent is localizable iff every coordinate of
    its block is identifiable.
    """

    N, d = layout.n_agents, layout.dim
    cov, ok = _block_inverse(F, layout.blocks(), rtol)
    labels, anchors = links.agents[:N], links.agents[N:]
    if not ok[:N].all() and not allow_singular:
        why = component_report(links)
        if layout.n_clocks:
            why += (
                "; or an agent's clock bias is not identifiable (its pseudoranges leave the "
                "clock and the position along one line confounded: it needs pseudoranges "
                "from d + 1 directions, or other links fixing its position)"
            )
        raise NotLocalizableError([labels[i] for i in np.flatnonzero(~ok[:N])], why)
    with np.errstate(over="ignore", invalid="ignore"):  # checked below
        cov[~ok] = np.inf
        pos = cov[:N, :d, :d]
        rmse = np.sqrt(np.trace(pos, axis1=1, axis2=2))
        total = float(np.sum(rmse[ok[:N]] ** 2))
        clock = np.full(N, np.nan)
        if layout.n_clocks:
            has = layout.clock_index >= 0
            clock[has] = np.sqrt(cov[:N, d, d][has])
    _check_representable(labels, pos, rmse, ok[:N], total)
    return PositionBounds(
        agents=labels,
        covariance=np.ascontiguousarray(pos),
        rmse=rmse,
        localizable=ok[:N],
        clock_rmse=clock,
        uncertain_anchors=anchors,
        anchor_covariance=np.ascontiguousarray(cov[N:, :d, :d]),
    )


def component_report(links: Links) -> str:
    """Explain why agents cannot be localized: components without any anchor link."""
    N = links.n_agents
    both = links.m >= 0
    adj = nx.Graph()
    adj.add_nodes_from(range(N))
    adj.add_edges_from(zip(links.k[both].tolist(), links.m[both].tolist()))
    anchored = np.zeros(N, dtype=bool)
    anchored[links.k[~both]] = True
    orphan = [
        links.agents[i]
        for comp in nx.connected_components(adj)
        if not anchored[list(comp)].any()
        for i in sorted(comp)
    ]
    if orphan:
        shown = ", ".join(repr(a) for a in orphan[:10])
        more = " ..." if len(orphan) > 10 else ""
        return f"agents with no path to any anchor (a translation is unobservable): {shown}{more}"
    return (
        "every component reaches an anchor, so the geometry is degenerate "
        "(too few links or anchors per agent, or collinear nodes)"
    )
