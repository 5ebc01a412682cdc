"""How many local worker processes a sweep starts, and how they end (private helper).

The rule (:func:`worker_count`): never more processes than the units still
to compute (chunks, with a fixed ``chunk_size``), and never more than
:data:`WORKERS_PER_CPU` times the CPUs this process may run on
(:func:`usable_cpus`: the scheduler affinity, else the CPU count); a request
above the second cap is reduced with a :class:`~crlb.errors.SweepWorkersWarning`.

A worker must not outlive the sweep that started it: when the parent process
is killed (``kill -9``), its workers would otherwise wait forever for work on
a pipe that no one writes to. :func:`watch_parent`, the initializer of every
worker, asks Linux to kill the worker when its parent dies
(``prctl(PR_SET_PDEATHSIG)``) and, where that is not available, starts a
thread that polls :func:`os.getppid` and exits the worker when the parent is
gone.

>>> worker_count(10**6, units=3)
(3, None)
>>> n, why = worker_count(10**6, units=10**9)
>>> n == WORKERS_PER_CPU * usable_cpus() and why.startswith("workers=1000000 is more than")
True
"""

from __future__ import annotations

import os
import signal
import sys
import threading
import time

__all__ = ["WORKERS_PER_CPU", "usable_cpus", "watch_parent", "worker_count"]

#: The most worker processes per usable CPU (more only queue for the same cores).
WORKERS_PER_CPU = 4

_PR_SET_PDEATHSIG = 1  # from <linux/prctl.h>
_POLL_SECONDS = 0.5  # the watchdog's period: a worker outlives its parent by at most this


def usable_cpus() -> int:
    """The CPUs this process may run on (at least 1).

    Examples
    --------
    >>> usable_cpus() >= 1
    True
    """
    count = getattr(os, "process_cpu_count", None)  # Python 3.13+
    if count is not None:
        return max(1, count() or 1)
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not on Linux
        return max(1, os.cpu_count() or 1)


def worker_count(requested: int, units: int) -> tuple[int, str | None]:
    """The processes to start for ``requested`` workers and ``units`` units to compute.

    Parameters
    ----------
    requested : int
        The workers asked for (>= 1, already checked).
    units : int
        Units (or fixed-size chunks) still to compute.

    Returns
    -------
    (int, str or None)
        The number of processes, and a sentence saying why when the CPU cap
        reduced it (None otherwise: fewer processes than units is never worth
        a word).
    """
    cap = WORKERS_PER_CPU * usable_cpus()
    n = max(1, min(requested, units, cap))
    why = None
    if min(requested, units) > cap:
        why = (
            f"workers={requested} is more than {WORKERS_PER_CPU} x the {usable_cpus()} "
            f"usable CPU(s): using {cap} worker processes"
        )
    return n, why


def watch_parent(parent: int) -> None:
    """Worker initializer: end this process when its parent (pid ``parent``) dies.

    On Linux the kernel sends SIGKILL to the worker when the thread that
    started it exits (``prctl(PR_SET_PDEATHSIG)``); elsewhere, or if that call
    fails, a daemon thread checks :func:`os.getppid` every
    ``_POLL_SECONDS`` and exits the worker when the parent is gone. A
    parent that died before this ran is detected at once.
    """
    direct = os.getppid() == parent  # False under forkserver: the server is the parent
    if not (sys.platform.startswith("linux") and _death_signal()):
        threading.Thread(target=_poll, args=(os.getppid(),), daemon=True).start()
    if direct and os.getppid() != parent:  # the parent died before the signal was armed
        os._exit(1)
    if not direct and os.name == "posix" and not _alive(parent):
        os._exit(1)


def _death_signal() -> bool:
    """``prctl(PR_SET_PDEATHSIG, SIGKILL)``; whether the kernel accepted it."""
    try:
        import ctypes

        libc = ctypes.CDLL(None, use_errno=True)
        return libc.prctl(_PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0) == 0
    except (OSError, AttributeError):  # no libc symbol, a sandbox that forbids it
        return False


def _poll(ppid: int) -> None:
    while True:
        time.sleep(_POLL_SECONDS)
        if os.getppid() != ppid:  # re-parented: the parent is gone
            os._exit(1)


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OSError:  # exists, owned by someone else
        return True
    return True
