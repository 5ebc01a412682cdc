"""Fig. 6 of the paper: the sky seen from 0 deg latitude, 0 deg longitude at GPS TOW 568800 s: entry
point of ``crlb.paper.figures.fig_skyplot``."""

import runpy

if __name__ == "__main__":
    runpy.run_module("crlb.paper.figures.fig_skyplot", run_name="__main__", alter_sys=True)
