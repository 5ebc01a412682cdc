"""Say so, once, when numba is about to compile kernels that are not cached yet.

The first sparse call on a fresh install compiles the selected-inversion
kernels (numba, ``cache=True``): tens of seconds of silence otherwise. A
package whose numba modules load lazily calls :func:`announce_compilation`
after loading one; if none of the package's cached kernels has a usable cache
entry (no index file, or one written for other source: a fresh install or an
upgrade), it prints one line on standard error. Later runs load the cache and
print nothing; a kernel that no run has needed yet (a rare path) compiles on
its first call without a message.

Only numba's cache index is read (the same check numba makes before
compiling); if numba's internals ever change shape the check stays silent
rather than fail.

:func:`plain_python` is the other half of keeping the first run short: the
same kernels run by the interpreter, for problems so small that compiling
them would cost more than running them slowly.
"""

from __future__ import annotations

import functools
import sys
from collections.abc import Iterable
from types import FunctionType, ModuleType, SimpleNamespace
from typing import Any, TextIO

__all__ = ["announce_compilation", "cold_kernels", "numba_kernels", "plain_python"]

_checked: set[int] = set()  # id() of dispatchers already looked at in this process


def _is_cold(dispatcher: Any) -> bool:
    """Whether a cached numba dispatcher has nothing compiled and no usable cache entry."""
    cache = getattr(dispatcher, "_cache", None)
    cache_file = getattr(cache, "_cache_file", None)
    if cache_file is None or getattr(dispatcher, "overloads", None):
        return False  # caching off, or already compiled in this process
    try:
        return not cache_file._load_index()
    except Exception:  # an unreadable index: numba recompiles, but do not guess
        return False


def cold_kernels(modules: Iterable[ModuleType]) -> tuple[list[str], int]:
    """The cached numba kernels of ``modules`` that would compile on first call.

    A kernel counts once per process: a second call looks only at kernels not
    seen before.

    Parameters
    ----------
    modules : iterable of module
        Modules whose global numba dispatchers (``@njit(cache=True)``) to check.

    Returns
    -------
    cold : list of str
        ``"module.function"`` for every kernel without a usable cache entry.
    seen : int
        How many kernels were looked at.

    Examples
    --------
    >>> import json
    >>> cold_kernels([json])  # no numba kernels there
    ([], 0)
    """
    if sys.modules.get("numba") is None:  # nothing can compile before numba is imported
        return [], 0
    from numba.core.dispatcher import Dispatcher

    cold, seen = [], 0
    for module in modules:
        for name, obj in sorted(vars(module).items()):
            if isinstance(obj, Dispatcher) and id(obj) not in _checked:
                _checked.add(id(obj))
                seen += 1
                if _is_cold(obj):
                    cold.append(f"{module.__name__}.{name}")
    return cold, seen


def announce_compilation(
    package: str, what: str, *, seconds: str, stream: TextIO | None = None
) -> bool:
    """Print one line on ``stream`` (standard error) if the kernels of ``package`` must compile.

    The line is printed when every kernel looked at is cold (none cached: a
    fresh install), not for the odd kernel that no earlier run needed.

    Parameters
    ----------
    package : str
        The package whose loaded modules to check (``"crlb.linalg"``: every
        ``crlb.linalg.*`` module imported so far).
    what : str
        What is compiling, for the message (``"the sparse kernels"``).
    seconds : str
        The expected duration, for the message (``"10-20 s"``).
    stream : file-like, optional
        Where to print; ``sys.stderr`` (looked up at the call) by default.

    Returns
    -------
    bool
        Whether the message was printed.

    Examples
    --------
    >>> import io
    >>> announce_compilation("json", "nothing", seconds="0 s", stream=io.StringIO())
    False
    """
    prefix = package + "."
    modules = [m for n, m in list(sys.modules.items()) if n.startswith(prefix) and m is not None]
    cold, seen = cold_kernels(modules)
    if not cold or len(cold) < seen:
        return False
    stream = sys.stderr if stream is None else stream
    print(
        f"crlb: compiling {what} with numba (about {seconds}; first run only, "
        "cached for later runs)...",
        file=stream,
        flush=True,
    )
    return True


@functools.cache
def numba_kernels(*modules: ModuleType) -> SimpleNamespace:
    """The numba kernels of ``modules`` as they are (compiled on first call), by name.

    The compiled counterpart of :func:`plain_python`, for code that picks one
    of the two.

    Examples
    --------
    >>> import json
    >>> vars(numba_kernels(json))
    {}
    """
    from numba.core.dispatcher import Dispatcher

    names: dict[str, Any] = {}
    for module in modules:
        names.update(vars(module))
    return SimpleNamespace(**{k: v for k, v in names.items() if isinstance(v, Dispatcher)})


@functools.cache
def plain_python(*modules: ModuleType) -> SimpleNamespace:
    """The numba kernels of ``modules`` as plain Python functions: same code, nothing compiled.

    Each ``@njit`` function becomes its ``py_func`` with its globals rebound,
    so that the kernels it calls (of any of ``modules``) run interpreted too;
    every other global (``np``, constants) is the module's own. For a small
    input the interpreted kernel is faster than compiling it on a fresh
    install, and gives the same result (the tests compare both).

    Parameters
    ----------
    *modules : module
        Modules holding ``@njit`` kernels; later modules' names shadow earlier ones.

    Returns
    -------
    types.SimpleNamespace
        One attribute per kernel, by its name.

    Examples
    --------
    >>> import json
    >>> vars(plain_python(json))  # no numba kernels there
    {}
    """
    from numba.core.dispatcher import Dispatcher

    names: dict[str, Any] = {}
    for module in modules:
        names.update(vars(module))
    twins = {
        name: FunctionType(
            obj.py_func.__code__, names, name, obj.py_func.__defaults__, obj.py_func.__closure__
        )
        for name, obj in names.items()
        if isinstance(obj, Dispatcher)
    }
    names.update(twins)  # calls between kernels now reach the twins
    return SimpleNamespace(**twins)
