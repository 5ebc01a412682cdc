r"""The mobile CRLB with receiver clocks: pseudorange satellites, a random-walk clock per vehicle.

The state of vehicle ``k`` at step ``t`` is its position ``u_t(k)`` and, when
any step has a pseudorange link of ``k`` (``modality="pseudorange"``), its
clock bias ``b_t(k)`` [m]. Between steps the INS reads the displacement, as
in :mod:`crlb.mobile`, and the clock drifts as a random walk,

.. math::

    b_t(k) = b_{t-1}(k) + v_t(k), \qquad v_t(k) \sim \mathcal{N}(0, \sigma_b^2),

with ``clock_drift`` = ``sigma_b`` [m per step] (the clock's frequency noise
times the speed of light and the step). The Fisher matrix is block
tridiagonal over the steps, each block ``(d + 1) N``: the positions in the
paper's ordering, then one clock per vehicle; the coupling is
``I / sigma^2`` on the positions and ``1 / sigma_b^2`` on the clocks. The
recursions of :mod:`crlb.linalg` give the full (smoothing) and the causal
(filtering) bounds as in :func:`crlb.mobile_bounds`; the position bound of
each step is the inverse of that step's EFIM (clocks eliminated).

A ``prior_sigma`` on a vehicle in a step's graph adds its information to that
step (the coarse first fix of :mod:`crlb.vehicular`'s scenario); ``pos_sigma``
is refused. A vehicle without any pseudorange link has no clock: its row is a decoupled
placeholder (unit information, never reported). Localizability is that of
the position alone: a clock not yet observed (no pseudorange so far) does not
make a position fixed by ranges unlocalizable; ``clock_rmse`` is ``inf`` there.

Examples
--------
One vehicle, four satellites at every step, clock drift 0.1 m per step: the
smoother's clock bound is below the one-step bound ``sigma * TDOP``.

>>> import networkx as nx
>>> from crlb import Gaussian
>>> def step():
...     G = nx.Graph()
...     G.add_node("car", pos=(0.0, 0.0))
...     for i, p in enumerate([(2e7, 0, 2e7), (-2e7, 0, 2e7), (0, 2e7, 2e7), (0, -2e7, 2e7)]):
...         G.add_node(i, pos=p, anchor=True)
...         G.add_edge("car", i, modality="pseudorange")
...     return G
>>> b = mobile_clock_bounds([step() for _ in range(5)], Gaussian(1.0),
...                         sigma_displacement=0.5, clock_drift=0.1)
>>> b.full_clock_rmse.shape, bool(np.all(b.full_clock_rmse <= b.causal_clock_rmse + 1e-12))
((5, 1), True)
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass

import networkx as nx
import numpy as np
from numpy.typing import NDArray

from crlb._lib.frozen import freeze_arrays
from crlb._lib.validate import positive
from crlb.linalg import (
    DEFAULT_RTOL,
    check_rtol,
    dense_inverse_blocks,
    filtered_information,
    smoothed_information,
)

from .errors import InvalidNetworkError, InvalidParameterError
from .fisher import add_diagonal_blocks, assemble, link_gradients, link_weights
from .mobile import MobileBounds, displacement_sigma
from .network import Links, extract_links
from .nuisance import clock_entries, clock_owners

__all__ = ["MobileClockBounds", "mobile_clock_bounds"]


@dataclass(frozen=True, eq=False)
class MobileClockBounds:
    """Position and clock-bias bounds of a moving network with receiver clocks.

    Attributes
    ----------
    positions : MobileBounds
        The position bounds (clocks eliminated), as :func:`crlb.mobile_bounds`.
    full_clock_rmse, causal_clock_rmse : ndarray, shape (T, N), or None
        Clock-bias bounds [m]: NaN for a vehicle without pseudorange links,
        ``inf`` where the clock is not identifiable (not yet observed).
    """

    positions: MobileBounds
    full_clock_rmse: NDArray[np.float64] | None
    causal_clock_rmse: NDArray[np.float64] | None

    def __post_init__(self) -> None:
        freeze_arrays(self)

    @property
    def full_clock_rmse_mean(self) -> NDArray[np.float64] | None:
        """Mean clock bound over the vehicles with a clock, per step [m]."""
        return _mean_clock(self.full_clock_rmse)


def _mean_clock(x):
    if x is None or np.all(np.isnan(x)):
        return None
    return np.nanmean(x, axis=1)


def _steps(graphs, modalities) -> list[Links]:
    if isinstance(graphs, nx.Graph):
        raise InvalidParameterError(
            "graphs must be a sequence of networkx graphs (one per step), got a single graph"
        )
    steps = []
    for i, G in enumerate(list(graphs)):
        try:
            links = extract_links(G, modalities, nuisance=True)
            if links.n_uncertain:
                raise InvalidNetworkError(
                    "uncertain anchors (pos_sigma) are not supported by the mobile bound"
                )
        except InvalidNetworkError as exc:
            raise InvalidNetworkError(f"graphs[{i}] (step t = {i + 1}): {exc}") from None
        if steps and (links.agents != steps[0].agents or links.dim != steps[0].dim):
            raise InvalidNetworkError(
                f"graphs[{i}] (step t = {i + 1}) does not have the agents (in the same node "
                "order) or the dimension of graphs[0]"
            )
        steps.append(links)
    if not steps:
        raise InvalidParameterError("graphs must be a non-empty sequence of networkx graphs")
    return steps


def _step_information(steps: list[Links], noise, modalities, owners) -> NDArray[np.float64]:
    """Per-step joint blocks ``(T, (d + 1) N, (d + 1) N)``: positions, then one clock each."""
    N, d = steps[0].n_agents, steps[0].dim
    n = (d + 1) * N
    clock_index = d * N + np.arange(N)
    out = np.zeros((len(steps), n, n))
    for t, links in enumerate(steps):
        grads = link_gradients(links, modalities)
        w = link_weights(links, noise, modalities)
        out[t, : d * N, : d * N] = assemble(links, grads, w)
        if links.prior is not None:  # prior_sigma: a fix of that step (the first, usually)
            add_diagonal_blocks(out[t, : d * N, : d * N], links.prior, out=out[t, : d * N, : d * N])
        rows, cols, vals = clock_entries(links, grads, w, clock_index, modalities)
        np.add.at(out[t], (rows, cols), vals)
        out[t, clock_index[~owners], clock_index[~owners]] = 1.0  # placeholders, decoupled
    return out


def _per_step_bounds(info, N: int, d: int, rtol: float):
    """Position blocks, position localizability and clock variances of each step's inverse."""
    pos_blocks = np.arange(N)[:, None] + N * np.arange(d)[None, :]
    clock_blocks = (d * N + np.arange(N))[:, None]
    T = info.shape[0]
    cov = np.empty((T, N, d, d))
    ok = np.empty((T, N), dtype=bool)
    clock = np.empty((T, N))
    for t in range(T):
        s = np.sqrt(np.where(np.diag(info[t]) > 0, np.diag(info[t]), 1.0))
        A = info[t] / s[:, None] / s[None, :]  # unit diagonal: the rule is scale-free
        c, ok[t] = dense_inverse_blocks(A, pos_blocks, rtol)
        sp_ = s[pos_blocks]
        cov[t] = c / sp_[:, :, None] / sp_[:, None, :]
        v, okc = dense_inverse_blocks(A, clock_blocks, rtol)
        clock[t] = np.where(okc, v[:, 0, 0] / s[clock_blocks[:, 0]] ** 2, np.inf)
    cov[~ok] = np.inf
    return cov, ok, np.sqrt(clock)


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
    r"""Full and causal CRLB of a moving network whose vehicles have random-walk clocks.

    Parameters
    ----------
    graphs : sequence of networkx.Graph
        One network per step, as :func:`crlb.mobile_bounds`; pseudorange links
        (``modality="pseudorange"``) hold the vehicle's clock bias.
    noise : noise model or dict
        As :func:`crlb.fisher_matrix`.
    clock_drift : float
        Standard deviation of the clock's change per step [m] (``> 0``).
    sigma_ins, dt, sigma_displacement
        INS noise, see :func:`crlb.mobile.displacement_sigma`.
    modalities : dict, optional
        Extra measurement models.
    smoothing, causal : bool
        Which bounds to compute.
    rtol : float
        Identifiability tolerance (as :func:`crlb.position_bounds`).

    Returns
    -------
    MobileClockBounds

    Raises
    ------
    InvalidNetworkError
        A graph breaks the conventions (a pseudorange between two agents, ...),
        has an anchor with ``pos_sigma``, or the steps differ in agents.
    InvalidParameterError
        Invalid INS or clock parameters.

    Notes
    -----
    Cost ``O(T ((d + 1) N)^3)``, as :func:`crlb.mobile_bounds` with one more
    unknown per vehicle. With ``clock_drift -> 0`` the clock is one constant
    over the steps; with ``clock_drift -> inf`` every step has its own clock.
    """
    sigma = displacement_sigma(sigma_ins=sigma_ins, dt=dt, sigma_displacement=sigma_displacement)
    drift = positive("clock_drift", clock_drift, unit="m")
    check_rtol(rtol)
    steps = _steps(graphs, modalities)
    N, d = steps[0].n_agents, steps[0].dim
    owners = np.zeros(N, dtype=bool)
    for links in steps:
        owners |= clock_owners(links, modalities)
    info = _step_information(steps, noise, modalities, owners)
    q = np.concatenate([np.full(d * N, 1.0 / sigma**2), np.where(owners, 1.0 / drift**2, 1.0)])
    Q = np.broadcast_to(np.diag(q), (len(steps) - 1, q.size, q.size))
    out = {"full": None, "causal": None}
    Y = filtered_information(info, Q)
    if causal:
        out["causal"] = _per_step_bounds(Y, N, d, rtol)
    if smoothing:
        J = smoothed_information(info, Q, filtered=Y)
        out["full"] = _per_step_bounds(J, N, d, rtol)

    def part(which, i):
        res = out[which]
        return None if res is None else res[i]

    def rmse(which):
        cov = part(which, 0)
        return None if cov is None else np.sqrt(np.trace(cov, axis1=2, axis2=3))

    def clock(which):
        c = part(which, 2)
        return None if c is None else np.where(owners[None, :], c, np.nan)

    positions = MobileBounds(
        agents=steps[0].agents,
        full_rmse=rmse("full"),
        causal_rmse=rmse("causal"),
        full_cov=part("full", 0),
        causal_cov=part("causal", 0),
        full_localizable=part("full", 1),
        causal_localizable=part("causal", 1),
    )
    return MobileClockBounds(
        positions=positions, full_clock_rmse=clock("full"), causal_clock_rmse=clock("causal")
    )
