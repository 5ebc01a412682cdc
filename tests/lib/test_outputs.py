"""crlb._lib.outputs: output paths checked before the work (issue 11, class 5)."""

from __future__ import annotations

import os

import pytest

from crlb._lib.outputs import figure_formats, output_directory, output_file
from crlb.errors import InvalidParameterError


def test_figure_formats_are_what_matplotlib_writes():
    from matplotlib.figure import Figure

    formats = figure_formats()
    assert {"png", "pdf", "svg", "eps"} <= formats
    assert formats <= set(Figure().canvas.get_supported_filetypes())
    assert "txt" not in formats and "doc" not in formats


def test_good_paths_pass_and_nothing_is_created(tmp_path):
    assert output_file(tmp_path / "a" / "b" / "plot.PNG", param="p", figure=True).name == "plot.PNG"
    assert output_directory(tmp_path / "new" / "dir", param="p") == tmp_path / "new" / "dir"
    (tmp_path / "old.png").write_text("x")
    assert output_file(tmp_path / "old.png", param="p", figure=True)  # overwriting is fine
    assert output_directory(tmp_path, param="p") == tmp_path
    assert sorted(p.name for p in tmp_path.iterdir()) == ["old.png"]  # nothing was made


@pytest.mark.parametrize(
    ("call", "match"),
    [
        (lambda d: output_file(d / "plot.txt", param="--plot", figure=True), "unsupported"),
        (lambda d: output_file(d / "plot", param="--plot", figure=True), "cannot tell"),
        (lambda d: output_file(d, param="--plot"), "is a directory"),
        (lambda d: output_file(d / "f" / "x.png", param="--plot"), "f is a file"),
        (lambda d: output_file(d / "f", param="--plot", overwrite=False), "exists already"),
        (lambda d: output_file("", param="--plot"), "an empty path"),
        (lambda d: output_directory(d / "f", param="--out"), "is a file, not a directory"),
        (lambda d: output_directory(d / "f" / "g" / "h", param="--out"), "cannot be created"),
        (lambda d: output_directory("", param="--out"), "an empty path"),
    ],
)
def test_bad_paths_name_the_option_and_the_path(tmp_path, call, match):
    (tmp_path / "f").write_text("x")
    with pytest.raises(InvalidParameterError, match=match) as ei:
        call(tmp_path)
    assert ei.value.param in ("--plot", "--out") and ei.value.path is not None
    assert str(ei.value).startswith(ei.value.param + " ")


def test_unwritable_places(tmp_path, monkeypatch):
    real = os.access
    locked = tmp_path / "locked"
    locked.mkdir()
    monkeypatch.setattr(
        os, "access", lambda p, mode: False if str(p) == str(locked) else real(p, mode)
    )
    with pytest.raises(InvalidParameterError, match=r"is not writable \(no write permission"):
        output_directory(locked, param="--out")
    with pytest.raises(InvalidParameterError, match="cannot be created"):
        output_directory(locked / "sub", param="--out")
    with pytest.raises(InvalidParameterError, match="its directory is not writable"):
        output_file(locked / "x.png", param="--plot", figure=True)
