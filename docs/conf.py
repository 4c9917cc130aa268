"""Sphinx configuration: MyST Markdown pages, the Furo theme, autodoc of the public modules.

The env's page is generated here, before the build, from the code (``_scripts/generate.py``);
``scripts/docs.sh`` builds with warnings as errors.
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE / "_scripts"))

import docstrings  # noqa: E402
import generate  # noqa: E402

import prismatic_arm  # noqa: E402, F401  (registers the ids)

project = "prismatic-arm"
author = "the prismatic-arm authors"
copyright = f"2026, {author}"

extensions = [
    "myst_parser",
    "sphinx.ext.autodoc",
    "sphinx.ext.mathjax",
]
myst_enable_extensions = ["dollarmath", "substitution", "colon_fence"]
myst_heading_anchors = 3
myst_substitutions = generate.substitutions()
source_suffix = {".md": "markdown"}
exclude_patterns = ["_build", "_scripts", "_generated"]
html_theme = "furo"
html_title = "prismatic-arm"
html_static_path = ["_static"]
# Single backquotes in docstrings are code, as in Markdown.
default_role = "code"

autodoc_default_options = {"members": True, "undoc-members": False, "show-inheritance": True}
autodoc_member_order = "bysource"
# A method without its own docstring shows none, not Gymnasium's base-class text.
autodoc_inherit_docstrings = False
autodoc_typehints = "none"
# Optional dependencies of public modules (the sb3 extra): the site builds with the docs extra
# alone.
autodoc_mock_imports = ["stable_baselines3"]

#: Pages generated from the code at every build (not committed).
GENERATED_PAGES = {
    "environments/prismatic_arm.md": generate.env_page,
    "api.md": generate.api_page,
    "_generated/params.md": generate.params_table,
    "_generated/headline.md": generate.headline,
    "_generated/bearing_summary.md": generate.bearing_summary,
}


def _write_generated(app: Any) -> None:
    for name, make in GENERATED_PAGES.items():
        path = HERE / name
        path.parent.mkdir(parents=True, exist_ok=True)
        text = make()
        if not path.exists() or path.read_text(encoding="utf-8") != text:
            path.write_text(text, encoding="utf-8")


def setup(app: Any) -> None:
    app.connect("builder-inited", _write_generated)
    app.connect("autodoc-process-docstring", docstrings.process_docstring)
