r"""Fisher information of ranging links whose LOS/NLOS state persists in time.

With i.i.d. LOS/NLOS states (the paper's model) a link contributes ``g
J_t^T J_t`` at every step ``t`` (``g`` the Fisher information of the mixture,
Theorem 1). When the state of a link follows a two-state Markov chain, the
noise sequence of the link is a hidden Markov process and its readings carry
information *jointly*: the Fisher information of a link's run of ``n``
readings about the positions is

.. math::

    F_{\text{link}} = \sum_{t, t'} c_{t t'}\, J_t^T J_{t'}, \qquad
    c_{t t'} = E[s_t s_{t'}], \qquad
    s_t = \sum_{z} P(z_t = z \mid \theta_{1:n})\, \psi_z(n_t),

where ``J_t`` is the gradient of the true distance at step ``t``, ``n_t`` the
noise, ``psi_z = d/dn log p_z`` the score of state ``z`` and ``s_t`` the score
of the whole run with respect to the distance at step ``t`` (Fisher's
identity: the posterior-weighted per-state score). ``c`` depends only on the
noise models, ``alpha``, ``rho`` and the run length, never on the geometry, so
it is tabulated once and reused by every link.

The chain
    The one of :mod:`crlb.vehicular`: stationary distribution ``pi = (alpha,
    1 - alpha)``, transition ``P = rho I + (1 - rho) 1 pi^T`` (the state is
    kept with probability ``rho`` and otherwise redrawn from ``pi``), a run
    starting from ``pi``. The process is stationary and reversible, so
    ``c_{t t'}`` of a run of length ``n`` equals ``c_{n-1-t', n-1-t}``.

Monte Carlo
    :func:`score_correlation` simulates ``M`` state and noise sequences
    (vectorized over sequences), runs the forward-backward recursion on each
    and returns the Gram matrix ``S^T S / M`` of the scores (symmetrized under
    the time reversal above), with standard errors. A Gram matrix is positive
    semidefinite by construction, so every exact-length table gives a PSD
    ``F``. At ``rho = 0`` (and ``alpha`` in {0, 1}) the states are
    independent and ``c = g I`` exactly, with no simulation.

Long runs
    :class:`CorrelationTable` caches the tables of every run length up to
    ``max_length``. A longer run is stitched from the ``max_length`` table:
    within ``E`` steps of either end the start table (the end by reversal),
    inside the stationary lag values ``c_k`` (averaged over the table's
    middle). ``E`` is where the chain forgets, ``rho^E <= band_tol``: the
    posterior of a state depends on a reading ``k`` steps away only through
    the chain's correlation ``rho^k``. Lags beyond the band ``B``, where
    ``|c_k|`` has decayed below ``band_tol * c_0`` plus two standard errors,
    are dropped. ``max_length >= 2 E + B + 1`` is required.

Checks
    :func:`fixed_state_information` (``rho = 1``: one unknown state for the
    whole run, the score of the two-component product mixture) and
    :func:`genie_information` (the states known: ``alpha g_LOS + (1 - alpha)
    g_NLOS`` per step) are the two limits that bracket ``c``; the tests
    check them by independent routes.

Examples
--------
>>> from crlb.noise import ExGaussian, Gaussian
>>> los, nlos = Gaussian(1.0), ExGaussian(1.0, tau=5.0)
>>> c0 = score_correlation(los, nlos, alpha=0.5, rho=0.0, length=3)
>>> c0.exact, bool(np.allclose(c0.c, c0.c[0, 0] * np.eye(3)))
(True, True)
>>> cp = score_correlation(los, nlos, alpha=0.5, rho=0.9, length=3, n_sequences=4000, rng=1)
>>> bool(cp.c[1, 1] > c0.c[1, 1]), bool(cp.c[0, 1] < 0)  # more per step, anticorrelated
(True, True)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from crlb._lib.frozen import freeze_arrays
from crlb._lib.validate import fraction, integer, real
from crlb.errors import InvalidParameterError
from crlb.information import fisher_information
from crlb.noise import NoiseModel, los_nlos

__all__ = [
    "CorrelationTable",
    "ScoreCorrelation",
    "fixed_state_information",
    "genie_information",
    "run_information",
    "score_correlation",
]


@dataclass(frozen=True, eq=False)
class ScoreCorrelation:
    """The score correlation ``c_{t t'}`` of one run of ``n`` readings (read-only arrays).

    Attributes
    ----------
    c : ndarray, shape (n, n)
        ``E[s_t s_t']`` [1/m^2], symmetric PSD.
    se : ndarray, shape (n, n)
        Monte Carlo standard errors of ``c`` [1/m^2] (zero when ``exact``).
    total : float
        ``sum_{t t'} c_{t t'} = E[(sum_t s_t)^2]``: the information of a run
        whose geometry does not change [1/m^2].
    total_se : float
        Its standard error [1/m^2].
    exact : bool
        ``c = g I`` with no simulation (independent or known states).
    n_sequences : int
        Simulated sequences (0 when ``exact``).
    """

    c: NDArray[np.float64]
    se: NDArray[np.float64]
    total: float
    total_se: float
    exact: bool
    n_sequences: int

    def __post_init__(self) -> None:
        freeze_arrays(self)


def _check_models(los: object, nlos: object, alpha: object, rho: object) -> tuple[float, float]:
    for name, model in (("los", los), ("nlos", nlos)):
        if not isinstance(model, NoiseModel):
            raise InvalidParameterError(
                f"{name} must be a noise model of crlb.noise, got {type(model).__name__}",
                param=name,
            )
    return fraction("alpha", alpha), fraction("rho", rho)


def _independent(los: NoiseModel, nlos: NoiseModel, alpha: float) -> float:
    """``g`` of the per-step mixture (or of the one state when alpha is 0 or 1)."""
    if alpha == 1.0:
        return fisher_information(los)
    if alpha == 0.0:
        return fisher_information(nlos)
    return fisher_information(los_nlos(alpha, los, nlos))


def _exact(g: float, n: int) -> ScoreCorrelation:
    return ScoreCorrelation(g * np.eye(n), np.zeros((n, n)), g * n, 0.0, True, 0)


class _Sequences:
    """``M`` simulated runs of length ``L``: noises, per-state scores, forward messages."""

    def __init__(self, los, nlos, alpha, rho, L, M, gen: np.random.Generator) -> None:
        u = gen.random((M, L))
        redraw = gen.random((M, L))
        z = np.empty((M, L), dtype=bool)  # True = LOS
        z[:, 0] = u[:, 0] < alpha
        for t in range(1, L):
            z[:, t] = np.where(redraw[:, t] < rho, z[:, t - 1], u[:, t] < alpha)
        n_los = los.sample((M, L), rng=gen)
        n_nlos = nlos.sample((M, L), rng=gen)
        n = np.where(z, n_los, n_nlos)
        self.psi_los, self.psi_nlos = los.score(n), nlos.score(n)
        ll, ln = los.logpdf(n), nlos.logpdf(n)
        top = np.maximum(ll, ln)
        self.e_los, self.e_nlos = np.exp(ll - top), np.exp(ln - top)  # scaled emissions
        self.alpha, self.rho = alpha, rho
        self.a_los = self._forward()

    def _forward(self) -> NDArray[np.float64]:
        """Filtered LOS probability ``P(z_t = LOS | theta_{0:t})``, shape (M, L)."""
        al, rho = self.alpha, self.rho
        a = np.empty_like(self.e_los)
        pred = np.full(a.shape[0], al)
        for t in range(a.shape[1]):
            num = pred * self.e_los[:, t]
            a[:, t] = num / (num + (1.0 - pred) * self.e_nlos[:, t])
            pred = rho * a[:, t] + (1.0 - rho) * al
        return a

    def scores(self, n: int) -> NDArray[np.float64]:
        """Scores ``s_t`` of runs of length ``n`` (the first ``n`` steps), shape (M, n)."""
        al, rho = self.alpha, self.rho
        M = self.e_los.shape[0]
        b_los, b_nlos = np.full(M, 0.5), np.full(M, 0.5)
        s = np.empty((M, n))
        for t in range(n - 1, -1, -1):
            a = self.a_los[:, t]
            w = a * b_los
            gamma = w / (w + (1.0 - a) * b_nlos)
            s[:, t] = gamma * self.psi_los[:, t] + (1.0 - gamma) * self.psi_nlos[:, t]
            v_los, v_nlos = self.e_los[:, t] * b_los, self.e_nlos[:, t] * b_nlos
            mix = (1.0 - rho) * (al * v_los + (1.0 - al) * v_nlos)
            b_los, b_nlos = rho * v_los + mix, rho * v_nlos + mix
            norm = b_los + b_nlos
            b_los, b_nlos = b_los / norm, b_nlos / norm
        return s


def _gram(s: NDArray[np.float64]) -> ScoreCorrelation:
    """Time-reversal-symmetrized Gram matrix of the scores, with standard errors."""
    M = s.shape[0]
    c = s.T @ s / M
    s2 = s * s
    var = np.maximum(s2.T @ s2 / M - c * c, 0.0)
    c = 0.5 * (c + c[::-1, ::-1].T)  # c_{t t'} = c_{n-1-t', n-1-t}; still a PSD matrix
    se = np.sqrt(var / M)  # the SE of the mean of two correlated estimates is at most
    se = np.maximum(se, se[::-1, ::-1].T)  # the larger of their two SEs
    tot = s.sum(axis=1) ** 2
    return ScoreCorrelation(c, se, float(tot.mean()), float(tot.std() / math.sqrt(M)), False, M)


def score_correlation(
    los: NoiseModel,
    nlos: NoiseModel,
    *,
    alpha: float,
    rho: float,
    length: int,
    n_sequences: int = 20000,
    rng=None,
    simulate_independent: bool = False,
) -> ScoreCorrelation:
    r"""Score correlation ``c_{t t'}`` of one link's run of ``length`` readings.

    Parameters
    ----------
    los, nlos : NoiseModel
        Noise densities of a LOS and an NLOS reading (e.g.
        ``Gaussian(sigma)``, ``ExGaussian(sigma, tau=tau)``) [m].
    alpha : float
        Stationary LOS probability, in [0, 1].
    rho : float
        Persistence in [0, 1] (module notes; 1 = one state for the whole run).
    length : int
        Run length ``n`` >= 1 (steps).
    n_sequences : int
        Monte Carlo sequences ``M``; standard errors scale as ``1/sqrt(M)``.
    rng : seed or Generator, optional
    simulate_independent : bool
        Simulate even when the states are independent (``rho = 0``), to check
        the Monte Carlo route against the exact ``g I``.

    Returns
    -------
    ScoreCorrelation

    Raises
    ------
    InvalidParameterError
        ``los``/``nlos`` not noise models, ``alpha``/``rho`` outside [0, 1],
        ``length`` or ``n_sequences`` below 1 (2 for ``n_sequences``).

    Notes
    -----
    With ``a_t`` the forward (filtered) and ``b_t`` the backward message of the
    chain, ``P(z_t \mid \theta_{1:n}) \propto a_t(z) b_t(z)``; both are
    normalized at every step, the emissions scaled by their maximum, so
    nothing underflows.

    Examples
    --------
    >>> from crlb.noise import ExGaussian, Gaussian
    >>> r = score_correlation(Gaussian(1.0), ExGaussian(1.0, tau=5.0), alpha=1.0, rho=0.9,
    ...                       length=2)
    >>> r.exact, r.c.tolist()  # all LOS: the Gaussian's 1/sigma^2 per step
    (True, [[1.0, 0.0], [0.0, 1.0]])
    """
    alpha, rho = _check_models(los, nlos, alpha, rho)
    n = integer("length", length, minimum=1)
    M = integer("n_sequences", n_sequences, minimum=2)
    if alpha in (0.0, 1.0) or (rho == 0.0 and not simulate_independent):
        return _exact(_independent(los, nlos, alpha), n)
    seqs = _Sequences(los, nlos, alpha, rho, n, M, np.random.default_rng(rng))
    return _gram(seqs.scores(n))


class CorrelationTable:
    r"""Score correlations of every run length for one (noise, alpha, rho), cached.

    Parameters
    ----------
    los, nlos : NoiseModel
        LOS and NLOS noise densities [m].
    alpha : float
        Stationary LOS probability, in [0, 1].
    rho : float
        Persistence, in [0, 1].
    max_length : int
        Runs up to this length get their exact table (simulated at that
        length: common random numbers for all of them); longer runs are
        stitched (module notes).
    n_sequences : int
        Monte Carlo sequences.
    band_tol : float
        Relative level ``|c_k| <= band_tol c_0`` (plus two standard errors)
        below which lags are dropped in stitched runs.
    rng : seed or Generator, optional

    Raises
    ------
    InvalidParameterError
        A parameter outside its domain; or (when a run longer than
        ``max_length`` is asked for) the correlation has not decayed within
        a third of ``max_length``.

    Examples
    --------
    >>> from crlb.noise import ExGaussian, Gaussian
    >>> tab = CorrelationTable(Gaussian(1.0), ExGaussian(1.0, tau=5.0), alpha=0.5, rho=0.5,
    ...                        max_length=40, n_sequences=2000, rng=0)
    >>> tab.matrix(5).shape, tab.matrix(100).shape
    ((5, 5), (100, 100))
    >>> 0 < tab.band < 14
    True
    """

    def __init__(
        self,
        los: NoiseModel,
        nlos: NoiseModel,
        *,
        alpha: float,
        rho: float,
        max_length: int = 128,
        n_sequences: int = 20000,
        band_tol: float = 1e-3,
        rng=None,
    ) -> None:
        self.alpha, self.rho = _check_models(los, nlos, alpha, rho)
        self.max_length = integer("max_length", max_length, minimum=1)
        self.n_sequences = integer("n_sequences", n_sequences, minimum=2)
        self.band_tol = real("band_tol", band_tol, minimum=0.0)
        self.los, self.nlos = los, nlos
        self._gen = np.random.default_rng(rng)
        self._seqs: _Sequences | None = None
        self._cache: dict[int, ScoreCorrelation] = {}
        self._stationary: tuple[NDArray[np.float64], int] | None = None

    @property
    def exact(self) -> bool:
        """``c = g I``: independent (``rho = 0``) or known (``alpha`` 0 or 1) states."""
        return self.alpha in (0.0, 1.0) or self.rho == 0.0

    def correlation(self, n: int) -> ScoreCorrelation:
        """The :class:`ScoreCorrelation` of a run of ``n <= max_length`` readings."""
        n = integer("n", n, minimum=1)
        if n > self.max_length:
            raise InvalidParameterError(
                f"n must be <= max_length = {self.max_length} (use matrix() for longer runs), "
                f"got {n}",
                param="n",
            )
        if n not in self._cache:
            if self.exact:
                self._cache[n] = _exact(_independent(self.los, self.nlos, self.alpha), n)
            else:
                if self._seqs is None:
                    self._seqs = _Sequences(
                        self.los, self.nlos, self.alpha, self.rho, self.max_length,
                        self.n_sequences, self._gen,
                    )  # fmt: skip
                self._cache[n] = _gram(self._seqs.scores(n))
        return self._cache[n]

    def matrix(self, n: int) -> NDArray[np.float64]:
        """``c`` of a run of ``n`` readings [1/m^2], shape (n, n) (stitched beyond max_length)."""
        n = integer("n", n, minimum=1)
        if n <= self.max_length:
            return np.array(self.correlation(n).c)
        if self.exact:
            return _independent(self.los, self.nlos, self.alpha) * np.eye(n)
        stat, B, edge = self._band()
        tab = self.correlation(self.max_length).c
        t = np.arange(n)
        c = np.zeros((n, n))
        for k in range(B + 1):
            i = t[: n - k]
            d = np.minimum(i, n - 1 - (i + k))  # distance of the pair to the nearest end
            v = np.full(i.size, stat[k])
            near = d < edge
            v[near] = tab[d[near], d[near] + k]
            c[i, i + k] = v
            c[i + k, i] = v
        return c

    @property
    def band(self) -> int:
        """Band ``B`` [steps]: lags beyond it are dropped in stitched runs."""
        return 0 if self.exact else self._band()[1]

    @property
    def edge(self) -> int:
        """Edge depth ``E`` [steps]: ``rho^E <= band_tol``, where an end of a run still matters."""
        return 0 if self.exact else self._band()[2]

    def _band(self) -> tuple[NDArray[np.float64], int, int]:
        """Stationary lag values, band ``B`` and edge depth ``E`` (module notes)."""
        if self._stationary is None:
            L, rho = self.max_length, self.rho
            tol = max(self.band_tol, 1e-300)
            E = math.inf if rho == 1.0 else max(1, math.ceil(math.log(tol) / math.log(rho)))
            if 2 * E + 2 > L:
                raise InvalidParameterError(
                    f"a run longer than max_length = {L} needs an edge depth of {E} steps at "
                    f"each end (rho^E <= band_tol = {self.band_tol}); raise max_length above "
                    f"2 E + band",
                    param="max_length",
                )
            r = self.correlation(L)
            ks = np.arange(L - 2 * E)
            stat = np.array([r.c[np.arange(E, L - E - k), np.arange(E + k, L - E)].mean()
                             for k in ks])  # fmt: skip
            se = r.se[E, E + ks]
            small = np.abs(stat) <= self.band_tol * stat[0] + 2.0 * se
            B = int(np.argmax(small)) if small.any() else L
            if 2 * E + B + 1 > L:
                raise InvalidParameterError(
                    f"the score correlation (rho = {rho}) needs a band of {B} and edges of {E} "
                    f"steps, more than max_length = {L} allows; raise max_length",
                    param="max_length",
                )
            self._stationary = (stat, B, E)
        return self._stationary


def run_information(c: NDArray[np.float64], rows: NDArray[np.float64]) -> NDArray[np.float64]:
    r"""Fisher information ``sum_{t t'} c_{t t'} J_t^T J_{t'}`` of one link's run.

    Parameters
    ----------
    c : ndarray, shape (n, n)
        Score correlation of the run [1/m^2].
    rows : ndarray, shape (n, m)
        Gradient ``J_t`` of the true distance at step ``t`` with respect to
        ``m`` local coordinates of that step (e.g. both ends' x, y) [m/m].

    Returns
    -------
    ndarray, shape (n, m, n, m)
        ``out[t, i, t', j] = c_{t t'} J_t[i] J_{t'}[j]``; reshape to
        ``(n m, n m)`` for the block of the run's coordinates.

    Raises
    ------
    InvalidParameterError
        Shapes that do not match.

    Examples
    --------
    >>> F = run_information(2.0 * np.eye(2), np.array([[1.0, 0.0], [0.0, 1.0]]))
    >>> F.reshape(4, 4).diagonal().tolist()
    [2.0, 0.0, 0.0, 2.0]
    """
    c = np.asarray(c, dtype=float)
    J = np.asarray(rows, dtype=float)
    if c.ndim != 2 or c.shape[0] != c.shape[1] or J.ndim != 2 or J.shape[0] != c.shape[0]:
        raise InvalidParameterError(
            f"c must be (n, n) and rows (n, m), got {c.shape} and {J.shape}", param="rows"
        )
    return c[:, None, :, None] * J[:, :, None, None] * J[None, None, :, :]


def fixed_state_information(
    los: NoiseModel, nlos: NoiseModel, *, alpha: float, length: int, n_sequences=20000, rng=None
) -> tuple[float, float]:
    r"""Information of a run whose state is fixed but unknown, and its standard error.

    The ``rho -> 1`` limit: the run's readings have the product-mixture density
    ``alpha prod_t p_L(n_t) + (1 - alpha) prod_t p_N(n_t)``; with a geometry
    that does not change, the information about the distance is ``E[S^2]``,
    ``S = sum_t (w psi_L(n_t) + (1 - w) psi_N(n_t))`` with ``w`` the posterior
    LOS probability of the whole run (closed form, no recursion).

    Parameters
    ----------
    los, nlos : NoiseModel
        LOS and NLOS noise densities [m].
    alpha : float
        LOS probability of the run, in [0, 1].
    length : int
        Run length ``n``.
    n_sequences : int
        Monte Carlo runs.
    rng : seed or Generator, optional

    Returns
    -------
    (float, float)
        The information and its Monte Carlo standard error [1/m^2].

    Raises
    ------
    InvalidParameterError
        A parameter outside its domain.

    Examples
    --------
    >>> from crlb.noise import ExGaussian, Gaussian
    >>> info, se = fixed_state_information(Gaussian(1.0), ExGaussian(1.0, tau=5.0), alpha=0.5,
    ...                                    length=30, n_sequences=4000, rng=0)
    >>> bool(16.0 < info < 19.0)  # the genie's 30 (1 + g_N) / 2 = 17.5: the state is learnt
    True
    """
    alpha, _ = _check_models(los, nlos, alpha, 1.0)
    n = integer("length", length, minimum=1)
    M = integer("n_sequences", n_sequences, minimum=2)
    gen = np.random.default_rng(rng)
    is_los = gen.random(M) < alpha
    noise = np.where(is_los[:, None], los.sample((M, n), rng=gen), nlos.sample((M, n), rng=gen))
    with np.errstate(divide="ignore"):
        log_odds = (np.log(alpha) - np.log1p(-alpha)
                    + los.logpdf(noise).sum(axis=1) - nlos.logpdf(noise).sum(axis=1))  # fmt: skip
    w = 0.5 * (1.0 + np.tanh(0.5 * log_odds))  # the logistic function, without overflow
    S = w * los.score(noise).sum(axis=1) + (1.0 - w) * nlos.score(noise).sum(axis=1)
    return float(np.mean(S * S)), float(np.std(S * S) / math.sqrt(M))


def genie_information(los: NoiseModel, nlos: NoiseModel, *, alpha: float) -> float:
    r"""Per-step information when the states are known: ``alpha g_L + (1 - alpha) g_N``.

    An upper bound on ``c`` (in the PSD order, ``c <= genie I``) for every
    ``rho``: knowing the states can only add information.

    Parameters
    ----------
    los, nlos : NoiseModel
        LOS and NLOS noise densities [m].
    alpha : float
        LOS probability, in [0, 1].

    Returns
    -------
    float
        [1/m^2]

    Raises
    ------
    InvalidParameterError
        A parameter outside its domain.

    Examples
    --------
    >>> from crlb.noise import Gaussian
    >>> genie_information(Gaussian(1.0), Gaussian(2.0), alpha=0.5)
    0.625
    """
    alpha, _ = _check_models(los, nlos, alpha, 0.0)
    out = 0.0
    if alpha > 0.0:
        out += alpha * fisher_information(los)
    if alpha < 1.0:
        out += (1.0 - alpha) * fisher_information(nlos)
    return out
