"""Full (smoothing) and causal (filtering) CRLB against time on a straight road (Section V): entry
point of ``crlb.paper.figures.fig_mobile_bounds``."""

import runpy

if __name__ == "__main__":
    runpy.run_module("crlb.paper.figures.fig_mobile_bounds", run_name="__main__", alter_sys=True)
