"""Lazy attributes of a package (PEP 562), so that importing it stays light.

A package names, for each of its public attributes, the module that defines
it; the module loads on first use of one of its names. ``import crlb`` then
costs a few milliseconds, and a command that needs only ``crlb.noise`` does
not pay for scipy.sparse, networkx or numba.

>>> getattr_, dir_ = lazy_attributes("json", by_module({".decoder": ("JSONDecoder",)}), {})
>>> getattr_("JSONDecoder").__name__
'JSONDecoder'
>>> dir_()
['JSONDecoder']
"""

from __future__ import annotations

import importlib
import importlib.util
import sys
from collections.abc import Callable, Iterable, Mapping
from types import ModuleType
from typing import Any

__all__ = ["by_module", "lazy_attributes"]


def by_module(groups: Mapping[str, Iterable[str]]) -> dict[str, str]:
    """Invert ``{module: names}`` into ``{name: module}``, refusing a name listed twice.

    Parameters
    ----------
    groups : mapping of str to iterable of str
        For each module (relative, ``".bounds"``), the names it defines.

    Returns
    -------
    dict
        ``name -> module``, the ``table`` of :func:`lazy_attributes`.

    Raises
    ------
    ValueError
        If a name is listed under two modules (a programming error).

    Examples
    --------
    >>> by_module({".a": ("x", "y"), ".b": ("z",)})
    {'x': '.a', 'y': '.a', 'z': '.b'}
    """
    table: dict[str, str] = {}
    for module, names in groups.items():
        for name in names:
            if name in table:
                raise ValueError(f"{name!r} is listed under {table[name]!r} and {module!r}")
            table[name] = module
    return table


def lazy_attributes(
    package: str,
    table: Mapping[str, str],
    namespace: dict[str, Any],
    *,
    submodules: Iterable[str] = (),
    moved: Mapping[str, str] | None = None,
    moved_in: str = "",
    on_load: Callable[[ModuleType], object] | None = None,
) -> tuple[Callable[[str], Any], Callable[[], list[str]]]:
    """Return ``__getattr__`` and ``__dir__`` loading ``name`` from ``table[name]`` on first use.

    Parameters
    ----------
    package : str
        The package's ``__name__`` (relative module names resolve against it).
    table : mapping of str to str
        Attribute name -> the module that defines it (relative to ``package``).
        The value is cached in ``namespace`` after the first access.
    namespace : dict
        The package's ``globals()``.
    submodules : iterable of str, optional
        Subpackages that load as attributes (``crlb.gnss`` after ``import crlb``).
    moved : mapping of str to str, optional
        Names that used to live here -> where they live now; accessing one
        raises an AttributeError that says so.
    moved_in : str, optional
        The release that moved them (``"crlb 0.2"``), for that message.
    on_load : callable, optional
        Called with a module of ``table`` right after it is first imported
        (:func:`crlb._lib.jit.announce_compilation` uses it to say that numba
        kernels are about to compile).

    Returns
    -------
    tuple of callable
        ``(__getattr__, __dir__)`` for the package's module namespace.

    Raises
    ------
    ImportError
        From ``__getattr__``, if the module of a listed name fails to import.
    """
    subs = frozenset(submodules)
    moved = dict(moved or {})

    def __getattr__(name: str) -> Any:
        module = table.get(name)
        if module is not None:
            fresh = importlib.util.resolve_name(module, package) not in sys.modules
            loaded = importlib.import_module(module, package)
            if fresh and on_load is not None:
                on_load(loaded)
            value = getattr(loaded, name)
            namespace[name] = value
            return value
        if name in subs:
            return importlib.import_module(f"{package}.{name}")
        if name in moved:
            where, since = moved[name], f" in {moved_in}" if moved_in else ""
            raise AttributeError(
                f"{package}.{name} moved to {where}.{name}{since}: use `from {where} import {name}`"
            )
        raise AttributeError(f"module {package!r} has no attribute {name!r}")

    def __dir__() -> list[str]:
        return sorted(set(namespace) | set(table) | subs)

    return __getattr__, __dir__
