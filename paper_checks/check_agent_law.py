"""Check of Theorem 3 (scaling law for agents), its corollary, and Appendix B: entry point of
``crlb.paper.checks.check_agent_law``."""

import runpy

if __name__ == "__main__":
    runpy.run_module("crlb.paper.checks.check_agent_law", run_name="__main__", alter_sys=True)
