"""Sphinx configuration of the dropsph documentation site.

Build: ``python -m sphinx -W --keep-going -b html docs docs/_build/html``
(``pip install ".[docs]"``). The pages are the Markdown files of this folder
(myst-parser), the notebooks of ``notebooks/`` rendered from what is stored
in them (myst-nb, never executed: a notebook run takes minutes and needs the
compiled core at full resolution), and an API reference pulled from the
docstrings of the installed package (autodoc with napoleon, numpydoc style).
"""

import dropsph

project = "dropsph"
author = "dropsph developers"
copyright = "dropsph developers"
release = dropsph.__version__
version = ".".join(release.split(".")[:2])

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.napoleon",
    "sphinx.ext.mathjax",
    "myst_nb",  # also registers myst-parser for the .md pages
]

exclude_patterns = ["_build", "**.ipynb_checkpoints"]
root_doc = "index"

# -- MyST: the pages are written for GitHub's renderer first
myst_enable_extensions = ["dollarmath", "colon_fence"]
# the pages link to each other's sections (validation.md -> accuracy.md#...)
myst_heading_anchors = 3

# -- notebooks (docs/notebooks links to the repository's notebooks/):
# shown as stored, never executed
nb_execution_mode = "off"

# -- autodoc: numpydoc-style docstrings through napoleon
napoleon_numpy_docstring = True
napoleon_google_docstring = False
napoleon_use_rtype = False
# types as text, not cross-references: the docstrings write shapes like
# "(n_fluid, dim)", whose words would resolve to several attributes
napoleon_use_param = False
autodoc_member_order = "bysource"
autodoc_typehints = "description"
autodoc_default_options = {"members": True, "show-inheritance": False}
autosummary_generate = False

html_theme = "alabaster"
html_title = f"dropsph {release}"


def _plain_text_docstring(app, what, name, obj, options, lines):
    """The option docs of ``Physics`` come from the core's option table,
    written as plain text: its ``|grad u|`` is not a reST substitution."""
    if name == "dropsph.scene.Physics":
        lines[:] = [line.replace("|", "\\|") for line in lines]


def setup(app):
    app.connect("autodoc-process-docstring", _plain_text_docstring)
