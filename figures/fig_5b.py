"""Fig. 5(b) of the paper: ``g'(alpha) = dg/dalpha`` for the ex-Gaussian NLOS mixture: entry point
of ``crlb.paper.figures.fig_5b``."""

import runpy

if __name__ == "__main__":
    runpy.run_module("crlb.paper.figures.fig_5b", run_name="__main__", alter_sys=True)
