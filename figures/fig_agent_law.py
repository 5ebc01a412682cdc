"""Theorem 3 (agents) and its corollary: exact mean ``Tr(S^-1)`` against both, vs ``N~``: entry
point of ``crlb.paper.figures.fig_agent_law``."""

import runpy

if __name__ == "__main__":
    runpy.run_module("crlb.paper.figures.fig_agent_law", run_name="__main__", alter_sys=True)
