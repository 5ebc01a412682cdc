"""The smallest M meeting a target: galloping search and bisection, several in lockstep.

Every deployment's statistic is non-increasing in M (common random numbers
nest the anchor sets), so "meets the target" is a monotone predicate of M and
the answer is found in ``O(log |answer - guess|)`` evaluations;
:func:`search_many` runs many searches together so that each round of
evaluations can be one parallel Monte Carlo sweep.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

__all__ = ["search_many", "smallest_meeting"]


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
