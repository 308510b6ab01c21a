"""Issue 14's arc-length targets, each a ratio against a baseline measured in the same run.

``python benchmarks/ratios.py results.json`` prints every group with its speed-up against the
group's baseline row (baseline median / row median); the targets read off it as:

- "1M random distances (issue 14)", baseline the NumPy chord table (64 chords a segment):
  hermite-certified-1e-10 >= 20x, hermite-chord-64 >= 25x. numba-chord-64 is the second
  baseline, the same chord table queried by a plain numba loop (``_baseline.NumbaChordTable``).
- "1M sorted distances (issue 14)": certified 1e-10 >= 40x, chord-64 >= 50x.
- "100k random queries by curve size, certified 1e-10", baseline the 100-segment curve: every
  row >= 0.5x (the per-query cost within 2x from 100 to 100,000 segments).
- "build, 100k segments (issue 14)", baseline hermite's 64-chord build: certified 1e-10 >= 0.67x
  (at most 1.5 times the chord build). The NumPy chord build is there for reference.
- "one scalar call (issue 14)": the baseline is a call of a Python function that does nothing,
  for scale; the target is absolute, hermite-certified-1e-10 at most 0.6 us (median).
  (Not the group name "one scalar call" of ``test_bench_arclength.py``: two groups of one name
  would be merged into one table when the whole directory runs.)

Bytes per segment are not a timing: ``python benchmarks/table_memory.py`` prints them.

Threads: as the environment sets them (``HERMITE_NUM_THREADS=1`` for the one-thread tables,
unset for one per core); each row records the setting in its ``extra_info``. The numba baseline
always runs on the calling thread. Every callable runs once before it is timed, so numba's
compilation (or cache load) is never timed. With ``--benchmark-disable`` (the CI smoke run) each
runs once more, untimed.
"""

from __future__ import annotations

import os

import numpy as np
import pytest

import hermite
import inverse_degree
import table_memory
from _baseline import NumbaChordTable, NumpyChordTable
from conftest import benchmark_curve

SAMPLES = 64
THREADS = os.environ.get("HERMITE_NUM_THREADS", "default (one per core)")
QUERY_KINDS = [
    "baseline-numpy-chord-64",
    "numba-chord-64",
    "hermite-chord-64",
    "hermite-certified-1e-10",
    "hermite-certified-1e-12",
]
SIZES = [100, 1_000, 10_000, 100_000]


def warmed(function, *args):
    function(*args)  # JIT warm-up (or cache load) before any timing
    return function


def _label(benchmark, group):
    benchmark.group = group
    benchmark.extra_info["HERMITE_NUM_THREADS"] = THREADS


def _table(curve, kind):
    if kind == "baseline-numpy-chord-64":
        return NumpyChordTable(curve, SAMPLES)
    if kind == "numba-chord-64":
        return NumbaChordTable(curve, SAMPLES)
    if kind == "hermite-chord-64":
        return hermite.ArcLengthTable(curve, samples_per_segment=SAMPLES)
    tolerance = {"hermite-certified-1e-10": 1e-10, "hermite-certified-1e-12": 1e-12}[kind]
    return hermite.ArcLengthTable(curve, tolerance=tolerance)


@pytest.fixture(scope="module")
def tables(curve):
    return {kind: _table(curve, kind) for kind in QUERY_KINDS}


@pytest.fixture(scope="module")
def curve_100k():
    return benchmark_curve(100_001, seed=7)


def test_default_tolerance_is_1e_10(curve, tables):
    # the "certified-1e-10" rows are the default table; they say so only while the default is 1e-10
    default = hermite.ArcLengthTable(curve)
    assert default.n_intervals == tables["hermite-certified-1e-10"].n_intervals
    d = np.linspace(0.0, default.length, 1001)
    assert np.array_equal(
        default.sample_by_distance(d), tables["hermite-certified-1e-10"].sample_by_distance(d)
    )


def test_numba_baseline_agrees_with_numpy_baseline(tables):
    numpy_table = tables["baseline-numpy-chord-64"]
    numba_table = tables["numba-chord-64"]
    rng = np.random.default_rng(3)
    # inside, at every node, both ends and beyond them (both clamp)
    d = np.concatenate(
        [rng.uniform(-1.0, numpy_table.length + 1.0, 100_000), numpy_table.s, [0.0, 1e300]]
    )
    expected = numpy_table.sample_by_distance(d)
    points = numba_table.sample_by_distance(d)
    assert points.shape == expected.shape == (d.size, 3)
    assert np.max(np.abs(points - expected)) <= 1e-12


def test_baselines_are_chord_tables_of_the_curve(tables):
    # every chord table row answers the question the certified rows answer, the point at
    # distance d, to a chord table's error: its distances fall short of the true ones by at most
    # its whole length's shortfall (chords are shorter than arcs), and a point moves along the
    # curve by at most the distance error. Linear interpolation of u inside a chord adds a
    # little: measured 0.01975 against a shortfall of 0.01945 on this curve.
    exact = tables["hermite-certified-1e-12"]
    d = np.random.default_rng(4).uniform(0.0, exact.length, 10_000)
    expected = exact.sample_by_distance(d)
    for kind in ("baseline-numpy-chord-64", "numba-chord-64", "hermite-chord-64"):
        shortfall = exact.length - tables[kind].length
        error = np.max(np.linalg.norm(tables[kind].sample_by_distance(d) - expected, axis=1))
        assert 0.0 < error <= 1.05 * shortfall < 0.05, kind


@pytest.mark.parametrize("kind", QUERY_KINDS)
def test_random_1m(benchmark, tables, random_distances, kind):
    _label(benchmark, "1M random distances (issue 14)")
    run = warmed(tables[kind].sample_by_distance, random_distances)
    points = benchmark(run, random_distances)
    assert points.shape == (random_distances.size, 3)


@pytest.mark.parametrize("kind", QUERY_KINDS)
def test_sorted_1m(benchmark, tables, sorted_distances, kind):
    _label(benchmark, "1M sorted distances (issue 14)")
    run = warmed(tables[kind].sample_by_distance, sorted_distances)
    points = benchmark(run, sorted_distances)
    assert points.shape == (sorted_distances.size, 3)


@pytest.mark.parametrize(
    "n_segments", SIZES, ids=[f"{'baseline-' * (n == SIZES[0])}{n}-segments" for n in SIZES]
)
def test_query_cost_by_curve_size(benchmark, curve_100k, n_segments):
    _label(benchmark, "100k random queries by curve size, certified 1e-10")
    curve = curve_100k if n_segments == 100_000 else benchmark_curve(n_segments + 1, seed=7)
    table = hermite.ArcLengthTable(curve, tolerance=1e-10)
    d = np.random.default_rng(1).uniform(0.0, table.length, 100_000)
    run = warmed(table.sample_by_distance, d)
    points = benchmark(run, d)
    assert points.shape == (d.size, 3)


@pytest.mark.parametrize(
    "kind", ["baseline-hermite-chord-64", "hermite-certified-1e-10", "numpy-chord-64"]
)
def test_build_100k_segments(benchmark, curve_100k, kind):
    _label(benchmark, "build, 100k segments (issue 14)")
    builders = {
        "baseline-hermite-chord-64": lambda: hermite.ArcLengthTable(
            curve_100k, samples_per_segment=SAMPLES
        ),
        "hermite-certified-1e-10": lambda: hermite.ArcLengthTable(curve_100k, tolerance=1e-10),
        "numpy-chord-64": lambda: NumpyChordTable(curve_100k, SAMPLES),
    }
    run = warmed(builders[kind])
    table = benchmark.pedantic(run, rounds=3, iterations=1)
    assert table.length > 0.0


def test_table_memory_script_rows():
    # table_memory.py's table (the memory target is not a timing), on the small curve only
    lines = table_memory.rows([49])
    assert len(lines) == 2 + len(table_memory.KINDS) + 2
    assert all(line.startswith("| ") and line.count("|") == 4 for line in lines[2:5])


def test_inverse_degree_script_counts_the_tables_bytes():
    # inverse_degree.py's degree-16 row is hermite's own table: the same intervals and bytes
    row = inverse_degree.rows(1e-10, [16])[-1].split("|")
    table = hermite.ArcLengthTable(benchmark_curve())
    n_segments = table.spline.n_segments
    assert float(row[2]) == pytest.approx(table.n_intervals / n_segments, abs=0.005)
    assert int(row[3]) == round(table.nbytes / n_segments)


def _noop(d):
    return d


@pytest.mark.parametrize(
    "kind", ["baseline-python-noop-call", "hermite-certified-1e-10", "hermite-chord-64"]
)
def test_scalar_call(benchmark, tables, kind):
    _label(benchmark, "one scalar call (issue 14)")
    run = _noop if kind == "baseline-python-noop-call" else tables[kind].sample_by_distance
    warmed(run, 3.7)
    benchmark(run, 3.7)
