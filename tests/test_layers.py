"""The package's layers: every import, at any depth of any module, points to a module before it.

The order below is the one the package docstring states. A module may import the modules listed
before it (its own layer's earlier modules and every lower layer), never one after it, so there
is no cycle. NumPy references (``_*_reference``) are for the tests: only other references may
import them. Every module of the package must be placed here, so a new one is placed on purpose.
"""

from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest

import hermite

SOURCE = Path(hermite.__file__).parent

LAYERS: list[tuple[str, list[str]]] = [
    (
        "foundations",
        [
            "_validation", "_deprecation", "_attributes", "_cache", "_threads", "_jit",
            "_quadrature", "_table_layout", "_frame_math", "_kernel_tools", "_pictures",
            "_knots",
        ],
    ),
    ("basis", ["basis"]),
    ("spline", ["_spline_reference", "_spline_kernels", "_bezier", "spline", "svg"]),
    (
        "tangents and closest points",
        ["tangents", "_closest_reference", "_closest_kernels", "closest"],
    ),
    (
        "arc length",
        [
            "_arclength_build_kernels", "_interval_kernels", "_arclength_kernels",
            "_closest_near_kernels",
            "_arclength_reference",
            "_arclength_build", "_arclength_queries", "arclength", "accuracy",
        ],
    ),
    (
        "orientation",
        [
            "quaternion", "_frames_kernels", "_rmf_kernels", "_frame_query_kernels",
            "_frames_reference", "_frame_nodes",
            "frames", "orientation", "engines", "gltf",
        ],
    ),
    ("motion and editing", ["follower", "_chunks", "edit"]),
    (
        "batches of paths",
        ["_batch_tangents", "_batch_kernels", "_batch_reference", "_spline_batch", "batch",
         "distributed"],
    ),
    (
        "the package and its programs",
        ["_compat", "__init__", "car", "_explainer_api", "_websocket", "explainer", "demo",
         "__main__"],
    ),
]  # fmt: skip

ORDER = [name for _, modules in LAYERS for name in modules]
POSITION = {name: k for k, name in enumerate(ORDER)}


def module_files() -> dict[str, Path]:
    return {path.stem: path for path in sorted(SOURCE.glob("*.py"))}


def imported_modules(path: Path) -> set[str]:
    """The package modules ``path`` imports, anywhere in the file (functions, TYPE_CHECKING)."""
    found: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            for alias in node.names:
                parts = alias.name.split(".")
                if parts[0] == "hermite":
                    found.add(parts[1] if len(parts) > 1 else "__init__")
        elif isinstance(node, ast.ImportFrom):
            assert node.level == 0, f"{path.name}: relative import of {node.module!r}"
            parts = (node.module or "").split(".")
            if parts[0] != "hermite":
                continue
            if len(parts) > 1:
                found.add(parts[1])
                continue
            for alias in node.names:  # from hermite import X: a module, or the package's X
                found.add(alias.name if (SOURCE / f"{alias.name}.py").exists() else "__init__")
    return found


def test_every_module_has_a_place_in_the_order():
    files = set(module_files())
    assert files == set(ORDER), (
        f"unplaced: {sorted(files - set(ORDER))}; gone: {sorted(set(ORDER) - files)}"
    )
    assert len(ORDER) == len(set(ORDER))


@pytest.mark.parametrize("name", ORDER)
def test_imports_point_down(name):
    path = module_files()[name]
    for target in sorted(imported_modules(path) - {name}):
        assert target in POSITION, f"{name} imports {target}, which has no place in the order"
        assert POSITION[target] < POSITION[name], (
            f"{name} imports {target}, which comes after it in the layer order"
        )


@pytest.mark.parametrize("name", [n for n in ORDER if not n.endswith("_reference")])
def test_references_are_for_the_tests(name):
    references = {t for t in imported_modules(module_files()[name]) if t.endswith("_reference")}
    assert not references, f"{name} imports the NumPy reference(s) {sorted(references)}"


def test_the_import_graph_has_no_cycle():
    # implied by the order, checked on its own so a cycle is reported as one
    graph = {name: imported_modules(path) - {name} for name, path in module_files().items()}
    state: dict[str, str] = {}

    def visit(node: str, trail: list[str]) -> None:
        if state.get(node) == "done":
            return
        assert state.get(node) != "open", f"import cycle: {' -> '.join([*trail, node])}"
        state[node] = "open"
        for target in sorted(graph.get(node, ())):
            visit(target, [*trail, node])
        state[node] = "done"

    for name in sorted(graph):
        visit(name, [])


def test_the_package_docstring_states_the_order():
    named = re.findall(r":mod:`hermite\.(\w+)`", hermite.__doc__ or "")
    public = [name for name in ORDER if not name.startswith("_") and name in named]
    assert named == public, f"the docstring lists {named}; the order is {public}"
    assert set(named) >= {n for n in ORDER if not n.startswith("_") and n != "__main__"}


def test_no_module_is_over_about_500_lines():
    sizes = {name: len(path.read_text().splitlines()) for name, path in module_files().items()}
    assert max(sizes.values()) <= 520, {n: s for n, s in sizes.items() if s > 520}


def test_the_check_sees_imports_inside_functions(tmp_path):
    # the scan must not miss a deferred import, the way the old cycle hid inside a method
    module = tmp_path / "sample.py"
    module.write_text(
        "def f():\n    from hermite.frames import FrameTable\n    import hermite.follower\n"
        "if True:\n    from hermite import closest, HermiteSpline\n"
    )
    assert imported_modules(module) == {"frames", "follower", "closest", "__init__"}
