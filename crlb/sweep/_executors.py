"""What runs where in a sweep (private helper of :mod:`crlb.sweep`).

:func:`run_chunk` is the worker side: it runs a list of units in order, each
with ``default_rng(SeedSequence(entropy, spawn_key))``, validates what the task
returns and stacks it; a failing unit stops the chunk and is returned (not
raised) with the units completed before it, so that the driver can store them.
The backends submit chunks and report completed futures: :class:`Serial`
(in-process, one chunk at a time), :class:`Processes` (a local
``ProcessPoolExecutor`` with the platform's start method, whose workers end
with their parent) and :class:`Dask` (a
``distributed.Client``). Each declares ``slots`` (parallel workers), ``window``
(chunks kept in flight) and ``portable`` (results cross a process boundary).
"""

from __future__ import annotations

import concurrent.futures as cf
import hashlib
import os
import pickle
import time
import traceback
from collections.abc import Callable, Iterable, Mapping, Sequence
from typing import Any

import numpy as np

from crlb.errors import InvalidParameterError

from ._workers import watch_parent

Params = dict[str, Any]
Task = Callable[[Params, np.random.Generator], Mapping[str, Any]]


def spawn_key(key: str, replicate: int, common_random_numbers: bool) -> tuple[int, ...]:
    if common_random_numbers:
        return (replicate,)
    digest = hashlib.sha256(key.encode()).digest()[:16]
    words = tuple(int.from_bytes(digest[i : i + 4], "little") for i in range(0, 16, 4))
    return (*words, replicate)  # fixed length 5: no two points share a key


def check_output(out: Any, first: dict[str, tuple[int, ...]] | None) -> dict[str, np.ndarray]:
    """Validate one unit's result; ``first`` holds the shapes of the chunk's first unit."""
    if not isinstance(out, Mapping) or not out:
        raise TypeError(f"the task must return a non-empty dict of name -> value, got {out!r}")
    row = {}
    for name, v in out.items():
        if not isinstance(name, str) or not name:
            raise TypeError(f"output names must be non-empty strings, got {name!r}")
        a = np.asarray(v)
        if a.dtype.kind not in "biuf":
            raise TypeError(
                f"output {name!r} = {v!r} (dtype {a.dtype}) is not a real number, boolean "
                "or real numeric array"
            )
        row[name] = a
    if first is not None:
        if set(row) != set(first):
            raise ValueError(
                f"the task returned outputs {sorted(row)} here but {sorted(first)} at another unit"
            )
        for name, a in row.items():
            if a.shape != first[name]:
                raise ValueError(
                    f"output {name!r} has shape {a.shape} here but {first[name]} at another unit"
                )
    return row


def run_chunk(
    task: Task,
    entropy: int,
    crn: bool,
    units: Sequence[tuple[Params, str, int]],
    portable: bool,
) -> tuple[dict[str, np.ndarray], int, float, tuple[int, BaseException, str, bool] | None]:
    """Run units in order; returns (stacked outputs, units done, seconds, failure)."""
    t0 = time.perf_counter()
    rows: list[dict[str, np.ndarray]] = []
    first: dict[str, tuple[int, ...]] | None = None
    failure = None
    point_words: dict[str, tuple[int, ...]] = {}  # hash each point once per chunk
    for i, (params, key, rep) in enumerate(units):
        if key not in point_words:
            point_words[key] = spawn_key(key, 0, crn)[:-1]
        seq = np.random.SeedSequence(entropy, spawn_key=(*point_words[key], rep))
        rng = np.random.default_rng(seq)
        try:
            out = task(dict(params), rng)
        except Exception as exc:
            failure = (i, exc, traceback.format_exc() if portable else "", False)
            break
        try:
            row = check_output(out, first)
        except (TypeError, ValueError) as exc:
            failure = (i, exc, "", True)
            break
        if first is None:
            first = {n: a.shape for n, a in row.items()}
        rows.append(row)
    if failure is not None and portable:
        try:
            pickle.dumps(failure[1])
        except Exception:
            exc = failure[1]
            failure = (failure[0], RuntimeError(f"{type(exc).__name__}: {exc}"), *failure[2:])
    stacked = {n: np.stack([r[n] for r in rows]) for n in first} if rows and first else {}
    return stacked, len(rows), time.perf_counter() - t0, failure


class Serial:
    """Runs each chunk when it is submitted, in this process."""

    window = 1
    portable = False
    slots = 1

    def submit(self, fn: Callable[..., Any], *args: Any) -> cf.Future:
        fut: cf.Future = cf.Future()
        fut.set_result(fn(*args))
        return fut

    def wait(self, fs: Iterable[Any]) -> tuple[set[Any], set[Any]]:
        done, not_done = cf.wait(list(fs), return_when=cf.FIRST_COMPLETED)
        return set(done), set(not_done)

    def abort(self, pending: Iterable[Any]) -> list[Any]:
        return []

    def close(self) -> None:
        pass


class Processes(Serial):
    """A local ProcessPoolExecutor (the platform's default start method).

    Its workers end when this process dies, even by SIGKILL
    (:func:`~crlb.sweep._workers.watch_parent`).
    """

    portable = True

    def __init__(self, workers: int) -> None:
        self.pool = cf.ProcessPoolExecutor(
            max_workers=workers, initializer=watch_parent, initargs=(os.getpid(),)
        )
        self.slots = workers
        self.window = 2 * workers

    def submit(self, fn: Callable[..., Any], *args: Any) -> cf.Future:
        return self.pool.submit(fn, *args)

    def abort(self, pending: Iterable[Any]) -> list[Any]:
        return [f for f in pending if not f.cancel()]  # running ones: collect their results

    def close(self) -> None:
        self.pool.shutdown(wait=True, cancel_futures=True)


def import_distributed() -> Any:
    try:
        import distributed
    except ImportError as exc:
        raise ImportError(
            "run_sweep(scheduler=...) needs Dask's distributed scheduler: "
            "pip install 'crlb[dask]' (or pip install dask distributed)"
        ) from exc
    return distributed


class Dask(Serial):
    """A dask.distributed Client: given, or connected to a scheduler address."""

    portable = True

    def __init__(self, scheduler: Any) -> None:
        distributed = import_distributed()
        self.own = isinstance(scheduler, str)
        if self.own:  # an OSError (cannot connect) is reported by run_sweep
            self.client = distributed.Client(scheduler, set_as_default=False)
        elif isinstance(scheduler, distributed.Client):
            self.client = scheduler
        else:
            raise InvalidParameterError(
                f"scheduler must be a Dask scheduler address ('tcp://host:port') or a "
                f"distributed.Client, got {scheduler!r}"
            )
        self.slots = max(1, sum(self.client.nthreads().values()))
        self.window = 2 * self.slots
        # bound to this client's loop: distributed.wait() would need a default client
        self.completed = distributed.as_completed(loop=self.client.loop)

    def submit(self, fn: Callable[..., Any], *args: Any) -> Any:
        fut = self.client.submit(fn, *args, pure=False)
        self.completed.add(fut)
        return fut

    def wait(self, fs: Iterable[Any]) -> tuple[set[Any], set[Any]]:
        done = {next(self.completed), *self.completed.next_batch(block=False)}
        return done, set(fs) - done

    def abort(self, pending: Iterable[Any]) -> list[Any]:
        self.client.cancel(list(pending))
        return []

    def close(self) -> None:
        if self.own:
            self.client.close()
