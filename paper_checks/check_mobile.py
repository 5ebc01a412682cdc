"""Check of the mobile case (Section V, Theorem "Mobile case", Appendix C): entry point of
``crlb.paper.checks.check_mobile``."""

import runpy

if __name__ == "__main__":
    runpy.run_module("crlb.paper.checks.check_mobile", run_name="__main__", alter_sys=True)
