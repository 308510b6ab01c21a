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
