"""save_figure: one resolution, PNG and PDF or a single file, for figures pyplot never saw."""

import pytest
from matplotlib.figure import Figure

from crlb.errors import InvalidParameterError
from crlb.plotting import DPI, DRAFT_DPI, save_figure


def png_width(path):
    return int.from_bytes(path.read_bytes()[16:20], "big")  # PNG IHDR width [px]


@pytest.mark.parametrize(("draft", "dpi"), [(False, DPI), (True, DRAFT_DPI)])
def test_png_and_pdf_of_a_plain_figure(tmp_path, draft, dpi):
    fig = Figure(figsize=(2.0, 1.0))
    fig.subplots().plot([0, 1], [1, 0])
    png, pdf = save_figure(fig, tmp_path / "new", "f", draft=draft)
    assert (png.name, pdf.name) == ("f.png", "f.pdf")
    assert png_width(png) == 2 * dpi and pdf.read_bytes()[:5] == b"%PDF-"
    fig.savefig(tmp_path / "again.png")  # the figure is still usable (nothing to close)


def test_single_file_format_from_the_suffix(tmp_path):
    fig = Figure(figsize=(1.5, 1.0))
    (png,) = save_figure(fig, tmp_path / "sub" / "one.png")
    (svg,) = save_figure(fig, tmp_path / "one.svg", bbox_inches="tight")
    assert png_width(png) == int(1.5 * DPI)  # the one DPI, also for a single raster
    assert svg.read_text().lstrip().startswith("<?xml")
    with pytest.raises(InvalidParameterError, match="suffix"):
        save_figure(fig, tmp_path / "no_suffix")
