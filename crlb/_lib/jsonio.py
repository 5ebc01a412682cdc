"""JSON in and out: results as plain JSON data, and JSON files read with located errors.

Every ``to_dict`` and ``--json`` output goes through :func:`json_ready`.

JSON has no infinity and no NaN (``json.dumps`` writes ``Infinity``, which
strict readers refuse), and it knows no numpy types. An infinite bound in crlb
means "not localizable", so it becomes ``null``:

>>> import numpy as np
>>> from crlb._lib.jsonio import json_ready
>>> json_ready({"rmse": np.array([0.5, np.inf]), "n": np.int64(3), "ok": np.bool_(True)})
{'rmse': [0.5, None], 'n': 3, 'ok': True}

:func:`read_json` parses a file; its errors carry the file, line and column
as fields (``exc.path``, ``exc.line``, ``exc.column``).
"""

from __future__ import annotations

import json
import math
from collections.abc import Hashable
from pathlib import Path
from typing import Any

import numpy as np

from crlb.errors import CrlbError, InvalidParameterError

__all__ = ["json_label", "json_ready", "numpy_default", "read_json"]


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


def read_json(path: str | Path, *, error: type[CrlbError] = InvalidParameterError) -> Any:
    """Parse the JSON file ``path``; errors name the file, line and column.

    Parameters
    ----------
    path : str or Path
        The file.
    error : type, optional
        The :class:`~crlb.errors.CrlbError` subclass to raise
        (:class:`~crlb.errors.InvalidParameterError` by default).

    Returns
    -------
    object
        The parsed document.

    Raises
    ------
    CrlbError
        Of type ``error``: the file cannot be read (``exc.path`` set), or it
        is not valid JSON (``exc.path``, ``exc.line`` and ``exc.column`` set,
        1-based, and in the message).

    Examples
    --------
    >>> import tempfile
    >>> bad = Path(tempfile.mkdtemp()) / "bad.json"
    >>> _ = bad.write_text('{"nodes": [1,\\n  2,,\\n]}')
    >>> try:
    ...     read_json(bad)
    ... except InvalidParameterError as exc:
    ...     print(exc.line, exc.column, str(exc).endswith("line 2 column 5: Expecting value"))
    2 5 True
    """
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as exc:
        raise error(f"cannot read {path}: {exc.strerror}", path=str(path)) from None
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        raise error(
            f"{path}: line {exc.lineno} column {exc.colno}: {exc.msg}",
            path=str(path),
            line=exc.lineno,
            column=exc.colno,
        ) from None
