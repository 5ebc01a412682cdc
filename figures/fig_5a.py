"""Fig. 5(a) of the paper: ``1/g`` against the LOS fraction alpha, and ``sigma^2/alpha``: entry
point of ``crlb.paper.figures.fig_5a``."""

import runpy

if __name__ == "__main__":
    runpy.run_module("crlb.paper.figures.fig_5a", run_name="__main__", alter_sys=True)
