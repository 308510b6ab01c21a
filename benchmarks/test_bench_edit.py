"""Edit benchmarks: moving one control point of a Catmull-Rom path against a full rebuild.

Both rows end with the same path (certified, default tolerance); the baseline builds it from
scratch with ``EditablePath(points)``, the edit recomputes the four segments around the moved
point, rebuilds the chunk they fall in and shares every other chunk (see :mod:`hermite.edit`).
Curves of 100 and 100,000 segments. The checks after the timed calls read the edit's own
fields (a path's ``spline`` and ``table`` are built on first access, a full build).
"""

from __future__ import annotations

import numpy as np
import pytest

from hermite import ArcLengthTable, catmull_rom
from hermite.edit import EditablePath

SIZES = [100, 100_000]


@pytest.fixture(scope="module", params=SIZES, ids=[f"{n}-segments" for n in SIZES])
def path(request):
    points = np.random.default_rng(12345).uniform(0.0, 10.0, (request.param + 1, 3))
    return EditablePath(points, alpha=0.0)


@pytest.mark.parametrize("kind", ["baseline-full-rebuild", "hermite-edit"])
def test_move_one_point(benchmark, path, kind):
    n = path.n_segments
    benchmark.group = f"move one point, {n} segments"
    k = n // 2
    target = path.points[k] + np.array([0.5, -0.25, 0.125])
    moved_points = path.points.copy()
    moved_points[k] = target
    if kind == "baseline-full-rebuild":

        def run():
            return EditablePath(moved_points, alpha=0.0)

    else:

        def run():
            return path.move(k, target)

    run()  # warm-up: JIT (or cache) and allocations
    result = benchmark(run)
    assert result.n_segments == n
    assert len(result.changed_segments) <= (4 if kind == "hermite-edit" else n)
    np.testing.assert_array_equal(result.points, moved_points)
    d = np.linspace(0.0, result.length, 101)
    np.testing.assert_allclose(result.sample_by_distance(d), reference(moved_points, d),
                               rtol=0, atol=1e-9 * result.length)  # fmt: skip


def reference(points, d):
    """Points at distances ``d`` on a table built from scratch (once per size)."""
    key = points.shape[0]
    if key not in _REFERENCES:
        _REFERENCES[key] = ArcLengthTable(catmull_rom(points, alpha=0.0))
    return _REFERENCES[key].sample_by_distance(d)


_REFERENCES: dict[int, ArcLengthTable] = {}


@pytest.fixture(scope="module")
def long_path():
    """A million segments with chord tables (4 per segment): a certified build takes minutes."""
    points = np.random.default_rng(12345).uniform(0.0, 10.0, (1_000_001, 3))
    return EditablePath(points, alpha=0.0, samples_per_segment=4)


@pytest.mark.parametrize("kind", ["baseline-full-rebuild", "hermite-edit"])
def test_move_one_point_of_a_million_segments(benchmark, long_path, kind):
    # the edit's own work does not grow with the path: only its O(n / 256) list of chunk
    # references and cumulative lengths does (about 4,000 chunks here)
    n = long_path.n_segments
    benchmark.group = f"move one point, {n} segments, chord table"
    k = n // 2
    target = long_path.points[k] + np.array([0.5, -0.25, 0.125])
    if kind == "baseline-full-rebuild":
        moved_points = long_path.points.copy()
        moved_points[k] = target

        def run():
            return EditablePath(moved_points, alpha=0.0, samples_per_segment=4)

        result = benchmark.pedantic(run, rounds=3, iterations=1)
    else:
        long_path.move(k, target)  # warm-up
        result = benchmark(long_path.move, k, target)
    assert result.n_segments == n
    assert result.length > 0.0


@pytest.mark.parametrize("kind", ["baseline-table", "hermite-path"])
def test_queries_on_an_edited_path(benchmark, path, kind):
    # 100,000 random distances on a path the edits left in chunks, against the table of the
    # same curve: the path groups them by chunk, the table has one bucket index
    n = path.n_segments
    benchmark.group = f"100000 random distances, edited path of {n} segments"
    edited = path.move(n // 2, path.points[n // 2] + 0.5)
    d = np.random.default_rng(0).uniform(0.0, edited.length, 100_000)
    query = edited.table.sample_by_distance if kind == "baseline-table" else (
        edited.sample_by_distance
    )  # fmt: skip
    query(d)  # warm-up
    result = benchmark(query, d)
    np.testing.assert_allclose(result, edited.table.sample_by_distance(d), rtol=0,
                               atol=1e-9 * edited.length)  # fmt: skip
