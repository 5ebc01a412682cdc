"""What every figure script shares: saving a figure, and its command line.

A figure script ends with ``return save_figure(fig, out, "fig_name", draft=quick)``
in its ``main(out_dir, quick=False) -> list[Path]`` and with
``if __name__ == "__main__": figure_main(main)``.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Sequence
from pathlib import Path

from crlb.plotting import DPI, DRAFT_DPI, save_figure

__all__ = ["DPI", "DRAFT_DPI", "figure_main", "save_figure"]


def figure_main(
    main: Callable[..., list[Path]],
    argv: Sequence[str] | None = None,
    *,
    options: Callable[[argparse.ArgumentParser], Callable[[argparse.Namespace], dict]]
    | None = None,
) -> list[Path]:
    """Command line of a figure script: ``python fig_x.py [OUT_DIR] [--quick]``.

    Parses the options (the description is the first line of the module
    docstring of ``main``), calls ``main(out_dir, quick=...)``, prints the
    paths written and returns them. ``OUT_DIR`` defaults to the current
    directory.

    Parameters
    ----------
    main : callable
        The script's ``main(out_dir, quick=False, **extra)``.
    argv : sequence of str, optional
        Arguments (default: ``sys.argv[1:]``).
    options : callable, optional
        ``options(parser)`` adds the script's own arguments and returns a
        function of the parsed namespace giving ``main``'s extra keywords.
    """
    doc = getattr(sys.modules.get(main.__module__), "__doc__", None) or ""
    parser = argparse.ArgumentParser(description=doc.strip().splitlines()[0] if doc else None)
    parser.add_argument("out_dir", type=Path, nargs="?", default=Path("."))
    parser.add_argument("--quick", action="store_true", help="small, fast version")
    extra = options(parser) if options is not None else None
    args = parser.parse_args(argv)
    paths = main(args.out_dir, quick=args.quick, **(extra(args) if extra else {}))
    for p in paths:
        print(p)
    return paths
