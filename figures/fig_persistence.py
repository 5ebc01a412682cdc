"""What persistent LOS/NLOS states cost: the valid bound against rho: entry point of
``crlb.paper.figures.fig_persistence``."""

import runpy

if __name__ == "__main__":
    runpy.run_module("crlb.paper.figures.fig_persistence", run_name="__main__", alter_sys=True)
