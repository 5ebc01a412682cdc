"""Check of Fig. 5(b): ``g'(alpha) = dg/dalpha`` for the Gaussian / ex-Gaussian mixture: entry point
of ``crlb.paper.checks.check_fig5b``."""

import runpy

if __name__ == "__main__":
    runpy.run_module("crlb.paper.checks.check_fig5b", run_name="__main__", alter_sys=True)
