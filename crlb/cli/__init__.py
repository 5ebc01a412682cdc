"""The ``crlb`` command line (``crlb --help``)."""

from ._main import main

__all__ = ["main"]
