"""The smallest M meeting a target: galloping search and bisection, several in lockstep.

Every deployment's statistic is non-increasing in M (common random numbers
nest the anchor sets), so "meets the target" is a monotone predicate of M and
the answer is found in ``O(log |answer - guess|)`` evaluations;
:func:`search_many` runs many searches together so that each round of
evaluations can be one parallel Monte Carlo sweep.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import Any

__all__ = ["search_many", "smallest_below", "smallest_meeting"]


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

    Parameters
    ----------
    preds : sequence of callable
        Non-decreasing predicates of M (False, ..., False, True, ...).
    starts : sequence of int
        A first guess per predicate.
    lo, hi : int
        The range of M searched.
    prefetch : callable, optional
        Called with the sorted list of the M every unfinished search asks for
        next, before any predicate is evaluated at them. If it returns
        ``False`` the searches stop there (a budget is spent): the unfinished
        ones answer None.

    Returns
    -------
    list of (int or None)
        Per predicate the smallest M in ``[lo, hi]`` where it holds (None: not even at ``hi``).

    Examples
    --------
    >>> search_many([lambda m: m >= 7, lambda m: m >= 30], [10, 10], 0, 100)
    [7, 30]
    >>> rounds = []
    >>> def budget(ms):  # allow three rounds of evaluations
    ...     rounds.append(ms)
    ...     return len(rounds) <= 3
    >>> search_many([lambda m: m >= 7], [10], 0, 100, prefetch=budget)
    [None]
    >>> rounds  # the fourth round was refused: the search had not reached 7 yet
    [[10], [9], [7], [3]]
    """
    gens = [_search(lo, hi, s) for s in starts]
    out: list[int | None] = [None] * len(gens)
    pending = {i: next(g) for i, g in enumerate(gens)}
    while pending:
        if prefetch is not None and prefetch(sorted(set(pending.values()))) is False:
            break  # the caller's budget is spent: the unfinished searches answer None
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
    ``O(log |answer - start|)`` evaluations.

    Parameters
    ----------
    pred : callable
        Non-decreasing predicate of M.
    lo, hi : int
        The range of M searched.
    start : int
        A guess of the answer.

    Returns
    -------
    int or None
        None if ``pred(hi)`` is False.

    Examples
    --------
    >>> smallest_meeting(lambda m: m * m >= 50, 0, 100, start=3)
    8
    """
    return search_many([pred], [start], lo, hi)[0]


def smallest_below(
    value: Callable[[int], float], target: float, lo: int, hi: int, start: int
) -> int | None:
    r"""Smallest integer M in [lo, hi] with ``value(M) <= target``, for a non-increasing value.

    The same answer as :func:`smallest_meeting` on the predicate ``value(M) <=
    target`` (both return the M where it changes), in fewer evaluations when
    ``value`` is smooth: the next M is where the line through the two points
    evaluated last, in ``log M``-``log value``, meets the target (a scaling
    law falls like a power of M; from a single point, the law ``value ~
    M^{-1/2}`` of an RMSE), kept strictly inside the bracket of M known to
    fail and to meet, so that near the answer it tests the neighbours; after
    :data:`SECANT_STEPS` steps it bisects in ``log M``. Where ``value`` is
    infinite or not positive it gallops (doubling) or bisects.

    Parameters
    ----------
    value : callable
        Non-increasing function of the integer M (may be ``inf``).
    target : float
        Level to meet (> 0).
    lo, hi : int
        The range of M searched.
    start : int
        A first guess.

    Returns
    -------
    int or None
        None if ``value(hi) > target``.

    Examples
    --------
    >>> calls = []
    >>> def rmse(m):
    ...     calls.append(m)
    ...     return 30.0 / m**0.5
    >>> smallest_below(rmse, 1.0, 1, 10**6, 1), len(calls)   # 900 in 3 evaluations
    (900, 3)
    >>> smallest_meeting(lambda m: rmse(m) <= 1.0, 1, 10**6, 1)   # bisection: the same M
    900
    """
    bad, good = lo - 1, hi + 1  # value(bad) > target (or bad < lo), value(good) <= target
    seen: list[tuple[int, float]] = []
    m = min(max(int(start), lo), hi)
    while True:
        v = float(value(m))
        seen.append((m, v))
        if v <= target:
            good = m
        else:
            bad = m
        if good - bad <= 1:
            return good if good <= hi else None
        m = _next_point(seen, bad, good, target, lo, hi)


#: Secant steps before :func:`smallest_below` falls back to bisection (in log M).
SECANT_STEPS = 10


def _next_point(seen, bad, good, target, lo, hi) -> int:
    """The next M strictly inside (bad, good), see :func:`smallest_below`."""
    (m1, v1), (m2, v2) = seen[-2] if len(seen) > 1 else (0, math.nan), seen[-1]
    if len(seen) > SECANT_STEPS and bad >= lo and good <= hi:
        guess = math.sqrt(max(bad, 0.5) * good)  # the safeguard: bisect
    elif len(seen) > 1 and _usable(m1, v1) and _usable(m2, v2) and v1 != v2:
        guess = _log_secant(m1, v1, m2, v2, target)
    elif _usable(m2, v2):
        guess = m2 * (v2 / target) ** 2  # an RMSE ~ M^{-1/2}
    elif good > hi:
        guess = 2.0 * bad + 1.0  # gallop
    else:
        guess = 0.5 * (bad + good)
    g = math.ceil(guess) if math.isfinite(guess) else (bad + good) // 2
    return int(min(max(g, bad + 1, lo), good - 1, hi))


def _usable(m, v) -> bool:
    return m > 0 and 0 < v < math.inf


def _log_secant(m1, v1, m2, v2, target) -> float:
    """Where the line through (log m, log v) of the two points meets log target."""
    x1, x2 = math.log(m1), math.log(m2)
    y1, y2, yt = math.log(v1), math.log(v2), math.log(target)
    return math.exp(min(x1 + (yt - y1) * (x2 - x1) / (y2 - y1), 700.0))  # capped: no overflow
