"""How hard the fuzz tests try: bounded in CI, thorough with ``CRLB_FUZZ=1``.

``CRLB_FUZZ=1 python -m pytest tests/fuzz`` runs every property with many
more examples (minutes); the default keeps the whole fuzz layer to well under
a minute of CI time.
"""

from __future__ import annotations

import os
from typing import Any

from hypothesis import HealthCheck, settings

LONG = os.environ.get("CRLB_FUZZ", "") not in ("", "0")


def fuzz_settings(max_examples: int = 60, **overrides: Any) -> settings:
    """Hypothesis settings: ``max_examples`` in CI, 50 times more with ``CRLB_FUZZ=1``."""
    return settings(
        max_examples=max_examples * 50 if LONG else max_examples,
        deadline=None,
        derandomize=not LONG,  # CI runs the same examples every time; long runs explore
        suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
        **overrides,
    )
