"""Saving figures the same way everywhere: one resolution for rasters, vector PDFs.

Used by the figure scripts (:mod:`crlb.paper.figures`) and by every plotting
function of :mod:`crlb.plotting`, so every figure crlb writes has the same
resolution and formats. It works for figures built with the object-oriented
API (:class:`matplotlib.figure.Figure`, which never selects a backend) and for
figures made with pyplot, which it closes.
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

from crlb._lib.outputs import output_directory, output_file
from crlb.errors import InvalidParameterError

__all__ = ["DPI", "DRAFT_DPI", "save_figure"]

#: PNG resolution of a report figure [dots per inch]; the PDF is vector.
DPI = 200
#: PNG resolution of a draft (quick runs, tests).
DRAFT_DPI = 80

# formats whose resolution is set by dpi (the others are vector)
_RASTER = {"png", "jpg", "jpeg", "tif", "tiff", "webp", "raw", "rgba"}


def save_figure(
    fig: Any, out: str | Path, name: str | None = None, *, draft: bool = False, **kw: Any
) -> list[Path]:
    """Write a figure as ``out/name.png`` and ``out/name.pdf``, or as the single file ``out``.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure. One made by pyplot is closed afterwards (pyplot forgets
        it); a plain :class:`~matplotlib.figure.Figure` needs no closing.
    out : str or Path
        With ``name``: the directory, created if needed. Without: the file to
        write, its format given by its suffix (``.png``, ``.pdf``, ``.svg``...).
    name : str, optional
        File name without extension: write the PNG and the PDF.
    draft : bool
        Raster at :data:`DRAFT_DPI` instead of :data:`DPI` (quick runs).
    **kw
        More keywords of :meth:`~matplotlib.figure.Figure.savefig`
        (e.g. ``bbox_inches="tight"``).

    Returns
    -------
    list of Path
        The files written (PNG then PDF, or the single file).

    Raises
    ------
    InvalidParameterError
        Checked before anything is written: without ``name``, ``out`` has no
        suffix or one matplotlib cannot write, is a directory, or its
        directory cannot be created; with ``name``, ``out`` is a file or cannot
        be created. Also when the operating system refuses the write.

    Examples
    --------
    >>> import tempfile
    >>> from matplotlib.figure import Figure
    >>> fig = Figure(figsize=(2.0, 1.0))
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     png, pdf = save_figure(fig, tmp, "demo")
    ...     (single,) = save_figure(fig, Path(tmp) / "demo.svg")
    ...     names = [png.name, pdf.name, single.name]
    >>> names
    ['demo.png', 'demo.pdf', 'demo.svg']
    """
    return _save(fig, out, name, draft=draft, param="out", **kw)


def _save(
    fig: Any, out: str | Path, name: str | None, *, draft: bool, param: str, **kw: Any
) -> list[Path]:
    """:func:`save_figure`, its errors naming the caller's parameter ``param``."""
    dpi = DRAFT_DPI if draft else DPI
    if name is None:
        path = output_file(out, param=param, figure=True)
        fmt = path.suffix.lower().lstrip(".")
        paths = [path]
        _write(fig, path, param=param, **({"dpi": dpi} if fmt in _RASTER else {}), **kw)
    else:
        folder = output_directory(out, param=param)
        paths = [folder / f"{name}.png", folder / f"{name}.pdf"]
        for p in paths:
            output_file(p, param=param)
        _write(fig, paths[0], param=param, dpi=dpi, **kw)
        _write(fig, paths[1], param=param, **kw)
    _release(fig)
    return paths


def _write(fig: Any, path: Path, *, param: str, **kw: Any) -> None:
    """``fig.savefig(path)`` into a directory created if needed; an OS error names the file."""
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(path, **kw)
    except OSError as exc:  # e.g. the disk filled up: the message names the file
        raise InvalidParameterError(
            f"{param} {path}: cannot write the figure: {exc.strerror or exc}",
            param=param,
            path=str(path),
        ) from exc


def _release(fig: Any) -> None:
    """Close a figure pyplot manages (without importing pyplot for one it does not)."""
    pyplot = sys.modules.get("matplotlib.pyplot")
    if pyplot is not None and getattr(fig.canvas, "manager", None) is not None:
        pyplot.close(fig)


def _finish(fig: Any, path: str | Path | None, **kw: Any) -> Any:
    """``fig``, written to ``path`` first when one is given (a plot function's last step)."""
    if path is not None:
        _save(fig, path, None, draft=False, param="path", **kw)
    return fig
