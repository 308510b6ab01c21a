"""The README's main job, ``python -m hermite``."""

from __future__ import annotations

import runpy

import numpy as np


def test_main_prints_points_on_the_path(capsys, monkeypatch):
    monkeypatch.setattr("sys.argv", ["python -m hermite"])
    runpy.run_module("hermite", run_name="__main__")
    lines = capsys.readouterr().out.strip().splitlines()
    assert lines[0].startswith("HermiteSpline(n_points=4, dim=3, n_segments=4, closed=True)")
    rows = np.array([[float(x) for x in line.split()] for line in lines[2:]])
    assert rows.shape == (17, 4)
    # the loop passes through its first waypoint at u = 0 and again at u = 4
    np.testing.assert_allclose(rows[0, 1:], [0.0, 0.0, 0.0], atol=5e-5)
    np.testing.assert_allclose(rows[-1, 1:], [0.0, 0.0, 0.0], atol=5e-5)
    np.testing.assert_allclose(rows[4, 1:], [4.0, 1.0, 0.5], atol=5e-5)
