r"""Receiver clocks in the mobile bound: random-walk clock biases coupled between steps.

The state of agent ``k`` at step ``t`` is its position ``u_t(k)`` and, when
any step has a pseudorange link of ``k`` (``modality="pseudorange"``), its
clock bias ``b_t(k)`` [m]. Between steps the INS reads the displacement, as
in :mod:`crlb.mobile`, and the clock drifts as a random walk,

.. math::

    b_t(k) = b_{t-1}(k) + v_t(k), \qquad v_t(k) \sim \mathcal{N}(0, \sigma_b^2),

with ``clock_drift_sigma`` = ``sigma_b`` [m per step] (the clock's frequency
noise times the speed of light and the step). The Fisher matrix is block
tridiagonal over the steps, each block ``d N + C``: the positions in the
paper's ordering, then the ``C`` clocks (:func:`crlb.mobile_blocks.mobile_step_blocks`);
the coupling is ``I / sigma^2`` on the positions and ``1 / sigma_b^2`` on
the clocks. The recursions of :mod:`crlb.linalg` give the full (smoothing)
and the causal (filtering) information of each step; the position bound is
the position block of its inverse (clocks eliminated).

:func:`crlb.mobile_bounds` calls :func:`clock_block_bounds` when a graph has
pseudorange links (give it ``clock_drift_sigma``); :func:`mobile_clock_bounds`
is the earlier, deprecated entry point.

Localizability is that of the position alone: a clock not yet observed (no
pseudorange so far) does not make a position fixed by ranges unlocalizable;
its ``clock_rmse`` is ``inf`` there.

Examples
--------
>>> import networkx as nx
>>> from crlb import Gaussian, mobile_bounds
>>> def step():
...     G = nx.Graph()
...     G.add_node("car", pos=(0.0, 0.0))
...     for i, p in enumerate([(2e7, 0, 2e7), (-2e7, 0, 2e7), (0, 2e7, 2e7), (0, -2e7, 2e7)]):
...         G.add_node(i, pos=p, anchor=True)
...         G.add_edge("car", i, modality="pseudorange")
...     return G
>>> b = mobile_bounds([step() for _ in range(5)], Gaussian(1.0),
...                   sigma_displacement=0.5, clock_drift_sigma=0.1)
>>> b.full_clock_rmse.shape, bool(np.all(b.full_clock_rmse <= b.causal_clock_rmse + 1e-12))
((5, 1), True)
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Iterable, Mapping
from dataclasses import dataclass

import networkx as nx
import numpy as np
from numpy.typing import NDArray

from crlb._lib.frozen import freeze_arrays
from crlb.linalg import (
    DEFAULT_RTOL,
    check_rtol,
    dense_inverse_blocks,
    filtered_information,
    smoothed_information,
)

from .errors import InvalidParameterError
from .mobile import MobileBounds, mobile_bounds
from .mobile_blocks import MobileBlocks

__all__ = ["MobileClockBounds", "clock_block_bounds", "mobile_clock_bounds"]


def clock_block_bounds(
    blocks: MobileBlocks,
    sigma_displacement: float,
    clock_drift_sigma: float,
    *,
    smoothing: bool = True,
    causal: bool = True,
    rtol: float = DEFAULT_RTOL,
) -> MobileBounds:
    r"""Full and causal CRLB of positions and clock biases from the steps' joint blocks.

    Parameters
    ----------
    blocks : MobileBlocks
        From :func:`crlb.mobile_blocks.mobile_step_blocks` (positions, then
        ``C >= 0`` clocks per step).
    sigma_displacement : float
        INS displacement noise per step and coordinate [m] (``inf``: none).
    clock_drift_sigma : float
        Standard deviation of each clock's change per step [m] (``inf``: an
        independent clock at every step).
    smoothing, causal : bool
        Which bounds to compute.
    rtol : float
        Identifiability tolerance (as :func:`crlb.position_bounds`).

    Returns
    -------
    MobileBounds
        With ``full_clock_rmse`` and ``causal_clock_rmse`` (NaN for agents
        without clock, ``inf`` for a clock not identifiable).

    Raises
    ------
    InvalidParameterError
        ``blocks`` not a :class:`~crlb.mobile_blocks.MobileBlocks`, a noise
        that is not positive, or a bad ``rtol``.

    Notes
    -----
    Cost ``O(T (d N + C)^3)``. Each step's inverse is read off with
    :func:`crlb.linalg.dense_inverse_blocks` on the unit-diagonal scaling of
    the information: each agent's position block (its localizability) and
    each clock on its own.

    Examples
    --------
    >>> from crlb.mobile_blocks import MobileBlocks
    >>> b = MobileBlocks(agents=("car",), dim=1, blocks=np.ones((2, 2, 2)),
    ...                  clock_agents=np.array([0]))
    >>> r = clock_block_bounds(b, 1.0, 1.0)  # range and clock always added: not separable
    >>> r.causal_localizable[:, 0].tolist(), r.full_localizable[:, 0].tolist()
    ([False, False], [False, False])
    """
    if not isinstance(blocks, MobileBlocks):
        raise InvalidParameterError(
            f"blocks must be a crlb.mobile_blocks.MobileBlocks, got {type(blocks).__name__}",
            param="blocks",
        )
    check_rtol(rtol)
    q = []
    for name, value in (("sigma_displacement", sigma_displacement),
                        ("clock_drift_sigma", clock_drift_sigma)):  # fmt: skip
        if not (isinstance(value, (int, float)) and value > 0):
            raise InvalidParameterError(f"{name} must be > 0 [m], got {value!r}", param=name)
        q.append(0.0 if value == math.inf else 1.0 / float(value) ** 2)
    N, d, C = len(blocks.agents), blocks.dim, blocks.n_clocks
    info = np.asarray(blocks.blocks, dtype=np.float64)
    diag = np.concatenate([np.full(d * N, q[0]), np.full(C, q[1])])
    Q = np.broadcast_to(np.diag(diag), (info.shape[0] - 1, diag.size, diag.size))
    out = {"full": (None, None, None, None), "causal": (None, None, None, None)}
    if smoothing or causal:
        Y = filtered_information(info, Q)
        if causal:
            out["causal"] = _per_step_bounds(Y, blocks, rtol)
        if smoothing:
            J = smoothed_information(info, Q, filtered=Y)
            out["full"] = _per_step_bounds(J, blocks, rtol)
    (fr, fc, fl, fk), (cr, cc, cl, ck) = out["full"], out["causal"]
    return MobileBounds(
        agents=blocks.agents, full_rmse=fr, causal_rmse=cr, full_cov=fc, causal_cov=cc,
        full_localizable=fl, causal_localizable=cl, full_clock_rmse=fk, causal_clock_rmse=ck,
    )  # fmt: skip


def _per_step_bounds(info: NDArray[np.float64], blocks: MobileBlocks, rtol: float):
    """Position RMSE, blocks, localizability and per-agent clock bounds of each step's inverse."""
    N, d, C = len(blocks.agents), blocks.dim, blocks.n_clocks
    pos_blocks = np.arange(N)[:, None] + N * np.arange(d)[None, :]
    clock_rows = d * N + np.arange(C)
    every = np.full((N + C, d), -1, dtype=np.intp)  # the positions' blocks, then [clock, -1..]
    every[:N] = pos_blocks
    every[N:, 0] = clock_rows
    T = info.shape[0]
    cov = np.empty((T, N, d, d))
    ok = np.empty((T, N), dtype=bool)
    clock = np.full((T, N), np.nan)
    for t in range(T):
        diag = np.diag(info[t])
        s = np.sqrt(np.where(diag > 0, diag, 1.0))
        A = info[t] / s[:, None] / s[None, :]  # unit diagonal: the rule is scale-free
        c, good = dense_inverse_blocks(A, every, rtol)  # the rule per block: as two calls
        ok[t] = good[:N]
        sp_ = s[pos_blocks]
        cov[t] = c[:N] / sp_[:, :, None] / sp_[:, None, :]
        var = np.where(good[N:], c[N:, 0, 0] / s[clock_rows] ** 2, np.inf)
        clock[t, blocks.clock_agents] = np.sqrt(var)
    cov[~ok] = np.inf
    return np.sqrt(np.trace(cov, axis1=2, axis2=3)), cov, ok, clock


@dataclass(frozen=True, eq=False)
class MobileClockBounds:
    """Position and clock-bias bounds of :func:`mobile_clock_bounds` (deprecated).

    Attributes
    ----------
    positions : MobileBounds
        The position bounds (clocks eliminated), as :func:`crlb.mobile_bounds`.
    full_clock_rmse, causal_clock_rmse : ndarray, shape (T, N), or None
        Clock-bias bounds [m] (``positions.full_clock_rmse``, ...).
    """

    positions: MobileBounds
    full_clock_rmse: NDArray[np.float64] | None
    causal_clock_rmse: NDArray[np.float64] | None

    def __post_init__(self) -> None:
        freeze_arrays(self)

    @property
    def full_clock_rmse_mean(self) -> NDArray[np.float64] | None:
        """Mean clock bound over the vehicles with a clock, per step [m]."""
        x = self.full_clock_rmse
        if x is None or np.all(np.isnan(x)):
            return None
        return np.nanmean(x, axis=1)


def mobile_clock_bounds(
    graphs: Iterable[nx.Graph],
    noise,
    *,
    clock_drift: float,
    sigma_ins: float | None = None,
    dt: float | None = None,
    sigma_displacement: float | None = None,
    modalities: Mapping | None = None,
    smoothing: bool = True,
    causal: bool = True,
    rtol: float = DEFAULT_RTOL,
) -> MobileClockBounds:
    """Deprecated: :func:`crlb.mobile_bounds` with ``clock_drift_sigma=clock_drift``.

    Parameters
    ----------
    graphs, noise, sigma_ins, dt, sigma_displacement, modalities, smoothing, causal, rtol
        As :func:`crlb.mobile_bounds`.
    clock_drift : float
        Standard deviation of the clock's change per step [m] (``> 0``).

    Returns
    -------
    MobileClockBounds
        The result of :func:`crlb.mobile_bounds` in ``positions``, its clock
        bounds alongside.

    Raises
    ------
    InvalidParameterError, InvalidNetworkError
        As :func:`crlb.mobile_bounds`; ``clock_drift`` not finite and positive.

    Warns
    -----
    DeprecationWarning
        Always: use :func:`crlb.mobile_bounds`.
    """
    warnings.warn(
        "crlb.mobile_clock.mobile_clock_bounds is deprecated: use crlb.mobile_bounds(..., "
        "clock_drift_sigma=...), whose result carries full_clock_rmse and causal_clock_rmse",
        DeprecationWarning,
        stacklevel=2,
    )
    if not (isinstance(clock_drift, (int, float)) and 0 < clock_drift < math.inf):
        raise InvalidParameterError(
            f"clock_drift must be finite and > 0 [m], got {clock_drift!r}", param="clock_drift"
        )
    b = mobile_bounds(
        graphs, noise, sigma_ins=sigma_ins, dt=dt, sigma_displacement=sigma_displacement,
        clock_drift_sigma=clock_drift, modalities=modalities, smoothing=smoothing,
        causal=causal, rtol=rtol,
    )  # fmt: skip
    return MobileClockBounds(
        positions=b, full_clock_rmse=b.full_clock_rmse, causal_clock_rmse=b.causal_clock_rmse
    )
