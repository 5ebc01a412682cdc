"""Section VI, Fig. "Neff": the effective number of particles against time: entry point of
``crlb.paper.figures.fig_section6_neff``."""

import runpy

if __name__ == "__main__":
    runpy.run_module("crlb.paper.figures.fig_section6_neff", run_name="__main__", alter_sys=True)
