"""Check of Theorem 2 (scaling law for anchors) and Appendix A: entry point of
``crlb.paper.checks.check_anchor_law``."""

import runpy

if __name__ == "__main__":
    runpy.run_module("crlb.paper.checks.check_anchor_law", run_name="__main__", alter_sys=True)
