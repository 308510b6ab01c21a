"""Immutable objects: pickling, equality, repr, and sharing one table between threads."""

from __future__ import annotations

import json
import os
import pickle
import shutil
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pytest

import hermite
from hermite import ArcLengthTable, FrameTable, HermiteSpline, catmull_rom


def curve(closed=False, seed=4):
    return catmull_rom(np.random.default_rng(seed).uniform(0, 10, (7, 3)), closed=closed)


@pytest.mark.parametrize("closed", [False, True])
def test_splines_pickle_to_equal_read_only_splines(closed):
    spline = curve(closed)
    copy = pickle.loads(pickle.dumps(spline))
    assert copy == spline
    assert hash(copy) == hash(spline)
    assert copy is not spline
    assert not copy.points.flags.writeable
    assert not copy.coefficients.flags.writeable
    u = np.linspace(0, spline.n_segments, 11)
    np.testing.assert_array_equal(copy(u), spline(u))


def test_spline_equality_sees_every_field():
    spline = curve()
    points, tangents = spline.points.copy(), spline.segment_tangents.copy()
    assert HermiteSpline(points, tangents) == spline
    moved = points.copy()
    moved[2, 1] += 1e-12
    assert HermiteSpline(moved, tangents) != spline
    assert HermiteSpline(points, tangents, extrapolate=True) != spline
    assert spline != "a spline"


@pytest.mark.parametrize("options", [{}, {"samples_per_segment": 8}, {"out_of_range": "error"}])
def test_tables_pickle_to_equal_tables(options):
    table = ArcLengthTable(curve(), **options)
    copy = pickle.loads(pickle.dumps(table))
    assert copy == table
    assert hash(copy) == hash(table)
    d = np.linspace(0, table.length, 17)
    np.testing.assert_array_equal(copy.sample_by_distance(d), table.sample_by_distance(d))
    assert copy.max_error == table.max_error
    assert ArcLengthTable(curve(), tolerance=1e-6) != ArcLengthTable(curve())


def test_frame_tables_pickle_with_their_options():
    table = ArcLengthTable(curve(closed=True))
    frames = FrameTable(table, mode="up_vector", roll=([0.0, 3.0], [0.2, -0.1]))
    copy = pickle.loads(pickle.dumps(frames))
    d = np.linspace(0, table.length, 13)
    np.testing.assert_array_equal(
        copy.orientation_by_distance(d), frames.orientation_by_distance(d)
    )
    assert copy.mode == "up_vector"


def test_reprs_are_readable():
    table = ArcLengthTable(curve())
    assert repr(table.spline) == "HermiteSpline(n_points=7, dim=3, n_segments=6, closed=False)"
    assert repr(table).startswith("ArcLengthTable(HermiteSpline(n_points=7")
    assert "tolerance=1e-10" in repr(table)
    assert repr(FrameTable(table)).startswith("FrameTable(ArcLengthTable(")


@pytest.mark.parametrize("options", [{}, {"samples_per_segment": 16}])
def test_eight_threads_share_one_table(options):
    table = ArcLengthTable(curve(closed=True, seed=9), **options)
    frames = FrameTable(table)
    rng = np.random.default_rng(2)
    batches = [rng.uniform(-table.length, 2 * table.length, 20_000) for _ in range(8)]
    expected = [
        (table.sample_by_distance(b), table.param_at(b), frames.orientation_by_distance(b[:500]))
        for b in batches
    ]

    def work(batch):
        return (
            table.sample_by_distance(batch),
            table.param_at(batch),
            frames.orientation_by_distance(batch[:500]),
        )

    with ThreadPoolExecutor(max_workers=8) as pool:
        results = list(pool.map(work, batches * 3))
    for index, result in enumerate(results):
        for got, want in zip(result, expected[index % 8], strict=True):
            np.testing.assert_array_equal(got, want)


def test_warm_up_runs():
    hermite.warm_up()


def test_imports_and_computes_where_no_numba_cache_is_writable(tmp_path):
    """An installed, read-only package: numba finds no cache directory and hermite still works.

    numba looks in NUMBA_CACHE_DIR, then ``__pycache__`` beside the source, then the user cache
    directory. Each is made impossible to create (a regular file stands where a directory must
    go), which fails even for root, who ignores permission bits.
    """
    package = tmp_path / "site" / "hermite"
    shutil.copytree(
        Path(hermite.__file__).parent, package, ignore=shutil.ignore_patterns("__pycache__")
    )
    (package / "__pycache__").write_text("not a directory")
    blocker = tmp_path / "blocker"
    blocker.write_text("not a directory")
    env = {key: value for key, value in os.environ.items() if not key.startswith("NUMBA_CACHE")}
    env |= {
        "PYTHONPATH": str(package.parent),
        "PYTHONDONTWRITEBYTECODE": "1",
        "NUMBA_CACHE_DIR": str(blocker / "numba"),
        "XDG_CACHE_HOME": str(blocker / "cache"),
        "HOME": str(blocker),
    }
    script = (
        "import json, hermite, hermite._jit as jit\n"
        "table = hermite.ArcLengthTable(hermite.catmull_rom([[0, 0], [3, 0], [3, 4]]))\n"
        "print(json.dumps([hermite.__file__, table.length, jit.cache_fallbacks]))\n"
    )
    completed = subprocess.run(
        [sys.executable, "-c", script], env=env, capture_output=True, text=True, timeout=600
    )
    assert completed.returncode == 0, completed.stderr
    location, length, fallbacks = json.loads(completed.stdout)
    assert Path(location).parent == package
    expected = hermite.ArcLengthTable(hermite.catmull_rom([[0, 0], [3, 0], [3, 4]])).length
    assert length == pytest.approx(expected, rel=1e-14)
    if os.environ.get("NUMBA_DISABLE_JIT", "0") == "0":
        assert "locate_segment" in fallbacks
        assert "build_certified" in fallbacks
    else:  # no compiling, so nothing to cache
        assert fallbacks == []
