r"""The Section VI bounds: the full and causal CRLB of a simulation, and their split.

:func:`scenario_bounds` evaluates the bounds of :mod:`crlb.mobile` on the
simulation's own graphs with the same prior the filter starts from;
:func:`split_bounds` splits them into the network's common translation and
the relative geometry.

Prior information
    The filter starts from the scenario's coarse fix ``N(u0, prior_sigma^2
    I)``; the bounds get the same information, ``I / prior_sigma^2`` added to
    the first step's Fisher block. This matters: under the [55, 85] deg mask a
    vehicle rarely sees more than one satellite, all at nearly the same
    azimuth, so the common translation of the whole network across that
    azimuth is observable only through the satellites' slow motion (full
    CRLB of order 600 m without a prior over 10 s); the prior, shared by 32
    vehicles, fixes it to about ``prior_sigma / sqrt(32)``.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from crlb.fisher import fisher_matrix
from crlb.linalg import filtered_information, smoothed_information
from crlb.mobile import MobileBounds, block_tridiagonal_bounds, mobile_bounds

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
        ``full_rmse`` and ``causal_rmse`` of shape (T, N) [m].

    Notes
    -----
    Without a prior (``prior_sigma = inf``) this is
    :func:`crlb.mobile.mobile_bounds` on ``sim.graphs()`` with the scenario's
    noise models per link class and ``sigma_ins``, ``dt``. With a prior, the
    same step Fisher matrices (:func:`crlb.fisher_matrix`) get ``I /
    prior_sigma^2`` on the first step (and the lane prior ``1 / lane_sigma^2``
    on every y coordinate, when the scenario has one) and go through
    :func:`crlb.mobile.block_tridiagonal_bounds` with the INS coupling
    ``1 / (sigma_ins dt)^2``.

    Examples
    --------
    >>> from crlb.vehicular import Scenario, simulate
    >>> sim = simulate(Scenario(n_steps=3, vehicles_per_lane=1, radius=20.0), rng=0)
    >>> b = scenario_bounds(sim)
    >>> b.full_rmse.shape, bool((b.full_rmse <= b.causal_rmse + 1e-12).all())
    ((3, 4), True)
    """
    sc = sim.scenario
    if not math.isfinite(sc.prior_sigma) and sc.lane_sigma is None:
        return mobile_bounds(sim.graphs(), sc.noise_models(), sigma_ins=sc.sigma_ins, dt=sc.dt,
                             smoothing=smoothing, causal=causal)  # fmt: skip
    return _prior_bounds(sim, _step_blocks(sim), smoothing=smoothing, causal=causal)


def _prior_bounds(
    sim: Simulation, F: NDArray[np.float64], *, smoothing: bool = True, causal: bool = True
) -> MobileBounds:
    """:func:`scenario_bounds` with a prior, from the blocks ``F`` of :func:`_step_blocks`."""
    return block_tridiagonal_bounds(
        F, 1.0 / sim.scenario.sigma_displacement**2, dim=2, agents=tuple(range(sim.n_vehicles)),
        smoothing=smoothing, causal=causal, check_input=False,
    )  # fmt: skip


def _step_blocks(sim: Simulation) -> NDArray[np.float64]:
    """Per-step Fisher blocks (T, 2N, 2N) of the readings, with the prior on the first step."""
    noise = sim.scenario.noise_models()
    F = np.stack([fisher_matrix(G, noise) for G in sim.graphs()])
    if math.isfinite(sim.scenario.prior_sigma):
        F[0] += np.eye(F.shape[1]) / sim.scenario.prior_sigma**2
    add_lane_information(F, sim)
    return F


def add_lane_information(F: NDArray[np.float64], sim: Simulation) -> None:
    """Add the lane prior ``1 / lane_sigma^2`` to every y coordinate of the (T, 2N, 2N) blocks."""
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
    F = _step_blocks(sim)
    sc = sim.scenario
    with_prior = math.isfinite(sc.prior_sigma) or sc.lane_sigma is not None
    bounds = _prior_bounds(sim, F) if with_prior else scenario_bounds(sim)
    return bounds, _split_bounds(sim, F)


def _split_bounds(sim: Simulation, F: NDArray[np.float64]) -> dict[str, NDArray[np.float64]]:
    """:func:`split_bounds` from the blocks ``F`` of :func:`_step_blocks`."""
    T, n, _ = F.shape
    N = n // 2
    q = 1.0 / sim.scenario.sigma_displacement**2
    Y = filtered_information(F, q)
    out = {}
    for name, info in (("causal", Y), ("full", smoothed_information(F, q, Y))):
        ones = np.zeros((n, 2))
        ones[:N, 0] = ones[N:, 1] = 1.0
        cm2, tr = np.full(T, np.nan), np.full(T, np.nan)
        for t in range(T):
            try:
                L = np.linalg.cholesky(info[t])
            except np.linalg.LinAlgError:
                continue  # not identifiable: no number
            w = np.linalg.solve(L, ones)  # 1^T C 1 = |L^-1 1|^2
            cm2[t] = np.sum(w * w) / N**2
            Li = np.linalg.solve(L, np.eye(n))
            tr[t] = np.sum(Li * Li) / N  # tr(C) / N = |L^-1|_F^2 / N
        out[f"{name}_cm"] = np.sqrt(cm2)
        out[f"{name}_rel"] = np.sqrt(np.maximum(tr - cm2, 0.0))
    return out
