"""Saving figures the same way everywhere: a PNG for reports and a vector PDF.

Used by the figure scripts (``figures/``) and by the library's own plotting
functions, so every figure crlb writes has the same resolution and formats.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

__all__ = ["DPI", "DRAFT_DPI", "save_figure"]

#: PNG resolution of a report figure [dots per inch]; the PDF is vector.
DPI = 200
#: PNG resolution of a draft (quick runs, tests).
DRAFT_DPI = 80


def save_figure(fig: Any, out_dir: str | Path, name: str, *, draft: bool = False, **kw: Any):
    """Write ``out_dir/name.png`` and ``out_dir/name.pdf``, then close the figure.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure (closed afterwards).
    out_dir : str or Path
        Directory, created if needed.
    name : str
        File name without extension.
    draft : bool
        PNG at :data:`DRAFT_DPI` instead of :data:`DPI` (quick runs).
    **kw
        More keywords of :meth:`~matplotlib.figure.Figure.savefig`
        (e.g. ``bbox_inches="tight"``).

    Returns
    -------
    list of Path
        The PNG and the PDF.
    """
    import matplotlib.pyplot as plt

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths = [out / f"{name}.png", out / f"{name}.pdf"]
    fig.savefig(paths[0], dpi=DRAFT_DPI if draft else DPI, **kw)
    fig.savefig(paths[1], **kw)
    plt.close(fig)
    return paths
