"""``python -m hermite`` with no command: a printed path (the demo and car have their tests)."""

from __future__ import annotations

import subprocess
import sys

import numpy as np

from hermite.__main__ import main


def test_main_prints_points_on_the_path(capsys):
    run = subprocess.run(
        [sys.executable, "-m", "hermite"], capture_output=True, text=True, check=True, timeout=600
    )
    lines = run.stdout.strip().splitlines()
    assert lines[0].startswith("HermiteSpline(n_points=4, dim=3, n_segments=4, closed=True)")
    rows = np.array([[float(x) for x in line.split()] for line in lines[2:]])
    assert rows.shape == (17, 4)
    # the loop passes through its first waypoint at u = 0 and again at u = 4
    np.testing.assert_allclose(rows[0, 1:], [0.0, 0.0, 0.0], atol=5e-5)
    np.testing.assert_allclose(rows[-1, 1:], [0.0, 0.0, 0.0], atol=5e-5)
    np.testing.assert_allclose(rows[4, 1:], [4.0, 1.0, 0.5], atol=5e-5)
    # `path` is the default command: the same lines, here printed in this process
    main(["path"])
    assert capsys.readouterr().out == run.stdout


def test_readme_example_runs():
    """The README's Python example, as written, runs and gives the shapes its comments say."""
    import re
    from pathlib import Path

    readme = (Path(__file__).parent.parent / "README.md").read_text(encoding="utf-8")
    (example,) = re.findall(r"```python\n(.*?)```", readme, flags=re.DOTALL)
    namespace: dict[str, object] = {}
    exec(compile(example, "README.md", "exec"), namespace)
    assert namespace["points"].shape == (9, 2)
    assert namespace["evenly"].shape == (100, 2)
    assert namespace["orientation"].shape == (4,)
    assert 0.0 <= float(namespace["nearest"]) <= namespace["track"].length
