r"""Per-agent position bounds: the d x d diagonal blocks of F^{-1}.

The CRLB of agent k is the block ``[F^{-1}]_{kk}``; its RMSE bound is
``sqrt(trace)`` and the network total is ``trace(F^{-1})``. Nothing here forms
a dense inverse: the dense path factors ``F`` once (Cholesky, after scaling to
a unit diagonal) and solves for the agents' columns only; the sparse path uses
the selected inversion of :mod:`crlb.linalg`.

A singular F is normal for an under-anchored network. The agents it touches
are found from the null space (an agent is not localizable when a null vector
of F moves it). Then :func:`position_bounds` raises
:class:`~crlb.errors.NotLocalizableError` naming them, or, with
``allow_singular=True``, reports ``inf`` for them and the exact bound for the
others (the blocks of a generalized inverse, which are exact for identifiable
agents). A pivot, or an eigenvalue of the unit-diagonal matrix, below ``rtol``
counts as zero: the coordinate keeps less than ``rtol`` of its information
once the others are eliminated, so its bound exceeds ``1/rtol`` times the
bound it would have with all other coordinates known.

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
import scipy.linalg as la
import scipy.sparse as sp
from numpy.typing import NDArray

from crlb._lib.jsonio import json_label, json_ready
from crlb._lib.validate import fraction

from .errors import InvalidParameterError, NotLocalizableError

__all__ = ["PositionBounds", "network_bounds", "position_bounds"]

_NULL_WEIGHT = (
    1e-9  # squared norm of an agent's share of the null space above which it is "touched"
)


@dataclass(frozen=True)
class PositionBounds:
    """Per-agent CRLB.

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


def _dense_blocks(F: NDArray[np.float64], blocks: NDArray[np.intp], rtol: float):
    n = F.shape[0]
    if not np.all(np.isfinite(F)):
        raise InvalidParameterError("F contains non-finite entries")
    scale = np.max(np.abs(F)) if n else 0.0
    if np.max(np.abs(F - F.T), initial=0.0) > 1e-10 * max(scale, np.finfo(float).tiny):
        raise InvalidParameterError("F is not symmetric")
    diag = np.diag(F).copy()
    if np.any(diag < -1e-12 * scale):
        raise InvalidParameterError(
            f"F is not positive semidefinite: F[{int(np.argmin(diag))}] < 0"
        )
    s = np.where(diag > 0, np.sqrt(np.maximum(diag, 0)), 1.0)
    Fs = F / s[:, None] / s[None, :]
    nb = blocks.shape[0]
    try:
        L = la.cholesky(Fs, lower=True, check_finite=False)
        if np.min(np.diag(L)) ** 2 > rtol and np.all(diag > 0):
            Linv, info = la.lapack.dtrtri(L, lower=1)
            if info == 0:
                W = Linv[:, blocks]  # Fs^{-1} = Linv^T Linv: only the agents' columns
                cov = np.einsum("ika,ikb->kab", W, W)
                ss = s[blocks]
                return cov / ss[:, :, None] / ss[:, None, :], np.ones(nb, dtype=bool)
    except la.LinAlgError:
        pass
    w, V = la.eigh(Fs, check_finite=False)
    if w[0] < -1e-8 * max(w[-1], 1.0):
        raise InvalidParameterError(
            f"F is not positive semidefinite (eigenvalue {w[0]:.3g} of the unit-diagonal matrix)"
        )
    null = w <= rtol * max(w[-1], 1.0)
    weight = np.sum(V[:, null] ** 2, axis=1)  # each row's share of the null space
    identifiable = ~np.any(weight[blocks] > _NULL_WEIGHT, axis=1)
    Vr, wr = V[:, ~null], w[~null]
    Vb = Vr[blocks]  # (nb, d, r)
    cov = np.einsum("kar,r,kbr->kab", Vb, 1.0 / wr, Vb)
    ss = s[blocks]
    return cov / ss[:, :, None] / ss[:, None, :], identifiable


def position_bounds(
    F,
    *,
    dim: int = 2,
    agents: Sequence[Hashable] | None = None,
    allow_singular: bool = False,
    rtol: float = 1e-10,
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
        Relative pivot tolerance below which information counts as zero.

    Returns
    -------
    PositionBounds

    Raises
    ------
    NotLocalizableError
        Some agents' bound is infinite and ``allow_singular`` is False.
    InvalidParameterError
        F is not square, symmetric, finite, or positive semidefinite.
    """
    fraction("rtol", rtol, interval="(0, 1)")
    if sp.issparse(F):
        from crlb.linalg import inverse_diagonal_blocks

        _check_square(F, F.shape[0])
        blocks = _blocks(F.shape[0], dim)
        cov, ok = inverse_diagonal_blocks(F, blocks, rtol=rtol)
    else:
        F = np.asarray(F, dtype=float)
        _check_square(F, F.shape[0] if F.ndim else 0)
        blocks = _blocks(F.shape[0], dim)
        cov, ok = _dense_blocks(F, blocks, rtol)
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
    rtol: float = 1e-10,
) -> PositionBounds:
    """Per-agent CRLB of a network: :func:`~crlb.fisher.fisher_matrix` then :func:`position_bounds`.

    ``sparse=None`` picks the sparse path above 500 agents. A
    :class:`~crlb.errors.NotLocalizableError` explains which components have
    no anchor.

    Examples
    --------
    >>> from crlb import Gaussian, random_network
    >>> G = random_network(30, 6, radius=0.4, size=1.0, rng=3)
    >>> b = network_bounds(G, Gaussian(0.01))
    >>> b.rmse.shape
    (30,)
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
