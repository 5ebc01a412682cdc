"""The documentation: its pages' examples run, and the site builds with warnings as errors.

The ``>>>`` examples of every Markdown page under ``docs/`` run as doctests here
(fast, no Sphinx needed), one doctest per page with the page's namespace shared
from block to block, in a temporary directory. The Sphinx build (API reference
from the docstrings, the gallery executed, every cross-reference resolved) runs
in a subprocess; it is marked ``docs`` (deselect with ``-m "not docs"``) and is
skipped, saying why, when Sphinx or an extension is not installed
(``pip install -e ".[docs]"``).
"""

from __future__ import annotations

import doctest
import importlib.util
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
DOCS = ROOT / "docs"
PAGES = sorted(
    p for p in DOCS.rglob("*.md") if not p.relative_to(DOCS).parts[0].startswith(("_", "auto_"))
)
BUILD_EXTENSIONS = ("sphinx", "numpydoc", "myst_parser", "sphinx_gallery", "pydata_sphinx_theme")
FLAGS = doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE


def pycon_blocks(text: str) -> str:
    """The page with everything but its ```` ```pycon ```` blocks blanked (line numbers kept)."""
    lines, inside = [], False
    for line in text.splitlines():
        fence = line.lstrip().startswith(("```", "~~~"))
        if fence:
            inside = not inside and line.strip().endswith("pycon")
        lines.append(line if inside and not fence else "")
    return "\n".join(lines) + "\n"


EXAMPLE_PAGES = [p for p in PAGES if ">>>" in pycon_blocks(p.read_text(encoding="utf-8"))]


def test_pages_found():
    assert len(PAGES) >= 15, [str(p) for p in PAGES]
    assert len(EXAMPLE_PAGES) >= 12, [str(p) for p in EXAMPLE_PAGES]


@pytest.mark.parametrize("page", EXAMPLE_PAGES, ids=lambda p: str(p.relative_to(DOCS)))
def test_page_examples(page, tmp_path, monkeypatch):
    """Every ``>>>`` example of a page runs and prints what the page says."""
    monkeypatch.chdir(tmp_path)  # examples may write files
    text = pycon_blocks(page.read_text(encoding="utf-8"))
    test = doctest.DocTestParser().get_doctest(text, {}, page.name, str(page), 0)
    runner = doctest.DocTestRunner(optionflags=FLAGS)
    report: list[str] = []
    try:
        runner.run(test, out=report.append)
    finally:
        test.globs.clear()
    if runner.failures:
        pytest.fail(
            f"{runner.failures} of {len(test.examples)} examples failed:\n" + "".join(report)
        )


@pytest.mark.docs
def test_sphinx_build(tmp_path):
    """``sphinx-build -W --keep-going -b html docs``: a broken reference fails."""
    missing = [name for name in BUILD_EXTENSIONS if importlib.util.find_spec(name) is None]
    if missing:
        pytest.skip(f"the docs build needs {', '.join(missing)}: pip install -e '.[docs]'")
    out = tmp_path / "html"
    env = {**os.environ, "MPLBACKEND": "Agg"}  # docs/conf.py puts this checkout first on sys.path
    cmd = [sys.executable, "-m", "sphinx", "-W", "--keep-going", "-q", "-b", "html", "-d",
           str(tmp_path / "doctrees"), str(DOCS), str(out)]  # fmt: skip
    proc = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True)
    assert proc.returncode == 0, (
        f"sphinx-build failed:\n{proc.stdout[-5000:]}\n{proc.stderr[-20000:]}"
    )
    assert (out / "index.html").is_file()
    assert (out / "api" / "generated" / "crlb.network_bounds.html").is_file()
    assert (out / "auto_examples" / "index.html").is_file()
