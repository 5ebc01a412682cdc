"""Task functions for tests/test_sweep.py.

They live in a module of their own so that worker processes (local and Dask)
import them by reference, as they would a study of the package. Environment
variables steer the side channels the tests need:

- ``CRLB_SWEEP_TEST_LOG``: a file to which every call appends its params (to
  count the units that were computed rather than loaded from a store);
- ``CRLB_SWEEP_TEST_FAIL``: the value of ``params["a"]`` at which
  :func:`mixed_task` raises (to interrupt a sweep in the middle).
"""

from __future__ import annotations

import json
import os
import time

import numpy as np

from crlb.sweep import task


class TaskFailure(Exception):
    """Raised on purpose by the test tasks."""


def _log(params: dict) -> None:
    path = os.environ.get("CRLB_SWEEP_TEST_LOG")
    if path:
        with open(path, "a") as f:  # one short O_APPEND write per call: safe across processes
            f.write(json.dumps(params, sort_keys=True) + "\n")


def mixed_task(params: dict, rng: np.random.Generator) -> dict:
    """A float, an int, a bool and a length-3 array drawn from ``rng``."""
    _log(params)
    if str(params.get("a")) == os.environ.get("CRLB_SWEEP_TEST_FAIL"):
        raise TaskFailure(f"failing on purpose at a={params['a']}")
    x = rng.normal(float(params.get("a", 0.0)), 1.0)
    v = rng.standard_normal(3)
    k = int(rng.integers(0, 1000))
    return {"x": x, "v": v, "k": k, "flag": bool(x > 0)}


mixed_task.sweep_parameters = ("a", "b", "c")


def normal_task(params: dict, rng: np.random.Generator) -> dict:
    """One standard normal draw (independent of the params)."""
    _log(params)
    return {"z": rng.standard_normal()}


@task("tests.sweep.old_module:renamed_task")
def moved_task(params: dict, rng: np.random.Generator) -> dict:
    """As :func:`normal_task`, under the stable name it had before it moved here."""
    _log(params)
    return {"z": rng.standard_normal()}


def slow_task(params: dict, rng: np.random.Generator) -> dict:
    """A unit that lasts 50 ms (so that a subprocess can be killed in the middle)."""
    _log(params)
    time.sleep(0.05)
    return {"z": rng.standard_normal(), "v": rng.standard_normal(2)}


def pid_task(params: dict, rng: np.random.Generator) -> dict:
    """As :func:`slow_task`, logging the worker's process id instead of the params."""
    path = os.environ.get("CRLB_SWEEP_TEST_LOG")
    if path:
        with open(path, "a") as f:
            f.write(json.dumps({"pid": os.getpid()}) + "\n")
    time.sleep(0.05)
    return {"z": rng.standard_normal()}


def raising_task(params: dict, rng: np.random.Generator) -> dict:
    """Raises at a == 2, else returns one draw."""
    z = rng.standard_normal()
    if params["a"] == 2:
        raise TaskFailure(f"bad luck: z={z!r}")
    return {"z": z}


class _Unpicklable(Exception):
    def __init__(self, msg: str) -> None:
        super().__init__(msg)
        self.handle = lambda: None  # lambdas do not pickle

    def __reduce__(self):
        raise TypeError("cannot pickle this exception")


def unpicklable_error_task(params: dict, rng: np.random.Generator) -> dict:
    """Raises an exception that cannot be sent back from a worker process."""
    raise _Unpicklable(f"unpicklable at {params}")


def bad_output_task(params: dict, rng: np.random.Generator) -> dict:
    """Returns what a sweep cannot store, depending on params["kind"]."""
    kind = params["kind"]
    if kind == "ok":
        return {"z": 1.0, "v": np.zeros(2)}
    if kind == "string":
        return {"z": "one", "v": np.zeros(2)}
    if kind == "complex":
        return {"z": 1j, "v": np.zeros(2)}
    if kind == "shape":
        return {"z": 1.0, "v": np.zeros(3)}
    if kind == "names":
        return {"w": 1.0, "v": np.zeros(2)}
    if kind == "ragged":
        return {"z": 1.0, "v": [[1.0], [1.0, 2.0]]}
    if kind == "empty":
        return {}
    if kind == "clash":
        return {"kind": 1.0}
    return [1.0]  # not a mapping


def dying_task(params: dict, rng: np.random.Generator) -> dict:
    """Kills its own (worker) process at a == 1."""
    if params["a"] == 1:
        os._exit(3)
    return {"z": rng.standard_normal()}


def array_task(params: dict, rng: np.random.Generator) -> dict:
    """A per-agent array whose length is the parameter n."""
    return {"rmse": rng.random(params["n"])}
