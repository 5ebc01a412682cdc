"""One progress bar policy for every long loop of crlb (sweeps, the particle filter).

A bar is a :mod:`tqdm` bar on standard error, shown only when it can help a
person watching: by default only when standard error is a terminal, never when
the caller asks for quiet output (``quiet=True``, a CLI's ``--json``) or inside
:func:`silenced`, and never when tqdm is not installed (it is a convenience,
not a requirement). Standard error is looked up at each call, so a redirected
``sys.stderr`` is respected.

>>> bar = progress_bar(10, desc="demo", show=False)
>>> bar.update(3); bar.close()  # a silent stand-in: callers never test for None
>>> list(track(range(3), total=3, desc="demo", show=False))
[0, 1, 2]
"""

from __future__ import annotations

import contextlib
import contextvars
import sys
from collections.abc import Iterable, Iterator
from typing import Any, TypeVar

__all__ = ["progress_bar", "shown", "silenced", "track"]

T = TypeVar("T")

_SILENCED = contextvars.ContextVar("crlb_progress_silenced", default=False)


class _Silent:
    """What :func:`progress_bar` returns when no bar is shown: accepts and ignores updates."""

    def __init__(self, initial: int = 0) -> None:
        self.n = initial

    def update(self, n: int = 1) -> None:
        self.n += n

    def close(self) -> None:
        pass


@contextlib.contextmanager
def silenced() -> Iterator[None]:
    """No progress bar inside the block, whatever the callers ask (quiet runs, ``--json``).

    Examples
    --------
    >>> with silenced():
    ...     shown(True)
    False
    """
    token = _SILENCED.set(True)
    try:
        yield
    finally:
        _SILENCED.reset(token)


def shown(show: bool | None) -> bool:
    """Whether a bar is shown: ``show`` (``None``: standard error is a terminal), unless
    inside :func:`silenced`."""
    if _SILENCED.get():
        return False
    if show is None:
        isatty = getattr(sys.stderr, "isatty", None)
        return bool(isatty is not None and isatty())
    return bool(show)


def progress_bar(
    total: int,
    *,
    desc: str,
    unit: str = "it",
    initial: int = 0,
    show: bool | None = None,
    leave: bool = True,
    delay: float = 0.0,
) -> Any:
    """A tqdm bar on standard error, or a silent stand-in with the same ``update``/``close``.

    Parameters
    ----------
    total : int
        Units of work in all.
    desc, unit : str
        The bar's label and the name of a unit.
    initial : int
        Units already done (resumed work).
    show : bool or None
        True: show (when tqdm is installed); False: never (quiet output);
        None: only when standard error is a terminal.
    leave : bool
        Keep the finished bar on screen.
    delay : float
        Seconds before the bar appears (short runs show nothing) [s].

    Returns
    -------
    tqdm.tqdm or silent stand-in
        Both have ``update(n)``, ``close()`` and the count ``n``.

    Examples
    --------
    >>> progress_bar(5, desc="work", show=False).n
    0
    """
    if not shown(show):
        return _Silent(initial)
    try:
        from tqdm import tqdm
    except ImportError:  # the bar is a convenience
        return _Silent(initial)
    return tqdm(
        total=total,
        initial=initial,
        desc=desc,
        unit=unit,
        leave=leave,
        delay=delay,
        file=sys.stderr,
    )


def track(
    iterable: Iterable[T],
    *,
    total: int,
    desc: str,
    unit: str = "it",
    show: bool | None = None,
    leave: bool = True,
) -> Iterator[T]:
    """Iterate over ``iterable``, advancing a :func:`progress_bar` (same policy) per item.

    Examples
    --------
    >>> sum(track(range(4), total=4, desc="sum", show=False))
    6
    """
    bar = progress_bar(total, desc=desc, unit=unit, show=show, leave=leave)
    try:
        for item in iterable:
            yield item
            bar.update(1)
    finally:
        bar.close()
