r"""The cooperative particle filter of Section IV, one filter per vehicle.

Each vehicle ``k`` runs a bootstrap particle filter over its own position
with ``K`` particles (2000 in the paper). The exact model is a coupled HMM
(all vehicles' positions and all links' LOS/NLOS states); the paper's
approximation (its Fig. "Approximation for the original coupled HMM") lets each
vehicle treat its neighbours' broadcast estimates of the previous step,
extrapolated with their INS readings, as known positions.

Proposal
    The INS motion model, ``u_t^i = u_{t-1}^i + s_t + w``,
    ``w ~ N(0, (sigma_ins dt)^2 I)``: with this choice the weight update is
    the likelihood alone (the last display of Section IV).

Neighbours
    Vehicle ``m`` broadcasts at step ``t - 1`` its posterior mean
    ``mu_m`` and covariance ``C_m``; at step ``t`` its neighbours use
    ``mu_m + s_t(m)`` and ``C_m + (sigma_ins dt)^2 I``. The likelihood of a
    V2V reading accounts for that uncertainty by adding ``e^T C_m e`` (``e`` the
    unit vector from the neighbour to the particle) to the variance of the
    Gaussian part of both the LOS and the NLOS (ex-Gaussian) densities.
    Satellites are exact anchors.

LOS/NLOS indicators are never sampled
    For every particle ``i`` and link ``(k, m)`` the filter keeps the
    normalized forward message ``phi_t(z)``, ``z`` in {LOS, NLOS}, of the
    link's two-state Markov chain given that particle's path,

    .. math::

        \tilde\phi_t(z) = p(\theta_t \mid z, u_t^i)
            \sum_{z'} P(z \mid z')\, \phi_{t-1}(z'), \qquad
        w_t^i \propto w_{t-1}^i \prod_{(k,m)} \sum_z \tilde\phi_t(z), \qquad
        \phi_t = \tilde\phi_t / \textstyle\sum_z \tilde\phi_t(z),

    which is the recursion for ``phi`` of Section IV with the proposal above
    (``P = rho I + (1 - rho) 1 pi^T``, ``pi = (alpha, 1 - alpha)``; see
    :mod:`crlb.vehicular`). It costs two density evaluations per particle and
    link instead of a state space exponential in the number of links. All of
    it is done in log space (log-sum-exp over ``z``; the weights are
    normalized with log-sum-exp), so no likelihood ever underflows. A link
    that appears starts from ``phi = pi``; a link that vanishes is dropped.

Resampling
    Multinomial, when ``N_eff = 1 / sum_i w_i^2`` (recorded before resampling)
    falls below ``resample_threshold`` (30). If fewer than ``min_distinct``
    distinct particles survive, the paper's "newly sampled around the
    estimated position" is done as: all ``K`` particles are redrawn from
    ``N(mu, c^2 C + (sigma_ins dt)^2 I)`` with ``mu, C`` the weighted mean and
    covariance before resampling and ``c = redraw_inflation`` (2), and every
    link message is set to its average over the particles.

Divergence flag
    Set for vehicle ``k`` at step ``t`` when (a) its estimate is off the road
    by more than ``divergence_margin`` (20 m) across it, or (b) the readings
    are implausible for the whole particle cloud: the predictive
    log-likelihood ``log sum_i w_{t-1}^i exp(inc_i)`` of the step's readings is
    below ``sum_links log N(c sigma; 0, sigma^2)`` with ``c =
    divergence_sigmas`` (6), i.e. worse than a 6-sigma residual on every link.
    The filter goes on (the paper's algorithm has no recovery); the flags are
    in :class:`FilterResult` and :mod:`crlb.vehicular` reports them.

Lane prior (optional)
    With a finite ``lane_sigma`` in the scenario, every vehicle knows the road
    geometry and its lane: before the readings of each step, the particle
    weights are multiplied by ``N(y; y_lane, lane_sigma^2)`` on the cross-road
    coordinate (a pseudo-measurement of the lane; the bounds of
    :mod:`crlb.vehicular` add the same information). Off by default.

Mirror detector
    V2V ranges on a nearly one-dimensional road cannot tell a lane from its
    mirror image across the road axis ``y = n_lanes lane_width / 2``. From
    the filter's own weighted particles and the vehicle's own INS (no truth),
    at every step: ``axis_mass``, the weight on the lighter side of the axis
    (a posterior that straddles it: bimodal across the road), and
    ``wrong_side_mass``, the weight in lanes whose driving direction
    contradicts the vehicle's heading (the sign of its summed INS
    displacement along the road; 0 before the first INS reading). A vehicle
    is flagged (``mirror``) when either exceeds ``mirror_threshold`` (0.25).
    A flag is a diagnosis, not a correction: the filter goes on. The second
    criterion, ``FilterResult.spread`` (``sqrt(trace)`` of the weighted
    particle covariance) against the causal CRLB, is
    :func:`crlb.vehicular.consistency_flags` (the filter computes no bounds).

Vectorization
    All vehicles are processed at once: particles are arrays of shape
    ``(N, K)``, the link messages ``(N, N + S, K)``, and one compiled kernel
    (numba) runs over the step's directed links and the particles, fusing the
    geometry, both densities and the message update in SIMD-vectorized
    loops over the particles. On one core the paper's size (32 vehicles,
    2000 particles, about 990 directed links at 50 m) takes about 27 ms per
    100 ms step, 84 million particle-link updates per second, over 300 times
    a plain per-particle Python loop (``benchmarks/bench_filter.py``; 2-3
    times slower when the machine is loaded).

Examples
--------
>>> from crlb.vehicular import Scenario, simulate
>>> sim = simulate(Scenario(n_steps=5, vehicles_per_lane=2, radius=20.0), rng=2)
>>> res = run_filter(sim, FilterSettings(n_particles=200), rng=3)
>>> res.mean.shape, res.neff.shape
((5, 8, 2), (5, 8))
>>> bool(res.diverged.any())
False
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numba
import numpy as np
from numpy.typing import NDArray

from crlb._lib.frozen import freeze_arrays
from crlb._lib.progress import track
from crlb._lib.validate import fraction, integer, real
from crlb.errors import InvalidParameterError

from ._scenario import Simulation

__all__ = [
    "DIVERGED_OFF_ROAD",
    "DIVERGED_READINGS",
    "FilterResult",
    "FilterSettings",
    "link_update",
    "multinomial_resample",
    "run_filter",
]

#: Divergence codes of :attr:`FilterResult.divergence` (bit flags).
DIVERGED_OFF_ROAD = 1
DIVERGED_READINGS = 2

_LOG_2PI = math.log(2.0 * math.pi)
_SQRT1_2 = math.sqrt(0.5)


@dataclass(frozen=True)
class FilterSettings:
    """Settings of the cooperative particle filter.

    Attributes
    ----------
    n_particles : int
        Particles per vehicle ``K`` (2000 in the paper).
    resample_threshold : float
        Multinomial resampling when ``N_eff`` falls below this (30).
    min_distinct : int
        Redraw around the estimate when fewer distinct particles survive a
        resampling (10).
    redraw_inflation : float
        Factor ``c`` on the standard deviation of the redraw (2).
    divergence_margin : float
        Distance [m] off the road (across it) beyond which the estimate is
        flagged as diverged (20).
    divergence_sigmas : float
        Readings are implausible when they fit the cloud worse than this many
        standard deviations on every link (6).
    use_neighbour_covariance : bool
        Add the neighbour's broadcast variance along the line of sight to the
        ranging variance (the paper's broadcast of "an estimate of the
        variance"); ``False`` treats the broadcast means as exact.
    mirror_threshold : float
        Posterior mass, in [0, 1], on the far side of the road axis or in
        lanes of the wrong driving direction above which the mirror detector
        flags a vehicle (0.25; module notes).
    spread_factor : float
        The consistency check's factor, > 0: a vehicle-step is inconsistent
        when its particle spread exceeds this times the causal CRLB
        (:func:`crlb.vehicular.consistency_flags`; 3).

    Raises
    ------
    InvalidParameterError
        A field outside its domain.

    Examples
    --------
    >>> FilterSettings(n_particles=500).resample_threshold
    30.0
    >>> FilterSettings(n_particles=1)
    Traceback (most recent call last):
    ...
    crlb.errors.InvalidParameterError: n_particles must be an integer >= 2, got 1
    """

    n_particles: int = 2000
    resample_threshold: float = 30.0
    min_distinct: int = 10
    redraw_inflation: float = 2.0
    divergence_margin: float = 20.0
    divergence_sigmas: float = 6.0
    use_neighbour_covariance: bool = True
    mirror_threshold: float = 0.25
    spread_factor: float = 3.0

    def __post_init__(self) -> None:
        fraction("mirror_threshold", self.mirror_threshold)
        real("spread_factor", self.spread_factor, minimum=0.0)
        integer("n_particles", self.n_particles, minimum=2)
        integer("min_distinct", self.min_distinct, minimum=0)
        for name in ("resample_threshold", "redraw_inflation", "divergence_margin",
                     "divergence_sigmas"):  # fmt: skip
            real(name, getattr(self, name), minimum=0.0, strict=False)
        if not isinstance(self.use_neighbour_covariance, bool):
            raise InvalidParameterError(
                f"use_neighbour_covariance must be true or false, got "
                f"{self.use_neighbour_covariance!r}",
                param="use_neighbour_covariance",
            )


@dataclass(frozen=True, eq=False)
class FilterResult:
    """Per-step output of :func:`run_filter` (``t = 0..T-1``, vehicles ``0..N-1``).

    Attributes
    ----------
    mean : ndarray, shape (T, N, 2)
        Posterior mean (the broadcast estimate) [m], x unwrapped.
    cov : ndarray, shape (T, N, 2, 2)
        Weighted particle covariance [m^2].
    neff : ndarray, shape (T, N)
        Effective sample size ``1 / sum w^2`` before resampling.
    resampled, redrawn : ndarray of bool, shape (T, N)
        A multinomial resampling / a redraw around the estimate happened.
    divergence : ndarray of int8, shape (T, N)
        Bit flags: :data:`DIVERGED_OFF_ROAD`, :data:`DIVERGED_READINGS`.
    log_predictive : ndarray, shape (T, N)
        Log predictive likelihood of the step's readings [log of 1/m^L].
    axis_mass : ndarray, shape (T, N)
        Posterior mass on the lighter side of the road axis (mirror detector).
    wrong_side_mass : ndarray, shape (T, N)
        Posterior mass in lanes whose driving direction contradicts the
        vehicle's INS heading (mirror detector).
    mirror : ndarray of bool, shape (T, N)
        The mirror detector's flag: either mass above ``mirror_threshold``.
    runtime : float
        Wall-clock time of the whole run [s].
    """

    mean: NDArray[np.float64]
    cov: NDArray[np.float64]
    neff: NDArray[np.float64]
    resampled: NDArray[np.bool_]
    redrawn: NDArray[np.bool_]
    divergence: NDArray[np.int8]
    log_predictive: NDArray[np.float64]
    axis_mass: NDArray[np.float64]
    wrong_side_mass: NDArray[np.float64]
    mirror: NDArray[np.bool_]
    runtime: float

    def __post_init__(self) -> None:
        freeze_arrays(self)

    @property
    def diverged(self) -> NDArray[np.bool_]:
        """``divergence != 0``, shape (T, N)."""
        return self.divergence != 0

    @property
    def spread(self) -> NDArray[np.float64]:
        """The particle cloud's spread ``sqrt(trace(cov))`` [m], shape (T, N): the
        filter's own RMSE claim, for :func:`crlb.vehicular.consistency_flags`."""
        return np.sqrt(np.maximum(self.cov[..., 0, 0] + self.cov[..., 1, 1], 0.0))


# ----------------------------------------------------------------------------- the kernel
#
# The kernel is written so that LLVM vectorizes its inner loops over particles (numba with
# error_model="numpy": no ZeroDivisionError branch; FMA contraction allowed): no libm call
# inside them except one log per particle every 8 links. erfcx is a Chebyshev fit, exp(-u^2/2)
# is range-reduced by hand with the power of two built from its IEEE-754 exponent bits.

_FASTMATH = {"contract"}
_INV_SQRT_2PI = 1.0 / math.sqrt(2.0 * math.pi)
_INV_LN2 = 1.0 / math.log(2.0)
_LN2_HI = 0.6931471803691238  # ln 2 split so that k * _LN2_HI is exact for |k| <= 1023
_LN2_LO = 1.9082149292705877e-10
_FLUSH_EVERY = 8  # links between two logs of the running product (see _link_kernel)


@numba.njit(inline="always", fastmath=_FASTMATH, error_model="numpy")
def _erfcx(y):
    """erfcx(y) = exp(y^2) erfc(y) for y >= 0, relative error below 6e-14.

    ``(1 + 2y)^-1 sum_n c_n T_n(t)``, ``t = (y - 3.75)/(y + 3.75)`` in [-1, 1): the
    least-squares Chebyshev fit of degree 18 of ``(1 + 2y) erfcx(y)`` (smooth in ``t``,
    2/sqrt(pi) at infinity) at 400 Chebyshev nodes of scipy's erfcx; unrolled Clenshaw
    summation. ``tests/test_filter.py`` refits and checks the error on the half-line.
    """
    t = (y - 3.75) / (y + 3.75)
    t2 = 2.0 * t
    b1 = -9.653454979100898e-13
    b2 = 0.0
    b1, b2 = 1.9459103044847402e-13 + t2 * b1 - b2, b1
    b1, b2 = 2.8688036503555032e-11 + t2 * b1 - b2, b1
    b1, b2 = -6.318084035028095e-11 + t2 * b1 - b2, b1
    b1, b2 = -7.754399191893668e-10 + t2 * b1 - b2, b1
    b1, b2 = 4.521959844165046e-09 + t2 * b1 - b2, b1
    b1, b2 = 1.0764999512171919e-08 + t2 * b1 - b2, b1
    b1, b2 = -2.18864010433751e-07 + t2 * b1 - b2, b1
    b1, b2 = 7.740383066910257e-07 + t2 * b1 - b2, b1
    b1, b2 = 4.139027986114989e-06 + t2 * b1 - b2, b1
    b1, b2 = -6.916973302495461e-05 + t2 * b1 - b2, b1
    b1, b2 = 0.0004907758365258735 + t2 * b1 - b2, b1
    b1, b2 = -0.00241316354041757 + t2 * b1 - b2, b1
    b1, b2 = 0.009074997670705342 + t2 * b1 - b2, b1
    b1, b2 = -0.026658668435305725 + t2 * b1 - b2, b1
    b1, b2 = 0.05920993999819195 + t2 * b1 - b2, b1
    b1, b2 = -0.08424913336651776 + t2 * b1 - b2, b1
    b1, b2 = -0.004590054580646413 + t2 * b1 - b2, b1
    return (1.1775789345674024 + t * b1 - b2) / (1.0 + 2.0 * y)


#: The Chebyshev coefficients c_0..c_18 of :func:`_erfcx` (for the test that refits them).
ERFCX_CHEBYSHEV = (
    1.1775789345674024, -0.004590054580646413, -0.08424913336651776, 0.05920993999819195,
    -0.026658668435305725, 0.009074997670705342, -0.00241316354041757, 0.0004907758365258735,
    -6.916973302495461e-05, 4.139027986114989e-06, 7.740383066910257e-07, -2.18864010433751e-07,
    1.0764999512171919e-08, 4.521959844165046e-09, -7.754399191893668e-10,
    -6.318084035028095e-11, 2.8688036503555032e-11, 1.9459103044847402e-13,
    -9.653454979100898e-13,
)  # fmt: skip


@numba.njit(inline="always", fastmath=_FASTMATH, error_model="numpy")
def _exp_reduced(r):
    """exp(r) for |r| <= ln(2)/2 by its Taylor polynomial of degree 12 (error < 2e-16)."""
    p = 1.0 / 479001600.0
    p = p * r + 1.0 / 39916800.0
    p = p * r + 1.0 / 3628800.0
    p = p * r + 1.0 / 362880.0
    p = p * r + 1.0 / 40320.0
    p = p * r + 1.0 / 5040.0
    p = p * r + 1.0 / 720.0
    p = p * r + 1.0 / 120.0
    p = p * r + 1.0 / 24.0
    p = p * r + 1.0 / 6.0
    p = p * r + 0.5
    p = p * r + 1.0
    return p * r + 1.0


@numba.njit(cache=True, fastmath=_FASTMATH, error_model="numpy")
def _link_kernel(px, py, k, j, mx, my, mz, cxx, cxy, cyy, wrap, period, theta, sig2, tau,
                 q0, q1, flush, phi, base, prod):  # fmt: skip
    """Message update and likelihood of every (directed link, particle).

    The LOS/NLOS mixture density of one reading is written ``exp(b) (g + f)``
    with the LOS part ``g`` and the NLOS part ``f`` both O(1). With
    ``n = theta - r``, ``s^2 = sig2 + e^T C e`` and ``u = n/s - s/tau``:

    - ``u < 0``: ``b = -n^2/(2 s^2)``, ``g = q / (sqrt(2 pi) s)``,
      ``f = (1 - q) erfcx(-u/sqrt2) / (2 tau)``;
    - ``u >= 0``: ``b = s^2/(2 tau^2) - n/tau - log tau``,
      ``g = q tau exp(-u^2/2) / (sqrt(2 pi) s)``,
      ``f = (1 - q) Phi(u)``, ``Phi(u) = 1 - exp(-u^2/2) erfcx(u/sqrt2) / 2``

    (the two stable forms of the ex-Gaussian density of :class:`crlb.ExGaussian`;
    ``-n^2/(2s^2) - b = -u^2/2`` in the second). ``q = q0 + q1 phi`` is the
    predicted LOS probability. ``b`` is summed into ``base`` and ``g + f``
    multiplied into ``prod``, which is folded into ``base`` by a log after
    every link flagged in ``flush`` (at most 8 links apart, where
    ``g + f`` > 1e-8 keeps the product far from underflow). The new message
    is ``g / (g + f)``.
    """
    n_links = k.shape[0]
    K = px.shape[1]
    s_ = np.empty(K)
    n_ = np.empty(K)
    u_ = np.empty(K)
    x_ = np.empty(K)
    r_ = np.empty(K)
    q_ = np.empty(K)
    bits = np.empty(K, dtype=np.int64)
    pow2 = bits.view(np.float64)
    per = period if math.isfinite(period) else 1.0
    inv_per = 1.0 / per
    for l in range(n_links):
        xr = px[k[l]]
        yr = py[k[l]]
        ph = phi[k[l], j[l]]
        br = base[k[l]]
        pr = prod[k[l]]
        w = 1.0 if (wrap[l] and math.isfinite(period)) else 0.0
        mxl, myl, mz2 = mx[l], my[l], mz[l] * mz[l]
        a11, a12, a22 = cxx[l], 2.0 * cxy[l], cyy[l]
        sl2, th = sig2[l], theta[l]
        tl = tau[l]
        inv_tau = 1.0 / tl
        log_tau = math.log(tl)
        qa, qb = q0[l], q1[l]
        for i in range(K):  # geometry, erfcx and the exponent of exp(-u^2/2)
            dx = xr[i] - mxl
            dx -= w * per * math.floor(dx * inv_per + 0.5)
            dy = yr[i] - myl
            r2 = dx * dx + dy * dy + mz2
            v = (a11 * dx * dx + a12 * dx * dy + a22 * dy * dy) / max(r2, 1e-300)
            s = math.sqrt(sl2 + v)
            n = th - math.sqrt(r2)
            u = n / s - s * inv_tau
            s_[i] = s
            n_[i] = n
            u_[i] = u
            x_[i] = _erfcx(abs(u) * _SQRT1_2)
            e = max(-0.5 * u * u, -708.3)
            kf = math.floor(e * _INV_LN2 + 0.5)
            r_[i] = (e - kf * _LN2_HI) - kf * _LN2_LO
            bits[i] = np.int64(kf + 1023.0) << 52
            q_[i] = qa + qb * ph[i]
        for i in range(K):  # the mixture, the message and the accumulators
            s = s_[i]
            n = n_[i]
            u = u_[i]
            q = q_[i]
            ex = _exp_reduced(r_[i]) * pow2[i]
            left = (u < 0.0) or (q >= 1.0)
            g0 = q * _INV_SQRT_2PI / s
            if left:
                b = -0.5 * n * n / (s * s)
                g = g0
                f = (1.0 - q) * x_[i] * 0.5 * inv_tau
            else:
                b = 0.5 * s * s * inv_tau * inv_tau - n * inv_tau - log_tau
                g = g0 * tl * ex
                f = (1.0 - q) * (1.0 - 0.5 * ex * x_[i])
            tot = g + f
            ph[i] = g / tot
            br[i] += b
            pr[i] *= tot
        if flush[l]:
            for i in range(K):
                br[i] += math.log(pr[i])
                pr[i] = 1.0


def _flush_flags(k: NDArray[np.intp]) -> NDArray[np.bool_]:
    """For links sorted by vehicle: fold the product after each vehicle's last link and every
    ``_FLUSH_EVERY`` links."""
    n = k.size
    last = np.ones(n, dtype=bool)
    last[:-1] = k[1:] != k[:-1]
    start = np.flatnonzero(np.r_[True, k[1:] != k[:-1]])
    rank = np.arange(n) - np.repeat(start, np.diff(np.r_[start, n]))
    return last | (rank % _FLUSH_EVERY == _FLUSH_EVERY - 1)


def link_update(
    px: NDArray[np.float64],
    py: NDArray[np.float64],
    links: dict,
    phi: NDArray[np.float64],
    *,
    period: float = math.inf,
) -> NDArray[np.float64]:
    r"""One step of the per-link forward messages and the log-weight increments.

    Parameters
    ----------
    px, py : ndarray, shape (N, K)
        Particle coordinates of every vehicle [m].
    links : dict of arrays, each of shape (L,)
        One entry per directed link (vehicle ``k`` receives a reading from
        partner ``j``): ``k``, ``j`` (index into ``phi``'s second axis),
        ``mx, my, mz`` partner position [m] (``mz`` = height of a 3-D anchor,
        0 for a neighbour), ``cxx, cxy, cyy`` partner covariance [m^2],
        ``wrap`` (bool: minimum image along x), ``theta`` reading [m],
        ``sig2`` LOS variance [m^2], ``tau`` NLOS excess scale [m], ``alpha``
        stationary LOS probability, ``rho`` persistence, ``new`` (bool: the
        link starts from ``pi``).
    phi : ndarray, shape (N, J, K), C-contiguous float64
        LOS probability of each link's normalized forward message; updated
        in place for the links given (each (vehicle, partner) at most once).
    period : float
        Ring length [m] for links with ``wrap``.

    Returns
    -------
    ndarray, shape (N, K)
        ``sum over k's links of log sum_z phi~_t(z)``: the log-weight increment
        of every particle.

    Raises
    ------
    InvalidParameterError
        A link's vehicle index outside ``[0, N)``.

    Notes
    -----
    Per link and particle, with ``r`` the predicted range, ``n = theta - r``
    and ``s^2 = sig2 + e^T C e``: ``q = alpha`` (new link) or
    ``rho phi + (1 - rho) alpha``; ``a_1 = log N(n; 0, s^2) + log q``,
    ``a_0 = log ExGaussian(n; s, tau) + log(1 - q)``; increment
    ``logaddexp(a_1, a_0)``; new ``phi = exp(a_1 - increment)``.

    Examples
    --------
    A static particle 5 m from a known neighbour, one LOS-only link
    (``alpha = 1``): the increment is the Gaussian log-density of the residual.

    >>> px, py = np.array([[5.0]]), np.array([[0.0]])
    >>> one = lambda v: np.array([v])
    >>> links = dict(k=one(0), j=one(0), mx=one(0.0), my=one(0.0), mz=one(0.0),
    ...              cxx=one(0.0), cxy=one(0.0), cyy=one(0.0), wrap=one(False),
    ...              theta=one(6.0), sig2=one(1.0), tau=one(5.0), alpha=one(1.0),
    ...              rho=one(0.0), new=one(True))
    >>> phi = np.zeros((1, 1, 1))
    >>> float(link_update(px, py, links, phi)[0, 0]) == -0.5 - 0.5 * math.log(2 * math.pi)
    True
    """
    n_vehicles = px.shape[0]
    base = np.zeros(px.shape)
    if len(links["k"]) == 0:
        return base
    order = np.argsort(links["k"], kind="stable")
    kk = np.ascontiguousarray(links["k"][order], dtype=np.intp)
    if kk[0] < 0 or kk[-1] >= n_vehicles:
        raise InvalidParameterError(f"link vehicle index out of range [0, {n_vehicles})")
    alpha = np.asarray(links["alpha"], dtype=float)[order]
    rho = np.asarray(links["rho"], dtype=float)[order]
    fresh = np.asarray(links["new"], dtype=bool)[order] | (alpha == 0.0) | (alpha == 1.0)
    q0 = np.where(fresh, alpha, (1.0 - rho) * alpha)
    q1 = np.where(fresh, 0.0, rho)

    def col(name, dtype=float):
        return np.ascontiguousarray(np.asarray(links[name], dtype=dtype)[order])

    prod = np.ones(px.shape)
    _link_kernel(
        np.ascontiguousarray(px, dtype=float), np.ascontiguousarray(py, dtype=float), kk,
        col("j", np.intp), col("mx"), col("my"), col("mz"), col("cxx"), col("cxy"),
        col("cyy"), col("wrap", bool), float(period), col("theta"), col("sig2"), col("tau"),
        q0, q1, _flush_flags(kk), phi, base, prod,
    )  # fmt: skip
    return base


# ------------------------------------------------------------------------------ resampling


def multinomial_resample(weights: NDArray[np.float64], rng=None) -> NDArray[np.intp]:
    """Multinomial resampling of several weight vectors at once.

    Parameters
    ----------
    weights : ndarray, shape (n, K)
        Normalized weights, one row per filter.
    rng : seed or Generator, optional

    Returns
    -------
    ndarray of int, shape (n, K)
        Ancestor indices, each row ``K`` i.i.d. draws from its weights.

    Examples
    --------
    >>> idx = multinomial_resample(np.array([[0.0, 1.0, 0.0]]), rng=0)
    >>> idx.tolist()
    [[1, 1, 1]]
    """
    gen = np.random.default_rng(rng)
    w = np.asarray(weights, dtype=float)
    n, K = w.shape
    cw = np.cumsum(w, axis=1)
    cw /= cw[:, -1:]
    cw[:, -1] = 1.0  # exact 1: every uniform in [0, 1) finds a slot
    rows = np.arange(n)[:, None]
    u = gen.random((n, K))
    flat = np.searchsorted((cw + rows).ravel(), (u + rows).ravel(), side="right")
    return (flat.reshape(n, K) - rows * K).astype(np.intp)


def _distinct_count(idx: NDArray[np.intp]) -> NDArray[np.intp]:
    s = np.sort(idx, axis=1)
    return 1 + np.count_nonzero(np.diff(s, axis=1), axis=1)


def _weighted_moments(px, py, w):
    mx = np.einsum("nk,nk->n", w, px)
    my = np.einsum("nk,nk->n", w, py)
    dx, dy = px - mx[:, None], py - my[:, None]
    cxx = np.einsum("nk,nk->n", w, dx * dx)
    cxy = np.einsum("nk,nk->n", w, dx * dy)
    cyy = np.einsum("nk,nk->n", w, dy * dy)
    return np.column_stack([mx, my]), np.stack([np.stack([cxx, cxy], -1),
                                                np.stack([cxy, cyy], -1)], -2)  # fmt: skip


def _gaussian_draw(mean, cov, K, gen):
    """K draws from N(mean_n, cov_n) for each row n (2-D, closed-form Cholesky)."""
    a = np.sqrt(np.maximum(cov[:, 0, 0], 0.0))
    b = np.divide(cov[:, 0, 1], a, out=np.zeros_like(a), where=a > 0)
    c = np.sqrt(np.maximum(cov[:, 1, 1] - b * b, 0.0))
    z = gen.standard_normal((2, mean.shape[0], K))
    px = mean[:, 0:1] + a[:, None] * z[0]
    py = mean[:, 1:2] + b[:, None] * z[0] + c[:, None] * z[1]
    return px, py


# ------------------------------------------------------------------------------ the filter


def _directed_links(sim: Simulation, t: int, bmean, bcov):
    """The step's readings as directed links (both ends of a V2V reading), kernel-ready."""
    sc = sim.scenario
    N = sim.n_vehicles
    sl = sim.links(t)
    a, b, theta = sim.link_a[sl], sim.link_b[sl], sim.link_range[sl]
    v = b < N
    av, bv, tv = a[v], b[v], theta[v]
    sat = ~v
    as_, ss, ts = a[sat], b[sat] - N, theta[sat]
    k = np.concatenate([av, bv, as_])
    part = np.concatenate([bv, av])  # the neighbour whose broadcast is used
    nv = part.size
    L = k.size
    mx, my, mz = np.empty(L), np.empty(L), np.zeros(L)
    mx[:nv], my[:nv] = bmean[part, 0], bmean[part, 1]
    sat_pos = sim.sat_enu[t, ss]
    mx[nv:], my[nv:], mz[nv:] = sat_pos[:, 0], sat_pos[:, 1], sat_pos[:, 2]
    cxx, cxy, cyy = np.zeros(L), np.zeros(L), np.zeros(L)
    if bcov is not None:
        cxx[:nv], cxy[:nv], cyy[:nv] = bcov[part, 0, 0], bcov[part, 0, 1], bcov[part, 1, 1]
    is_v = np.arange(L) < nv
    return {
        "k": k.astype(np.intp),
        "j": np.concatenate([part, N + ss]).astype(np.intp),
        "mx": mx,
        "my": my,
        "mz": mz,
        "cxx": cxx,
        "cxy": cxy,
        "cyy": cyy,
        "wrap": is_v.copy(),
        "theta": np.concatenate([tv, tv, ts]),
        "sig2": np.where(is_v, sc.sigma_r**2, sc.sigma_sat**2),
        "tau": np.where(is_v, sc.tau, sc.tau_sat),
        "alpha": np.where(is_v, sc.alpha, sc.satellite_alpha),
        "rho": np.full(L, sc.los_persistence),
    }


def _progress(iterable, total: int, show: bool | None):
    return track(iterable, total=total, desc="particle filter", unit="step", show=show, leave=False)


def run_filter(
    sim: Simulation,
    settings: FilterSettings | None = None,
    rng=None,
    *,
    progress: bool | None = None,
) -> FilterResult:
    """Run the cooperative particle filter on a simulated scenario.

    Parameters
    ----------
    sim : Simulation
        From :func:`crlb.vehicular.simulate`; the filter uses its readings,
        INS readings, satellite positions, the initial fix, and the
        scenario's noise parameters (a matched model).
    settings : FilterSettings, optional
    rng : seed or Generator, optional
        The filter's own randomness (proposal noise, resampling).
    progress : bool, optional
        Show a tqdm progress bar; by default only when stderr is a terminal.

    Returns
    -------
    FilterResult

    Raises
    ------
    InvalidParameterError
        A link refers to a vehicle outside the simulation (a corrupt ``sim``),
        or the scenario has pseudorange satellite links (no clock state).

    Notes
    -----
    Initialization: with a finite ``prior_sigma`` the particles of vehicle
    ``k`` are drawn from ``N(u0_k, prior_sigma^2 I)`` (the scenario's coarse
    fix, the same prior the bounds of :mod:`crlb.vehicular` use) and the
    first broadcasts are ``(u0_m, prior_sigma^2 I)``; with ``prior_sigma =
    inf`` they are uniform over the road section, broadcast as its centre
    and the uniform covariance. Step 0 then weights them by the first
    readings; every later step first moves them with the INS proposal.
    Each step is predict (the INS proposal), weight (the readings' messages
    and log-weights; the estimate is recorded and broadcast), resample (where
    ``N_eff`` is below ``resample_threshold``) and move (the redraw when too
    few distinct particles survive), drawing from ``rng`` in that order.

    Examples
    --------
    >>> from crlb.vehicular import Scenario, simulate
    >>> sim = simulate(Scenario(n_steps=3, vehicles_per_lane=1, radius=20.0), rng=0)
    >>> res = run_filter(sim, FilterSettings(n_particles=100), rng=1)
    >>> res.mean.shape, round(float(res.neff.max()))  # N_eff: at most the 100 particles
    ((3, 4, 2), 100)
    """
    if sim.scenario.pseudorange:  # the particles have no clock state
        raise InvalidParameterError(
            "run_filter does not estimate receiver clocks: use "
            "satellite_links='range' (the bounds handle pseudoranges)"
        )
    st = FilterSettings() if settings is None else settings
    gen = np.random.default_rng(rng)
    start = time.perf_counter()
    T, N = sim.n_steps, sim.n_vehicles
    cloud = _Cloud(sim, st, gen)
    out = {
        "mean": np.empty((T, N, 2)),
        "cov": np.empty((T, N, 2, 2)),
        "neff": np.empty((T, N)),
        "resampled": np.zeros((T, N), dtype=bool),
        "redrawn": np.zeros((T, N), dtype=bool),
        "divergence": np.zeros((T, N), dtype=np.int8),
        "log_predictive": np.empty((T, N)),
        "axis_mass": np.empty((T, N)),
        "wrong_side_mass": np.empty((T, N)),
    }
    for t in _progress(range(T), T, progress):
        if t > 0:
            cloud.predict(t)
        links, w, neff, lse = cloud.weight(t)
        out["mean"][t], out["cov"][t] = cloud.bmean, cloud.bcov
        out["neff"][t], out["log_predictive"][t] = neff, lse
        out["divergence"][t] = cloud.divergence(links, lse)
        out["axis_mass"][t], out["wrong_side_mass"][t] = cloud.mirror_masses(t, w)
        res, idx = cloud.resample(links, w, neff)
        out["resampled"][t, res] = True
        out["redrawn"][t, cloud.move(links, res, idx)] = True
    thr = st.mirror_threshold
    mirror = (out["axis_mass"] > thr) | (out["wrong_side_mass"] > thr)
    return FilterResult(**out, mirror=mirror, runtime=time.perf_counter() - start)


class _Cloud:
    """The particle clouds of all vehicles, their link messages and broadcasts.

    One step is :meth:`predict` (the INS proposal), :meth:`weight` (the step's
    readings), :meth:`resample` and :meth:`move` (a redraw around the estimate
    when too few distinct particles survive), the steps of particles' ``SMC``.
    Every random draw comes from ``gen``, in this order.
    """

    def __init__(self, sim: Simulation, st: FilterSettings, gen: np.random.Generator) -> None:
        sc = sim.scenario
        N, S, K = sim.n_vehicles, sim.n_satellites, st.n_particles
        self.sim, self.st, self.gen, self.K = sim, st, gen, K
        self.width = sc.n_lanes * sc.lane_width
        self.sd = sc.sigma_displacement
        self.px, self.py, self.bmean, self.bcov = _initial_cloud(sim, K, gen)
        self.logw = np.full((N, K), -math.log(K))
        self.phi = np.zeros((N, N + S, K))
        self.active = np.zeros((N, N + S), dtype=bool)  # the links of the previous step
        self.lane_y = sc.lane_centres()[sim.lane]
        self.lane_dir = np.asarray(sc.lane_directions)
        self.heading = np.sign(np.cumsum(sim.ins[:, :, 0], axis=0))  # (T, N); 0 at t = 0

    def predict(self, t: int) -> None:
        """INS proposal: the particles, and the neighbours' broadcasts, move by the INS."""
        N, K, sd, ins = self.sim.n_vehicles, self.K, self.sd, self.sim.ins[t]
        self.px += ins[:, 0:1] + sd * self.gen.standard_normal((N, K))
        self.py += ins[:, 1:2] + sd * self.gen.standard_normal((N, K))
        self.bmean = self.bmean + ins
        self.bcov = self.bcov + sd**2 * np.eye(2)

    def weight(self, t: int) -> tuple[dict, NDArray, NDArray, NDArray]:
        """The step's readings: link messages and log-weights; the estimate becomes the
        broadcast. Returns the links, the weights, N_eff and the log predictive likelihood."""
        lane = self.sim.scenario.lane_sigma
        if lane is not None:  # the lane pseudo-measurement, before the readings
            lw = self.logw - 0.5 * ((self.py - self.lane_y[:, None]) / lane) ** 2
            top = lw.max(axis=1, keepdims=True)
            self.logw = lw - (top + np.log(np.exp(lw - top).sum(axis=1, keepdims=True)))
        cov = self.bcov if self.st.use_neighbour_covariance else None
        links = _directed_links(self.sim, t, self.bmean, cov)
        links["new"] = ~self.active[links["k"], links["j"]]
        inc = link_update(self.px, self.py, links, self.phi, period=self.sim.scenario.road_length)
        self.active[:] = False
        self.active[links["k"], links["j"]] = True
        lw = self.logw + inc
        top = lw.max(axis=1, keepdims=True)
        lse = top[:, 0] + np.log(np.exp(lw - top).sum(axis=1))
        self.logw = lw - lse[:, None]
        w = np.exp(self.logw)
        neff = 1.0 / np.einsum("nk,nk->n", w, w)
        self.bmean, self.bcov = _weighted_moments(self.px, self.py, w)
        return links, w, neff, lse

    def divergence(self, links: dict, lse: NDArray[np.float64]) -> NDArray[np.int64]:
        """Divergence bit flags of the step (module notes): off the road, implausible readings."""
        st, N = self.st, self.sim.n_vehicles
        thresh_c = -0.5 * st.divergence_sigmas**2 - 0.5 * _LOG_2PI
        thresh = np.bincount(links["k"], thresh_c - 0.5 * np.log(links["sig2"]), minlength=N)
        n_links = np.bincount(links["k"], minlength=N)
        flag = np.where((n_links > 0) & (lse < thresh), DIVERGED_READINGS, 0)
        y = self.bmean[:, 1]
        off = (y < -st.divergence_margin) | (y > self.width + st.divergence_margin)
        return flag | np.where(off, DIVERGED_OFF_ROAD, 0)

    def mirror_masses(self, t: int, w: NDArray[np.float64]) -> tuple[NDArray, NDArray]:
        """Mirror detector (module notes): mass beyond the road axis, mass in wrong-way lanes."""
        sc = self.sim.scenario
        below = np.einsum("nk,nk->n", w, self.py < 0.5 * self.width)
        lane = np.clip(np.floor(self.py / sc.lane_width), 0, sc.n_lanes - 1).astype(np.intp)
        head = self.heading[t]
        wrong = (self.lane_dir[lane] != head[:, None]) & (head[:, None] != 0)
        return np.minimum(below, 1.0 - below), np.einsum("nk,nk->n", w, wrong)

    def resample(
        self, links: dict, w: NDArray[np.float64], neff: NDArray[np.float64]
    ) -> tuple[NDArray[np.intp], NDArray[np.intp] | None]:
        """Multinomial resampling of the vehicles whose N_eff fell below the threshold; the
        resampled vehicles and their ancestor indices."""
        res = np.flatnonzero(neff < self.st.resample_threshold)
        if not res.size:
            return res, None
        idx = multinomial_resample(w[res], self.gen)
        self.px[res] = np.take_along_axis(self.px[res], idx, axis=1)
        self.py[res] = np.take_along_axis(self.py[res], idx, axis=1)
        # only the messages of this step's links are ever read again (a link that
        # vanishes restarts from pi when it reappears)
        row_of = np.full(self.sim.n_vehicles, -1)
        row_of[res] = np.arange(res.size)
        sel = np.flatnonzero(row_of[links["k"]] >= 0)
        lk, lj = links["k"][sel], links["j"][sel]
        self.phi[lk, lj] = np.take_along_axis(self.phi[lk, lj], idx[row_of[lk]], axis=1)
        self.logw[res] = -math.log(self.K)
        return res, idx

    def move(
        self, links: dict, res: NDArray[np.intp], idx: NDArray[np.intp] | None
    ) -> NDArray[np.intp]:
        """Redraw the vehicles left with fewer than ``min_distinct`` distinct particles from
        ``N(mu, c^2 C + (sigma_ins dt)^2 I)`` (the moments before resampling); those vehicles."""
        if idx is None:
            return res
        few = res[_distinct_count(idx) < self.st.min_distinct]
        if few.size:
            spread = self.st.redraw_inflation**2 * self.bcov[few] + self.sd**2 * np.eye(2)
            self.px[few], self.py[few] = _gaussian_draw(self.bmean[few], spread, self.K, self.gen)
            is_few = np.zeros(self.sim.n_vehicles, dtype=bool)
            is_few[few] = True
            sel = np.flatnonzero(is_few[links["k"]])
            lk, lj = links["k"][sel], links["j"][sel]
            self.phi[lk, lj] = self.phi[lk, lj].mean(axis=1, keepdims=True)
        return few


def _initial_cloud(sim: Simulation, K: int, gen: np.random.Generator):
    """Particles ``(px, py)`` and first broadcasts ``(mean, cov)`` (run_filter's Notes)."""
    sc = sim.scenario
    N = sim.n_vehicles
    L, width = sc.road_length, sc.n_lanes * sc.lane_width
    if math.isfinite(sc.prior_sigma):
        bmean = sim.prior_mean.copy()
        bcov = np.broadcast_to(sc.prior_sigma**2 * np.eye(2), (N, 2, 2)).copy()
        px = bmean[:, 0:1] + sc.prior_sigma * gen.standard_normal((N, K))
        py = bmean[:, 1:2] + sc.prior_sigma * gen.standard_normal((N, K))
    else:
        bmean = np.tile([L / 2.0, width / 2.0], (N, 1))
        bcov = np.broadcast_to(np.diag([L**2 / 12.0, width**2 / 12.0]), (N, 2, 2)).copy()
        px = gen.uniform(0.0, L, (N, K))
        py = gen.uniform(0.0, width, (N, K))
    return px, py, bmean, bcov
