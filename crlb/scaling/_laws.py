r"""Scaling laws for adding anchors and agents (Theorems 2-3), and Schur complements.

Section V of the paper predicts how the bound of an existing network of N
agents and M anchors (Fisher matrix ``F = g F_G``) improves when more nodes are
deployed at random, each measuring ranges to the nodes within a radius R:

* :func:`anchor_law` -- Theorem 2, ``M~`` new anchors:
  :math:`\mathrm{Tr}(\tilde F^{-1}) = \frac1g \sum_i 1/(\lambda_i + \rho\tilde M/2)`,
  :math:`\lambda_i` the eigenvalues of ``F_G``;
* :func:`agent_law` -- Theorem 3, ``N~`` new agents that measure only to the
  existing nodes: the Schur complement onto the existing agents tends to
  ``F + g C`` with the correction :func:`agent_law_correction`;
  :func:`agent_law_corollary` is its large-N trace;
* :func:`rho_disk`, :func:`rho_torus`, :func:`rho_square` -- the probability
  ``rho`` that a random node falls within R of a given node;
* :func:`schur_complement` -- the information left for some parameters once
  the others are eliminated (how Theorem 3 is proved, and how its exact
  counterpart in :mod:`crlb.scaling` is computed).

The laws are asymptotic. Every one of them has an exact Monte Carlo
counterpart in :mod:`crlb.scaling` and a paper check in ``paper_checks/``
that reports how far apart they are. Where an expression stops being a valid
information matrix it raises :class:`LawNotApplicableError` instead of
returning a number.

Examples
--------
Four agents, eigenvalues of F_G known; 100 new anchors with rho = 0.2:

>>> import numpy as np
>>> F_G = np.diag([1.0, 2.0, 3.0, 4.0])
>>> round(anchor_law(F_G, 100, rho=0.2), 6)   # sum 1 / (lambda + 10)
0.322594

The agent law as printed is an information matrix only when
``rho (N + M) >= N + 1``:

>>> agent_law_correction(n_agents=2, n_anchors=0, n_new_agents=10, rho=1.0)
... # doctest: +ELLIPSIS
Traceback (most recent call last):
...
crlb.errors.LawNotApplicableError: Theorem 3 does not apply: rho (N + M) = ... = 2 < N + 1 = 3, ...
"""

from __future__ import annotations

import math
import sys
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np
import scipy.linalg as la
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from numpy.typing import ArrayLike, NDArray

from crlb._lib.validate import fraction, integer, is_real, positive
from crlb.errors import InvalidParameterError, LawNotApplicableError, NotLocalizableError

__all__ = [
    "AgentLaw",
    "LawNotApplicableError",
    "agent_law",
    "agent_law_corollary",
    "agent_law_correction",
    "agent_law_eigenvalues",
    "agent_law_trace",
    "anchor_law",
    "is_information_matrix",
    "rho_disk",
    "rho_square",
    "rho_torus",
    "schur_complement",
]


# --------------------------------------------------------------------------- rho


def rho_disk(radius: float, area: float) -> float:
    r"""``rho = pi R^2 / A``: Appendix A's probability that a random node is within R.

    Parameters
    ----------
    radius : float
        Communication radius R [m].
    area : float
        Area A of the field [m^2].

    Returns
    -------
    float
        Exact on a torus of area ``A = L^2`` when ``R <= L / 2`` (the disk then
        fits in the torus, and every node sees the same disk). In a bounded
        field it ignores the boundary: nodes near an edge see less area, so
        the mean probability is smaller (:func:`rho_square`).

    Raises
    ------
    InvalidParameterError
        If ``pi R^2 > A`` (not a probability: use :func:`rho_torus` or
        :func:`rho_square`), or R, A are not positive.

    Notes
    -----
    Theorem 2 prints ``rho = pi R^2``, an area [m^2], not a probability;
    Appendix A divides by A. Only the latter makes ``rho M~`` "the average
    number of new anchor measurements of every node".

    Examples
    --------
    >>> round(rho_disk(0.25, 1.0), 6)
    0.19635
    """
    R, A = positive("radius", radius, unit="m"), positive("area", area, unit="m^2")
    r = R / math.sqrt(A)  # pi r^2 without overflow or underflow of R^2
    rho = math.pi * r * r
    if rho > 1.0:
        raise InvalidParameterError(
            f"pi R^2 / A = {rho:.4g} > 1 for radius={R:g}, area={A:g}: the disk is larger than "
            "the field; use rho_torus(R, L) or rho_square(R, L)"
        )
    return _probability(rho, f"R / sqrt(A) = {r:.3g}")


def _probability(rho: float, ratio: str) -> float:
    """``rho`` if it is a normal float, else refuse: a radius too small for its field."""
    if not rho >= sys.float_info.min:
        raise InvalidParameterError(
            f"rho underflows the float range ({ratio}): the radius is too small for the field",
            param="radius",
        )
    return rho


def rho_torus(radius: float, size: float) -> float:
    r"""Probability that a uniform node on an ``L x L`` torus is within R (minimum image).

    Parameters
    ----------
    radius : float
        R [m]; any positive value (``inf`` gives 1).
    size : float
        Side L of the torus [m].

    Returns
    -------
    float
        ``pi R^2 / L^2`` for ``R <= L/2``; the area of the disk inside the
        square ``[-L/2, L/2]^2`` over ``L^2`` for ``L/2 < R < L/sqrt(2)``
        (minus four circular segments); 1 beyond.

    Examples
    --------
    >>> rho_torus(0.5, 1.0) == rho_disk(0.5, 1.0), rho_torus(0.75, 1.0)
    (True, 1.0)
    """
    R = positive("radius", radius, unit="m", allow_inf=True)
    L = positive("size", size, unit="m")
    r = R / L  # in units of the side: no overflow or underflow of R^2 or L^2
    if r <= 0.5:
        return _probability(math.pi * r * r, f"R / L = {r:.3g}")
    if r >= 0.5 * math.sqrt(2.0):
        return 1.0
    segment = r * r * math.acos(0.5 / r) - 0.5 * math.sqrt(r * r - 0.25)
    return math.pi * r * r - 4.0 * segment


def rho_square(radius: float, size: float) -> float:
    r"""Probability that two independent uniform points of an ``L x L`` square are within R.

    This is the mean, over uniformly placed nodes, of the probability that a
    new uniform node falls within R of a node (boundary effects included).

    Parameters
    ----------
    radius : float
        R [m]; any positive value (``inf`` gives 1).
    size : float
        Side L of the square [m].

    Returns
    -------
    float
        With ``r = R / L``: :math:`\pi r^2 - \frac83 r^3 + \frac12 r^4` for
        ``r <= 1``; for ``1 < r < sqrt(2)``
        :math:`\frac13 - 2r^2 - \frac{r^4}2 + \frac43 (2r^2+1)\sqrt{r^2-1}
        + 2r^2(\arcsin\frac1r - \arccos\frac1r)`; 1 beyond.

    Notes
    -----
    The distance CDF of two uniform points in the unit square,
    :math:`4\iint_{x^2+y^2\le r^2}(1-x)(1-y)\,dx\,dy` over ``[0, 1]^2``
    (integrated with sympy; tested against Monte Carlo).

    Examples
    --------
    >>> round(rho_square(0.25, 1.0), 6)   # below pi r^2 = 0.19635
    0.156636
    """
    R = positive("radius", radius, unit="m", allow_inf=True)
    L = positive("size", size, unit="m")
    r = R / L
    if r <= 1.0:
        rho = math.pi * r * r - 8.0 / 3.0 * r**3 + 0.5 * r**4
        return _probability(rho, f"R / L = {r:.3g}")
    if r >= math.sqrt(2.0):
        return 1.0
    q = math.sqrt(r * r - 1.0)
    value = (
        1.0 / 3.0
        - 2.0 * r * r
        - 0.5 * r**4
        + 4.0 / 3.0 * (2.0 * r * r + 1.0) * q
        + 2.0 * r * r * (math.asin(1.0 / r) - math.acos(1.0 / r))
    )
    return min(value, 1.0)


# ------------------------------------------------------------------ validation


def _rho(rho) -> float:
    x = float(rho) if is_real(rho) else math.nan  # a bool is not a probability
    if not (0.0 < x <= 1.0):
        raise InvalidParameterError(
            f"rho must be a probability in (0, 1] (pi R^2 / A, not pi R^2), got {rho!r}"
        )
    return x


def _g(g) -> float:
    return positive("g", g, unit="1/m^2")


def _real_array(name: str, value, what: str) -> NDArray[np.float64]:
    """``value`` as a float array of real numbers (no strings, bools, complex numbers)."""
    if sp.issparse(value):
        value = value.toarray()
    try:
        A = np.asarray(value)
        if A.dtype.kind == "O":
            A = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise InvalidParameterError(f"{name} must be {what}, got {value!r:.80}") from None
    if A.dtype.kind not in "iuf":
        raise InvalidParameterError(f"{name} must be {what}, got {value!r:.80}")
    return A.astype(float)


def _counts(name: str, value, minimum: int = 0) -> NDArray[np.float64]:
    arr = _real_array(name, value, f"integer(s) >= {minimum}")
    if not np.all(np.isfinite(arr)) or np.any(arr < minimum) or np.any(arr != np.round(arr)):
        raise InvalidParameterError(f"{name} must be integer(s) >= {minimum}, got {value!r}")
    return arr


def _symmetric_stack(F, name: str = "F_G") -> NDArray[np.float64]:
    A = _real_array(name, F, "a square matrix of real numbers (or a stack of them)")
    if A.ndim < 2 or A.shape[-1] != A.shape[-2] or A.shape[-1] == 0:
        raise InvalidParameterError(
            f"{name} must be square (or a stack of square matrices), got shape {A.shape}"
        )
    if not np.all(np.isfinite(A)):
        raise InvalidParameterError(f"{name} contains non-finite entries")
    scale = np.max(np.abs(A), initial=0.0)
    with np.errstate(over="ignore"):  # |A_ij - A_ji| beyond the float range: not symmetric
        asym = np.max(np.abs(A - np.swapaxes(A, -1, -2)), initial=0.0)
    if asym > 1e-10 * max(scale, 1e-300):
        raise InvalidParameterError(f"{name} is not symmetric")
    return A


def _eigenvalues(F_G, rtol: float, what: str) -> NDArray[np.float64]:
    """Eigenvalues of a full-rank PSD F_G (stack); LawNotApplicableError if singular."""
    rtol = fraction("rtol", rtol, interval="[0, 1)")
    A = _symmetric_stack(F_G)
    lam = np.linalg.eigvalsh(A)
    top = np.maximum(lam[..., -1:], np.finfo(float).tiny)
    if np.any(lam[..., 0:1] < -1e-8 * top):
        raise InvalidParameterError("F_G is not positive semidefinite")
    singular = lam[..., 0] <= rtol * top[..., 0]
    if np.any(singular):
        i = np.unravel_index(int(np.argmax(singular)), singular.shape) if singular.ndim else ()
        raise LawNotApplicableError(
            f"{what} assumes F_G full rank, but F_G{list(i) if i else ''} has eigenvalue "
            f"{float(lam[i][0]) if i else float(lam[0]):.3g} <= rtol * lambda_max "
            "(an agent is not localizable in the existing network)",
            condition="F_G full rank",
            values={"lambda_min": float(np.min(lam[..., 0]))},
        )
    return lam


def is_information_matrix(F, *, rtol: float = 1e-10) -> bool:
    """True when ``F`` is symmetric positive semidefinite (a valid Fisher matrix).

    The smallest eigenvalue of the unit-diagonal scaling ``D^-1/2 F D^-1/2``
    must be ``>= -rtol`` (a zero diagonal entry requires its row to be zero).

    Examples
    --------
    >>> is_information_matrix([[2.0, 1.0], [1.0, 1.0]])
    True
    >>> is_information_matrix([[1.0, 2.0], [2.0, 1.0]])
    False
    """
    try:
        A = _symmetric_stack(F, "F")
    except InvalidParameterError:
        return False
    d = np.diagonal(A, axis1=-2, axis2=-1)
    if np.any(d < 0):
        return False
    s = np.where(d > 0, 1.0 / np.sqrt(np.where(d > 0, d, 1.0)), 0.0)
    zero_rows = (d == 0)[..., :, None] & (np.abs(A) > 0)
    if np.any(zero_rows):
        return False
    As = A * s[..., :, None] * s[..., None, :]
    return bool(np.all(np.linalg.eigvalsh(As)[..., 0] >= -rtol))


# ------------------------------------------------------------------ anchor law


def anchor_law(
    F_G: ArrayLike,
    n_new_anchors: ArrayLike,
    rho: float,
    g: float = 1.0,
    *,
    rtol: float = 1e-10,
) -> float | NDArray[np.float64]:
    r"""Theorem 2: ``Tr(F~^-1) = (1/g) sum_i 1 / (lambda_i + rho M~ / 2)``.

    Parameters
    ----------
    F_G : array_like, shape (..., 2N, 2N)
        Geometry matrix of the existing network (or a stack of them), full rank.
    n_new_anchors : int or array_like of int
        Number of randomly placed new anchors ``M~``.
    rho : float
        Probability that a new anchor falls within R of a node, in (0, 1]
        (:func:`rho_torus`, :func:`rho_square`).
    g : float
        Fisher information of the noise [1/m^2] (:func:`crlb.fisher_information`).
    rtol : float
        ``F_G`` is singular when ``lambda_min <= rtol * lambda_max``.

    Returns
    -------
    float or ndarray
        Predicted ``Tr(F~^-1)`` [m^2], shape ``F_G.shape[:-2] + shape(n_new_anchors)``.

    Raises
    ------
    LawNotApplicableError
        If ``F_G`` is singular (the theorem assumes full rank).
    InvalidParameterError
        If ``rho`` is not a probability, or the other inputs are invalid.

    Notes
    -----
    Each new anchor adds ``cos^2, sin^2, cos sin`` of its angle to the diagonal
    blocks of the agents within R. With angles i.i.d. uniform and each agent
    reached with probability ``rho``, the sum tends to ``(rho M~ / 2) I``, so
    ``F~ -> g (F_G + (rho M~/2) I)`` and the trace follows from the
    eigenvalues of ``F_G``. The statement's ``lambda_i`` are those of ``F_G``
    (the proof's "eigen values of F" holds only for g = 1), and ``rho`` must
    be ``pi R^2 / A`` (Appendix A), not ``pi R^2`` (as printed in Theorem 2).
    The exact mean exceeds the law (the trace of an inverse is convex) by a
    relative ``O(1 / (rho M~))``; see ``paper_checks/check_anchor_law.py``.

    Examples
    --------
    >>> import numpy as np
    >>> anchor_law(np.eye(2), [0, 2], rho=1.0)   # 2 / (1 + 0), 2 / (1 + 1)
    array([2., 1.])
    """
    lam = _eigenvalues(F_G, rtol, "Theorem 2")
    m = _counts("n_new_anchors", n_new_anchors)
    shift = 0.5 * _rho(rho) * m
    out = np.sum(1.0 / (lam[..., None, :] + shift.reshape(-1, 1)), axis=-1) / _g(g)
    out = out.reshape(lam.shape[:-1] + m.shape)
    return float(out) if out.ndim == 0 else out


# ------------------------------------------------------------------- agent law


def agent_law_eigenvalues(
    n_agents: int, n_anchors: int, n_new_agents: ArrayLike, rho: float
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    r"""The two distinct eigenvalues of Theorem 3's correction ``C`` (unit g).

    Returns
    -------
    bulk : ndarray
        :math:`\frac{\rho\tilde N}2 (1 - \frac1K)`, multiplicity ``2N - 2``.
    translation : ndarray
        :math:`\frac{\rho\tilde N}2 (1 - \frac{N+1}K)` on the two directions
        that translate every agent together (``[1; 0]`` and ``[0; 1]``), with
        ``K = rho (N + M)``. Negative when ``K < N + 1``.

    Examples
    --------
    >>> [float(x) for x in agent_law_eigenvalues(20, 4, 48, 1.0)]   # K = 24
    [23.0, 3.0]
    """
    N = integer("n_agents", n_agents, minimum=1)
    M = integer("n_anchors", n_anchors, minimum=0)
    nt = _counts("n_new_agents", n_new_agents)
    r = _rho(rho)
    K = r * (N + M)
    return 0.5 * r * nt * (1.0 - 1.0 / K), 0.5 * r * nt * (1.0 - (N + 1) / K)


def _require_valid_agent_law(N: int, M: int, rho: float, n_new: float) -> None:
    K = rho * (N + M)
    if n_new > 0 and K < N + 1:
        _, ones = agent_law_eigenvalues(N, M, int(n_new), rho)
        raise LawNotApplicableError(
            f"Theorem 3 does not apply: rho (N + M) = {rho:.4g} * ({N} + {M}) = {K:.4g} "
            f"< N + 1 = {N + 1}, so the correction has the negative eigenvalue "
            f"(rho N~ / 2)(1 - (N + 1) / (rho (N + M))) = {float(ones):.4g} along the common "
            "translation of the agents; an information gain cannot be negative (with M = 0 "
            "the exact gain along it is 0 by translation invariance)",
            condition="rho (N + M) >= N + 1",
            values={"rho": rho, "N": N, "M": M, "K": K, "eigenvalue": float(ones)},
        )


def agent_law_correction(
    n_agents: int, n_anchors: int, n_new_agents: int, rho: float
) -> NDArray[np.float64]:
    r"""Theorem 3's correction ``C`` (unit g), shape (2N, 2N), paper ordering.

    .. math::

        C = \frac{\rho\tilde N}{2}\left[\left(1 - \frac1K\right) I_{2N}
            - \frac1K \begin{pmatrix} 1 1^T & 0 \\ 0 & 1 1^T\end{pmatrix}\right],
        \qquad K = \rho (N + M).

    Raises
    ------
    LawNotApplicableError
        If ``K < N + 1``: ``C`` then has a negative eigenvalue and is not an
        information gain (see :func:`agent_law_eigenvalues`).

    Examples
    --------
    >>> agent_law_correction(2, 2, 4, 1.0)   # K = 4: 2 (3/4 I - 1/4 blockdiag(11^T))
    array([[ 1. , -0.5,  0. ,  0. ],
           [-0.5,  1. ,  0. ,  0. ],
           [ 0. ,  0. ,  1. , -0.5],
           [ 0. ,  0. , -0.5,  1. ]])
    """
    N = integer("n_agents", n_agents, minimum=1)
    M = integer("n_anchors", n_anchors, minimum=0)
    nt = integer("n_new_agents", n_new_agents, minimum=0)
    r = _rho(rho)
    _require_valid_agent_law(N, M, r, nt)
    K = r * (N + M)
    ones = np.kron(np.eye(2), np.ones((N, N)))
    return 0.5 * r * nt * ((1.0 - 1.0 / K) * np.eye(2 * N) - ones / K)


def agent_law_trace(
    F_G: ArrayLike,
    n_agents_existing: int,
    n_anchors_existing: int,
    n_new_agents: ArrayLike,
    rho: float,
    g: float = 1.0,
) -> float | NDArray[np.float64]:
    r"""Trace of the inverse of Theorem 3's ``F~ = g (F_G + C)``, for many ``N~`` and stacks.

    Parameters
    ----------
    F_G : array_like, shape (..., 2N, 2N)
        Geometry matrix of the existing network (a stack is allowed).
    n_agents_existing, n_anchors_existing : int
        N and M of the existing network.
    n_new_agents : int or array_like of int
        ``N~``.
    rho : float
        Probability that a new agent is within R of a given node.
    g : float
        Fisher information of the noise [1/m^2].

    Returns
    -------
    float or ndarray
        ``Tr(F~^-1)`` [m^2], shape ``F_G.shape[:-2] + shape(n_new_agents)``.

    Raises
    ------
    LawNotApplicableError
        If ``rho (N + M) < N + 1`` (the correction is not PSD).
    NotLocalizableError
        If ``F_G + C`` is singular (``F_G`` singular along a direction that
        ``C`` does not inform).

    Notes
    -----
    ``C = a I - b U U^T`` with ``U = blockdiag(1_N, 1_N)`` has rank-2
    structure beyond the identity, so with ``F_G = V diag(lambda) V^T`` and
    ``W = V^T U``, Woodbury gives

    .. math::

        \mathrm{Tr}[(F_G + C)^{-1}] = \sum_i \frac1{\lambda_i + a}
        + b\,\mathrm{Tr}\!\left[(I_2 - b W^T \Lambda_a^{-1} W)^{-1}
        W^T \Lambda_a^{-2} W\right],

    ``Lambda_a = diag(lambda + a)``: one eigendecomposition serves every ``N~``.

    Examples
    --------
    >>> import numpy as np
    >>> F_G = np.eye(4)
    >>> C = agent_law_correction(2, 2, 4, 1.0)
    >>> bool(np.isclose(agent_law_trace(F_G, 2, 2, 4, 1.0), np.trace(np.linalg.inv(F_G + C))))
    True
    """
    A = _symmetric_stack(F_G)
    N = integer("n_agents_existing", n_agents_existing, minimum=1)
    M = integer("n_anchors_existing", n_anchors_existing, minimum=0)
    if A.shape[-1] != 2 * N:
        raise InvalidParameterError(
            f"F_G has {A.shape[-1]} rows but n_agents_existing={N} needs 2N = {2 * N} (2-D)"
        )
    nt = _counts("n_new_agents", n_new_agents)
    r, gg = _rho(rho), _g(g)
    _require_valid_agent_law(N, M, r, float(np.max(nt, initial=0.0)))
    K = r * (N + M)
    lam, V = np.linalg.eigh(A)
    if np.any(lam[..., 0] < -1e-8 * np.maximum(lam[..., -1], 1e-300)):
        raise InvalidParameterError("F_G is not positive semidefinite")
    lam = np.maximum(lam, 0.0)
    W = np.stack([V[..., :N, :].sum(axis=-2), V[..., N:, :].sum(axis=-2)], axis=-1)  # (..., 2N, 2)
    a = (0.5 * r * nt * (1.0 - 1.0 / K)).reshape(-1, 1)
    b = (0.5 * r * nt / K).reshape(-1, 1, 1)
    lam_a = lam[..., None, :] + a  # (..., k, 2N)
    tiny = 1e-12 * np.maximum(lam[..., -1:], 1.0)[..., None, :]
    if np.any(lam_a <= tiny):
        raise NotLocalizableError(
            [], detail="F_G + C is singular (F_G singular and N~ = 0); Theorem 3 gives no bound"
        )
    P1 = np.einsum("...ia,...ki,...ib->...kab", W, 1.0 / lam_a, W)
    P2 = np.einsum("...ia,...ki,...ib->...kab", W, 1.0 / lam_a**2, W)
    Mm = np.eye(2) - b * P1
    if np.any(np.linalg.eigvalsh(Mm)[..., 0] <= 1e-12):
        raise NotLocalizableError(
            [], detail="F_G + C is singular along the common translation of the agents"
        )
    tr = np.sum(1.0 / lam_a, axis=-1) + b[..., 0, 0] * np.trace(
        np.linalg.solve(Mm, P2), axis1=-2, axis2=-1
    )
    out = (tr / gg).reshape(A.shape[:-2] + nt.shape)
    return float(out) if out.ndim == 0 else out


class AgentLaw(NamedTuple):
    """Theorem 3's prediction for the existing agents after adding ``N~`` agents."""

    matrix: NDArray[np.float64]
    """``F~ = g (F_G + C)``, shape (2N, 2N) [1/m^2]."""
    trace: float
    """``Tr(F~^-1)`` [m^2]."""


def agent_law(
    F_G: ArrayLike,
    n_agents_existing: int,
    n_anchors_existing: int,
    n_new_agents: int,
    rho: float,
    g: float = 1.0,
) -> AgentLaw:
    r"""Theorem 3, corrected: the existing agents' Fisher matrix after adding ``N~`` agents.

    Parameters
    ----------
    F_G : array_like, shape (2N, 2N)
        Geometry matrix of the existing network (paper ordering).
    n_agents_existing, n_anchors_existing : int
        N and M.
    n_new_agents : int
        ``N~``, new agents measuring only to the existing nodes within R.
    rho : float
        Probability that a new agent is within R of a given node, in (0, 1].
    g : float
        Fisher information of the noise [1/m^2].

    Returns
    -------
    AgentLaw
        ``matrix = g (F_G + C)`` (:func:`agent_law_correction`) and its ``trace``
        of the inverse.

    Raises
    ------
    LawNotApplicableError
        If ``rho (N + M) < N + 1``: the printed correction then has a negative
        eigenvalue, so the expression is not an information matrix.

    Notes
    -----
    The paper prints ``F~ = F + (1/g)(rho N~/2)(...)``. The exact Schur
    complement of ``g F~_G`` is ``g`` times that of ``F~_G``, so with
    ``F = g F_G`` (Theorem 1) the correction is multiplied by ``g``, not
    ``1/g`` (``paper_checks/check_agent_law.py`` shows it numerically).

    Examples
    --------
    >>> import numpy as np
    >>> law = agent_law(np.eye(4), 2, 2, 4, rho=1.0, g=2.0)
    >>> law.matrix[0, :2], round(law.trace, 6)
    (array([ 4., -1.]), 1.066667)
    """
    A = _symmetric_stack(F_G)
    if A.ndim != 2:
        raise InvalidParameterError(f"F_G must be one (2N, 2N) matrix, got shape {A.shape}")
    C = agent_law_correction(n_agents_existing, n_anchors_existing, n_new_agents, rho)
    if C.shape != A.shape:
        raise InvalidParameterError(
            f"F_G has shape {A.shape} but n_agents_existing={n_agents_existing} needs "
            f"{C.shape} (2-D positions)"
        )
    gg = _g(g)
    trace = agent_law_trace(A, n_agents_existing, n_anchors_existing, n_new_agents, rho, gg)
    return AgentLaw(matrix=gg * (A + C), trace=float(trace))


def agent_law_corollary(
    F_G: ArrayLike, n_new_agents: ArrayLike, rho: float, g: float = 1.0, *, rtol: float = 1e-10
) -> float | NDArray[np.float64]:
    r"""Corollary of Theorem 3: ``Tr(F~^-1) ~ (1/g) sum_i 1 / (lambda_i + rho N~ / 2)``.

    The same expression as :func:`anchor_law` with ``N~`` new agents in
    place of ``M~`` anchors ("agents as virtual anchors"): it drops the
    ``1/K`` terms of Theorem 3, including the ``1 1^T`` coupling that reduces
    the gain along the common translation of the agents.

    Parameters
    ----------
    F_G : array_like, shape (..., 2N, 2N)
        Geometry matrix of the existing network, full rank.
    n_new_agents : int or array_like of int
        ``N~``.
    rho : float
        Probability that a new agent is within R of a given node.
    g : float
        Fisher information of the noise [1/m^2].
    rtol : float
        Singularity threshold on the eigenvalues of ``F_G``.

    Raises
    ------
    LawNotApplicableError
        If ``F_G`` is singular (the corollary assumes full rank).

    Examples
    --------
    >>> import numpy as np
    >>> agent_law_corollary(np.eye(2), 2, rho=1.0)
    1.0
    """
    lam = _eigenvalues(F_G, rtol, "The corollary of Theorem 3")
    m = _counts("n_new_agents", n_new_agents)
    shift = 0.5 * _rho(rho) * m
    out = np.sum(1.0 / (lam[..., None, :] + shift.reshape(-1, 1)), axis=-1) / _g(g)
    out = out.reshape(lam.shape[:-1] + m.shape)
    return float(out) if out.ndim == 0 else out


# ------------------------------------------------------------- Schur complement


def _index(keep, n: int) -> NDArray[np.intp]:
    arr = np.asarray(keep)
    if arr.dtype == bool:
        if arr.shape != (n,):
            raise InvalidParameterError(f"boolean keep must have shape ({n},), got {arr.shape}")
        return np.flatnonzero(arr)
    if arr.ndim != 1 or (arr.size and not np.issubdtype(arr.dtype, np.integer)):
        raise InvalidParameterError(f"keep must be a 1-D sequence of indices, got {keep!r}")
    arr = arr.astype(np.intp)
    if arr.size and (arr.min() < -n or arr.max() >= n):
        raise InvalidParameterError(f"keep has an index out of range for a {n} x {n} matrix")
    arr = np.where(arr < 0, arr + n, arr)
    if np.unique(arr).size != arr.size:
        raise InvalidParameterError("keep has repeated indices")
    return arr


def schur_complement(
    F,
    keep: Sequence[int] | NDArray,
    *,
    singular: str = "raise",
    rtol: float = 1e-10,
) -> NDArray[np.float64]:
    r"""Information left for the parameters ``keep`` once all the others are eliminated.

    Parameters
    ----------
    F : ndarray or scipy.sparse array, shape (n, n)
        A Fisher matrix (symmetric positive semidefinite).
    keep : sequence of int or boolean mask
        Parameters to keep, in the order wanted for the result.
    singular : {"raise", "generalized"}
        What to do when the eliminated block ``F_dd`` is singular (some
        eliminated parameter is not identifiable even with ``keep`` known):
        ``"raise"`` raises :class:`~crlb.errors.NotLocalizableError`;
        ``"generalized"`` treats the unidentifiable directions as free
        nuisance parameters (see Notes).
    rtol : float
        A pivot (dense: an eigenvalue) of the unit-diagonal ``F_dd`` below
        ``rtol`` counts as zero.

    Returns
    -------
    ndarray, shape (len(keep), len(keep))
        :math:`S = F_{kk} - F_{kd} F_{dd}^{-1} F_{dk}`, dense (a Schur
        complement fills in, even for sparse ``F``), symmetrized.

    Raises
    ------
    NotLocalizableError
        ``singular="raise"`` and ``F_dd`` is singular; ``agents`` holds the
        indices (into ``F``) of the eliminated parameters that are not
        identifiable.
    InvalidParameterError
        ``F`` not square, symmetric, finite, or (with ``"generalized"``) not
        PSD; ``keep`` invalid; ``singular`` unknown.

    Notes
    -----
    ``S^{-1}`` is the ``keep`` block of ``F^{-1}`` (the CRLB of the kept
    parameters with the others unknown), and
    :math:`x^T S x = \min_z [x; z]^T F [x; z]`. ``F_dd`` is factored once
    (dense: Cholesky after scaling to unit diagonal; sparse:
    ``scipy.sparse.linalg.splu`` with a symmetric fill-reducing ordering and
    no row pivoting, i.e. an ``LDL^T``) and solved against ``F_dk``: no
    inverse is formed.

    With ``singular="generalized"`` the minimum over ``z`` is still attained
    for PSD ``F`` (the range of ``F_dk`` lies in that of ``F_dd``), and
    ``S = F_kk - F_kd F_dd^+ F_dk`` with the pseudo-inverse computed from the
    eigendecomposition of ``F_dd`` restricted to its nonzero eigenvalues. For
    example a new agent with a single range link contributes nothing about
    the node it measures: its position along the link is unknown, and its
    position across the link is not identifiable at all.

    Examples
    --------
    >>> import numpy as np
    >>> F = np.array([[2.0, -1.0], [-1.0, 1.0]])
    >>> schur_complement(F, [0])
    array([[1.]])
    >>> schur_complement(np.array([[1.0, 1.0, 0.0], [1.0, 1.0, 0.0], [0.0, 0.0, 0.0]]), [0],
    ...                  singular="generalized")
    array([[0.]])
    """
    if singular not in ("raise", "generalized"):
        raise InvalidParameterError(f"singular must be 'raise' or 'generalized', got {singular!r}")
    sparse = sp.issparse(F)
    if sparse:
        if F.ndim != 2 or F.shape[0] != F.shape[1]:
            raise InvalidParameterError(f"F must be square, got shape {F.shape}")
        Fc = sp.csc_array(F, dtype=float)
        if Fc.nnz and not np.all(np.isfinite(Fc.data)):
            raise InvalidParameterError("F contains non-finite entries")
        asym = abs(Fc - Fc.T)
        scale = float(abs(Fc).max()) if Fc.nnz else 0.0
        if asym.nnz and float(asym.max()) > 1e-10 * max(scale, 1e-300):
            raise InvalidParameterError("F is not symmetric")
        n = Fc.shape[0]
    else:
        Fd = _symmetric_stack(F, "F")
        if Fd.ndim != 2:
            raise InvalidParameterError(f"F must be a matrix, got shape {Fd.shape}")
        n = Fd.shape[0]
    k = _index(keep, n)
    drop = np.setdiff1d(np.arange(n), k)
    if sparse:
        Fkk = Fc[k][:, k].toarray()
        if drop.size == 0:
            return 0.5 * (Fkk + Fkk.T)
        Fdd = Fc[drop][:, drop].tocsc()
        Fdk = Fc[drop][:, k].toarray()
        X = _sparse_solve(Fdd, Fdk, drop, singular, rtol)
    else:
        Fkk = Fd[np.ix_(k, k)]
        if drop.size == 0:
            return 0.5 * (Fkk + Fkk.T)
        Fdd = Fd[np.ix_(drop, drop)]
        Fdk = Fd[np.ix_(drop, k)]
        X = _dense_solve(Fdd, Fdk, drop, singular, rtol)
    S = Fkk - Fdk.T @ X
    return 0.5 * (S + S.T)


def _unit_scaling(diag: NDArray[np.float64], drop: NDArray[np.intp], singular: str):
    if np.any(diag < 0):
        raise InvalidParameterError(
            f"F is not positive semidefinite: F[{int(drop[np.argmin(diag)])}, "
            f"{int(drop[np.argmin(diag)])}] < 0"
        )
    zero = diag <= 0
    if np.any(zero) and singular == "raise":
        raise NotLocalizableError(
            drop[zero].tolist(),
            detail="eliminated parameters with no information (zero diagonal); pass "
            "singular='generalized' to eliminate them as free nuisance parameters",
        )
    return np.where(zero, 1.0, np.sqrt(np.where(zero, 1.0, diag)))


def _dense_solve(Fdd, Fdk, drop, singular: str, rtol: float) -> NDArray[np.float64]:
    """``F_dd^{-1} F_dk`` (or the pseudo-inverse solution), by Cholesky or eigh."""
    s = _unit_scaling(np.diag(Fdd).copy(), drop, singular)
    As = Fdd / s[:, None] / s[None, :]
    Bs = Fdk / s[:, None]
    try:
        c, lower = la.cho_factor(As, lower=True, check_finite=False)
        if np.min(np.diag(c)) ** 2 > rtol:
            return la.cho_solve((c, lower), Bs, check_finite=False) / s[:, None]
    except la.LinAlgError:
        pass
    w, V = la.eigh(As, check_finite=False)
    top = max(float(w[-1]), 1.0)
    if w[0] < -1e-8 * top:
        raise InvalidParameterError(
            f"F is not positive semidefinite (eigenvalue {w[0]:.3g} of the unit-diagonal "
            "eliminated block)"
        )
    null = w <= rtol * top
    if singular == "raise":
        weight = np.sum(V[:, null] ** 2, axis=1)
        bad = drop[weight > 1e-9]
        raise NotLocalizableError(
            bad.tolist(),
            detail="the eliminated block F[drop][:, drop] is singular: these eliminated "
            "parameters are not identifiable even with the kept ones known; pass "
            "singular='generalized' to eliminate them as free nuisance parameters",
        )
    return _pseudo_solve(w, V, null, Bs, top) / s[:, None]


def _pseudo_solve(w, V, null, Bs, top) -> NDArray[np.float64]:
    Vn = V[:, null]
    leak = np.abs(Vn.T @ Bs).max(initial=0.0)
    if leak > 1e-6 * max(np.abs(Bs).max(initial=0.0), 1e-300) * math.sqrt(top):
        raise InvalidParameterError(
            "F is not positive semidefinite: the kept parameters couple to a direction the "
            "eliminated block does not inform"
        )
    Vr = V[:, ~null]
    return Vr @ ((Vr.T @ Bs) / w[~null][:, None])


def _sparse_solve(Fdd, Fdk, drop, singular: str, rtol: float) -> NDArray[np.float64]:
    """``F_dd^{-1} F_dk`` with one sparse LDL^T-like factorization (splu, symmetric ordering)."""
    s = _unit_scaling(Fdd.diagonal().copy(), drop, singular)
    Sinv = sp.diags_array(1.0 / s)
    As = (Sinv @ Fdd @ Sinv).tocsc()
    Bs = Fdk / s[:, None]
    try:
        lu = spla.splu(
            As,
            permc_spec="MMD_AT_PLUS_A",
            diag_pivot_thresh=0.0,
            options={"SymmetricMode": True},
        )
        pivots = np.abs(lu.U.diagonal())
        if pivots.size and pivots.min() > rtol:
            return lu.solve(Bs) / s[:, None]
    except RuntimeError:  # "Factor is exactly singular"
        pass
    # Singular: identify (raise) or pseudo-solve on the dense block (documented cost).
    return _dense_solve(Fdd.toarray(), Fdk, drop, singular, rtol)
