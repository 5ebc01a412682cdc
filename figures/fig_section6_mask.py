"""Section VI, Fig. "ErrorMaskAngle": error against the elevation mask (satellites seen): entry
point of ``crlb.paper.figures.fig_section6_mask``."""

import runpy

if __name__ == "__main__":
    runpy.run_module("crlb.paper.figures.fig_section6_mask", run_name="__main__", alter_sys=True)
