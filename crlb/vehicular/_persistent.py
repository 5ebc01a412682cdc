r"""The Section VI bound when the LOS/NLOS states persist (``los_persistence > 0``).

:func:`scenario_bounds` multiplies each step's geometry by the i.i.d.
mixture's ``g``; with persistent states that is not a bound. Here every link's
run (the maximal stretch of consecutive steps in which a pair is linked; a
link that reappears starts a new, independent run from ``pi``) contributes
``sum_{t t'} c_{t t'} J_t^T J_{t'}`` with the score correlation ``c`` of
:mod:`crlb.persistence`, tabulated once per link class (V2V, satellite) and
reused by every run of every length. The INS coupling, the prior of the
first step (and the lane information, when the scenario has it) are added
as in :func:`scenario_bounds`; the Fisher matrix of all positions at all
steps is banded in time (the band of ``c``), and its diagonal blocks are
inverted by the sparse selected inversion of :mod:`crlb.linalg`.

The causal (filtering) bound, on request, cuts every run at each step and
factors the information so far once per step: ``O(T (2 N T)^3)``, for the
reduced sizes of the figures.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.linalg
import scipy.sparse as sp
from numpy.typing import NDArray

from crlb._lib.frozen import freeze_arrays
from crlb._lib.torus import min_image
from crlb._lib.validate import integer
from crlb.errors import InvalidParameterError
from crlb.linalg import dense_inverse_blocks, inverse_diagonal_blocks
from crlb.noise import ExGaussian, Gaussian
from crlb.persistence import CorrelationTable, run_information

from ._scenario import Simulation

__all__ = ["PersistentBounds", "link_runs", "persistent_bounds"]

#: Largest number of coordinates (2 N T) assembled: the dense F is (2 N T)^2 doubles.
MAX_COORDINATES = 8000


@dataclass(frozen=True, eq=False)
class PersistentBounds:
    """Full CRLB of a simulation with persistent LOS/NLOS states (read-only arrays).

    Attributes
    ----------
    full_rmse : ndarray, shape (T, N)
        ``sqrt(trace)`` of each vehicle's position covariance bound [m]
        (``inf`` where not identifiable).
    full_cov : ndarray, shape (T, N, 2, 2)
        The covariance bounds [m^2].
    full_cm, full_rel : ndarray, shape (T,)
        The RMS bound split into the network's common translation and the
        relative geometry, as in :func:`crlb.vehicular.split_bounds` [m]; NaN
        when ``F`` is singular.
    causal_rmse, causal_cov : ndarray or None
        The causal (filtering) bound, shapes (T, N) and (T, N, 2, 2), when
        asked for (``causal=True``), else None.
    tables : dict
        The :class:`crlb.persistence.CorrelationTable` of each link class
        (``"veh"``, ``"sat"``), for reuse on other simulations with the same noise.
    n_runs : int
        Link runs assembled.
    """

    full_rmse: NDArray[np.float64]
    full_cov: NDArray[np.float64]
    full_cm: NDArray[np.float64]
    full_rel: NDArray[np.float64]
    causal_rmse: NDArray[np.float64] | None
    causal_cov: NDArray[np.float64] | None
    tables: dict
    n_runs: int

    def __post_init__(self) -> None:
        freeze_arrays(self)


def link_runs(sim: Simulation) -> list[tuple[int, int, int, NDArray[np.intp]]]:
    """Maximal runs of consecutive steps in which a pair is linked.

    Parameters
    ----------
    sim : Simulation

    Returns
    -------
    list of (a, b, start, rows)
        Vehicle ``a``, partner ``b`` (a vehicle, or ``N + s`` for satellite
        ``s``), first step of the run and the indices of its readings in the
        simulation's link arrays (one per step).

    Examples
    --------
    >>> from crlb.vehicular import Scenario, simulate
    >>> sim = simulate(Scenario(n_steps=4, vehicles_per_lane=1, radius=60.0), rng=0)
    >>> runs = link_runs(sim)
    >>> sum(len(r) for *_, r in runs) == sim.link_a.size
    True
    """
    T = sim.n_steps
    step = np.repeat(np.arange(T), np.diff(sim.offsets))
    key = sim.link_a * (sim.n_vehicles + sim.n_satellites) + sim.link_b
    order = np.lexsort((step, key))
    k, s = key[order], step[order]
    new = np.ones(k.size, dtype=bool)
    new[1:] = (k[1:] != k[:-1]) | (s[1:] != s[:-1] + 1)
    starts = np.flatnonzero(new)
    ends = np.append(starts[1:], k.size)
    return [(int(sim.link_a[order[i]]), int(sim.link_b[order[i]]), int(s[i]), order[i:j])
            for i, j in zip(starts, ends)]  # fmt: skip


def _gradients(sim: Simulation, idx: NDArray[np.intp], a: int, b: int, steps):
    """Gradient of each reading's true distance w.r.t. (a.x, a.y[, b.x, b.y]), shape (n, 2|4)."""
    N = sim.n_vehicles
    ua = sim.truth[steps, a]
    if b < N:
        d = ua - sim.truth[steps, b]
        min_image(d, (sim.scenario.road_length, math.inf), out=d)
        e = d / np.hypot(d[:, 0], d[:, 1])[:, None]
        return np.hstack([e, -e])
    rel = sim.sat_enu[steps, b - N] - np.column_stack([ua, np.zeros(len(steps))])
    return -rel[:, :2] / sim.link_true[idx][:, None]


def _tables(sim: Simulation, n_sequences: int, max_length: int, gen) -> dict:
    sc = sim.scenario
    out = {}
    classes = (("veh", sc.alpha, sc.sigma_r, sc.tau),
               ("sat", sc.satellite_alpha, sc.sigma_sat, sc.tau_sat))  # fmt: skip
    for name, alpha, sigma, tau in classes:
        out[name] = CorrelationTable(Gaussian(sigma), ExGaussian(sigma, tau=tau), alpha=alpha,
                                     rho=sc.los_persistence, max_length=max_length,
                                     n_sequences=n_sequences, rng=gen)  # fmt: skip
    return out


def persistent_information(
    sim: Simulation, tables: dict, upto: int | None = None, runs: list | None = None
) -> NDArray[np.float64]:
    """Dense Fisher matrix of the positions of steps ``0..upto`` from the readings up to ``upto``.

    Order ``t 2N + [x_1..x_N, y_1..y_N]``; ``upto = None`` is the last step. A run
    that goes on after ``upto`` is cut there and gets the table of its cut length.
    """
    sc = sim.scenario
    T = sim.n_steps if upto is None else upto + 1
    N = sim.n_vehicles
    n = 2 * N
    F = np.zeros((T * n, T * n))
    for a, b, start, idx in link_runs(sim) if runs is None else runs:
        if start >= T:
            continue
        idx = idx[: T - start]
        steps = np.arange(start, start + idx.size)
        rows = _gradients(sim, idx, a, b, steps)
        ends = (a, N + a) if b >= N else (a, N + a, b, N + b)
        cols = (steps[:, None] * n + np.asarray(ends)[None, :]).ravel()
        c = tables["sat" if b >= N else "veh"].matrix(idx.size)
        F[np.ix_(cols, cols)] += run_information(c, rows).reshape(cols.size, cols.size)
    q = 1.0 / sc.sigma_displacement**2
    i = np.arange((T - 1) * n)
    F[i, i] += q
    F[i + n, i + n] += q
    F[i, i + n] -= q
    F[i + n, i] -= q
    if math.isfinite(sc.prior_sigma):
        F[np.arange(n), np.arange(n)] += 1.0 / sc.prior_sigma**2
    if sc.lane_sigma is not None:
        y = (np.arange(T)[:, None] * n + np.arange(N, n)[None, :]).ravel()
        F[y, y] += 1.0 / sc.lane_sigma**2
    return F


def _causal(sim: Simulation, tables: dict, runs: list):
    """Causal bound: for each step, the last block of the inverse of the information so far."""
    T, N = sim.n_steps, sim.n_vehicles
    cov = np.empty((T, N, 2, 2))
    ok = np.empty((T, N), dtype=bool)
    for t in range(T):
        F = persistent_information(sim, tables, upto=t, runs=runs)
        blocks = t * 2 * N + np.column_stack([np.arange(N), N + np.arange(N)])
        cov[t], ok[t] = dense_inverse_blocks(F, blocks)
    return cov, ok


def _rmse(cov, ok):
    cov[~ok] = np.inf
    return np.where(ok, np.sqrt(np.trace(cov, axis1=2, axis2=3)), np.inf)


def persistent_bounds(
    sim: Simulation,
    *,
    n_sequences: int = 20000,
    max_length: int | None = None,
    tables: dict | None = None,
    causal: bool = False,
    rng=None,
) -> PersistentBounds:
    r"""Full CRLB of a simulation whose LOS/NLOS states persist (module notes).

    Parameters
    ----------
    sim : Simulation
        From :func:`crlb.vehicular.simulate`; its ``los_persistence`` ``rho``.
    n_sequences : int
        Monte Carlo sequences of each correlation table.
    max_length : int, optional
        Longest run with its own exact table
        (:class:`crlb.persistence.CorrelationTable`); by default ``T``, so
        that every run has its exact table (no band truncation).
    tables : dict, optional
        ``{"veh": table, "sat": table}`` from an earlier result (same noise
        and ``rho``): no new simulation.
    causal : bool
        Also the causal (filtering) bound: for each step ``t`` the
        information of the readings up to ``t`` (runs cut at ``t``, with the
        tables of their cut lengths), one dense factorization per step
        (``O(T (2 N T)^3)``).
    rng : seed or Generator, optional
        Seeds the tables' Monte Carlo.

    Returns
    -------
    PersistentBounds

    Raises
    ------
    InvalidParameterError
        The problem is too large to assemble (``2 N T`` above
        :data:`MAX_COORDINATES`), bad ``n_sequences``/``max_length``, or a
        scenario with pseudorange satellite links (no clock rows).

    Notes
    -----
    At ``rho = 0`` the tables are exactly ``g I`` and the bounds equal
    :func:`crlb.vehicular.scenario_bounds` (``full_rmse``, ``causal_rmse``).

    Examples
    --------
    >>> from crlb.vehicular import Scenario, scenario_bounds, simulate
    >>> sim = simulate(Scenario(n_steps=4, vehicles_per_lane=1, radius=20.0), rng=0)
    >>> b = persistent_bounds(sim)  # rho = 0: the i.i.d. bound, exactly
    >>> bool(np.allclose(b.full_rmse, scenario_bounds(sim).full_rmse, rtol=1e-9))
    True
    """
    if sim.scenario.pseudorange:  # its F has no clock rows
        raise InvalidParameterError(
            "persistent_bounds does not model receiver clocks: use "
            "satellite_links='range' (scenario_bounds has pseudoranges)"
        )
    T, N = sim.n_steps, sim.n_vehicles
    if 2 * N * T > MAX_COORDINATES:
        raise InvalidParameterError(
            f"persistent_bounds assembles a dense F of 2 N T = {2 * N * T} coordinates, more "
            f"than {MAX_COORDINATES}; use fewer steps or vehicles",
            param="n_steps",
        )
    n_sequences = integer("n_sequences", n_sequences, minimum=2)
    max_length = T if max_length is None else integer("max_length", max_length, minimum=1)
    if tables is None:
        tables = _tables(sim, n_sequences, max_length, np.random.default_rng(rng))
    runs = link_runs(sim)
    F = persistent_information(sim, tables, runs=runs)
    n = 2 * N
    blocks = np.array([[t * n + k, t * n + N + k] for t in range(T) for k in range(N)])
    cov, ok = inverse_diagonal_blocks(sp.csr_array(F), blocks)
    cov, ok = cov.reshape(T, N, 2, 2), ok.reshape(T, N)
    rmse = _rmse(cov, ok)
    cm, rel = _split(F, cov, T, N)
    ccov = crmse = None
    if causal:
        ccov, cok = _causal(sim, tables, runs)
        crmse = _rmse(ccov, cok)
    return PersistentBounds(rmse, cov, cm, rel, crmse, ccov, dict(tables), len(runs))


def _split(F, cov, T: int, N: int):
    """Common-translation and relative parts (:func:`crlb.vehicular.split_bounds`)."""
    n = 2 * N
    ones = np.zeros((T * n, 2 * T))
    for t in range(T):
        ones[t * n : t * n + N, 2 * t] = ones[t * n + N : (t + 1) * n, 2 * t + 1] = 1.0
    try:
        L = np.linalg.cholesky(F)
    except np.linalg.LinAlgError:
        return np.full(T, np.nan), np.full(T, np.nan)
    w = scipy.linalg.solve_triangular(L, ones, lower=True)  # 1^T C 1 = |L^-1 1|^2
    cm2 = (w * w).sum(axis=0).reshape(T, 2).sum(axis=1) / N**2
    tr = np.trace(cov, axis1=2, axis2=3).mean(axis=1)
    return np.sqrt(cm2), np.sqrt(np.maximum(tr - cm2, 0.0))
