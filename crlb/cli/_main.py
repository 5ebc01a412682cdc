"""The ``crlb`` command line: a thin layer that parses arguments and calls the library.

:func:`build_parser` makes one subcommand per entry of the command table
(:data:`crlb.cli._commands.COMMANDS`); :func:`main` runs the one asked for.
Every command that prints results accepts ``--json`` for machine-readable
output on stdout. Errors in the input print one line on stderr and exit with
status 1 (2 for usage errors, as argparse does).

Startup is kept short: ``crlb --help`` imports no family module and no numpy
(the table of :mod:`crlb.cli._commands` holds names, not functions), and a
command imports only its family module and the library it calls. BLAS runs on
one thread unless the environment says otherwise (see :func:`main`).
"""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Iterable, Sequence

from crlb import __version__
from crlb.errors import CrlbError

from ._commands import BY_NAME, COMMANDS

__all__ = ["build_parser", "main"]


def build_parser(commands: Iterable[str] | None = None) -> argparse.ArgumentParser:
    """The ``crlb`` parser, with a subcommand for every command of the table.

    Parameters
    ----------
    commands : iterable of str, optional
        The commands whose arguments to declare (all by default). The others
        are listed with their help but take no arguments: :func:`main` declares
        only the command it runs, so ``crlb g`` imports neither the other
        family modules nor what they need to declare their arguments (the
        sweep options of ``design`` and ``scaling``).

    Returns
    -------
    argparse.ArgumentParser
        Parsing sets ``args.command`` (the name, None without one).

    Examples
    --------
    >>> build_parser().parse_args(["g", "--alpha", "0.2", "0.8"]).alpha
    [0.2, 0.8]
    """
    wanted = set(BY_NAME) if commands is None else set(commands)
    parser = argparse.ArgumentParser(
        prog="crlb",
        description="Cramer-Rao bounds for cooperative localization in LOS/NLOS multipath "
        "(Ekambaram, Ramchandran, Sengupta).",
    )
    parser.add_argument("--version", action="version", version=f"crlb {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for cmd in COMMANDS:
        p = sub.add_parser(cmd.name, help=cmd.help, description=cmd.help)
        if cmd.name in wanted:
            add, _ = cmd.functions()
            add(p)
    return parser


def _requested(argv: Sequence[str]) -> str | None:
    """The command named on the command line: the first word that is not an option.

    The top-level options (``--help``, ``--version``) take no value, so the
    first other word is the command (or a typo argparse reports).
    """
    return next((a for a in argv if not a.startswith("-")), None)


# any of these set by the user decides the BLAS threads (OpenBLAS reads them in this order)
_BLAS_THREADS = ("OPENBLAS_NUM_THREADS", "GOTO_NUM_THREADS", "OMP_NUM_THREADS")


def _one_blas_thread() -> None:
    """Ask OpenBLAS for one thread, unless the user chose or numpy is already loaded.

    The command line solves small problems (a dense ``F`` of at most a few
    hundred agents; the sparse kernels run BLAS on one thread anyway), where
    starting and synchronizing BLAS threads costs more than it gains: on a
    loaded 2-core machine, 0.8 s instead of 1 ms for one 200 x 200 Cholesky.
    Worker processes of a sweep inherit the setting, which also avoids
    oversubscribing the cores.
    """
    if "numpy" not in sys.modules and not any(v in os.environ for v in _BLAS_THREADS):
        os.environ["OPENBLAS_NUM_THREADS"] = "1"


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``crlb`` with the arguments ``argv`` (``sys.argv[1:]`` by default).

    Returns
    -------
    int
        The exit status: 0 on success, 1 for an error in the input (a
        :class:`~crlb.errors.CrlbError`, printed on one line of stderr), 2
        without a command; argparse exits with 2 for a usage error.

    Notes
    -----
    Run as a new process (the ``crlb`` script), it sets
    ``OPENBLAS_NUM_THREADS=1`` before numpy loads unless one of
    ``OPENBLAS_NUM_THREADS``, ``GOTO_NUM_THREADS`` or ``OMP_NUM_THREADS`` is
    set: one BLAS thread is faster on the problems a command solves.
    """
    _one_blas_thread()
    argv = sys.argv[1:] if argv is None else list(argv)
    parser = build_parser(commands=[c for c in [_requested(argv)] if c is not None])
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return 2
    try:
        _, run = BY_NAME[args.command].functions()
        status = run(args)
    except CrlbError as exc:
        print(f"crlb {args.command}: error: {exc}", file=sys.stderr)
        return 1
    except BrokenPipeError:  # e.g. `crlb bound net.json | head`
        return 0
    return int(status or 0)
