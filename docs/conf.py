# Sphinx configuration of tgq's documentation: markdown pages (MyST), the Python API from
# the docstrings (autodoc, importing the installed or PYTHONPATH tgq with its compiled core)
# and the C++ API from the public headers' /// comments (_ext/cpp_headers.py).
# Built with warnings as errors by scripts/test.sh:
#   python3 -P -m sphinx -W --keep-going -q -b html docs build/docs
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent / "_ext"))

project = "tgq"
author = "the tgq authors"
copyright = "the tgq authors"
extensions = ["myst_parser", "sphinx.ext.autodoc", "sphinx.ext.napoleon", "cpp_headers", "cli_help"]
source_suffix = {".md": "markdown"}
root_doc = "index"
exclude_patterns = ["_build"]
myst_heading_anchors = 3
autodoc_member_order = "bysource"
autodoc_typehints = "none"  # the signatures' annotations name private types
autodoc_default_options = {"members": True, "undoc-members": False}
napoleon_numpy_docstring = True
napoleon_google_docstring = False
# furo: a content column that code blocks fit (docs' code lines are at most 88 characters,
# tests/test_docs.py), a sidebar of the pages, and a light and a dark scheme.
html_theme = "furo"
html_title = "tgq"
html_static_path = []
# Figures and file names in the pages refer to the repository, not to the site.
suppress_warnings = ["myst.xref_missing"]
