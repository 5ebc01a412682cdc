"""The design statistic against the number of new anchors M, at unit g, as a curve.

:class:`DesignCurve` holds, for each evaluated M, the design statistic with
its confidence limits and the per-deployment samples; the rows are evaluated
on demand, per M, from per-agent MSE bounds (by the scaling law or exact, see
:mod:`crlb.design`).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from crlb._lib.frozen import freeze_arrays

from ._problem import DesignProblem
from ._statistics import _summary, deployment_statistic, wilson_interval

__all__ = ["DesignCurve"]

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


@dataclass(frozen=True, eq=False)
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

    Examples
    --------
    >>> from crlb.design import DesignProblem, law_curve
    >>> c = law_curve(DesignProblem(n_agents=6, size=100.0, radius=60.0, target=0.8), [5, 50],
    ...               n_base=4)
    >>> sorted(c.at(50)) == sorted(_COLUMNS), c.samples.shape, c.value.flags.writeable
    (True, (2, 4), False)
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

    def __post_init__(self) -> None:
        freeze_arrays(self)

    @property
    def n_deployments(self) -> int:
        return int(self.samples.shape[1])

    def index(self, m: int) -> int:
        """Position of M = ``m`` in :attr:`m` (KeyError if it was not evaluated)."""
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
        """Every M evaluated so far, in increasing order."""
        ms = np.array(sorted(self.rows), dtype=np.int64)
        arr = {c: np.array([self.rows[m][c] for m in ms], dtype=float) for c in _COLUMNS}
        S = np.stack([self.samples[m] for m in ms]) if len(ms) else np.zeros((0, 1))
        p = self.p
        return DesignCurve(method, ms, **arr, samples=S, reliability=p.reliability,
                           confidence=p.confidence)  # fmt: skip
