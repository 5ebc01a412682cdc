"""Command-line options of a sweep (private helper of :mod:`crlb.sweep`).

A study's script or CLI command adds the execution options of
:func:`crlb.sweep.run_sweep` with :func:`add_sweep_arguments` and passes
:func:`sweep_options` of the parsed arguments on to it.
"""

from __future__ import annotations

import argparse
import sys
from typing import Any

from crlb._lib.validate import integer

from ._store import check_store_path
from ._workers import worker_count

__all__ = ["add_sweep_arguments", "sweep_options"]


def add_sweep_arguments(parser: argparse.ArgumentParser, *, seed: int = 0) -> None:
    """Add the options of :func:`run_sweep` to a study's command-line parser.

    Adds ``--workers N``, ``--scheduler ADDRESS``, ``--store DIR``,
    ``--overwrite-store``, ``--seed N`` (default ``seed``) and ``--chunk-size N``
    in an argument group; :func:`sweep_options` turns them back into keywords.

    Examples
    --------
    >>> import argparse
    >>> from crlb.sweep import add_sweep_arguments, sweep_options
    >>> p = argparse.ArgumentParser()
    >>> add_sweep_arguments(p)
    >>> opts = sweep_options(p.parse_args(["--workers", "1", "--seed", "5"]), quiet=True)
    >>> opts["workers"], opts["seed"], opts["store"], opts["quiet"]
    (1, 5, None, True)
    >>> run_sweep_keywords = sorted(opts)  # all of them are run_sweep keywords
    >>> run_sweep_keywords
    ['chunk_size', 'overwrite', 'quiet', 'scheduler', 'seed', 'store', 'workers']
    """
    g = parser.add_argument_group("sweep execution (crlb.sweep)")
    g.add_argument(
        "--workers",
        type=int,
        metavar="N",
        help="local worker processes (default: every core; 1: in-process, for debugging)",
    )
    g.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="run on a Dask cluster, e.g. tcp://host:8786 (pip install 'crlb[dask]')",
    )
    g.add_argument(
        "--store",
        metavar="DIR",
        help="keep completed units in DIR; re-running the command resumes where it stopped",
    )
    g.add_argument(
        "--overwrite-store",
        action="store_true",
        help="discard what --store DIR holds instead of refusing a different study",
    )
    g.add_argument(
        "--seed", type=int, default=seed, metavar="N", help=f"root seed (default {seed})"
    )
    g.add_argument(
        "--chunk-size",
        type=int,
        metavar="N",
        help="units per submission (default: adaptive, about 0.25 s of work)",
    )


def sweep_options(args: argparse.Namespace, *, quiet: bool = False) -> dict[str, Any]:
    """Keywords for :func:`run_sweep` from options added by :func:`add_sweep_arguments`.

    Checks them before any work starts: ``--workers`` must be at least 1 (a
    request above :data:`~crlb.sweep.WORKERS_PER_CPU` per usable CPU is
    reduced to that, with a note on stderr), ``--chunk-size`` at least 1, and
    ``--store`` must be a directory that exists or can be created.

    Raises
    ------
    InvalidParameterError
        A bad option (the message names it).
    """
    workers = args.workers
    if workers is not None:
        workers = integer("--workers", workers, minimum=1)
        n, why = worker_count(workers, units=workers)
        if why is not None:
            print(f"note: --{why.replace('=', ' ', 1)}", file=sys.stderr)
        workers = n
    if args.chunk_size is not None:
        integer("--chunk-size", args.chunk_size, minimum=1)
    if args.store is not None:
        check_store_path(args.store, param="--store")
    return {
        "workers": workers,
        "scheduler": args.scheduler,
        "store": args.store,
        "overwrite": args.overwrite_store,
        "seed": args.seed,
        "chunk_size": args.chunk_size,
        "quiet": quiet,
    }
