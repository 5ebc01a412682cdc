"""Input quoted in error messages, cut to a readable length.

An error message shows the value it refuses, but never all of it: a 5 MB line
of an almanac, a huge list given as a position or a long string in a settings
file is shown by its head and tail, about 80 characters in all. Every reader
and validator quotes input with :func:`quote`:

>>> from crlb._lib.quote import quote
>>> quote("false")
"'false'"
>>> line = quote("ID: " + "9" * 5_000_000)
>>> line[:12], line[-22:], len(line)
("'ID: 9999999", "' (5000004 characters)", 101)
>>> quote(list(range(1000)))
'[0, 1, 2, 3, 4, 5, ...] (1000 items)'
"""

from __future__ import annotations

import reprlib
from collections.abc import Sized
from typing import Any

__all__ = ["MAX_QUOTE", "quote"]

#: About how many characters of an input value a message shows.
MAX_QUOTE = 80

_REPR = reprlib.Repr()
_REPR.maxstring = MAX_QUOTE
_REPR.maxother = MAX_QUOTE
_REPR.maxlong = MAX_QUOTE
_REPR.maxlist = _REPR.maxtuple = _REPR.maxset = _REPR.maxfrozenset = _REPR.maxdeque = 6
_REPR.maxarray = 6
_REPR.maxdict = 4
_REPR.maxlevel = 3


def quote(value: Any) -> str:
    """``repr(value)``, shortened to about :data:`MAX_QUOTE` characters with ``...``.

    Strings keep their head and tail; containers their first items. A
    shortened value is followed by its full length, so the reader knows it
    was cut: ``'aaa...aaa' (5000000 characters)``, ``[1, 2, ...] (1000 items)``.

    Parameters
    ----------
    value : object
        What the message quotes.

    Returns
    -------
    str
        The (possibly shortened) representation.

    Examples
    --------
    >>> quote(1.5), quote(None), quote({"a": [1, 2]})
    ('1.5', 'None', "{'a': [1, 2]}")
    """
    text = _REPR.repr(value)
    if "..." not in text or not isinstance(value, Sized):
        return text
    try:
        n = len(value)
    except Exception:  # a broken __len__ must not hide the message being built
        return text
    text_like = isinstance(value, (str, bytes))
    shown = MAX_QUOTE if text_like else _REPR.maxdict if isinstance(value, dict) else _REPR.maxlist
    if n <= shown:  # only nested parts were cut
        return text
    return f"{text} ({n} {'characters' if text_like else 'items'})"
