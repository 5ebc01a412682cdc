"""The mobile theorem's F_INS (Appendix C), derived symbolically: entry point of
``crlb.paper.checks.check_symbolic_ins``."""

import runpy

if __name__ == "__main__":
    runpy.run_module("crlb.paper.checks.check_symbolic_ins", run_name="__main__", alter_sys=True)
