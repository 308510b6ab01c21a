"""Edit benchmarks: moving one control point of a Catmull-Rom path against a full rebuild.

Both rows end with the same spline and arc-length table (certified, default tolerance); the
baseline builds them from scratch with ``EditablePath(points)``, the edit recomputes the four
segments around the moved point and copies the rest. Curves of 100 and 100,000 segments.
"""

from __future__ import annotations

import numpy as np
import pytest

from hermite.edit import EditablePath

SIZES = [100, 100_000]


@pytest.fixture(scope="module", params=SIZES, ids=[f"{n}-segments" for n in SIZES])
def path(request):
    points = np.random.default_rng(12345).uniform(0.0, 10.0, (request.param + 1, 3))
    return EditablePath(points, alpha=0.0)


@pytest.mark.parametrize("kind", ["baseline-full-rebuild", "hermite-edit"])
def test_move_one_point(benchmark, path, kind):
    n = path.spline.n_segments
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
    assert result.spline.n_segments == n
    np.testing.assert_array_equal(result.points, moved_points)
