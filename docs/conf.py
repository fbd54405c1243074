"""Sphinx configuration of the elevator-analysis documentation.

Build it from the repository's root (warnings are errors)::

    python -m sphinx -W -b html docs docs/_build/html

The API reference is generated from the docstrings (autosummary + numpydoc); the gallery is
built by running ``examples/*.py`` (sphinx-gallery), whose figures are the PNG files those
scripts save. Nothing is fetched from the network, at build time (no intersphinx) or when
the pages are read (MathJax is copied into the site).
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

DOCS = Path(__file__).resolve().parent
ROOT = DOCS.parent
sys.path.insert(0, str(ROOT))          # document the checkout's package, not another install
sys.path.insert(0, str(DOCS / "_ext"))  # ea_docs: the gallery's scraper and the reference check

# The gallery's scripts read their settings from the environment: a sample period of 2 ms
# (the quick report's; at 5 ms the designed PI is unstable) keeps the whole build under about
# two minutes, and their figures go to the folder that ea_docs' scraper watches.
os.environ.setdefault("MPLBACKEND", "Agg")
os.environ["EA_TOUR_H"] = os.environ.get("EA_DOCS_H", "0.002")
os.environ["EA_TOUR_OUT"] = str(DOCS / "_build" / "gallery_figures")

import elevator_analysis  # noqa: E402

project = "elevator-analysis"
author = "elevator-analysis developers"
copyright = "elevator-analysis developers"
release = version = elevator_analysis.__version__

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.mathjax",
    "sphinx-mathjax-offline",           # MathJax copied into the site: it reads offline
    "numpydoc",
    "myst_parser",
    "sphinx_gallery.gen_gallery",
    "ea_docs",
]

source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
exclude_patterns = ["_build", "auto_examples/*.ipynb",
                    "auto_examples/*.py", "auto_examples/*.zip", "auto_examples/*.json"]
templates_path = ["_templates"]
root_doc = "index"

# --- API reference: one page per public name, from its numpydoc docstring
autosummary_generate = True
autosummary_imported_members = True
autodoc_default_options = {"members": False}
autodoc_typehints = "none"              # the numpydoc sections give types and units
numpydoc_show_class_members = False     # the class template lists the members itself
numpydoc_class_members_toctree = False
numpydoc_xref_param_type = False

# --- MyST: the README's tour and the changelog are included from their Markdown files
myst_heading_anchors = 3
suppress_warnings = ["myst.header"]     # the included README starts below its own title

# --- gallery: examples/*.py run at build time; their saved PNGs are the figures
sphinx_gallery_conf = {
    "examples_dirs": str(ROOT / "examples"),
    "gallery_dirs": "auto_examples",
    "filename_pattern": r"\.py$",        # run every example: their figures come from running
    "image_scrapers": ("ea_docs.saved_pngs",),
    "download_all_examples": False,
    "remove_config_comments": True,
    "within_subsection_order": "FileNameSortKey",
    "matplotlib_animations": False,
    "show_memory": False,
    "capture_repr": ("__repr__",),
    "abort_on_example_error": True,
}

# --- HTML
html_theme = "pydata_sphinx_theme"
html_title = f"elevator-analysis {release}"
html_static_path: list[str] = []
html_theme_options = {
    "navigation_with_keys": False,
    "show_toc_level": 2,
    "footer_start": ["copyright"],
    "footer_end": [],
    "secondary_sidebar_items": ["page-toc"],
}
html_sidebars = {"index": [], "changelog": []}
html_show_sourcelink = False
