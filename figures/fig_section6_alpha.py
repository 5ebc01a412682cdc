"""Section VI, Fig. "ErrorAlpha": error against the fraction of LOS readings alpha: entry point of
``crlb.paper.figures.fig_section6_alpha``."""

import runpy

if __name__ == "__main__":
    runpy.run_module("crlb.paper.figures.fig_section6_alpha", run_name="__main__", alter_sys=True)
