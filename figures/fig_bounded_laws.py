"""Beyond the paper: the anchor law that holds in bounded fields, against Theorem 2 and exact:
entry point of ``crlb.paper.figures.fig_bounded_laws``."""

import runpy

if __name__ == "__main__":
    runpy.run_module("crlb.paper.figures.fig_bounded_laws", run_name="__main__", alter_sys=True)
