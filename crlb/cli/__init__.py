"""The ``crlb`` command line (``crlb --help``).

One module per family of commands (``_theory``, ``_paper``, ``_gnss``,
``_vehicular``, ``_design``, ``_scaling``), shared flags in ``_common``, and
the table of every command in ``_commands``; :func:`main` parses and runs.
"""

from ._main import build_parser, main

__all__ = ["build_parser", "main"]
