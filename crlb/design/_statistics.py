r"""Design statistics with confidence intervals (at unit g).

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

import math
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from crlb._lib.validate import fraction, integer
from crlb.errors import InvalidParameterError

from ._problem import DesignProblem, parse_statistic

__all__ = ["deployment_statistic", "min_replicates", "summarize_bounds", "wilson_interval"]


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

    Raises
    ------
    InvalidParameterError
        ``confidence`` outside (0, 1).

    Examples
    --------
    >>> lo, hi = wilson_interval(9, 10)
    >>> round(float(lo), 4), round(float(hi), 4)
    (0.5958, 0.9821)
    """
    k = np.asarray(k, dtype=float)
    z2 = _z(fraction("confidence", confidence, interval="(0, 1)")) ** 2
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

    Parameters
    ----------
    reliability : float
        Fraction of deployments that must meet the target, in (0, 1).
    confidence : float
        Two-sided confidence level, in (0, 1).

    Returns
    -------
    int

    Raises
    ------
    InvalidParameterError
        ``reliability`` or ``confidence`` outside (0, 1).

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

    Parameters
    ----------
    mse : array_like, shape (D, N)
        Per-agent MSE bounds of D deployments [u^2].
    statistic : str
        ``"mean"``, ``"worst"`` or ``"q<percent>"``.

    Returns
    -------
    ndarray, shape (D,)
        [u].

    Raises
    ------
    InvalidParameterError
        An unknown statistic.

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

    Raises
    ------
    InvalidParameterError
        ``mse`` is not a non-empty 2-D array, or an unknown statistic.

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


def _check_replicates(problem: DesignProblem, replicates: Any) -> int:
    """``replicates`` as an int, if it can certify the problem's reliability (else raise)."""
    n = integer("replicates", replicates, minimum=2)
    need = min_replicates(problem.reliability, problem.confidence)
    if n < need:
        raise InvalidParameterError(
            f"replicates={n} cannot certify reliability {problem.reliability:g} at "
            f"{100 * problem.confidence:g}% confidence: even if every deployment met the target, "
            f"Wilson's lower limit would be below {problem.reliability:g}; use replicates >= {need}"
        )
    return n
