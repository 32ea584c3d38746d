"""Sphinx configuration of the uvwaves documentation.

Build: ``python -m sphinx -W --keep-going -b html docs docs/_build/html``
(``pip install -e '.[docs]'``). Everything comes from the repository: the
API pages from the package's docstrings (numpydoc, autosummary), the FMU,
CLI and file-format pages from where those are defined (``_ext/uvwaves_reference.py``),
the examples from ``examples/`` run at build time (sphinx-gallery).
"""

import pathlib
import sys

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(pathlib.Path(__file__).parent / "_ext"))
sys.path.insert(0, str(ROOT / "fmu_src"))   # the FMUs' adapter package, bundled, not installed

project = "uvwaves"
author = "the uvwaves developers"
copyright = "2026, the uvwaves developers"

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.mathjax",
    "sphinx-mathjax-offline",   # MathJax in _static: the math renders with no network
    "numpydoc",
    "myst_parser",
    "sphinx_gallery.gen_gallery",
    "sphinxarg.ext",
    "uvwaves_reference",
]

source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
exclude_patterns = ["_build", "auto_examples/*.ipynb", "auto_examples/*.py",
                    "auto_examples/*.zip", "auto_examples/*.json", "auto_examples/*.md5"]
myst_heading_anchors = 3
myst_enable_extensions = ["dollarmath"]

autosummary_generate = True
autodoc_default_options = {"members": True, "inherited-members": False}
numpydoc_show_class_members = False
numpydoc_xref_param_type = False

sphinx_gallery_conf = {
    "examples_dirs": str(ROOT / "examples"),
    "gallery_dirs": "auto_examples",
    "filename_pattern": r"/plot_",
    "download_all_examples": False,
    "remove_config_comments": True,
    "within_subsection_order": "FileNameSortKey",
    "image_scrapers": ("matplotlib",),
    "matplotlib_animations": False,
    "reset_modules": ("matplotlib",),
    "show_memory": False,
    "write_computation_times": False,   # its page loads scripts from the network
    "abort_on_example_error": True,
}

html_theme = "pydata_sphinx_theme"
html_title = "uvwaves"
html_theme_options = {"navigation_with_keys": False, "show_toc_level": 2,
                      "secondary_sidebar_items": ["page-toc"]}
# the reference tables take the page's width: no section navigation beside them
html_sidebars = {"reference/fmus": [], "reference/files": [], "reference/cli": [], "guide/*": [],
                 "theory": []}
html_static_path = ["_static"]
html_css_files = ["uvwaves.css"]
