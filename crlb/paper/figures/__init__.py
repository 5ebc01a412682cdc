"""Scripts that regenerate the paper's figures (and a few beyond it).

One module ``fig_<name>.py`` per figure, each with
``main(out_dir, quick=False) -> list[pathlib.Path]`` writing PNG and PDF files
through :func:`crlb.plotting.save_figure`, and a command line built by
:func:`figure_main`. ``crlb reproduce`` runs them all.
"""

from ._common import figure_main

__all__ = ["figure_main"]
