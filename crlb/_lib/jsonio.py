"""JSON out: results as plain JSON data (files are read by :mod:`crlb._lib.files`).

Every ``to_dict`` and ``--json`` output goes through :func:`json_ready`.

JSON has no infinity and no NaN (``json.dumps`` writes ``Infinity``, which
strict readers refuse), and it knows no numpy types. An infinite bound in crlb
means "not localizable", so it becomes ``null``:

>>> import numpy as np
>>> from crlb._lib.jsonio import json_ready
>>> json_ready({"rmse": np.array([0.5, np.inf]), "n": np.int64(3), "ok": np.bool_(True)})
{'rmse': [0.5, None], 'n': 3, 'ok': True}
"""

from __future__ import annotations

import math
from collections.abc import Hashable
from typing import Any

import numpy as np

__all__ = ["json_label", "json_ready", "numpy_default"]


def numpy_default(obj: Any) -> Any:
    """``default=`` of :func:`json.dumps` for files that may hold numpy scalars and arrays.

    Unlike :func:`json_ready` it keeps infinities as they are (``json.dumps``
    writes ``Infinity``, which Python's and networkx's readers accept): a
    network file's ``torus=(100, inf)`` must read back the same.
    """
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    raise TypeError(f"cannot write {type(obj).__name__} to JSON")


def json_ready(obj: Any) -> Any:
    """``obj`` with numpy values made Python ones and non-finite floats made None.

    Parameters
    ----------
    obj : object
        Nested dicts, lists, tuples and numpy arrays of numbers, booleans,
        strings and None.

    Returns
    -------
    object
        The same structure with tuples and arrays as lists, numpy floats
        as floats, numpy integers as ints, numpy booleans as bools, and inf
        and NaN as None. Python ints stay ints (``3`` is not ``3.0``); other
        objects (strings, None) are returned as they are.

    Examples
    --------
    >>> json_ready([(1, 2.5), float("nan"), -float("inf"), "a", None])
    [[1, 2.5], None, None, 'a', None]
    """
    if isinstance(obj, dict):
        return {k: json_ready(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [json_ready(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return json_ready(obj.tolist())
    if isinstance(obj, (float, np.floating)):
        return float(obj) if math.isfinite(obj) else None
    if isinstance(obj, np.integer):
        return int(obj)
    if isinstance(obj, np.bool_):
        return bool(obj)
    return obj


def json_label(label: Hashable) -> str | int:
    """A node label as JSON keeps it: a string or an int as it is, anything else as ``str``.

    Examples
    --------
    >>> json_label(3), json_label("a1"), json_label((0, 1)), json_label(True)
    (3, 'a1', '(0, 1)', 'True')
    """
    return label if isinstance(label, (str, int)) and not isinstance(label, bool) else str(label)
