"""Closest-point benchmarks: hermite's pruned exact search against brute force in NumPy.

100,000 query points near a 1,000-segment curve. The baseline samples 16 points per segment,
takes the nearest sample to each query over all pairs, and refines it by Newton steps; hermite
solves each candidate segment's quintic exactly and prunes segments with a box hierarchy.
"""

from __future__ import annotations

import numpy as np
import pytest

import hermite
from _baseline import NumpyClosestPoint
from hermite.closest import closest_parameter

QUERIES = 100_000


@pytest.fixture(scope="module")
def long_curve():
    walk = np.random.default_rng(7).normal(size=(1001, 3)).cumsum(axis=0)
    return hermite.catmull_rom(walk, alpha=0.5)


@pytest.fixture(scope="module")
def queries(long_curve):
    rng = np.random.default_rng(8)
    on_curve = long_curve(rng.uniform(0, long_curve.n_segments, QUERIES))
    return on_curve + rng.normal(scale=1.0, size=(QUERIES, 3))


def test_closest_100k_on_1000_segments(benchmark, long_curve, queries, kind):
    benchmark.group = "100k closest points, 1000 segments"
    if kind == "baseline-numpy-brute-force-16":
        run = NumpyClosestPoint(long_curve, samples=16).closest_parameter
    else:
        closest_parameter(long_curve, queries[:10])  # warm-up: JIT (or cache) and the boxes

        def run(points):
            return closest_parameter(long_curve, points)

    u = benchmark(run, queries)
    gaps = np.linalg.norm(long_curve(u) - queries, axis=1)
    exact = np.linalg.norm(long_curve(closest_parameter(long_curve, queries)) - queries, axis=1)
    # the exact search is never beaten; the brute force misses a few far-off minima
    assert np.all(exact <= gaps + 1e-9)


@pytest.fixture(params=["baseline-numpy-brute-force-16", "hermite-exact-pruned"])
def kind(request):
    return request.param


# -- warm-started search: near= a previous distance, against the global search ---------------


def _track(n_segments):
    """A closed wobbly loop of ``n_segments`` uniform Catmull-Rom segments, each about 1 long."""
    angle = np.linspace(0.0, 2.0 * np.pi, n_segments, endpoint=False)
    radius = n_segments / (2.0 * np.pi) * (1.0 + 0.05 * np.sin(7.0 * angle))
    loop = np.column_stack([radius * np.cos(angle), radius * np.sin(angle)])
    return hermite.ArcLengthTable(hermite.catmull_rom(loop, closed=True, alpha=0.0))


@pytest.fixture(scope="module", params=[20, 10_000], ids=lambda n: f"{n}-segments")
def track(request):
    table = _track(request.param)
    rng = np.random.default_rng(9)
    d = rng.uniform(0.0, table.length, 1000)
    points = table.sample_by_distance(d) + rng.normal(scale=0.2, size=(d.size, 2))
    near = np.mod(d + rng.normal(scale=0.3, size=d.size), table.length)  # the previous frame
    return request.param, table, points, near


SEARCHES = {
    "baseline-global": {},
    "near-default-window": {"window": None},
    "near-window-10": {"window": 10.0},
}


@pytest.mark.parametrize("batch", [1, 1000], ids=["one-point", "1000-points"])
@pytest.mark.parametrize("search", list(SEARCHES))
def test_closest_near_previous(benchmark, track, batch, search):
    n_segments, table, points, near = track
    benchmark.group = f"closest_distance, {n_segments} segments, {batch} point(s)"
    if batch == 1:
        points, near = points[0], float(near[0])
    else:
        points, near = points[:batch], near[:batch]
    options = SEARCHES[search]
    if not options:
        args: tuple = (points,)
        kwargs: dict = {}
    else:
        args, kwargs = (points,), {"near": near, "window": options["window"]}
    table.closest_distance(*args, **kwargs)  # warm-up: JIT (or cache), boxes, table
    found = benchmark(table.closest_distance, *args, **kwargs)
    # the points lie 0.2 off a loop of radius >= 3 and 0.3 from `near`: every search agrees
    np.testing.assert_allclose(found, table.closest_distance(points), rtol=0, atol=1e-9)
