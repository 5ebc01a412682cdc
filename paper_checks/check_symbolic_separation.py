"""Theorem 1 (separation principle), derived symbolically: entry point of
``crlb.paper.checks.check_symbolic_separation``."""

import runpy

if __name__ == "__main__":
    runpy.run_module(
        "crlb.paper.checks.check_symbolic_separation", run_name="__main__", alter_sys=True
    )
