"""Theorem 3 (scaling law for agents) and Appendix B, derived symbolically: entry point of
``crlb.paper.checks.check_symbolic_agent_law``."""

import runpy

if __name__ == "__main__":
    runpy.run_module(
        "crlb.paper.checks.check_symbolic_agent_law", run_name="__main__", alter_sys=True
    )
