"""save_run checks its directory before writing anything (issue 11, class 5)."""

from __future__ import annotations

import pytest

from crlb.errors import InvalidParameterError
from crlb.vehicular import run, save_run

TINY = {"seed": 2, "burn_in": 1, "filter": {"n_particles": 50},
        "scenario": {"n_steps": 3, "vehicles_per_lane": 1, "radius": 20.0}}  # fmt: skip


def test_a_file_or_an_impossible_directory_is_refused_before_writing(tmp_path):
    m = run(TINY)
    existing = tmp_path / "metrics.json"
    existing.write_text("mine")
    for out in (existing, existing / "sub"):
        with pytest.raises(InvalidParameterError, match=f"out_dir {out}: ") as ei:
            save_run(m, out)
        assert ei.value.param == "out_dir" and ei.value.path == str(out)
    assert existing.read_text() == "mine"
    assert [p.name for p in save_run(m, tmp_path / "new")] == [
        "metrics.json", "errors.png", "errors.pdf"]  # fmt: skip
