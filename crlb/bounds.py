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

import networkx as nx
import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray

from crlb._lib.frozen import freeze_arrays
from crlb._lib.jsonio import json_label, json_ready
from crlb.linalg import DEFAULT_RTOL, check_rtol, dense_inverse_blocks

from .errors import InvalidParameterError, NotLocalizableError

__all__ = ["PositionBounds", "network_bounds", "position_bounds"]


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
    """

    agents: tuple
    covariance: NDArray[np.float64]
    rmse: NDArray[np.float64]
    localizable: NDArray[np.bool_]

    def __post_init__(self) -> None:
        freeze_arrays(self)

    @property
    def trace(self) -> float:
        """``trace(F^{-1})`` [m^2]: the bound on the sum of squared errors (inf if any agent is
        not localizable)."""
        return float(np.sum(np.trace(self.covariance, axis1=1, axis2=2)))

    @property
    def dim(self) -> int:
        return int(self.covariance.shape[-1])

    def to_dict(self) -> dict:
        """JSON-ready summary (inf becomes None)."""
        return {
            "agents": [json_label(a) for a in self.agents],
            "rmse": json_ready(self.rmse),
            "localizable": json_ready(self.localizable),
            "covariance": json_ready(self.covariance),
            "trace": json_ready(self.trace),
            "mean_rmse": json_ready(float(np.mean(self.rmse))) if len(self.rmse) else None,
        }


def _blocks(n: int, dim: int) -> NDArray[np.intp]:
    if dim not in (1, 2, 3) or n % dim:
        raise InvalidParameterError(f"F has {n} rows, which is not a multiple of dim={dim}")
    N = n // dim
    return np.arange(N)[:, None] + N * np.arange(dim)[None, :]


def _check_square(F, n: int) -> None:
    if F.ndim != 2 or F.shape[0] != F.shape[1]:
        raise InvalidParameterError(f"F must be a square matrix, got shape {F.shape}")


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
        F is not square, symmetric, finite, or positive semidefinite, or
        ``rtol`` is outside ``(0, 1)``.

    Examples
    --------
    Agent 0 is fixed by two anchors; agent 1 can slide along y:

    >>> F = np.diag([1.0, 1.0, 1.0, 0.0])  # [x_0, x_1, y_0, y_1]
    >>> b = position_bounds(F, allow_singular=True)
    >>> b.localizable.tolist(), b.rmse.tolist()
    ([True, False], [1.4142135623730951, inf])
    """
    check_rtol(rtol)
    if sp.issparse(F):
        from crlb.linalg import inverse_diagonal_blocks

        _check_square(F, F.shape[0])
        blocks = _blocks(F.shape[0], dim)
        cov, ok = inverse_diagonal_blocks(F, blocks, rtol=rtol)
    else:
        F = np.asarray(F, dtype=float)
        _check_square(F, F.shape[0] if F.ndim else 0)
        blocks = _blocks(F.shape[0], dim)
        cov, ok = dense_inverse_blocks(F, blocks, rtol)
    N = blocks.shape[0]
    labels = tuple(range(N)) if agents is None else tuple(agents)
    if len(labels) != N:
        raise InvalidParameterError(f"got {len(labels)} agent labels for {N} agents")
    if not ok.all() and not allow_singular:
        raise NotLocalizableError([labels[i] for i in np.flatnonzero(~ok)])
    cov = np.array(cov, dtype=float)
    cov[~ok] = np.inf
    rmse = np.sqrt(np.trace(cov, axis1=1, axis2=2))
    return PositionBounds(agents=labels, covariance=cov, rmse=rmse, localizable=ok)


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
        ``link_class`` and ``modality``).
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
        in the graph's node order of the agents.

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
    from .network import component_report, extract_links

    links = extract_links(G, modalities)
    if sparse is None:
        sparse = links.n_agents > 500
    F = links_fisher(links, noise, modalities, sparse=sparse)
    try:
        return position_bounds(
            F, dim=links.dim, agents=links.agents, allow_singular=allow_singular, rtol=rtol
        )
    except NotLocalizableError as exc:
        raise NotLocalizableError(exc.agents, component_report(links)) from None
