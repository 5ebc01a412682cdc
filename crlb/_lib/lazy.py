"""Lazy attributes of a package (PEP 562), so that importing it stays light.

The numba-compiled modules take about a second to load; a package lists them
here and they load on first use of one of their names.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Mapping
from typing import Any


def lazy_attributes(
    package: str, table: Mapping[str, str], namespace: dict[str, Any]
) -> tuple[Callable[[str], Any], Callable[[], list[str]]]:
    """Return ``__getattr__`` and ``__dir__`` loading ``name`` from ``table[name]`` on first use.

    ``table`` maps an attribute name to the module (relative to ``package``)
    that defines it; the value is cached in ``namespace`` (the package's
    ``globals()``) after the first access.
    """

    def __getattr__(name: str) -> Any:
        module = table.get(name)
        if module is None:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        value = getattr(importlib.import_module(module, package), name)
        namespace[name] = value
        return value

    def __dir__() -> list[str]:
        return sorted(set(namespace) | set(table))

    return __getattr__, __dir__
