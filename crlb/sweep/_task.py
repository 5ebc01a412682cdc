"""Sweep tasks: a stable name for the store fingerprint, and the built-in example task.

A store (:class:`crlb.sweep.Store`) records the name of the task that filled
it and refuses another task. By default that name is ``module:qualname``, so
moving a task to another module would orphan every store it wrote; a task of
a long-lived study therefore carries an explicit name with :func:`task`:

>>> from crlb.sweep import task
>>> @task("mystudy:trial")
... def trial(params, rng):
...     return {"x": rng.normal()}
>>> task_name(trial)
'mystudy:trial'
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any, TypeVar

import numpy as np

from crlb.errors import InvalidParameterError

__all__ = ["gaussian_mean_task", "task", "task_name"]

F = TypeVar("F", bound=Callable[..., Any])

_NAME = "sweep_name"  # the attribute set by task() and read by task_name()


def task(name: str) -> Callable[[F], F]:
    """Give a sweep task a stable name: the one its stores record, wherever it lives.

    Parameters
    ----------
    name : str
        The name recorded in a store's fingerprint (``study.json``) and in the
        ``sweep_task`` attribute of results, instead of the function's
        ``module:qualname``. Keep it when the function moves or is renamed, so
        that existing stores keep resuming; change the run's ``version`` (not
        the name) when the task's results change.

    Returns
    -------
    callable
        A decorator that sets the name on the function and returns the same
        function (it still pickles by reference for worker processes).

    Raises
    ------
    InvalidParameterError
        If ``name`` is not a non-empty string.

    Examples
    --------
    >>> from crlb.sweep import run_sweep, task
    >>> @task("examples:coin")
    ... def coin(params, rng):
    ...     return {"heads": bool(rng.random() < params["p"])}
    >>> run_sweep(coin, {"p": [0.5]}, workers=1, quiet=True).attrs["sweep_task"]
    'examples:coin'
    """
    if not isinstance(name, str) or not name.strip():
        raise InvalidParameterError(f"a sweep task name must be a non-empty string, got {name!r}")

    def tag(function: F) -> F:
        if not callable(function):
            raise InvalidParameterError(
                f"crlb.sweep.task({name!r}) decorates a function, got {function!r}"
            )
        setattr(function, _NAME, name)
        return function

    return tag


def task_name(function: Any) -> str:
    """The name a store records for ``function``: its :func:`task` name, else
    ``module:qualname``."""
    stable = getattr(function, _NAME, None)
    if isinstance(stable, str):
        return stable
    mod, qual = getattr(function, "__module__", None), getattr(function, "__qualname__", None)
    if isinstance(mod, str) and isinstance(qual, str):
        return f"{mod}:{qual}"
    return repr(function)


def check_parameters(function: Any, names: tuple[str, ...]) -> None:
    """Refuse grid parameters a task does not declare in its ``sweep_parameters``."""
    accepted = getattr(function, "sweep_parameters", None)
    if accepted is None:
        return
    unknown = [n for n in names if n not in accepted]
    if unknown:
        raise InvalidParameterError(
            f"task {task_name(function)} does not take parameter(s) "
            f"{', '.join(map(repr, unknown))}; it takes: {', '.join(map(str, accepted))}"
        )


@task("crlb.sweep:gaussian_mean_task")
def gaussian_mean_task(params: Mapping[str, Any], rng: np.random.Generator) -> dict[str, float]:
    """Squared error of the sample mean of ``n`` Gaussian samples (a tiny example study).

    Parameters
    ----------
    params : mapping
        ``n`` (int, number of samples) and ``sigma`` (float, noise standard
        deviation [m]).
    rng : numpy.random.Generator
        Source of the samples.

    Returns
    -------
    dict
        ``error`` [m]: the sample mean minus the true location 0;
        ``sq_error`` [m^2]: its square, whose expectation is the CRLB
        :math:`\\sigma^2 / n` (the sample mean is efficient).

    Examples
    --------
    >>> out = gaussian_mean_task({"n": 4, "sigma": 1.0}, np.random.default_rng(0))
    >>> out["sq_error"] == out["error"] ** 2
    True
    """
    x = rng.normal(0.0, params["sigma"], size=params["n"])
    err = float(x.mean())
    return {"error": err, "sq_error": err * err}


gaussian_mean_task.sweep_parameters = ("n", "sigma")  # type: ignore[attr-defined]
