"""reproduce and run_checks check their output directory before running anything (issue 11)."""

from __future__ import annotations

import pytest

from crlb.errors import InvalidParameterError
from crlb.paper import reproduce, run_checks


@pytest.fixture
def no_checks(monkeypatch):
    import importlib

    def refuse(name, *args, **kw):
        if name.startswith("crlb.paper."):
            raise AssertionError(f"{name} was imported before the output was checked")
        return real(name, *args, **kw)

    real = importlib.import_module
    monkeypatch.setattr(importlib, "import_module", refuse)


def test_a_file_as_the_output_directory_is_refused_first(tmp_path, no_checks):
    report = tmp_path / "report.md"
    report.write_text("mine")
    for call in (
        lambda out: reproduce(out, checks=["check_mobile"], figures=[]),
        lambda out: run_checks(names=["check_mobile"], out=out),
    ):
        for out in (report, report / "sub"):
            with pytest.raises(InvalidParameterError, match=f"out {out}: ") as ei:
                call(out)
            assert ei.value.param == "out"
    assert report.read_text() == "mine"
