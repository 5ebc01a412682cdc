r"""The Section VI bounds: the full and causal CRLB of a simulation, and their split.

:func:`scenario_bounds` evaluates :func:`crlb.mobile_bounds` on the
simulation's own graphs, which carry the prior the filter starts from;
:func:`split_bounds` splits them into the network's common translation and
the relative geometry.

Prior information
    The filter starts from the scenario's coarse fix ``N(u0, prior_sigma^2
    I)``; the first step's graph has the same information as the node
    attribute ``prior_sigma`` of every vehicle, and :func:`crlb.mobile_bounds`
    adds ``I / prior_sigma^2`` to that step. This matters: under the [55, 85]
    deg mask a vehicle rarely sees more than one satellite, all at nearly the
    same azimuth, so the common translation of the whole network across that
    azimuth is observable only through the satellites' slow motion (full
    CRLB of order 600 m without a prior over 10 s); the prior, shared by 32
    vehicles, fixes it to about ``prior_sigma / sqrt(32)``.

Receiver clocks
    With ``Scenario(satellite_links="pseudorange", clock_drift_sigma=...)``
    the satellite edges are pseudoranges and every vehicle that sees a
    satellite has a random-walk clock bias, eliminated by the bounds
    (:mod:`crlb.mobile_clock`); under the paper's mask a vehicle sees at most
    one satellite per step, whose reading then informs only its clock.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from crlb.linalg import filtered_information, smoothed_information
from crlb.mobile import MobileBounds, block_tridiagonal_bounds, mobile_bounds
from crlb.mobile_blocks import MobileBlocks, mobile_step_blocks
from crlb.mobile_clock import clock_block_bounds

from ._scenario import Simulation

__all__ = ["scenario_bounds", "split_bounds"]

#: The keys of :func:`split_bounds`.
SPLIT_KEYS = ("full_cm", "causal_cm", "full_rel", "causal_rel")


def scenario_bounds(
    sim: Simulation, *, smoothing: bool = True, causal: bool = True
) -> MobileBounds:
    """Full and causal CRLB of a simulation, with the filter's prior information.

    Parameters
    ----------
    sim : Simulation
    smoothing, causal : bool
        Which bounds to compute.

    Returns
    -------
    MobileBounds
        ``full_rmse`` and ``causal_rmse`` of shape (T, N) [m]; with
        pseudoranges also ``full_clock_rmse`` and ``causal_clock_rmse`` [m].

    Notes
    -----
    :func:`crlb.mobile.mobile_bounds` on ``sim.graphs()`` (the prior
    ``prior_sigma`` on the first step's vehicles) with the scenario's noise
    models per link class, ``sigma_ins``, ``dt`` and, with pseudoranges,
    ``clock_drift_sigma``. With a lane prior, the same step blocks
    (:func:`crlb.mobile_blocks.mobile_step_blocks`) get ``1 / lane_sigma^2``
    on every y coordinate and go through the same recursions.

    Examples
    --------
    >>> from crlb.vehicular import Scenario, simulate
    >>> sim = simulate(Scenario(n_steps=3, vehicles_per_lane=1, radius=20.0), rng=0)
    >>> b = scenario_bounds(sim)
    >>> b.full_rmse.shape, bool((b.full_rmse <= b.causal_rmse + 1e-12).all())
    ((3, 4), True)
    """
    sc = sim.scenario
    if sc.lane_sigma is None:
        return mobile_bounds(sim.graphs(), sc.noise_models(), sigma_ins=sc.sigma_ins, dt=sc.dt,
                             clock_drift_sigma=sc.bound_clock_drift, smoothing=smoothing,
                             causal=causal)  # fmt: skip
    return _block_bounds(sim, _step_blocks(sim), smoothing=smoothing, causal=causal)


def _block_bounds(
    sim: Simulation, b: MobileBlocks, *, smoothing: bool = True, causal: bool = True
) -> MobileBounds:
    """:func:`scenario_bounds` from the blocks of :func:`_step_blocks` (mobile_bounds' route)."""
    sc = sim.scenario
    if b.n_clocks:
        return clock_block_bounds(b, sc.sigma_displacement, sc.clock_drift_sigma,
                                  smoothing=smoothing, causal=causal)  # fmt: skip
    return block_tridiagonal_bounds(
        b.blocks, 1.0 / sc.sigma_displacement**2, dim=2, agents=b.agents,
        smoothing=smoothing, causal=causal, check_input=False,
    )  # fmt: skip


def _step_blocks(sim: Simulation) -> MobileBlocks:
    """Per-step blocks (T, 2N + C, 2N + C) of the readings and the prior, and the lane prior."""
    b = mobile_step_blocks(sim.graphs(), sim.scenario.noise_models())
    if sim.scenario.lane_sigma is None:
        return b
    F = np.array(b.blocks)
    add_lane_information(F, sim)
    return MobileBlocks(agents=b.agents, dim=b.dim, blocks=F, clock_agents=b.clock_agents)


def add_lane_information(F: NDArray[np.float64], sim: Simulation) -> None:
    """Add the lane prior ``1 / lane_sigma^2`` to every y coordinate of the (T, n, n) blocks."""
    lane = sim.scenario.lane_sigma
    if lane is not None:
        N = sim.n_vehicles
        y = np.arange(N, 2 * N)
        F[:, y, y] += 1.0 / lane**2


def split_bounds(sim: Simulation) -> dict[str, NDArray[np.float64]]:
    r"""The RMS bounds split into the network's common translation and the rest.

    With ``C_t`` the joint (2N x 2N) covariance bound of all positions at step
    ``t`` (``Y_t^{-1}`` causal, ``J_t^{-1}`` full: :mod:`crlb.linalg`), the
    mean error ``c_t = (1/N) sum_k e_k`` and the relative errors ``e_k - c_t``
    have the bounds

    .. math::

        E|c_t|^2 \ge \frac{1}{N^2} \sum_{a \in \{x, y\}} \mathbf 1^T C_{aa} \mathbf 1,
        \qquad
        \frac1N \sum_k E|e_k - c_t|^2 \ge \frac1N \operatorname{tr} C - \frac{1}{N^2}
        \sum_a \mathbf 1^T C_{aa} \mathbf 1,

    which add up to the RMS bound (``tr C / N``). The common translation is
    what cooperation cannot fix (only the prior and the satellites can); the
    relative part is what the V2V ranging resolves.

    Parameters
    ----------
    sim : Simulation

    Returns
    -------
    dict of ndarray, shape (T,)
        ``causal_cm``, ``causal_rel``, ``full_cm``, ``full_rel`` [m]: square
        roots of the two terms; NaN at steps where the information is singular
        (only without a prior).

    Examples
    --------
    The two parts add up to the RMS bound over the vehicles:

    >>> from crlb.vehicular import Scenario, simulate
    >>> sim = simulate(Scenario(n_steps=3, vehicles_per_lane=1, radius=20.0), rng=0)
    >>> s, b = split_bounds(sim), scenario_bounds(sim)
    >>> bool(np.allclose(s["full_cm"] ** 2 + s["full_rel"] ** 2, (b.full_rmse**2).mean(axis=1)))
    True
    """
    return _split_bounds(sim, _step_blocks(sim))


def bounds_and_split(sim: Simulation) -> tuple[MobileBounds, dict[str, NDArray[np.float64]]]:
    """:func:`scenario_bounds` and :func:`split_bounds`, assembling the step blocks once."""
    b = _step_blocks(sim)
    return _block_bounds(sim, b), _split_bounds(sim, b)


def _split_bounds(sim: Simulation, b: MobileBlocks) -> dict[str, NDArray[np.float64]]:
    """:func:`split_bounds` from the blocks of :func:`_step_blocks`."""
    F = np.asarray(b.blocks)
    T, n, _ = F.shape
    N = sim.n_vehicles
    sc = sim.scenario
    Q = 1.0 / sc.sigma_displacement**2
    if b.n_clocks:  # the INS on the positions, the clock drift on the clocks
        q = np.full(n, Q)
        q[2 * N :] = 1.0 / sc.clock_drift_sigma**2
        Q = np.broadcast_to(np.diag(q), (T - 1, n, n))
    Y = filtered_information(F, Q)
    out = {}
    for name, info in (("causal", Y), ("full", smoothed_information(F, Q, Y))):
        cm2, tr = np.full(T, np.nan), np.full(T, np.nan)
        for t in range(T):
            seen = np.diag(info[t]) > 0  # a clock not yet observed: a zero row, left out
            seen[: 2 * N] = True
            ones = np.zeros((int(seen.sum()), 2))
            ones[:N, 0] = ones[N : 2 * N, 1] = 1.0
            try:
                L = np.linalg.cholesky(info[t][np.ix_(seen, seen)])
            except np.linalg.LinAlgError:
                continue  # not identifiable: no number
            w = np.linalg.solve(L, ones)  # 1^T C 1 = |L^-1 1|^2
            cm2[t] = np.sum(w * w) / N**2
            Li = np.linalg.solve(L, np.eye(L.shape[0])[:, : 2 * N])
            tr[t] = np.sum(Li * Li) / N  # tr(C_pp) / N = |L^-1 [I; 0]|_F^2 / N
        out[f"{name}_cm"] = np.sqrt(cm2)
        out[f"{name}_rel"] = np.sqrt(np.maximum(tr - cm2, 0.0))
    return out
