"""Section VI, Fig. "div": the filter diverges when the INS noise is large: entry point of
``crlb.paper.figures.fig_section6_divergence``."""

import runpy

if __name__ == "__main__":
    runpy.run_module(
        "crlb.paper.figures.fig_section6_divergence", run_name="__main__", alter_sys=True
    )
