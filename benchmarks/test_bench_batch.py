"""Issue 19's batch targets: many small paths at once against the same paths one by one.

``python benchmarks/ratios.py results.json`` prints every group with its speed-up against the
group's baseline row, the one-path API looping over the same paths in the same run:

- "build 5000 paths of 12 points, ..." : ``BatchTable(SplineBatch(points, offsets))`` against
  ``[ArcLengthTable(catmull_rom(p, alpha=0.5)) for p in paths]``; the target is 20x (1/20 of the
  time), certified (the default, 1e-10) and chord (8 chords a segment).
- "evenly_spaced(n=50) of 5000 paths, ..." : ``table.evenly_spaced(n=50)`` against
  ``[t.evenly_spaced(n=50) for t in tables]``; the target is 10x.
- "build 100000 paths of 12 points (batch only)": the issue's 1e5 paths, for the per-path cost at
  that size (a one-by-one baseline of 1e5 paths would take about a minute a round).

The issue's paths are 12 uniform random points in [0, 10]^3 each. Threads: as the environment
sets them (``HERMITE_NUM_THREADS=1`` for the issue's one-thread targets); rows record it in
``extra_info``, with the bytes per path of the tables. Every callable runs once before it is
timed (numba's compilation or cache load is never timed).
"""

from __future__ import annotations

import itertools
import os

import numpy as np
import pytest

import hermite

THREADS = os.environ.get("HERMITE_NUM_THREADS", "default (one per core)")
POINTS = 12
PATHS = 5_000
MANY_PATHS = 100_000
KINDS = {"certified-1e-10": {}, "chord-8": {"samples_per_segment": 8}}


def random_paths(n_paths: int, seed: int = 19) -> tuple[np.ndarray, np.ndarray]:
    """``n_paths`` paths of 12 uniform random points in [0, 10]^3: points and offsets."""
    points = np.random.default_rng(seed).uniform(0.0, 10.0, (n_paths * POINTS, 3))
    return points, np.arange(n_paths + 1) * POINTS


def _label(benchmark, group):
    benchmark.group = group
    benchmark.extra_info["HERMITE_NUM_THREADS"] = THREADS


@pytest.fixture(scope="module")
def paths():
    points, offsets = random_paths(PATHS)
    return points, offsets, [points[a:b] for a, b in itertools.pairwise(offsets)]


def one_by_one(paths, options):
    return [hermite.ArcLengthTable(hermite.catmull_rom(p, alpha=0.5), **options) for p in paths]


def test_batch_equals_one_by_one_on_the_benchmark_paths(paths):
    points, offsets, separate = paths
    for options in KINDS.values():
        table = hermite.BatchTable(hermite.SplineBatch(points, offsets), **options)
        tables = one_by_one(separate[:50], options)
        ragged = table.evenly_spaced(n=50)
        for i, one in enumerate(tables):
            assert np.array_equal(table.table(i)._buffer, one._buffer)
            assert np.array_equal(ragged.path(i), one.evenly_spaced(n=50))


@pytest.mark.parametrize("kind", list(KINDS))
@pytest.mark.parametrize("way", ["baseline-one-by-one", "batch"])
def test_build(benchmark, paths, kind, way):
    _label(benchmark, f"build {PATHS} paths of {POINTS} points, {kind} (issue 19)")
    points, offsets, separate = paths
    options = KINDS[kind]
    if way == "batch":

        def run():
            return hermite.BatchTable(hermite.SplineBatch(points, offsets), **options)
    else:

        def run():
            return one_by_one(separate, options)

    run()  # warm-up
    built = benchmark.pedantic(run, rounds=3, iterations=1)
    if way == "batch":
        benchmark.extra_info["table bytes per path"] = built.nbytes / PATHS
        benchmark.extra_info["batch bytes per path"] = built.batch.nbytes / PATHS
    else:
        benchmark.extra_info["table bytes per path"] = sum(t.nbytes for t in built) / PATHS
    assert len(built) == PATHS


@pytest.mark.parametrize("kind", list(KINDS))
@pytest.mark.parametrize("way", ["baseline-one-by-one", "batch"])
def test_evenly_spaced(benchmark, paths, kind, way):
    _label(benchmark, f"evenly_spaced(n=50) of {PATHS} paths, {kind} (issue 19)")
    points, offsets, separate = paths
    options = KINDS[kind]
    if way == "batch":
        table = hermite.BatchTable(hermite.SplineBatch(points, offsets), **options)

        def run():
            return table.evenly_spaced(n=50).values
    else:
        tables = one_by_one(separate, options)

        def run():
            return [t.evenly_spaced(n=50) for t in tables]

    run()  # warm-up
    result = benchmark.pedantic(run, rounds=5, iterations=1)
    assert len(result) == (PATHS * 50 if way == "batch" else PATHS)


@pytest.mark.parametrize("kind", list(KINDS))
def test_build_many(benchmark, kind):
    _label(benchmark, f"build {MANY_PATHS} paths of {POINTS} points (batch only, issue 19)")
    points, offsets = random_paths(MANY_PATHS, seed=20)
    options = KINDS[kind]

    def run():
        return hermite.BatchTable(hermite.SplineBatch(points, offsets), **options)

    hermite.BatchTable(hermite.SplineBatch(points[:120], offsets[:11]), **options)  # warm-up
    built = benchmark.pedantic(run, rounds=1, iterations=1)
    benchmark.extra_info["table bytes per path"] = built.nbytes / MANY_PATHS
    assert len(built) == MANY_PATHS
