"""Output paths checked before the work starts, so that a bad path never loses results.

Every command and function that writes (a figure, a report directory, a
sweep store) calls one of these before it computes anything; a path that
could not be written at the end raises
:class:`~crlb.errors.InvalidParameterError` now, naming the option and the
path (``exc.param``, ``exc.path``):

>>> import tempfile
>>> from pathlib import Path
>>> from crlb._lib.outputs import output_directory, output_file
>>> with tempfile.TemporaryDirectory() as tmp:
...     plot = output_file(Path(tmp) / "new" / "plot.png", param="--plot", figure=True)
...     report = output_directory(Path(tmp) / "report", param="--out")
...     plot.name, report.name
('plot.png', 'report')
>>> output_file("results.txt", param="--plot", figure=True)  # doctest: +ELLIPSIS
Traceback (most recent call last):
...
crlb.errors.InvalidParameterError: --plot results.txt: unsupported figure format '.txt' ...

The rules: the target is not an existing directory (for a file) or an
existing file (for a directory); its parent directory exists or can be
created (the nearest existing ancestor is a directory this process may write
into); a figure's suffix is a format matplotlib can write
(:func:`figure_formats`). Missing directories are not created here: the
writer creates them when it writes, so a failed run leaves nothing behind.
"""

from __future__ import annotations

import os
import shutil
from pathlib import Path

from crlb.errors import InvalidParameterError

__all__ = ["figure_formats", "output_directory", "output_file", "writable_directory"]


def figure_formats() -> frozenset[str]:
    """The file suffixes (without the dot) matplotlib can write here, without pyplot.

    ``pgf`` is left out when its TeX system is not installed (matplotlib needs
    it to measure text, and would fail only when the figure is written).

    Examples
    --------
    >>> {"png", "pdf", "svg"} <= figure_formats()
    True
    """
    import matplotlib
    from matplotlib.backend_bases import FigureCanvasBase

    formats = set(FigureCanvasBase.get_supported_filetypes())
    if "pgf" in formats and shutil.which(str(matplotlib.rcParams["pgf.texsystem"])) is None:
        formats.discard("pgf")
    return frozenset(formats)


def _error(param: str, path: Path, message: str) -> InvalidParameterError:
    return InvalidParameterError(f"{param} {path}: {message}", param=param, path=str(path))


def _nearest_existing(path: Path) -> Path:
    p = path
    while not p.exists() and p != p.parent:
        p = p.parent
    return p


def writable_directory(path: str | os.PathLike[str]) -> bool:
    """Whether this process may create files in the existing directory ``path``.

    Examples
    --------
    >>> import tempfile
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     writable_directory(tmp)
    True
    """
    return os.path.isdir(path) and os.access(path, os.W_OK | os.X_OK)


def _creatable(param: str, path: Path, directory: Path, what: str) -> None:
    """Raise unless ``directory`` (``path`` or its parent) is writable or can be created."""
    base = _nearest_existing(directory.absolute())
    if not base.is_dir():
        raise _error(param, path, f"{what} cannot be created: {base} is a file")
    if not writable_directory(base):
        verb = "is not writable" if base == directory.absolute() else "cannot be created"
        raise _error(param, path, f"{what} {verb} (no write permission in {base})")


def output_file(
    path: str | os.PathLike[str],
    *,
    param: str,
    figure: bool = False,
    overwrite: bool = True,
) -> Path:
    """Check that the file ``path`` can be written; return it as a :class:`~pathlib.Path`.

    Parameters
    ----------
    path : str or path-like
        The file to be written later.
    param : str
        The option or parameter that gave it (named in the error).
    figure : bool
        The suffix must be a format matplotlib can write (:func:`figure_formats`).
    overwrite : bool
        Whether an existing file may be replaced.

    Returns
    -------
    Path

    Raises
    ------
    InvalidParameterError
        ``path`` is an existing directory (or an existing file and not
        ``overwrite``), its directory cannot be created or written, or (for a
        figure) its suffix is not a supported format.

    Examples
    --------
    >>> import tempfile
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     output_file(tmp, param="--plot")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    crlb.errors.InvalidParameterError: --plot ...: is a directory; give a file name
    """
    p = Path(path)
    if str(path) == "":
        raise _error(param, p, "an empty path")
    if p.is_dir():
        raise _error(param, p, "is a directory; give a file name")
    if figure:
        fmt = p.suffix.lower().lstrip(".")
        known = figure_formats()
        if not fmt:
            raise _error(
                param, p, "cannot tell the figure format: give a suffix such as .png or .pdf"
            )
        if fmt not in known:
            listed = ", ".join(f".{f}" for f in sorted(known))
            raise _error(param, p, f"unsupported figure format '.{fmt}' (supported: {listed})")
    if p.exists() and not overwrite:
        raise _error(param, p, "exists already; remove it or choose another name")
    if p.exists() and not os.access(p, os.W_OK):
        raise _error(param, p, "exists and is not writable")
    _creatable(param, p, p.parent, "its directory")
    return p


def output_directory(path: str | os.PathLike[str], *, param: str) -> Path:
    """Check that files can be written into the directory ``path`` (existing or to be made).

    Parameters
    ----------
    path : str or path-like
        The directory to be written into later.
    param : str
        The option or parameter that gave it (named in the error).

    Returns
    -------
    Path

    Raises
    ------
    InvalidParameterError
        ``path`` is an existing file, or it cannot be created or written into.

    Examples
    --------
    >>> import tempfile
    >>> with tempfile.NamedTemporaryFile() as f:
    ...     output_directory(f.name, param="--out")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    crlb.errors.InvalidParameterError: --out ...: is a file, not a directory
    """
    p = Path(path)
    if str(path) == "":
        raise _error(param, p, "an empty path")
    if p.exists() and not p.is_dir():
        raise _error(param, p, "is a file, not a directory")
    _creatable(param, p, p, "the directory")
    return p
