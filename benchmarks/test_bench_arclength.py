"""Arc-length benchmarks: hermite's tables against the plain NumPy chord table.

Every group has a baseline row measured in the same run; ``ratios.py`` turns the JSON output into
the ratio tables of RESULTS.md. Each benchmarked callable runs once before timing, so numba's
compilation (or cache load) is never timed.
"""

from __future__ import annotations

import numpy as np
import pytest

import hermite
from _baseline import NumpyChordTable
from conftest import benchmark_curve

SAMPLES = 64


def warmed(function, *args):
    function(*args)  # JIT warm-up (or cache load) before any timing
    return function


@pytest.fixture(scope="module")
def tables(curve):
    return {
        "baseline-numpy-64": NumpyChordTable(curve, SAMPLES),
        "hermite-chord-64": hermite.ArcLengthTable(curve, samples_per_segment=SAMPLES),
        "hermite-certified-1e-12": hermite.ArcLengthTable(curve, tolerance=1e-12),
    }


KINDS = ["baseline-numpy-64", "hermite-chord-64", "hermite-certified-1e-12"]


@pytest.mark.parametrize("kind", KINDS)
def test_random_1m(benchmark, tables, random_distances, kind):
    benchmark.group = "1M random distances"
    run = warmed(tables[kind].sample_by_distance, random_distances)
    points = benchmark(run, random_distances)
    assert points.shape == (random_distances.size, 3)


@pytest.mark.parametrize("kind", KINDS)
def test_sorted_1m(benchmark, tables, sorted_distances, kind):
    benchmark.group = "1M sorted distances"
    run = warmed(tables[kind].sample_by_distance, sorted_distances)
    points = benchmark(run, sorted_distances)
    assert points.shape == (sorted_distances.size, 3)


def _noop(d):
    return d


@pytest.mark.parametrize("kind", ["baseline-python-noop-call", *KINDS[1:]])
def test_scalar_call(benchmark, tables, kind):
    benchmark.group = "one scalar call"
    run = _noop if kind == "baseline-python-noop-call" else tables[kind].sample_by_distance
    warmed(run, 3.7)
    benchmark(run, 3.7)


@pytest.mark.parametrize("n_segments", [100, 1_000, 10_000, 100_000])
def test_query_cost_by_curve_size(benchmark, n_segments):
    benchmark.group = "100k random queries by curve size (certified 1e-12)"
    table = hermite.ArcLengthTable(benchmark_curve(n_segments + 1, seed=7), tolerance=1e-12)
    d = np.random.default_rng(1).uniform(0.0, table.length, 100_000)
    run = warmed(table.sample_by_distance, d)
    benchmark(run, d)


@pytest.mark.parametrize(
    "kind",
    ["baseline-numpy-64", "hermite-chord-64", "hermite-certified-1e-10", "hermite-certified-1e-12"],
)
def test_build_100k_segments(benchmark, kind):
    benchmark.group = "build, 100k segments"
    curve = benchmark_curve(100_001, seed=7)
    builders = {
        "baseline-numpy-64": lambda: NumpyChordTable(curve, SAMPLES),
        "hermite-chord-64": lambda: hermite.ArcLengthTable(curve, samples_per_segment=SAMPLES),
        "hermite-certified-1e-10": lambda: hermite.ArcLengthTable(curve, tolerance=1e-10),
        "hermite-certified-1e-12": lambda: hermite.ArcLengthTable(curve, tolerance=1e-12),
    }
    run = warmed(builders[kind])
    benchmark.pedantic(run, rounds=3, iterations=1)


@pytest.mark.parametrize("kind", ["baseline-two-calls", "one-call-nu-0-1"])
def test_positions_and_tangents_1m(benchmark, tables, random_distances, kind):
    benchmark.group = "positions and unit tangents, 1M random distances (certified 1e-12)"
    table = tables["hermite-certified-1e-12"]
    if kind == "baseline-two-calls":

        def run(d):
            return table.sample_by_distance(d), table.sample_by_distance(d, nu=1)
    else:

        def run(d):
            return table.sample_by_distance(d, nu=(0, 1))

    warmed(run, random_distances[:10])
    places, tangents = benchmark(run, random_distances)
    assert places.shape == tangents.shape == (random_distances.size, 3)
