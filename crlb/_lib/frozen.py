"""Result objects that stay as they were returned.

A result dataclass is ``@dataclass(frozen=True, eq=False)`` (identity equality
and hashing: comparing two results field by field is ambiguous for arrays)
and calls :func:`freeze_arrays` in ``__post_init__`` so that its array fields
are read-only views: ``bounds.rmse[0] = 99`` raises instead of silently
changing a returned result.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["freeze_arrays", "readonly"]


def readonly(value: ArrayLike) -> NDArray[Any]:
    """A read-only view of ``value`` (the array itself is not copied)."""
    view = np.asarray(value).view()
    view.flags.writeable = False
    return view


def freeze_arrays(obj: Any) -> None:
    """Replace every ndarray field of the dataclass instance ``obj`` by a read-only view.

    Examples
    --------
    >>> from dataclasses import dataclass
    >>> @dataclass(frozen=True, eq=False)
    ... class Result:
    ...     x: np.ndarray
    ...     def __post_init__(self):
    ...         freeze_arrays(self)
    >>> r = Result(np.zeros(2))
    >>> r.x[0] = 1.0
    Traceback (most recent call last):
    ...
    ValueError: assignment destination is read-only
    >>> r == Result(np.zeros(2)), r == r
    (False, True)
    """
    for f in dataclasses.fields(obj):
        value = getattr(obj, f.name)
        if isinstance(value, np.ndarray):
            object.__setattr__(obj, f.name, readonly(value))
