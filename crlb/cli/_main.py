"""The ``crlb`` command line: a thin layer that parses arguments and calls the library.

:func:`build_parser` makes one subcommand per entry of the command table
(:data:`crlb.cli._commands.COMMANDS`); :func:`main` runs the one asked for.
Every command that prints results accepts ``--json`` for machine-readable
output on stdout. Errors in the input print one line on stderr and exit with
status 1 (2 for usage errors, as argparse does).
"""

from __future__ import annotations

import argparse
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


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``crlb`` with the arguments ``argv`` (``sys.argv[1:]`` by default).

    Returns
    -------
    int
        The exit status: 0 on success, 1 for an error in the input (a
        :class:`~crlb.errors.CrlbError`, printed on one line of stderr), 2
        without a command; argparse exits with 2 for a usage error.
    """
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
