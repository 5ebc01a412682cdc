"""Section VI, Fig. "ErrorINS": error against the INS noise sigma_INS: entry point of
``crlb.paper.figures.fig_section6_ins``."""

import runpy

if __name__ == "__main__":
    runpy.run_module("crlb.paper.figures.fig_section6_ins", run_name="__main__", alter_sys=True)
