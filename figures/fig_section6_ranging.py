"""Section VI, Fig. "ErrorRanging" and Table "Neff": error and N_eff against the ranging noise:
entry point of ``crlb.paper.figures.fig_section6_ranging``."""

import runpy

if __name__ == "__main__":
    runpy.run_module("crlb.paper.figures.fig_section6_ranging", run_name="__main__", alter_sys=True)
