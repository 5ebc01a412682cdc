"""Test of the sky plot figure script over crlb.gnss (crlb.paper.figures.fig_skyplot)."""

from __future__ import annotations

import pytest


def load_figure_module():
    from crlb.paper.figures import fig_skyplot

    return fig_skyplot


@pytest.mark.parametrize("galileo", [False, True])
def test_skyplot_quick_writes_png_and_pdf(tmp_path, galileo):
    paths = load_figure_module().main(tmp_path, quick=True, galileo=galileo)
    assert [p.suffix for p in paths] == [".png", ".pdf"]
    assert all(p.is_file() and p.stat().st_size > 1000 for p in paths)
    assert paths[0].read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert paths[1].read_bytes()[:5] == b"%PDF-"
