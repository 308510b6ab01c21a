"""Sphinx configuration for the hermite documentation.

Build (from the repository root, after ``pip install -e '.[docs]'``)::

    sphinx-build -W --keep-going -b html docs docs/_build/html

Figures are drawn at build time by the library itself: ``.. plot::`` directives run the
scripts in ``docs/figures/`` (matplotlib's plot directive), and a ``builder-inited`` hook runs
``docs/scripts/equal_distance_gif.py``, which writes ``docs/_generated/equal_distance.gif``.
The built site fetches nothing from the network: MathJax comes from ``sphinx-mathjax-offline``.
"""

from __future__ import annotations

import importlib.util
import os
import sys
from pathlib import Path

# Headless and deterministic: matplotlib must use Agg before anything imports pyplot.
os.environ.setdefault("MPLBACKEND", "Agg")
import matplotlib

matplotlib.use("Agg")

import hermite

DOCS = Path(__file__).resolve().parent
GENERATED = DOCS / "_generated"

# -- project -------------------------------------------------------------------------------------

project = "hermite"
author = "the hermite developers"
copyright = "2026, the hermite developers"
release = hermite.__version__
version = ".".join(release.split(".")[:2])

# -- extensions ----------------------------------------------------------------------------------

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.doctest",
    "sphinx.ext.mathjax",
    # MathJax 3 bundled in the package and copied to ``_static/mathjax``; the extension points
    # ``mathjax_path`` at that copy, so formulas render with no network (no CDN).
    "sphinx-mathjax-offline",
    "numpydoc",
    "matplotlib.sphinxext.plot_directive",
]

exclude_patterns = ["_build", "_generated", "figures", "scripts", ".gitignore"]
templates_path: list[str] = []
default_role = "code"

# autodoc / autosummary: the numpydoc docstrings already give every type, so signatures stay
# short (numpy's ArrayLike alias would otherwise expand into a page-wide union).
autodoc_typehints = "none"
autodoc_member_order = "bysource"
autodoc_default_options = {"members": True, "undoc-members": False}
autosummary_generate = False  # the summary tables link to the explicit API pages

# numpydoc: autodoc lists the members; numpydoc must not add its own member tables as well.
numpydoc_show_class_members = False
numpydoc_show_inherited_class_members = False
numpydoc_class_members_toctree = False
numpydoc_attributes_as_param_list = True
numpydoc_xref_param_type = False

# doctest builder (``sphinx-build -b doctest docs docs/_build/doctest``): it runs the
# ``.. doctest::`` and ``.. testcode::`` blocks of these pages. The docstrings' own examples
# are pytest's (``--doctest-modules`` with its NUMBER option and each module's globals), so the
# plain ``>>>`` blocks that autodoc brings in are left alone here.
doctest_test_doctest_blocks = ""
doctest_global_setup = "import numpy as np\nimport hermite\n"
import doctest as _doctest  # noqa: E402

doctest_default_flags = (
    _doctest.ELLIPSIS | _doctest.NORMALIZE_WHITESPACE | _doctest.DONT_ACCEPT_TRUE_FOR_1
)

# -- plot directive ------------------------------------------------------------------------------

plot_include_source = False
plot_html_show_source_link = False
plot_html_show_formats = False
plot_formats = [("png", 110)]
plot_pre_code = "import numpy as np\nimport matplotlib.pyplot as plt\nimport hermite\n"
plot_rcparams = {
    "figure.figsize": (6.4, 4.0),
    "figure.autolayout": True,
    "savefig.facecolor": "white",
    "axes.grid": True,
    "grid.alpha": 0.3,
    "font.size": 9,
}
plot_apply_rcparams = True
plot_basedir = str(DOCS)  # ``.. plot:: figures/basis.py``

# -- HTML ----------------------------------------------------------------------------------------

html_theme = "furo"
html_title = f"hermite {release}"
html_static_path: list[str] = []
html_theme_options = {"navigation_with_keys": True}

# -- build-time animation ------------------------------------------------------------------------


def _make_animation(app: object) -> None:
    """Write ``_generated/equal_distance.gif`` before the sources are read."""
    script = DOCS / "scripts" / "equal_distance_gif.py"
    spec = importlib.util.spec_from_file_location("_equal_distance_gif", script)
    assert spec is not None
    assert spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    module.main(GENERATED / "equal_distance.gif")


_LAYERS = ("basis", "spline", "tangents", "arclength", "frames")


def _public_name(app, env, node, contnode):  # type: ignore[no-untyped-def]
    """Resolve references to the layer modules' names onto the documented public names.

    The API pages document ``hermite.HermiteSpline`` and friends where users import them, so a
    docstring's ``:class:`~hermite.spline.HermiteSpline``` or, inside ``hermite.arclength``,
    ``:attr:`ArcLengthTable.max_error``` would otherwise render as plain text.
    """
    if node.get("refdomain") != "py":
        return None
    target = node["reftarget"]
    parts = target.split(".")
    if parts[0] == "hermite" and len(parts) > 2 and parts[1] in _LAYERS:
        public = "hermite." + ".".join(parts[2:])
    elif parts[0] != "hermite":
        public = "hermite." + target
    else:
        return None
    domain = env.get_domain("py")
    return domain.resolve_xref(
        env, node.get("refdoc", ""), app.builder, node["reftype"], public, node, contnode
    )


def setup(app: object) -> dict[str, object]:
    """Connect the animation hook and the reference resolver."""
    app.connect("builder-inited", _make_animation)  # type: ignore[attr-defined]
    app.connect("missing-reference", _public_name)  # type: ignore[attr-defined]
    return {"parallel_read_safe": True}
