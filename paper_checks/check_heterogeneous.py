"""Check of the heterogeneous-noise separation ``F = g(p^veh) F_G^veh + g(p^sat) F_G^sat``: entry
point of ``crlb.paper.checks.check_heterogeneous``."""

import runpy

if __name__ == "__main__":
    runpy.run_module("crlb.paper.checks.check_heterogeneous", run_name="__main__", alter_sys=True)
