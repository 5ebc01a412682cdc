"""Section VI, Fig. "ErrorVeh": error against the communication radius: entry point of
``crlb.paper.figures.fig_section6_radius``."""

import runpy

if __name__ == "__main__":
    runpy.run_module("crlb.paper.figures.fig_section6_radius", run_name="__main__", alter_sys=True)
