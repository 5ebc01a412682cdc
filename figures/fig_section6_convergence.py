"""Section VI, Fig. "conv": error convergence against the distance travelled: entry point of
``crlb.paper.figures.fig_section6_convergence``."""

import runpy

if __name__ == "__main__":
    runpy.run_module(
        "crlb.paper.figures.fig_section6_convergence", run_name="__main__", alter_sys=True
    )
