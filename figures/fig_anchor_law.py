"""Theorem 2 (anchors): exact mean ``Tr(F~^-1)`` with error bars against the law, vs ``M~``: entry
point of ``crlb.paper.figures.fig_anchor_law``."""

import runpy

if __name__ == "__main__":
    runpy.run_module("crlb.paper.figures.fig_anchor_law", run_name="__main__", alter_sys=True)
