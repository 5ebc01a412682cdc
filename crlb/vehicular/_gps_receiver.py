r"""A standard least-squares GPS receiver: the baseline of the paper's mask-angle figure.

Each vehicle, at each step, solves for its own horizontal position from the
satellite ranges of that step alone (no cooperation, no INS, no memory other
than the starting point), by Gauss-Newton on

.. math::

    \min_{p \in \mathbb R^2} \sum_s \big(\rho_s - \lVert S_s - (p, h) \rVert\big)^2,

with ``S_s`` the satellite's ENU position, ``rho_s`` the reading and ``h``
the known height (0 on the road). The simulation has no receiver clock bias
(:mod:`crlb.vehicular`), so the unknowns are the two coordinates and **two
satellites suffice**; with fewer there is no fix. With exactly two there are
generally two solutions (mirror images about the vertical plane through the
two satellites): Gauss-Newton converges to the one nearest its starting
point, the previous fix.

No fix is reported as NaN with a status code per vehicle and step
(:data:`NO_FIX_FEW_SATELLITES`, :data:`NO_FIX_SINGULAR`,
:data:`NO_FIX_NOT_CONVERGED`); :func:`ls_track` counts them.

Examples
--------
Two satellites high in the east and the north, noiseless ranges: the fix is exact.

>>> sats = np.array([[[2.0e7, 0.0, 1.5e7], [0.0, 2.0e7, 1.5e7]]])
>>> truth = np.array([3.0, -4.0])
>>> rho = np.linalg.norm(sats[0] - np.r_[truth, 0.0], axis=1)[None]
>>> fix = ls_fixes(sats, rho, np.ones((1, 2), bool), np.zeros((1, 2)))
>>> np.allclose(fix.position[0], truth, atol=1e-6), int(fix.status[0])
(True, 0)
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from crlb._lib.frozen import freeze_arrays
from crlb.errors import InvalidParameterError

from ._scenario import Simulation

__all__ = [
    "FIX_OK",
    "NO_FIX_FEW_SATELLITES",
    "NO_FIX_NOT_CONVERGED",
    "NO_FIX_SINGULAR",
    "LsFixes",
    "ls_fixes",
    "ls_track",
]

FIX_OK = 0
#: Fewer satellites than the two unknowns.
NO_FIX_FEW_SATELLITES = 1
#: The normal matrix is singular (e.g. two satellites at the same or opposite azimuths).
NO_FIX_SINGULAR = 2
#: Gauss-Newton did not converge within ``max_iter`` iterations.
NO_FIX_NOT_CONVERGED = 3


@dataclass(frozen=True, eq=False)
class LsFixes:
    """Least-squares fixes.

    Attributes
    ----------
    position : ndarray, shape (..., 2)
        Fix [m]; NaN where there is none.
    n_satellites : ndarray of int, shape (...)
        Satellites used.
    status : ndarray of int8, shape (...)
        :data:`FIX_OK` or one of the ``NO_FIX_*`` codes.
    """

    position: NDArray[np.float64]
    n_satellites: NDArray[np.int64]
    status: NDArray[np.int8]

    def __post_init__(self) -> None:
        freeze_arrays(self)

    @property
    def has_fix(self) -> NDArray[np.bool_]:
        return self.status == FIX_OK

    def counts(self) -> dict[str, int]:
        """Number of fixes and of each reason for no fix."""
        s = self.status
        return {
            "fix": int((s == FIX_OK).sum()),
            "too_few_satellites": int((s == NO_FIX_FEW_SATELLITES).sum()),
            "singular_geometry": int((s == NO_FIX_SINGULAR).sum()),
            "not_converged": int((s == NO_FIX_NOT_CONVERGED).sum()),
        }


def ls_fixes(
    sat_pos: ArrayLike,
    ranges: ArrayLike,
    used: ArrayLike,
    x0: ArrayLike,
    *,
    height: float = 0.0,
    max_iter: int = 20,
    tol: float = 1e-6,
    rcond: float = 1e-10,
) -> LsFixes:
    """Gauss-Newton least-squares 2-D fixes of many receivers at once.

    Parameters
    ----------
    sat_pos : array_like, shape (n, S, 3)
        Satellite positions (east, north, up) [m], per receiver.
    ranges : array_like, shape (n, S)
        Range readings [m] (anything where ``used`` is False).
    used : array_like of bool, shape (n, S)
        Which satellites each receiver uses.
    x0 : array_like, shape (n, 2)
        Starting points [m] (e.g. the previous fix).
    height : float
        Known receiver height [m].
    max_iter : int
        Iteration limit.
    tol : float
        Convergence when the step is below ``tol`` [m].
    rcond : float
        The geometry is singular when the normal matrix's eigenvalue ratio is below this.

    Returns
    -------
    LsFixes

    Raises
    ------
    InvalidParameterError
        Inconsistent shapes.

    Examples
    --------
    Two satellites far apart, exact ranges: the fix is the receiver.

    >>> sats = np.array([[[2e7, 0.0, 2e7], [0.0, 2e7, 2e7]]])
    >>> truth = np.array([3.0, 4.0, 0.0])
    >>> fix = ls_fixes(sats, np.linalg.norm(sats - truth, axis=2), [[True, True]], [[0.0, 0.0]])
    >>> np.round(fix.position, 6).tolist(), fix.counts()["fix"]
    ([[3.0, 4.0]], 1)
    """
    S3 = np.asarray(sat_pos, dtype=float)
    rho = np.asarray(ranges, dtype=float)
    m = np.asarray(used, dtype=bool)
    p = np.array(x0, dtype=float, copy=True)
    if S3.ndim != 3 or S3.shape[2] != 3 or rho.shape != S3.shape[:2] or m.shape != rho.shape:
        raise InvalidParameterError(
            f"sat_pos must be (n, S, 3) and ranges, used (n, S); got {S3.shape}, {rho.shape}, "
            f"{m.shape}"
        )
    if p.shape != (S3.shape[0], 2):
        raise InvalidParameterError(f"x0 must have shape ({S3.shape[0]}, 2), got {p.shape}")
    n_sat = m.sum(axis=1)
    status = np.where(n_sat < 2, NO_FIX_FEW_SATELLITES, NO_FIX_NOT_CONVERGED).astype(np.int8)
    todo = n_sat >= 2
    p[~todo] = np.nan
    w = m.astype(float)
    for _ in range(max_iter):
        if not todo.any():
            break
        i = np.flatnonzero(todo)
        d = np.concatenate([p[i], np.full((i.size, 1), height)], axis=1)[:, None, :] - S3[i]
        r = np.linalg.norm(d, axis=2)
        J = d[:, :, :2] / r[:, :, None]  # d r / d p
        res = np.where(m[i], rho[i] - r, 0.0)
        H = np.einsum("ns,nsa,nsb->nab", w[i], J, J)
        g = np.einsum("ns,nsa,ns->na", w[i], J, res)
        tr = H[:, 0, 0] + H[:, 1, 1]
        det = H[:, 0, 0] * H[:, 1, 1] - H[:, 0, 1] ** 2
        # det / tr^2 ~ lambda_min / lambda_max for a 2x2 SPD matrix (exactly within a factor 2)
        singular = ~(det > rcond * tr * tr)
        status[i[singular]] = NO_FIX_SINGULAR
        p[i[singular]] = np.nan
        ok = ~singular
        i, H, g, det = i[ok], H[ok], g[ok], det[ok]
        step = (
            np.column_stack(
                [
                    H[:, 1, 1] * g[:, 0] - H[:, 0, 1] * g[:, 1],
                    H[:, 0, 0] * g[:, 1] - H[:, 0, 1] * g[:, 0],
                ]
            )
            / det[:, None]
        )
        p[i] += step
        done = np.hypot(step[:, 0], step[:, 1]) < tol
        status[i[done]] = FIX_OK
        todo[:] = False
        todo[i[~done]] = True
    p[status != FIX_OK] = np.nan
    return LsFixes(position=p, n_satellites=n_sat, status=status)


def ls_track(sim: Simulation, **kw) -> LsFixes:
    """The LS receiver of every vehicle at every step of a simulation.

    Each vehicle starts from its previous fix (before its first fix: the
    scenario's initial coarse fix, which is the road centre without a prior).

    Parameters
    ----------
    sim : Simulation
    **kw
        Passed to :func:`ls_fixes`.

    Returns
    -------
    LsFixes
        Arrays of shape (T, N, 2) and (T, N).

    Raises
    ------
    InvalidParameterError
        A bad keyword value for :func:`ls_fixes`, or pseudorange satellite
        links (no clock in the fix).

    Examples
    --------
    >>> from crlb.vehicular import Scenario, simulate
    >>> sim = simulate(Scenario(n_steps=2, vehicles_per_lane=1, mask_deg=(0.0, 0.0)), rng=0)
    >>> track = ls_track(sim)
    >>> track.position.shape, bool(track.has_fix.all())
    ((2, 4, 2), True)
    """
    if sim.scenario.pseudorange:  # two unknowns per fix, no clock
        raise InvalidParameterError(
            "ls_track does not estimate receiver clocks: use satellite_links='range'"
        )
    T, N, S = sim.n_steps, sim.n_vehicles, sim.n_satellites
    pos = np.full((T, N, 2), np.nan)
    n_sat = np.zeros((T, N), dtype=np.int64)
    status = np.zeros((T, N), dtype=np.int8)
    last = sim.prior_mean.copy()
    sat = sim.is_satellite_link()
    for t in range(T):
        sl = sim.links(t)
        a, s, rho = (
            sim.link_a[sl][sat[sl]],
            sim.link_b[sl][sat[sl]] - N,
            sim.link_range[sl][sat[sl]],
        )
        used = np.zeros((N, S), dtype=bool)
        ranges = np.zeros((N, S))
        used[a, s] = True
        ranges[a, s] = rho
        fix = ls_fixes(np.broadcast_to(sim.sat_enu[t], (N, S, 3)), ranges, used, last, **kw)
        pos[t], n_sat[t], status[t] = fix.position, fix.n_satellites, fix.status
        ok = fix.has_fix
        last[ok] = fix.position[ok]
    return LsFixes(position=pos, n_satellites=n_sat, status=status)
