"""Measured ranging errors and their LOS/NLOS labels: checked once for every fit, read from CSV.

>>> as_errors([0.1, -0.2, 3.5]).tolist()
[0.1, -0.2, 3.5]
>>> as_labels(["los", "NLOS", 1], 3).tolist()
[True, False, True]

The CSV format of :func:`read_errors`: one error [m] per line, optionally a
LOS/NLOS label in a second column (``1``/``los`` for LOS, ``0``/``nlos`` for
NLOS), optionally a header line first; fields separated by commas (or
semicolons, tabs, spaces); blank lines and lines starting with ``#`` skipped::

    error_m,los
    0.12,1
    3.80,0
"""

from __future__ import annotations

import math
import os
import re
from os import PathLike

import numpy as np
from numpy.typing import ArrayLike, NDArray

from crlb._lib.files import MAX_DATA_BYTES, read_text
from crlb._lib.quote import quote
from crlb.errors import InvalidParameterError

__all__ = ["as_errors", "as_labels", "read_errors"]

_SPLIT = re.compile(r"\s*[,;\t]\s*|\s+")
_DELIMITERS = (",", ";", "\t")

_LABEL_WORDS = {"los": True, "nlos": False, "1": True, "0": False, "true": True, "false": False}


def as_errors(errors: ArrayLike, name: str = "errors") -> NDArray[np.float64]:
    """``errors`` as a 1-D float array of finite values [m].

    Raises
    ------
    InvalidParameterError
        Not numbers, not 1-D, empty, or a value is NaN or infinite (the
        message names its index).
    """
    try:
        x = np.asarray(errors, dtype=float)
    except (TypeError, ValueError):
        raise InvalidParameterError(
            f"{name} must be a 1-D sequence of numbers [m], got {errors!r}"[:300], param=name
        ) from None
    if x.ndim != 1:
        raise InvalidParameterError(
            f"{name} must be 1-D (one error per measurement), got shape {x.shape}", param=name
        )
    if x.size == 0:
        raise InvalidParameterError(f"{name} is empty", param=name)
    bad = np.flatnonzero(~np.isfinite(x))
    if bad.size:
        raise InvalidParameterError(
            f"{name}[{bad[0]}] is {float(x[bad[0]])!r}: every error must be a finite number [m] "
            f"({bad.size} non-finite value(s))",
            param=name,
        )
    return x


def _label(value: object, i: int) -> bool:
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, str):
        word = _LABEL_WORDS.get(value.strip().lower())
        if word is not None:
            return word
    elif isinstance(value, (int, float, np.integer, np.floating)) and value in (0, 1):
        return bool(value)
    raise InvalidParameterError(
        f"labels[{i}] is {value!r}: a label is True/1/'los' (LOS) or False/0/'nlos' (NLOS)",
        param="labels",
    )


def as_labels(labels: ArrayLike, n: int) -> NDArray[np.bool_]:
    """``labels`` as a boolean array of length ``n``: True for LOS, False for NLOS.

    Accepts booleans, 0/1 and the words ``los``/``nlos`` (any case).

    Raises
    ------
    InvalidParameterError
        A length other than ``n`` or a value that is not a label (the message
        names its index).
    """
    arr = np.asarray(labels, dtype=object if not isinstance(labels, np.ndarray) else None)
    if arr.ndim != 1:
        raise InvalidParameterError(
            f"labels must be 1-D (one per error), got shape {arr.shape}", param="labels"
        )
    if arr.shape[0] != n:
        raise InvalidParameterError(
            f"labels has {arr.shape[0]} entries but there are {n} errors", param="labels"
        )
    if arr.dtype == bool:
        return arr.copy()
    return np.array([_label(v, i) for i, v in enumerate(arr.tolist())], dtype=bool)


_NEWLINE = re.compile(r"\r\n|\r|\n")  # str.splitlines also splits at \v, \f, \x1c, ...


def _is_header(line: str) -> bool:
    """Whether ``line`` names columns: its first field is text, not a number."""
    fields = [f for f in _SPLIT.split(line.strip()) if f != ""]
    return bool(fields) and _number(fields[0]) is None


def _splitter(line: str):
    """``(split, delimited)``: at the first of , ; tab in the first data line, else at spaces."""
    delim = next((d for d in _DELIMITERS if d in line), None)
    if delim is None:
        return (lambda text: text.split()), False
    return (lambda text: [f.strip() for f in text.strip().split(delim)]), True


def _number(text: str) -> float | None:
    try:
        return float(text)
    except ValueError:
        return None


def read_errors(path: str | PathLike[str]) -> tuple[NDArray[np.float64], NDArray[np.bool_] | None]:
    """Measured errors (and LOS/NLOS labels, if present) from a CSV file.

    Parameters
    ----------
    path : str or path-like
        The file (format in the module docstring): one error [m] per line,
        optionally a label column and a header line.

    Returns
    -------
    errors : ndarray, shape (n,)
        The errors [m].
    labels : ndarray of bool, shape (n,), or None
        True for LOS, False for NLOS; None without a label column.

    Raises
    ------
    InvalidParameterError
        The file cannot be read (missing, a directory, larger than
        :data:`crlb._lib.files.MAX_DATA_BYTES`, not UTF-8), has no data, a
        field is not a finite number or a label, or the lines have different
        numbers of columns; the message starts with the file name and, with
        the fields ``path`` and ``line``, gives the 1-based line number.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> f = pathlib.Path(tempfile.mkdtemp()) / "errors.csv"
    >>> _ = f.write_text("error_m,los\\n0.1,1\\n2.5,nlos\\n")
    >>> x, labels = read_errors(f)
    >>> x.tolist(), labels.tolist()
    ([0.1, 2.5], [True, False])
    """
    text = read_text(path, limit=MAX_DATA_BYTES, what="file of errors")
    name = os.fsdecode(os.fspath(path))
    rows = [
        (lineno, line)
        for lineno, line in enumerate(_NEWLINE.split(text), start=1)
        if line.strip() and not line.lstrip().startswith("#")
    ]
    header = bool(rows) and _is_header(rows[0][1])
    first = rows[1 if header else 0][1] if len(rows) > header else ""
    split, delimited = _splitter(first if _splitter(first)[1] or not header else rows[0][1])
    # a header counts its columns only in a delimited file ("error [m]" is one name)
    width = len(split(rows[0][1])) if header and delimited else None
    if width is not None and width > 2:
        raise InvalidParameterError(
            f"{name}: line {rows[0][0]}: a header of {width} columns: expected the error [m] "
            "and optionally a label",
            path=name,
            line=rows[0][0],
        )
    errors: list[float] = []
    labels: list[bool] = []
    for lineno, line in rows[1:] if header else rows:
        fields = split(line)
        where = f"{name}: line {lineno}"
        if len(fields) not in (1, 2) or (width is not None and len(fields) != width):
            also = f", but the {'lines above have' if errors else 'header has'} {width}"
            raise InvalidParameterError(
                f"{where}: {len(fields)} field(s){also if width else ''}: expected the error "
                "[m] and optionally a label",
                path=name,
                line=lineno,
            )
        width = len(fields)
        value = _number(fields[0])
        if value is None or not math.isfinite(value):
            raise InvalidParameterError(
                f"{where}: the error {quote(fields[0])} is not a finite number [m]",
                path=name,
                line=lineno,
            )
        errors.append(value)
        if width == 2:
            word = _LABEL_WORDS.get(fields[1].strip().lower())
            if word is None:
                raise InvalidParameterError(
                    f"{where}: the label {quote(fields[1])} is not 1/los (LOS) or 0/nlos (NLOS)",
                    path=name,
                    line=lineno,
                )
            labels.append(word)
    if not errors:
        raise InvalidParameterError(f"{name}: no errors in the file", path=name)
    x = np.array(errors)
    return x, (np.array(labels, dtype=bool) if width == 2 else None)
