"""Sphinx configuration of the crlb documentation.

Build (what the test suite runs, warnings as errors)::

    python -m sphinx -W --keep-going -b html docs docs/_build/html

The prose pages are MyST Markdown, the API reference is autosummary over the
curated public names (``docs/api/``), the gallery is sphinx-gallery over
``docs/examples/plot_*.py``. The project's own Sphinx glue (alias
resolution, the gallery's figure scraper, the API completeness check) is the
local extension ``docs/_ext/crlb_docs.py``.
"""

import os
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE / "_ext"))
sys.path.insert(0, str(HERE.parent))  # the checkout's crlb, not an installed one

import crlb  # noqa: E402

project = "crlb"
author = "crlb developers"
copyright = "crlb developers"
release = version = crlb.__version__

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.mathjax",
    "numpydoc",
    "myst_parser",
    "sphinx_gallery.gen_gallery",
    "crlb_docs",
]

source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
root_doc = "index"
exclude_patterns = ["_build", "examples/README.rst", "**/GALLERY_HEADER.rst"]
templates_path = ["_templates"]

# Every cross-reference must resolve. There is no network here for intersphinx,
# so references into numpy, scipy, networkx, matplotlib... are rendered as code
# without a link (crlb_docs.EXTERNAL); every reference to crlb must hit a page.
nitpicky = True

# -- API reference ----------------------------------------------------------
autosummary_generate = True
autosummary_imported_members = True
autodoc_typehints = "none"  # the numpydoc Parameters section carries the types
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False
numpydoc_xref_param_type = False
add_module_names = False

# -- MyST --------------------------------------------------------------------
myst_enable_extensions = ["dollarmath", "colon_fence", "deflist"]
myst_heading_anchors = 3

# -- Gallery -----------------------------------------------------------------
sphinx_gallery_conf = {
    "examples_dirs": "examples",
    "gallery_dirs": "auto_examples",
    "filename_pattern": r"/plot_",
    # Every build runs every example: one left out because its own text did not
    # change could hide a library change that breaks it.
    "run_stale_examples": True,
    "image_scrapers": ("matplotlib", "crlb_docs.figure_scraper"),
    "reset_modules": ("matplotlib",),
    "download_all_examples": False,
    "remove_config_comments": True,
    "show_memory": False,
    "abort_on_example_error": True,
    "only_warn_on_example_error": False,
    "capture_repr": (),  # printed output only, not the repr of a block's last value
    "within_subsection_order": "crlb_docs.GalleryOrder",
    "min_reported_time": 1,
    "matplotlib_animations": False,
    "write_computation_times": False,
}

# -- HTML --------------------------------------------------------------------
html_theme = "pydata_sphinx_theme"
html_title = "crlb"
html_theme_options = {
    "navigation_with_keys": False,
    "header_links_before_dropdown": 6,
    "show_toc_level": 2,
    "secondary_sidebar_items": ["page-toc"],
    "footer_start": ["copyright"],
    "footer_end": ["sphinx-version"],
}
html_show_sourcelink = False
html_copy_source = False
html_last_updated_fmt = None

# The gallery's figures are drawn off screen whatever the caller's environment.
os.environ.setdefault("MPLBACKEND", "Agg")
