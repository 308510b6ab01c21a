"""The optional file formats: reachable as ``hermite.<name>``, loaded only when asked for."""

from __future__ import annotations

import subprocess
import sys

import pytest

import hermite
from hermite import gltf, svg


def test_the_format_functions_are_the_package_attributes_the_issue_names():
    assert hermite.from_svg_path is svg.from_svg_path
    assert hermite.read_svg is svg.read_svg
    assert hermite.export_gltf is gltf.export_gltf
    assert {"from_svg_path", "read_svg", "export_gltf"} <= set(dir(hermite))
    with pytest.raises(AttributeError, match="no attribute 'from_svg'"):
        _ = hermite.from_svg


@pytest.mark.parametrize(
    ("name", "blocked", "extra"),
    [("from_svg_path", "svgelements", "svg"), ("export_gltf", "pygltflib", "gltf")],
)
def test_without_an_extra_hermite_imports_and_the_format_names_its_install(name, blocked, extra):
    """The core never imports the formats' libraries: blocked, `import hermite` still works."""
    script = (
        f"import sys; sys.modules[{blocked!r}] = None\n"
        "import hermite\n"
        "assert 'hermite.svg' not in sys.modules and 'hermite.gltf' not in sys.modules\n"
        "try:\n"
        f"    hermite.{name}\n"
        "except ImportError as error:\n"
        "    print(error)\n"
    )
    done = subprocess.run(
        [sys.executable, "-c", script], capture_output=True, text=True, timeout=120, check=True
    )
    assert f"pip install 'hermite[{extra}]'" in done.stdout
