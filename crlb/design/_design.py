r"""The design question: how many anchors, and what LOS fraction, for a target accuracy?

A planner describes a deployment (:class:`DesignProblem`: N agents uniform
in an ``L x L`` square, radius R, the LOS/NLOS noise, the LOS fraction
``alpha``) and a target RMSE; :func:`design` answers with the smallest
number of randomly placed anchors ``M`` that meets it, computed two ways:

1. **the anchor scaling law** (Theorem 2): new anchors add on average
   ``(rho M / 2) I`` to ``F_G``, so the bound is read off the eigenvalues of
   the agents' own ``F_G`` (fast; a bisection over M);
2. **exact bounds on random deployments**: a Monte Carlo over deployments
   through :func:`crlb.sweep.run_sweep`; the answer is the smallest M whose
   *upper* confidence limit meets the target.

Both use the separation principle (Theorem 1): for a given geometry every
bound is ``1/sqrt(g(alpha))`` times its value at ``g = 1``, so one Monte
Carlo over deployments serves every ``alpha`` (and every target and noise
model), and the feasible region over ``(alpha, M)`` costs no more than one
answer.

>>> from crlb.design import DesignProblem, design
>>> prob = DesignProblem(n_agents=12, size=100.0, radius=45.0, target=0.6, alpha=0.6)
>>> res = design(prob, replicates=40, seed=1, workers=1)
>>> res.feasible, res.law_anchors[0] <= res.exact_anchors[0]
(True, True)
>>> print(res.to_text().splitlines()[0])  # doctest: +ELLIPSIS
Answer (alpha = 0.6): M = ... anchors: in 90% of deployments the network RMSE bound ...

What must meet the target. Each deployment has a statistic of its agents'
RMSE bounds ``r_k = sqrt(tr [F^{-1}]_kk)`` [m] (``statistic``):

``"mean"``
    ``sqrt(tr F^{-1} / N)``, the network's RMS bound (the quantity Theorem 2
    predicts).
``"worst"``
    ``max_k r_k``.
``"q90"`` (any ``q<percent>``)
    the level met by 90% of the deployment's agents.

and the target must be met in a fraction ``reliability`` (default 90%) of
random deployments: the design statistic is the ``reliability`` quantile of
the per-deployment statistic. Its confidence interval inverts Wilson's
interval for the probability ``P(statistic <= v)``, so "the upper limit meets
the target" means exactly "Wilson's lower limit of the fraction of
deployments meeting the target is at least ``reliability``".

Why not the mean over deployments: it does not exist. An agent with exactly
two links at angle ``theta`` has ``tr F^{-1} = 2 / sin^2 theta``, and
``E[1/|sin theta|] = inf`` for any angle density positive at 0; every finite
M leaves such agents with positive probability, so the expected RMSE bound
is infinite, the sample mean is ruled by rare near-collinear deployments and
its Student-t interval undercovers (measured: 36% coverage for a nominal 95%,
batches of 25 deployments of N = 8 agents and M = 12 anchors, L = 100 m,
R = 50 m; the largest of 20000 deployments was 1657 m against a median of
0.84 m). Quantiles exist and have distribution-free intervals.

Non-localizable agents (too few links, or a component no anchor reaches)
have an infinite bound: ``"mean"`` and ``"worst"`` are then infinite, a
quantile is infinite when more than ``1 - q`` of the agents are not
localizable, and such a deployment misses the target. The fraction of
deployments with every agent localizable is reported alongside.
"""

from __future__ import annotations

import json
import math
import re
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from crlb._lib.jsonio import json_ready
from crlb._lib.validate import fraction, integer, positions_2d, positive
from crlb.bounds import position_bounds
from crlb.errors import InvalidParameterError
from crlb.information import los_nlos_information
from crlb.noise import ExGaussian, Gaussian, NoiseModel
from crlb.sweep import task as sweep_task

__all__ = [
    "DesignCurve",
    "DesignProblem",
    "DesignResult",
    "deployment_statistic",
    "design",
    "design_task",
    "exact_curve",
    "law_curve",
    "min_replicates",
    "parse_statistic",
    "plot_design",
    "plot_feasible_region",
    "search_many",
    "smallest_meeting",
    "summarize_bounds",
    "wilson_interval",
]

_TASK_VERSION = "design/1"
_Q_RE = re.compile(r"^q(\d+(?:\.\d*)?)$")


# ---------------------------------------------------------------------------
# The problem
# ---------------------------------------------------------------------------


def parse_statistic(statistic: str) -> tuple[str, float | None]:
    """``("mean", None)``, ``("worst", None)`` or ``("quantile", q)`` from ``"q90"`` etc.

    Raises
    ------
    InvalidParameterError
        Unknown name, or a quantile outside (0, 100) percent.

    Examples
    --------
    >>> parse_statistic("q90"), parse_statistic("mean")
    (('quantile', 0.9), ('mean', None))
    """
    if statistic in ("mean", "worst"):
        return statistic, None
    m = _Q_RE.match(statistic) if isinstance(statistic, str) else None
    if m is None:
        raise InvalidParameterError(
            f"statistic must be 'mean', 'worst' or a quantile 'q<percent>' such as 'q90', "
            f"got {statistic!r}"
        )
    q = float(m.group(1)) / 100.0
    if not 0 < q < 1:
        raise InvalidParameterError(
            f"statistic {statistic!r}: the quantile must be in (0, 100) percent, got {100 * q:g}"
        )
    return "quantile", q


def _positions(name: str, value: Any) -> tuple[tuple[float, float], ...] | None:
    return tuple((float(x), float(y)) for x, y in positions_2d(name, value)) or None


def _alpha(value: Any) -> float | tuple[float, ...]:
    if isinstance(value, (str, bytes, bool)):
        raise InvalidParameterError(f"alpha must be a number or a list in [0, 1], got {value!r}")
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise InvalidParameterError(
            f"alpha must be a number or a list in [0, 1], got {value!r}"
        ) from None
    if a.ndim > 1 or a.size == 0:
        raise InvalidParameterError(f"alpha must be a number or a 1-D list, got {value!r}")
    bad = np.flatnonzero(~(np.isfinite(a) & (a >= 0) & (a <= 1)).ravel())
    if bad.size:
        raise InvalidParameterError(f"alpha must be in [0, 1], got {float(a.ravel()[bad[0]])!r}")
    return float(a) if a.ndim == 0 else tuple(map(float, a))


@dataclass(frozen=True)
class DesignProblem:
    """A deployment to plan and the accuracy it must reach.

    Parameters
    ----------
    n_agents : int
        Number of agents N (uniform in the field, unless ``agent_positions``).
    size : float
        Side L of the square field [m] (see :meth:`from_density`).
    radius : float
        Communication radius R [m]: every pair within R measures its range.
    target : float
        Target RMSE bound [m] for ``statistic``.
    alpha : float or sequence of float
        LOS fraction(s) in [0, 1]; several give the feasible region.
    los, nlos : NoiseModel
        LOS and NLOS ranging noise [m] (default N(0, 1 m^2) and an ex-Gaussian
        with sigma = 1 m and mean excess delay tau = 5 m, as in the CLI).
    statistic : str
        Per deployment: ``"mean"``, ``"worst"`` or a quantile of the agents
        such as ``"q90"`` (module docstring).
    reliability : float
        Fraction of random deployments that must meet the target, in (0, 1).
    max_anchors : int
        Anchor budget: the largest M searched (beyond it the answer is
        "infeasible").
    anchors : array_like (M0, 2), optional
        Anchors already in place [m]; the answer counts the *new* anchors.
    agent_positions : array_like (N, 2), optional
        A given agent deployment [m] instead of uniform random agents (the
        Monte Carlo then randomizes the new anchors only).
    torus : bool
        Wrap the field into a torus (no boundary effects, as the law assumes).
    confidence : float
        Confidence level of every interval, in (0, 1).
    rho : float, optional
        Probability that a new anchor is within R of an agent, for the law;
        default the exact value (:func:`crlb.scaling.rho_square`, or
        :func:`crlb.scaling.rho_torus` on a torus).

    Raises
    ------
    InvalidParameterError
        A field outside its domain (the message names it).
    IrregularDensityError
        A noise model violates the assumptions of Theorem 1.
    """

    n_agents: int
    size: float
    radius: float
    target: float
    alpha: float | tuple[float, ...] = 0.5
    los: NoiseModel = field(default_factory=lambda: Gaussian(1.0))
    nlos: NoiseModel = field(default_factory=lambda: ExGaussian(1.0, 5.0))
    statistic: str = "mean"
    reliability: float = 0.9
    max_anchors: int = 1000
    anchors: Any = None
    agent_positions: Any = None
    torus: bool = False
    confidence: float = 0.95
    rho: float | None = None

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        set_(self, "n_agents", integer("n_agents", self.n_agents, minimum=1))
        set_(self, "size", positive("size [m]", self.size))
        set_(self, "radius", positive("radius [m]", self.radius))
        set_(self, "target", positive("target [m]", self.target))
        set_(self, "alpha", _alpha(self.alpha))
        for name in ("los", "nlos"):
            if not isinstance(getattr(self, name), NoiseModel):
                raise InvalidParameterError(
                    f"{name} must be a crlb.noise model, got {getattr(self, name)!r}"
                )
        parse_statistic(self.statistic)
        set_(self, "reliability", fraction("reliability", self.reliability, interval="(0, 1)"))
        set_(self, "max_anchors", integer("max_anchors", self.max_anchors, minimum=1))
        set_(self, "anchors", _positions("anchors", self.anchors))
        pos = _positions("agent_positions", self.agent_positions)
        if pos is not None and len(pos) != self.n_agents:
            raise InvalidParameterError(
                f"agent_positions has {len(pos)} positions but n_agents = {self.n_agents}"
            )
        set_(self, "agent_positions", pos)
        set_(self, "torus", bool(self.torus))
        set_(self, "confidence", fraction("confidence", self.confidence, interval="(0, 1)"))
        if self.rho is not None:
            set_(self, "rho", fraction("rho", self.rho, interval="(0, 1]"))
        self.g()  # validates the noise models

    @classmethod
    def from_density(cls, n_agents: int, density: float, **kw: Any) -> DesignProblem:
        """The problem with ``size = sqrt(n_agents / density)``, density in agents/m^2."""
        d = positive("density [1/m^2]", density)
        n = integer("n_agents", n_agents, minimum=1)
        return cls(n_agents=n_agents, size=math.sqrt(n / d), **kw)

    @property
    def alphas(self) -> NDArray[np.float64]:
        """The LOS fraction(s) as a 1-D array."""
        return np.atleast_1d(np.asarray(self.alpha, dtype=float))

    def g(self) -> NDArray[np.float64]:
        """Fisher information g(alpha) [1/m^2] of the LOS/NLOS mixture at each alpha."""
        return np.atleast_1d(los_nlos_information(self.alphas, self.los, self.nlos))

    def rho_value(self) -> tuple[float, str]:
        """``(rho, how)``: the law's probability that a new anchor is within R of an agent."""
        from crlb.scaling import rho_square, rho_torus

        if self.rho is not None:
            return self.rho, "given"
        if self.torus:
            return rho_torus(self.radius, self.size), "exact on the torus, rho_torus"
        return (
            rho_square(self.radius, self.size),
            "exact mean pair probability in the square, rho_square = pi r^2 - 8/3 r^3 + r^4/2",
        )

    def describe(self) -> str:
        """One line describing the deployment."""
        where = "torus" if self.torus else "square"
        agents = "given" if self.agent_positions else "uniform"
        extra = f", {len(self.anchors)} existing anchors" if self.anchors else ""
        return (
            f"N = {self.n_agents} agents ({agents}) in a {self.size:g} m x {self.size:g} m "
            f"{where}, R = {self.radius:g} m{extra}; LOS {self.los!r}, NLOS {self.nlos!r}"
        )


# ---------------------------------------------------------------------------
# The Monte Carlo task (run through crlb.sweep)
# ---------------------------------------------------------------------------


def _task_points(problem: DesignProblem) -> dict[str, Any]:
    """The grid parameters shared by every M (numbers, bools and JSON strings)."""
    return {
        "n_agents": problem.n_agents,
        "size": problem.size,
        "radius": problem.radius,
        "torus": problem.torus,
        "anchor_positions": json.dumps(problem.anchors) if problem.anchors else "",
        "agent_positions": json.dumps(problem.agent_positions) if problem.agent_positions else "",
    }


def _draw_agents(params: dict, rng: np.random.Generator) -> NDArray[np.float64]:
    if params["agent_positions"]:
        return np.asarray(json.loads(params["agent_positions"]), dtype=float)
    return rng.uniform(0.0, params["size"], size=(params["n_agents"], 2))


def _existing(params: dict) -> NDArray[np.float64]:
    raw = json.loads(params["anchor_positions"]) if params["anchor_positions"] else []
    return np.asarray(raw, dtype=float).reshape(-1, 2)


def _base_geometry(params: dict, agents: NDArray[np.float64], new: NDArray[np.float64]):
    """Dense F_G of one deployment (:func:`crlb.scaling.geometry_matrices`)."""
    from crlb.scaling import geometry_matrices

    B = np.vstack([_existing(params), new.reshape(-1, 2)])
    torus = params["size"] if params["torus"] else None
    return geometry_matrices(agents[None], B[None], params["radius"], torus=torus)[0]


@sweep_task("crlb.design:design_task")
def design_task(params: dict, rng: np.random.Generator) -> dict[str, NDArray[np.float64]]:
    """One random deployment: the per-agent MSE bound at g = 1 [m^2 * (1/m^2) = 1].

    Parameters
    ----------
    params : dict
        ``n_agents``, ``n_anchors`` (new, uniform), ``size`` [m], ``radius``
        [m], ``torus`` (bool), ``anchor_positions`` and ``agent_positions``
        (JSON lists of [x, y] or ``""``).
    rng : numpy.random.Generator
        Draws the agents (unless given) and then the new anchors, in this
        order: with the sweep's common random numbers the anchors of a
        deployment at ``M`` are the first ``M`` of those at ``M + 1``.

    Returns
    -------
    dict
        ``mse``: ``tr [F_G^{-1}]_kk`` for each agent (``inf`` where not
        localizable); divide by ``g`` for the bound in m^2.
    """
    agents = _draw_agents(params, rng)
    new = rng.uniform(0.0, params["size"], size=(int(params["n_anchors"]), 2))
    b = position_bounds(_base_geometry(params, agents, new), allow_singular=True)
    return {"mse": np.trace(b.covariance, axis1=1, axis2=2)}


design_task.sweep_parameters = (  # type: ignore[attr-defined]
    "n_agents",
    "n_anchors",
    "size",
    "radius",
    "torus",
    "anchor_positions",
    "agent_positions",
)


# ---------------------------------------------------------------------------
# Statistics with confidence intervals (unit g)
# ---------------------------------------------------------------------------


def _z(confidence: float) -> float:
    """Two-sided normal critical value (scipy.special, not the slow-to-import scipy.stats)."""
    from scipy.special import ndtri

    return float(ndtri(0.5 + 0.5 * confidence))


def wilson_interval(k: ArrayLike, n: int, confidence: float = 0.95):
    r"""Wilson's score interval for a binomial proportion ``k / n``.

    Parameters
    ----------
    k : int or array_like of int
        Successes (deployments meeting the target), ``0 <= k <= n``.
    n : int
        Trials (deployments).
    confidence : float
        Two-sided confidence level.

    Returns
    -------
    (lower, upper) : ndarrays shaped like ``k``
        :math:`\frac{\hat p + z^2/2n \mp z\sqrt{\hat p(1-\hat p)/n + z^2/4n^2}}{1 + z^2/n}`,
        exactly 0 at ``k = 0`` and 1 at ``k = n``.

    Examples
    --------
    >>> lo, hi = wilson_interval(9, 10)
    >>> round(float(lo), 4), round(float(hi), 4)
    (0.5958, 0.9821)
    """
    k = np.asarray(k, dtype=float)
    z2 = _z(confidence) ** 2
    p = k / n
    den = 1.0 + z2 / n
    center = (p + z2 / (2 * n)) / den
    half = math.sqrt(z2) * np.sqrt(p * (1 - p) / n + z2 / (4 * n * n)) / den
    lo = np.where(k <= 0, 0.0, np.clip(center - half, 0.0, 1.0))
    hi = np.where(k >= n, 1.0, np.clip(center + half, 0.0, 1.0))
    return lo, hi


def min_replicates(reliability: float, confidence: float = 0.95) -> int:
    """Fewest deployments whose Wilson lower limit can reach ``reliability``.

    With every one of ``n`` deployments meeting the target the lower limit is
    ``n / (n + z^2)``, so ``n >= reliability z^2 / (1 - reliability)``.

    Examples
    --------
    >>> min_replicates(0.9), min_replicates(0.5)
    (35, 4)
    """
    r = fraction("reliability", reliability, interval="(0, 1)")
    z2 = _z(fraction("confidence", confidence, interval="(0, 1)")) ** 2
    n = max(1, math.ceil(r * z2 / (1 - r) - 1e-9))
    while wilson_interval(n, n, confidence)[0] < r:  # guard the rounding of the bound
        n += 1
    return n


def deployment_statistic(mse: ArrayLike, statistic: str) -> NDArray[np.float64]:
    """The statistic of each deployment (row) of per-agent MSE bounds [u^2] -> [u].

    ``"mean"``: ``sqrt(mean_k mse_k)``; ``"worst"``: ``max_k sqrt(mse_k)``;
    ``"q<p>"``: the smallest ``sqrt(mse_k)`` met by a fraction ``p`` of the
    agents. ``inf`` entries (non-localizable agents) propagate.

    Examples
    --------
    >>> deployment_statistic([[1.0, 9.0], [4.0, 4.0]], "worst")
    array([3., 2.])
    """
    x = np.atleast_2d(np.asarray(mse, dtype=float))
    kind, q = parse_statistic(statistic)
    if kind == "mean":
        return np.sqrt(np.mean(x, axis=1))
    r = np.sqrt(x)
    if kind == "worst":
        return np.max(r, axis=1)
    j = max(0, math.ceil(q * x.shape[1] - 1e-9) - 1)
    return np.sort(r, axis=1)[:, j]


def _quantile_interval(s: NDArray[np.float64], reliability: float, confidence: float):
    """The reliability quantile of s and its interval from inverted Wilson intervals.

    ``upper`` is the k-th order statistic for the smallest k whose Wilson lower
    limit of ``k / D`` reaches ``reliability``: ``upper <= v`` exactly when
    ``Wilson_lower(#{s <= v} / D) >= reliability``; ``lower`` likewise with the
    Wilson upper limit (0 when even ``k = 0`` reaches it).
    """
    D = s.size
    srt = np.sort(s)
    value = float(srt[max(0, math.ceil(reliability * D - 1e-9) - 1)])
    k = np.arange(0, D + 1)
    lo_w, hi_w = wilson_interval(k, D, confidence)
    ext = np.concatenate([[0.0], srt])  # order statistic k (k = 0: below every sample)
    up_ok, lo_ok = lo_w >= reliability, hi_w >= reliability
    upper = float(ext[np.argmax(up_ok)]) if up_ok.any() else math.inf
    lower = float(ext[np.argmax(lo_ok)]) if lo_ok.any() else math.inf
    return value, lower, upper


def summarize_bounds(
    mse: ArrayLike, statistic: str, reliability: float = 0.9, confidence: float = 0.95
) -> dict[str, float]:
    """Design statistic of per-agent MSE bounds (D deployments x N agents) with its interval.

    Parameters
    ----------
    mse : array_like, shape (D, N)
        Per-agent MSE bounds (``inf`` where not localizable), any unit u^2.
    statistic : str
        ``"mean"``, ``"worst"`` or ``"q<percent>"`` (per deployment).
    reliability : float
        The quantile over deployments.
    confidence : float
        Confidence level of the intervals.

    Returns
    -------
    dict
        ``value``, ``lower``, ``upper`` [u]: the ``reliability`` quantile over
        deployments of :func:`deployment_statistic` and its interval;
        ``localizable`` (fraction of deployments with every agent
        localizable) and ``finite`` (with a finite statistic), each with
        ``_lower`` and ``_upper`` Wilson limits.

    Examples
    --------
    >>> s = summarize_bounds([[1.0, 1.0], [4.0, 4.0], [9.0, np.inf]], "mean", reliability=0.5)
    >>> s["value"], s["localizable"]
    (2.0, 0.6666666666666666)
    """
    x = np.asarray(mse, dtype=float)
    if x.ndim != 2 or x.size == 0:
        raise InvalidParameterError(f"mse must be a (deployments, agents) array, got {x.shape}")
    s = deployment_statistic(x, statistic)
    return _summary(s, np.isfinite(x).all(axis=1), reliability, confidence)


def _summary(s, localizable, reliability, confidence) -> dict[str, float]:
    D = s.size
    value, lower, upper = _quantile_interval(s, reliability, confidence)
    out = {"value": value, "lower": lower, "upper": upper}
    for name, flags in (("localizable", localizable), ("finite", np.isfinite(s))):
        k = int(np.sum(flags))
        lo, hi = wilson_interval(k, D, confidence)
        out.update({name: k / D, f"{name}_lower": float(lo), f"{name}_upper": float(hi)})
    return out


# ---------------------------------------------------------------------------
# Curves: the statistic vs M at g = 1, from the law and from exact bounds
# ---------------------------------------------------------------------------

_COLUMNS = (
    "value",
    "lower",
    "upper",
    "localizable",
    "localizable_lower",
    "localizable_upper",
    "finite",
    "finite_lower",
    "finite_upper",
)


@dataclass(frozen=True)
class DesignCurve:
    """The design statistic against the number of new anchors M, at g = 1.

    Divide the values by ``sqrt(g)`` for metres at another noise
    (separation principle).

    Attributes
    ----------
    method : {"law", "exact"}
    m : ndarray of int, shape (K,)
        Numbers of new anchors.
    value, lower, upper : ndarray, shape (K,)
        The ``reliability`` quantile over deployments and its confidence
        limits; for the law, over its base agent deployments.
    localizable, finite : ndarray, shape (K,)
        Fractions of deployments with every agent localizable, and with a
        finite statistic (``_lower``/``_upper``: Wilson limits).
    samples : ndarray, shape (K, D)
        The statistic of every deployment.
    reliability, confidence : float
    """

    method: str
    m: NDArray[np.int64]
    value: NDArray[np.float64]
    lower: NDArray[np.float64]
    upper: NDArray[np.float64]
    localizable: NDArray[np.float64]
    localizable_lower: NDArray[np.float64]
    localizable_upper: NDArray[np.float64]
    finite: NDArray[np.float64]
    finite_lower: NDArray[np.float64]
    finite_upper: NDArray[np.float64]
    samples: NDArray[np.float64]
    reliability: float
    confidence: float

    @property
    def n_deployments(self) -> int:
        return int(self.samples.shape[1])

    def index(self, m: int) -> int:
        idx = np.flatnonzero(self.m == m)
        if idx.size == 0:
            raise KeyError(f"M = {m} was not evaluated by the {self.method} curve")
        return int(idx[0])

    def at(self, m: int) -> dict[str, float]:
        """The row of M = ``m`` as a dict (KeyError if it was not evaluated)."""
        i = self.index(m)
        return {c: float(getattr(self, c)[i]) for c in _COLUMNS}

    def probability(self, m: int, threshold: float) -> tuple[float, float, float]:
        """Fraction of deployments at M = ``m`` with statistic <= ``threshold`` (g = 1 units),
        with its Wilson interval."""
        s = self.samples[self.index(m)]
        k = int(np.sum(s <= threshold))
        lo, hi = wilson_interval(k, s.size, self.confidence)
        return k / s.size, float(lo), float(hi)


def _curve(method: str, rows: dict[int, dict], samples: dict[int, NDArray], p) -> DesignCurve:
    ms = np.array(sorted(rows), dtype=np.int64)
    arr = {c: np.array([rows[m][c] for m in ms], dtype=float) for c in _COLUMNS}
    S = np.stack([samples[m] for m in ms]) if len(ms) else np.zeros((0, 1))
    return DesignCurve(
        method=method, m=ms, samples=S, reliability=p.reliability, confidence=p.confidence, **arr
    )


class _Law:
    """The anchor law on base agent deployments: per-agent MSE at any M by eigenvectors.

    For base ``F_G = V diag(lambda) V^T`` (the agents' links and any existing
    anchors) agent k's MSE with M new anchors is
    ``sum_i (V_{k,i}^2 + V_{N+k,i}^2) / (lambda_i + rho M / 2)``: the diagonal
    blocks of ``(F_G + rho M/2 I)^{-1}``, whose trace is Theorem 2's sum.
    """

    def __init__(self, problem: DesignProblem, n_base: int, seed: int) -> None:
        from crlb.sweep import unit_seed

        self.rho, self.rho_how = problem.rho_value()
        params = {**_task_points(problem), "n_anchors": 0}
        n_base = 1 if problem.agent_positions else n_base
        N = problem.n_agents
        self.F, self.lam, self.W = [], [], []
        for r in range(n_base):
            # the agents of Monte Carlo replicate r (common random numbers)
            rng = np.random.default_rng(unit_seed(params, r, seed=seed, common_random_numbers=True))
            F = _base_geometry(params, _draw_agents(params, rng), np.zeros((0, 2)))
            lam, V = np.linalg.eigh(F)
            self.F.append(F)
            self.lam.append(np.maximum(lam, 0.0))  # round-off below 0 on the null space
            self.W.append(V[:N] ** 2 + V[N:] ** 2)
        self.n_base = n_base

    def mse(self, m: int) -> NDArray[np.float64]:
        """(n_base, N) per-agent MSE at g = 1 with m new anchors."""
        c = 0.5 * self.rho * m
        if c == 0:  # no new anchors: the exact bound of the base network
            return np.stack(
                [
                    np.trace(position_bounds(F, allow_singular=True).covariance, axis1=1, axis2=2)
                    for F in self.F
                ]
            )
        return np.stack([W @ (1.0 / (lam + c)) for W, lam in zip(self.W, self.lam)])

    def trace(self, m: ArrayLike) -> NDArray[np.float64]:
        """(n_base, len(m)) Theorem 2's trace at g = 1 (valid for m > 0)."""
        c = 0.5 * self.rho * np.atleast_1d(np.asarray(m, dtype=float))
        return np.stack([np.sum(1.0 / (lam[None, :] + c[:, None]), axis=1) for lam in self.lam])


class _Exact:
    """Exact per-agent bounds on random deployments at each M, cached, via crlb.sweep."""

    def __init__(self, problem: DesignProblem, replicates: int, seed: int, sweep_kw: dict) -> None:
        self.problem, self.replicates, self.seed, self.kw = problem, replicates, seed, sweep_kw
        self.cache: dict[int, NDArray[np.float64]] = {}

    def mse(self, ms: Sequence[int]) -> dict[int, NDArray[np.float64]]:
        from crlb.sweep import run_sweep

        todo = sorted({int(m) for m in ms} - set(self.cache))
        if todo:
            base = _task_points(self.problem)
            ds = run_sweep(
                design_task,
                [{**base, "n_anchors": m} for m in todo],
                replicates=self.replicates,
                seed=self.seed,
                dims={"mse": ("agent",)},
                common_random_numbers=True,
                version=_TASK_VERSION,
                **self.kw,
            )
            vals = ds["mse"].values  # (point, replicate, agent)
            for i, m in enumerate(todo):
                self.cache[m] = vals[i]
        return {int(m): self.cache[int(m)] for m in ms}


class _Rows:
    """Summaries (and per-deployment samples) of one method, evaluated on demand per M."""

    def __init__(self, problem: DesignProblem, mse_of: Callable[[int], NDArray]) -> None:
        self.p, self.mse_of = problem, mse_of
        self.rows: dict[int, dict[str, float]] = {}
        self.samples: dict[int, NDArray[np.float64]] = {}

    def __call__(self, m: int) -> dict[str, float]:
        if m not in self.rows:
            x = self.mse_of(m)
            s = deployment_statistic(x, self.p.statistic)
            self.samples[m] = s
            loc = np.isfinite(x).all(axis=1)
            self.rows[m] = _summary(s, loc, self.p.reliability, self.p.confidence)
        return self.rows[m]

    def curve(self, method: str) -> DesignCurve:
        return _curve(method, self.rows, self.samples, self.p)


def _check_replicates(problem: DesignProblem, replicates: Any) -> int:
    n = integer("replicates", replicates, minimum=2)
    need = min_replicates(problem.reliability, problem.confidence)
    if n < need:
        raise InvalidParameterError(
            f"replicates={n} cannot certify reliability {problem.reliability:g} at "
            f"{100 * problem.confidence:g}% confidence: even if every deployment met the target, "
            f"Wilson's lower limit would be below {problem.reliability:g}; use replicates >= {need}"
        )
    return n


def law_curve(
    problem: DesignProblem, m: ArrayLike, *, n_base: int = 16, seed: int = 0
) -> DesignCurve:
    """The scaling law's design statistic at g = 1 for each M in ``m``.

    The base agent deployments are those of Monte Carlo replicates
    ``0..n_base-1`` of :func:`exact_curve` with the same seed (one when the
    agent positions are given).
    """
    law = _Law(problem, integer("n_base", n_base, minimum=1), seed)
    rows = _Rows(problem, law.mse)
    for k in np.atleast_1d(m):
        rows(int(k))
    return rows.curve("law")


def exact_curve(
    problem: DesignProblem,
    m: ArrayLike,
    *,
    replicates: int = 200,
    seed: int = 0,
    **sweep_kw: Any,
) -> DesignCurve:
    """Exact design statistic at g = 1 for each M in ``m``, from random deployments.

    ``sweep_kw`` go to :func:`crlb.sweep.run_sweep` (``workers``, ``store``,
    ``scheduler``, ``quiet``, ...).
    """
    sweep_kw.setdefault("quiet", True)
    ex = _Exact(problem, _check_replicates(problem, replicates), seed, sweep_kw)
    ms = [int(k) for k in np.atleast_1d(m)]
    mse = ex.mse(ms)
    rows = _Rows(problem, mse.__getitem__)
    for k in ms:
        rows(k)
    return rows.curve("exact")


# ---------------------------------------------------------------------------
# Searching M
# ---------------------------------------------------------------------------


def _search(lo: int, hi: int, start: int):
    """:func:`smallest_meeting` as a generator: yields M, receives ``pred(M)``, returns M."""
    start = min(max(start, lo), hi)
    if (yield start):
        good, bad, step = start, lo - 1, 1
        while good - step >= lo:
            if not (yield good - step):
                bad = good - step
                break
            good, step = good - step, 2 * step
    else:
        bad, step = start, max(1, start)
        while True:
            cand = min(bad + step, hi)
            if (yield cand):
                good = cand
                break
            if cand == hi:
                return None
            bad, step = cand, 2 * step
    while good - bad > 1:
        mid = (good + bad) // 2
        if (yield mid):
            good = mid
        else:
            bad = mid
    return good


def search_many(
    preds: Sequence[Callable[[int], bool]],
    starts: Sequence[int],
    lo: int,
    hi: int,
    prefetch: Callable[[list[int]], Any] | None = None,
) -> list[int | None]:
    """Run several :func:`smallest_meeting` searches in lockstep.

    Each round collects the M that every unfinished search asks for and
    calls ``prefetch`` on them once (e.g. one parallel Monte Carlo sweep for
    all of them) before the predicates are evaluated: about ``2 log2`` rounds
    in all instead of one sweep per evaluation.

    Examples
    --------
    >>> search_many([lambda m: m >= 7, lambda m: m >= 30], [10, 10], 0, 100)
    [7, 30]
    """
    gens = [_search(lo, hi, s) for s in starts]
    out: list[int | None] = [None] * len(gens)
    pending = {i: next(g) for i, g in enumerate(gens)}
    while pending:
        if prefetch is not None:
            prefetch(sorted(set(pending.values())))
        for i, m in list(pending.items()):
            try:
                pending[i] = gens[i].send(bool(preds[i](m)))
            except StopIteration as stop:
                out[i] = stop.value
                del pending[i]
    return out


def smallest_meeting(pred: Callable[[int], bool], lo: int, hi: int, start: int) -> int | None:
    """Smallest integer M in [lo, hi] with ``pred(M)``, for a non-decreasing predicate.

    Gallops from ``start`` (a guess) to bracket the change, then bisects:
    ``O(log |answer - start|)`` evaluations. Returns None if ``pred(hi)`` is False.

    Examples
    --------
    >>> smallest_meeting(lambda m: m * m >= 50, 0, 100, start=3)
    8
    """
    return search_many([pred], [start], lo, hi)[0]


# ---------------------------------------------------------------------------
# The answer
# ---------------------------------------------------------------------------


@dataclass(frozen=True)
class DesignResult:
    """The answer of :func:`design`, per alpha, from the law and from exact bounds.

    Attributes
    ----------
    problem : DesignProblem
    alpha, g : tuple of float
        LOS fractions and their Fisher information [1/m^2].
    rho : float
        Probability that a new anchor is within R of an agent (law); ``rho_how``
        says which formula.
    law_anchors : tuple of (int or None)
        Smallest M whose law statistic meets the target (None: not within
        ``max_anchors``).
    exact_anchors : tuple of (int or None)
        Smallest M whose upper confidence limit meets the target: the answer.
    exact_point_anchors, exact_lower_anchors : tuple of (int or None)
        The same with the point estimate and with the lower limit: for M in
        ``[exact_lower_anchors, exact_anchors - 1]`` the target is inside the
        confidence interval (ambiguous at this number of deployments).
    law, exact : DesignCurve or None
        The curves at g = 1 (exact: every M evaluated).
    feasible : bool
        The target is reachable within the budget at every alpha.
    reason : str
        Why (or why not), in words.
    per_alpha_feasible : tuple of bool
    alpha_min : float or None
        The smallest alpha at which ``max_anchors`` anchors suffice (by the
        exact upper limit when run, else the law); None when no alpha does or
        M = ``max_anchors`` was not evaluated (every alpha feasible below it).
    settings : dict
        Method, replicates, base deployments, seed.
    """

    problem: DesignProblem
    alpha: tuple
    g: tuple
    rho: float
    rho_how: str
    law_anchors: tuple
    exact_anchors: tuple
    exact_point_anchors: tuple
    exact_lower_anchors: tuple
    law: DesignCurve
    exact: DesignCurve | None
    feasible: bool
    reason: str
    per_alpha_feasible: tuple
    alpha_min: float | None
    settings: dict

    @property
    def n_anchors(self) -> int | None:
        """The answer at the first alpha: exact (conservative) if run, else the law's."""
        return self.exact_anchors[0] if self.exact is not None else self.law_anchors[0]

    def statistic(self, method: str, i: int, m: int | None) -> dict[str, float] | None:
        """The design statistic [m] of ``method`` at alpha index ``i`` and M = ``m``.

        Also ``p_meet`` (with ``p_meet_lower``, ``p_meet_upper``): the fraction of
        deployments meeting the target. None if that M was not evaluated.
        """
        curve = self.law if method == "law" else self.exact
        if curve is None or m is None or m not in curve.m:
            return None
        row = curve.at(m)
        s = 1.0 / math.sqrt(self.g[i])
        for k in ("value", "lower", "upper"):
            row[k] *= s
        p, lo, hi = curve.probability(m, self.problem.target * math.sqrt(self.g[i]))
        row.update(p_meet=p, p_meet_lower=lo, p_meet_upper=hi)
        return row

    def to_dict(self) -> dict:
        """JSON-ready summary: inf and NaN become None."""
        p = self.problem
        rows = []
        for i, a in enumerate(self.alpha):
            exact = None
            if self.exact is not None:
                exact = {
                    "n_anchors": self.exact_anchors[i],
                    "n_anchors_point_estimate": self.exact_point_anchors[i],
                    "ambiguous_from": self.exact_lower_anchors[i],
                    "statistic": self.statistic("exact", i, self.exact_anchors[i]),
                    "gap_anchors": _gap(self.exact_anchors[i], self.law_anchors[i]),
                }
            rows.append(
                {
                    "alpha": a,
                    "g": self.g[i],
                    "feasible": self.per_alpha_feasible[i],
                    "law": {
                        "n_anchors": self.law_anchors[i],
                        "statistic": self.statistic("law", i, self.law_anchors[i]),
                    },
                    "exact": exact,
                }
            )
        curves = {}
        for c in (self.law, self.exact):
            if c is not None:
                curves[c.method] = {
                    "m": c.m.tolist(),
                    "value_g1": c.value.tolist(),
                    "lower_g1": c.lower.tolist(),
                    "upper_g1": c.upper.tolist(),
                    "localizable": c.localizable.tolist(),
                    "n_deployments": c.n_deployments,
                }
        out = {
            "problem": {
                "n_agents": p.n_agents,
                "size_m": p.size,
                "radius_m": p.radius,
                "target_m": p.target,
                "statistic": p.statistic,
                "reliability": p.reliability,
                "los": repr(p.los),
                "nlos": repr(p.nlos),
                "max_anchors": p.max_anchors,
                "existing_anchors": len(p.anchors or ()),
                "agent_positions_given": p.agent_positions is not None,
                "torus": p.torus,
                "confidence": p.confidence,
            },
            "rho": self.rho,
            "rho_how": self.rho_how,
            "answer": self.n_anchors,
            "feasible": self.feasible,
            "reason": self.reason,
            "alpha_min": self.alpha_min,
            "per_alpha": rows,
            "curves": curves,
            "settings": self.settings,
        }
        return json_ready(out)

    def to_text(self) -> str:
        """A short report: the answer, both methods side by side, the CI, the gap, assumptions."""
        p = self.problem
        name = _stat_name(p.statistic)
        conf = f"{100 * p.confidence:g}%"
        rel = f"{100 * p.reliability:g}%"
        lines = []
        if self.exact is not None:
            m = self.exact_anchors[0]
            s = self.statistic("exact", 0, m)
            if s is None:
                lines.append(f"Answer (alpha = {self.alpha[0]:g}): infeasible within the budget.")
            else:
                lines.append(
                    f"Answer (alpha = {self.alpha[0]:g}): M = {m} anchors: in {rel} of deployments "
                    f"the {name} is at most {s['value']:.3g} m [{s['lower']:.3g}, "
                    f"{s['upper']:.3g}] ({conf} CI, {self.exact.n_deployments} deployments); "
                    f"{100 * s['p_meet']:.1f}% [{100 * s['p_meet_lower']:.1f}, "
                    f"{100 * s['p_meet_upper']:.1f}] of deployments meet {p.target:g} m."
                )
        else:
            m = self.law_anchors[0]
            lines.append(
                f"Answer by the scaling law (alpha = {self.alpha[0]:g}): "
                + ("infeasible within the budget." if m is None else f"M = {m} anchors.")
            )
        lines.append(f"Deployment: {p.describe()}.")
        lines.append(
            f"Target: the {name} <= {p.target:g} m in {rel} of random deployments; budget "
            f"{p.max_anchors} new anchors; rho = {self.rho:.4g} ({self.rho_how})."
        )
        head = f"{'alpha':>6} {'g [1/m^2]':>10} {'law M':>6} {'law [m]':>8}"
        if self.exact is not None:
            head += f" {'exact M':>8} {'exact [m] (' + conf + ' CI)':>26} {'meet':>6} {'gap':>5}"
            head += "  ambiguous"
        lines.append(head)
        for i, a in enumerate(self.alpha):
            lm = self.law_anchors[i]
            ls = self.statistic("law", i, lm)
            row = f"{a:>6.3g} {self.g[i]:>10.4g} {_fmt_m(lm):>6} {_fmt_v(ls):>8}"
            if self.exact is not None:
                em = self.exact_anchors[i]
                es = self.statistic("exact", i, em)
                ci = (
                    "-"
                    if es is None
                    else f"{es['value']:.3g} [{es['lower']:.3g}, {es['upper']:.3g}]"
                )
                meet = "-" if es is None else f"{100 * es['p_meet']:.0f}%"
                lo = self.exact_lower_anchors[i]
                amb = "-" if lo is None or em is None or lo >= em else f"M in {lo}..{em - 1}"
                row += f" {_fmt_m(em):>8} {ci:>26} {meet:>6} {_fmt_gap(_gap(em, lm)):>5}  {amb}"
            lines.append(row)
        lines.append(f"Feasible: {self.feasible}. {self.reason}")
        lines.append("Assumptions: " + _assumptions(p, self.settings))
        return "\n".join(lines)


def _gap(a, b):
    return None if a is None or b is None else int(a) - int(b)


def _fmt_m(m):
    return "none" if m is None else str(m)


def _fmt_v(s):
    return "-" if s is None else f"{s['value']:.3g}"


def _fmt_gap(g):
    return "-" if g is None else f"{g:+d}"


def _stat_name(statistic: str) -> str:
    kind, q = parse_statistic(statistic)
    if kind == "mean":
        return "network RMSE bound sqrt(tr F^-1 / N)"
    if kind == "worst":
        return "worst agent's RMSE bound"
    return f"{100 * q:g}th-percentile agent RMSE bound"


def _assumptions(p: DesignProblem, settings: dict) -> str:
    parts = [
        "unbiased estimators (CRLB); i.i.d. link noise, so F = g(alpha) F_G (Theorem 1) and "
        "every bound scales as 1/sqrt(g); new anchors uniform in the field",
        f"law: F_G of the agents' own links{' and the existing anchors' if p.anchors else ''} "
        f"on {settings.get('n_base')} agent deployment(s) (the Monte Carlo's first ones), each "
        "agent's MSE from the diagonal blocks of (F_G + rho M/2 I)^-1 / g (Theorem 2's trace, "
        "per agent; a singular F_G is allowed)",
    ]
    if settings.get("replicates"):
        parts.append(
            f"exact: {settings['replicates']} deployments per M through crlb.sweep (seed "
            f"{settings['seed']}; common random numbers nest the anchor sets across M, so every "
            "deployment's bound falls with M and the search is exact); the answer is the "
            "smallest M whose upper confidence limit meets the target"
        )
    parts.append("a non-localizable agent has an infinite bound and misses the target")
    return "; ".join(parts) + "."


def _alpha_min(problem: DesignProblem, needed_g: float) -> float | None:
    """Smallest alpha in [0, 1] with g(alpha) >= needed_g (None if no alpha reaches it)."""
    from scipy.optimize import brentq

    grid = np.linspace(0.0, 1.0, 401)
    gv = np.atleast_1d(los_nlos_information(grid, problem.los, problem.nlos))
    ok = gv >= needed_g
    if not ok.any():
        return None
    j = int(np.argmax(ok))
    if j == 0:
        return 0.0

    def f(a: float) -> float:
        return float(los_nlos_information(a, problem.los, problem.nlos)) - needed_g

    return float(brentq(f, grid[j - 1], grid[j], xtol=1e-12))


def design(
    problem: DesignProblem,
    *,
    method: str = "both",
    replicates: int = 200,
    n_base: int = 16,
    seed: int = 0,
    extra_m: Sequence[int] = (),
    **sweep_kw: Any,
) -> DesignResult:
    """Answer the design question: the smallest number of new anchors meeting the target.

    Parameters
    ----------
    problem : DesignProblem
    method : {"both", "law"}
        ``"law"`` skips the Monte Carlo (fast).
    replicates : int
        Random deployments per evaluated M; at least :func:`min_replicates`
        (35 for reliability 0.9 at 95% confidence).
    n_base : int
        Agent deployments on which the law is evaluated (the first
        ``n_base`` Monte Carlo deployments; one when agent positions are given).
    seed : int
        Root seed of the sweep and of the law's base deployments.
    extra_m : sequence of int
        More M values to evaluate exactly (for curves and contour plots).
    **sweep_kw
        Passed to :func:`crlb.sweep.run_sweep`: ``workers``, ``store``,
        ``scheduler``, ``chunk_size``, ``quiet`` (default True).

    Returns
    -------
    DesignResult
        Infeasibility is an answer (``feasible=False`` and a ``reason``), not
        an exception.

    Raises
    ------
    InvalidParameterError
        Bad arguments, or too few replicates to certify the reliability.

    Notes
    -----
    Law: for each base deployment with ``F_G = V diag(lambda) V^T`` the law
    gives agent k the MSE
    :math:`\\frac1g \\sum_i (V_{ki}^2 + V_{N+k,i}^2)/(\\lambda_i + \\rho M/2)`,
    which sums over agents to Theorem 2's trace and falls with M; the design
    statistic over the base deployments is bisected in M.

    Exact: per-agent bounds of ``replicates`` random deployments per M
    (:func:`design_task` through :func:`crlb.sweep.run_sweep` with common
    random numbers, so deployment ``r`` at M + 1 is deployment ``r`` at M plus
    one anchor). Every deployment's statistic is then non-increasing in M, so
    the count of deployments meeting the target, and with it the point
    estimate and both Wilson limits, are monotone in M: the galloping search
    from the law's answer followed by bisection finds the exact smallest M
    for each; the searches of every alpha and level run in lockstep
    (:func:`search_many`), one sweep per round. Every ``alpha`` reuses the
    same bounds (separation principle: the target at ``alpha`` is
    ``target * sqrt(g(alpha))`` at g = 1).
    """
    if method not in ("both", "law"):
        raise InvalidParameterError(f"method must be 'both' or 'law', got {method!r}")
    seed = integer("seed", seed, minimum=0)
    n_base = integer("n_base", n_base, minimum=1)
    p = problem
    run_exact = method == "both"
    if run_exact:
        replicates = _check_replicates(p, replicates)
    extra = [integer("extra_m", m, minimum=0) for m in extra_m]
    sweep_kw.setdefault("quiet", True)
    gs = p.g()
    targets = p.target * np.sqrt(gs)  # the target at g = 1, per alpha
    lo_m, hi = (0 if p.anchors else 1), p.max_anchors
    law = _Law(p, n_base, seed)
    law_row = _Rows(p, law.mse)

    def meets(rows: _Rows, tg: float, level: str) -> Callable[[int], bool]:
        return lambda m: rows(m)[level] <= tg

    law_ans = search_many(
        [meets(law_row, tg, "value") for tg in targets], [max(lo_m, 1)] * len(targets), lo_m, hi
    )
    ex_ans, ex_point, ex_lower = [], [], []
    exact_row = None
    if run_exact:
        ex = _Exact(p, replicates, seed, sweep_kw)
        exact_row = _Rows(p, lambda m: ex.mse([m])[m])
        if extra:
            ex.mse(extra)  # one sweep for all of them
            for m in extra:
                exact_row(m)
        levels = ("upper", "value", "lower")
        preds = [meets(exact_row, tg, level) for tg in targets for level in levels]
        starts = [hi if lm is None else lm for lm in law_ans for _ in levels]
        found = search_many(preds, starts, lo_m, hi, prefetch=ex.mse)
        ex_ans, ex_point, ex_lower = found[0::3], found[1::3], found[2::3]
    # the law's curve for plots: every M evaluated, and a grid up to twice the largest answer
    answers = [m for m in (*law_ans, *ex_ans) if m is not None]
    evaluated = list(exact_row.rows) if exact_row is not None else []
    top = min(p.max_anchors, max([2 * max(answers, default=10), *evaluated, 10]))
    grid = np.r_[np.arange(lo_m, min(top, 60) + 1), np.geomspace(max(lo_m, 1), top, 60).round()]
    for m in (*np.unique(grid).astype(int), *evaluated):
        law_row(int(m))

    answer = ex_ans if run_exact else law_ans
    per_ok = [m is not None for m in answer]
    top_rows = exact_row.rows if run_exact else law_row.rows
    top_row = top_rows.get(p.max_anchors)
    reasons = [
        _why_not(p, a, gs[i], law_row(p.max_anchors), top_row if run_exact else None)
        for i, a in enumerate(p.alphas)
        if not per_ok[i]
    ]
    alpha_min = None
    if top_row is not None and math.isfinite(top_row["upper" if run_exact else "value"]):
        alpha_min = _alpha_min(p, (top_row["upper" if run_exact else "value"] / p.target) ** 2)
    feasible = all(per_ok)
    if feasible:
        reason = "The target is met within the budget at every alpha."
    else:
        reason = " ".join(reasons)
        if alpha_min is not None:
            reason += f" With {p.max_anchors} anchors the target needs alpha >= {alpha_min:.3g}."
        elif top_row is not None:
            reason += f" No alpha in [0, 1] meets the target with {p.max_anchors} anchors."
    settings = {
        "method": method,
        "replicates": replicates if run_exact else None,
        "n_base": law.n_base,
        "seed": seed,
        "reliability": p.reliability,
        "confidence": p.confidence,
    }
    none = (None,) * len(gs)
    return DesignResult(
        problem=p,
        alpha=tuple(map(float, p.alphas)),
        g=tuple(map(float, gs)),
        rho=law.rho,
        rho_how=law.rho_how,
        law_anchors=tuple(law_ans),
        exact_anchors=tuple(ex_ans) if run_exact else none,
        exact_point_anchors=tuple(ex_point) if run_exact else none,
        exact_lower_anchors=tuple(ex_lower) if run_exact else none,
        law=law_row.curve("law"),
        exact=exact_row.curve("exact") if run_exact else None,
        feasible=feasible,
        reason=reason,
        per_alpha_feasible=tuple(per_ok),
        alpha_min=alpha_min,
        settings=settings,
    )


def _why_not(p: DesignProblem, alpha: float, g: float, law_row: dict, exact_row) -> str:
    """A sentence saying why alpha cannot meet the target within the budget."""
    s = 1.0 / math.sqrt(g)
    name = _stat_name(p.statistic)
    M = p.max_anchors
    if exact_row is None:
        return (
            f"alpha = {alpha:g}: even {M} anchors give a law {name} of "
            f"{law_row['value'] * s:.3g} m > {p.target:g} m."
        )
    if exact_row["finite_lower"] < p.reliability:
        rho, _ = p.rho_value()
        neighbours = rho * (p.n_agents - 1 + M + len(p.anchors or ()))
        return (
            f"alpha = {alpha:g}: even with {M} anchors the {name} is finite (enough agents "
            f"localizable) in only {100 * exact_row['finite']:.1f}% of deployments (each agent "
            f"has on average {neighbours:.2g} nodes within R = {p.radius:g} m): the radius is "
            "too small, or the budget too low, for the agents to link."
        )
    if exact_row["value"] * s <= p.target:
        return (
            f"alpha = {alpha:g}: at M = {M} the {name} is {exact_row['value'] * s:.3g} m "
            f"[{exact_row['lower'] * s:.3g}, {exact_row['upper'] * s:.3g}]: the target is inside "
            "the confidence interval, so more replicates may decide."
        )
    return (
        f"alpha = {alpha:g}: even {M} anchors give an exact {name} of "
        f"{exact_row['value'] * s:.3g} m > {p.target:g} m (law: {law_row['value'] * s:.3g} m)."
    )


# ---------------------------------------------------------------------------
# Plots
# ---------------------------------------------------------------------------


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def plot_design(result: DesignResult, path: str | Path | None = None, *, max_alphas: int = 4):
    """Statistic vs M: the law's curve, exact points with CI bars, the target and the answer.

    One colour per alpha (at most ``max_alphas``, evenly chosen). Writes
    ``path`` if given (format from the suffix); returns the figure.
    """
    plt = _pyplot()
    p = result.problem
    fig, ax = plt.subplots(figsize=(6.0, 4.2))
    n = min(max_alphas, len(result.alpha))
    idx = np.unique(np.linspace(0, len(result.alpha) - 1, n).round()).astype(int)
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    law = result.law
    pos = (law.m > 0) & np.isfinite(law.value)
    for c, i in enumerate(idx):
        col = colors[c % len(colors)]
        s = 1.0 / math.sqrt(result.g[i])
        ax.plot(law.m[pos], law.value[pos] * s, "-", color=col, lw=1.3,
                label=f"law, alpha = {result.alpha[i]:g}")  # fmt: skip
        e = result.exact
        if e is not None:
            fin = np.isfinite(e.value) & (e.m > 0)
            v, lo, up = e.value[fin], e.lower[fin], e.upper[fin]
            up = np.where(np.isfinite(up), up, v)  # an uncertifiable limit: no bar
            err = np.vstack([v - lo, up - v]) * s
            label = f"exact, {e.n_deployments} deployments ({100 * p.confidence:g}% CI)"
            ax.errorbar(e.m[fin], v * s, yerr=err, fmt="o", ms=3.5, color=col, capsize=2,
                        label=label if c == 0 else None)  # fmt: skip
        m = result.exact_anchors[i] if e is not None else result.law_anchors[i]
        if m is not None:
            ax.axvline(m, color=col, ls=":", lw=1.0)
            ax.annotate(f"M = {m}", (m, p.target), textcoords="offset points",
                        xytext=(4, 6 + 11 * c), color=col, fontsize=8)  # fmt: skip
    ax.axhline(p.target, color="k", ls="--", lw=1.0, label=f"target {p.target:g} m")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("number of new anchors M")
    ax.set_ylabel(f"{_stat_name(p.statistic)} [m]", fontsize=8)
    ax.set_title(
        f"{100 * p.reliability:g}% of deployments; N = {p.n_agents}, L = {p.size:g} m, "
        f"R = {p.radius:g} m",
        fontsize=9,
    )
    ax.legend(fontsize=7)
    ax.grid(True, which="both", alpha=0.3)
    if path is not None:
        fig.savefig(path, dpi=130, bbox_inches="tight")
    return fig


def plot_feasible_region(
    result: DesignResult, path: str | Path | None = None, *, n_alpha: int = 101
):
    """The feasible region over (alpha, M): smallest M vs alpha, and a contour of the statistic.

    Left: the smallest M meeting the target against alpha, from the law (line,
    every alpha by the separation principle), the exact answers at the
    problem's alphas (squares; bars down to the ambiguous range) and, between
    them, the smallest evaluated M whose upper limit meets the target (steps).
    Right: the exact upper limit over ``(alpha, M)`` at the evaluated Ms (each
    column is the g = 1 curve over ``sqrt(g(alpha))``) with the target contour
    (white; M above it is feasible) and the law's (red, dashed). Returns the figure.
    """
    from matplotlib.colors import LogNorm

    plt = _pyplot()
    p = result.problem
    lo_a, hi_a = (0.0, 1.0) if len(result.alpha) == 1 else (min(result.alpha), max(result.alpha))
    A = np.linspace(lo_a, hi_a, n_alpha)
    g = np.atleast_1d(los_nlos_information(A, p.los, p.nlos))
    tg = p.target * np.sqrt(g)
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10.5, 4.2))
    law = result.law
    pos = (law.m > 0) & np.isfinite(law.value)

    def first_meeting(values: NDArray[np.float64], ms: NDArray[np.int64]) -> NDArray[np.float64]:
        ok = values[None, :] <= tg[:, None]
        return np.where(ok.any(axis=1), ms[np.argmax(ok, axis=1)], np.nan)

    ax1.plot(A, first_meeting(law.value[pos], law.m[pos]), "-", label="scaling law")
    e = result.exact
    if e is not None:
        ax1.step(A, first_meeting(e.upper, e.m), where="mid", color="0.5", lw=0.8,
                 label="exact, smallest evaluated M")  # fmt: skip
        ea = np.array([np.nan if m is None else m for m in result.exact_anchors], dtype=float)
        el = np.array([np.nan if m is None else m for m in result.exact_lower_anchors], float)
        ax1.errorbar(result.alpha, ea, yerr=[np.nan_to_num(ea - el), np.zeros_like(ea)], fmt="s",
                     capsize=3, label="exact answer (bar: ambiguous)")  # fmt: skip
    ax1.set_xlabel("LOS fraction alpha")
    ax1.set_ylabel("smallest M meeting the target")
    ax1.set_yscale("log")
    ax1.set_title(
        f"{_stat_name(p.statistic)} <= {p.target:g} m in {100 * p.reliability:g}% of deployments",
        fontsize=8,
    )
    ax1.legend(fontsize=7)
    ax1.grid(True, which="both", alpha=0.3)

    src, col = (e, e.upper) if e is not None and len(e.m) >= 2 else (law, law.value)
    keep = (src.m > 0) & np.isfinite(col)
    Ms = src.m[keep]
    if Ms.size >= 2:
        Z = col[keep][None, :] / np.sqrt(g)[:, None]  # (alpha, M)
        levels = np.geomspace(Z.min(), Z.max(), 15)
        cf = ax2.contourf(A, Ms, Z.T, levels=levels, cmap="viridis", norm=LogNorm())
        cb = fig.colorbar(cf, ax=ax2, format="%.2g")
        cb.set_label(f"{src.method} {'upper limit' if src is e else 'value'} [m]", fontsize=8)
        ax2.contour(A, Ms, Z.T, levels=[p.target], colors="w", linewidths=1.6)
        Zl = law.value[pos][None, :] / np.sqrt(g)[:, None]
        ax2.contour(A, law.m[pos], Zl.T, levels=[p.target], colors="r", linestyles="--",
                    linewidths=1.0)  # fmt: skip
    ax2.set_facecolor("0.85")  # where no finite value was evaluated
    ax2.set_yscale("log")
    ax2.set_xlabel("LOS fraction alpha")
    ax2.set_ylabel("number of new anchors M")
    ax2.set_title(
        "white: target (exact), red dashed: target (law); grey: infinite or not evaluated",
        fontsize=8,
    )
    fig.tight_layout()
    if path is not None:
        fig.savefig(path, dpi=130, bbox_inches="tight")
    return fig
