"""Design figures: how many anchors for a target accuracy, and where to put them: entry point of
``crlb.paper.figures.fig_design``."""

import runpy

if __name__ == "__main__":
    runpy.run_module("crlb.paper.figures.fig_design", run_name="__main__", alter_sys=True)
