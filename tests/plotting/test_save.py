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


# ---------------------------------------------------------------------- issue 11: bad paths


@pytest.mark.parametrize(
    ("target", "match"),
    [
        ("out.txt", r"^out .*out\.txt: unsupported figure format '\.txt' \(supported: .*\.png"),
        ("{file}/x.png", r"its directory cannot be created: .*file is a file"),
        ("{tmp}", "is a directory; give a file name"),
    ],
)
def test_bad_single_files_are_refused_before_writing(tmp_path, target, match):
    (tmp_path / "file").write_text("x")
    out = target.format(file=tmp_path / "file", tmp=tmp_path)
    if not out.startswith("/"):
        out = str(tmp_path / out)
    with pytest.raises(InvalidParameterError, match=match) as ei:
        save_figure(Figure(figsize=(1.0, 1.0)), out)
    assert ei.value.param == "out" and ei.value.path == out
    assert sorted(p.name for p in tmp_path.iterdir()) == ["file"]  # nothing written


def test_a_directory_that_cannot_be_made_is_refused(tmp_path):
    (tmp_path / "file").write_text("x")
    with pytest.raises(InvalidParameterError, match="the directory cannot be created") as ei:
        save_figure(Figure(figsize=(1.0, 1.0)), tmp_path / "file" / "sub", "f")
    assert ei.value.param == "out"


def test_plot_functions_name_their_path_parameter(tmp_path):
    from crlb.plotting import plot_run

    metrics = {"per_step": {k: [0.0, 1.0] for k in ("distance", "mean_error", "p90_error",
                                                     "rmse", "bound_full_rms",
                                                     "bound_causal_rms")}}  # fmt: skip
    with pytest.raises(InvalidParameterError, match=r"^path .*errors\.txt: unsupported") as ei:
        plot_run(metrics, tmp_path / "errors.txt")
    assert ei.value.param == "path"


def test_an_os_error_while_writing_names_the_file(tmp_path, monkeypatch):
    fig = Figure(figsize=(1.0, 1.0))

    def disk_full(*args, **kw):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(fig, "savefig", disk_full)
    with pytest.raises(InvalidParameterError, match=r"cannot write the figure: No space left"):
        save_figure(fig, tmp_path / "f.png")
