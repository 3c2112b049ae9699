"""Sphinx configuration: the user guide (Markdown, MyST), the API reference from the
docstrings (autodoc + napoleon) and a gallery of runnable examples (sphinx-gallery).

Build with ``make docs``; warnings are errors."""

from __future__ import annotations

import os
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
os.environ.setdefault("MPLBACKEND", "Agg")

project = "p2a"
author = "the p2a developers"
copyright = "2026, the p2a developers"

extensions = [
    "myst_parser",
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.napoleon",
    "sphinx.ext.mathjax",
    "sphinx_gallery.gen_gallery",
]

source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
exclude_patterns = ["_build", "auto_examples/*.ipynb", "auto_examples/*.py", "auto_examples/*.zip",
                    "auto_examples/*.md5", "auto_examples/*.json"]
myst_heading_anchors = 3
myst_enable_extensions = ["dollarmath"]

autosummary_generate = True
autodoc_default_options = {"members": True, "show-inheritance": True, "ignore-module-all": True}
autodoc_member_order = "bysource"
autodoc_typehints = "description"
napoleon_google_docstring = True
napoleon_numpy_docstring = False

sphinx_gallery_conf = {
    "examples_dirs": str(ROOT / "examples"),
    "gallery_dirs": "auto_examples",
    "filename_pattern": r"/plot_",
    "download_all_examples": False,
    "remove_config_comments": True,
    "within_subsection_order": "FileNameSortKey",
}

# Two classes may share a short name in different subpackages (a link's Channel and the
# takeover settings' Channel); a type hint naming one is then ambiguous to Sphinx, not wrong.
suppress_warnings = ["ref.python"]

html_theme = "furo"
html_title = "p2a"
html_static_path: list[str] = []


def _escape_bars(app, what, name, obj, options, lines):
    """``|x|`` in a docstring is a norm or an absolute value and ``a|b`` an alternative, not an
    RST substitution: escape each bar outside inline literals and tables."""
    for i, line in enumerate(lines):
        if line.lstrip().startswith(("|", "+")):          # an RST table row
            continue
        parts = line.split("``")
        lines[i] = "``".join(p if k % 2 else p.replace("|", "\\|") for k, p in enumerate(parts))


def setup(app):
    app.connect("autodoc-process-docstring", _escape_bars)
