"""The paper's claims and figures: the check harness and ``crlb reproduce``.

:mod:`crlb.paper.checks` holds one script per claim (``check_*.py``, each with
``main(quick=False, out=None) -> CheckResult``) and :mod:`crlb.paper.figures`
one script per figure (``fig_*.py``, each with ``main(out_dir, quick=False)``).
:func:`run_checks` and :func:`reproduce` run them; they ship inside the package,
so ``crlb check`` and ``crlb reproduce`` work from an installed wheel.
"""

from ._harness import (
    VERDICTS,
    CheckResult,
    Row,
    check_main,
    discover,
    format_table,
    report_markdown,
    run_checks,
    symbolic_row,
)
from ._reproduce import Reproduction, discover_figures, reproduce

__all__ = [
    "VERDICTS",
    "CheckResult",
    "Reproduction",
    "Row",
    "check_main",
    "discover",
    "discover_figures",
    "format_table",
    "report_markdown",
    "reproduce",
    "run_checks",
    "symbolic_row",
]
