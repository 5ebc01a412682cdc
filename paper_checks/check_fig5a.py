"""Check of Fig. 5(a): ``1/g(p_NOISE)`` against ``sigma^2 / alpha`` for two NLOS models: entry point
of ``crlb.paper.checks.check_fig5a``."""

import runpy

if __name__ == "__main__":
    runpy.run_module("crlb.paper.checks.check_fig5a", run_name="__main__", alter_sys=True)
