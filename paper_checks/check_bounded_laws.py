"""Beyond the paper: the scaling laws that hold in bounded fields: entry point of
``crlb.paper.checks.check_bounded_laws``."""

import runpy

if __name__ == "__main__":
    runpy.run_module("crlb.paper.checks.check_bounded_laws", run_name="__main__", alter_sys=True)
