"""Check of Theorem 1 (separation principle): ``F = g(p_NOISE) F_G``: entry point of
``crlb.paper.checks.check_separation``."""

import runpy

if __name__ == "__main__":
    runpy.run_module("crlb.paper.checks.check_separation", run_name="__main__", alter_sys=True)
