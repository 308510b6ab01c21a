"""Issue 19's Dask speed-up: one job in one process against two worker processes.

The job, from points to resampled points: ``SplineBatch(points, offsets)`` of 20,000 paths of 12
uniform random points in [0, 10]^3, their certified tables (1e-10) and ``evenly_spaced(n=50)``.

- "baseline-one-process": ``BatchTable(SplineBatch(points, offsets)).evenly_spaced(n=50)`` here,
  with the threads the environment sets (``HERMITE_NUM_THREADS=1``: one thread, the issue's
  comparison; unset: one per core, two here).
- "two-plain-processes": the same split by hand over a ``ProcessPoolExecutor`` of two
  processes (one thread each), no Dask: each gets half of the points and offsets, builds its
  batch and tables, resamples and returns the values, and the halves are joined. What two
  processes gain on this machine at best, the control for the Dask row.
- "dask-2-workers": ``hermite.distributed.evenly_spaced_on(client, SplineBatch(points,
  offsets), n=50)`` on a ``LocalCluster`` of two worker processes with one thread each (and
  ``HERMITE_NUM_THREADS=1`` in them): the batch split in two (the client), each half pickled to
  a worker as points and offsets, rebuilt there, measured, resampled and sent back, the two
  halves joined (the client).

A second group times ``evenly_spaced(n=50)`` alone on tables already built (a ``BatchTable``
here, a ``ShardedTable`` on the workers): what a query of 1e6 points costs through the cluster,
mostly sending 24 MB of points back. ``python benchmarks/ratios.py results.json`` prints the
speed-ups. The cluster starts once per module, outside the timing; a small job runs on it before
any timing, so each worker has loaded hermite and its compiled kernels; every callable also runs
once before it is timed. With ``--benchmark-disable`` (the CI smoke run) the batch has 2,000
paths, not 20,000, and each callable runs once more, untimed.
"""

from __future__ import annotations

import multiprocessing
import os
from concurrent.futures import ProcessPoolExecutor

import numpy as np
import pytest

import hermite
from hermite import distributed as sharding

distributed = pytest.importorskip("distributed")

THREADS = os.environ.get("HERMITE_NUM_THREADS", "default (one per core)")
POINTS = 12
PATHS = 20_000
SMOKE_PATHS = 2_000
WORKERS = 2


def _label(benchmark, group):
    benchmark.group = group
    benchmark.extra_info["HERMITE_NUM_THREADS"] = THREADS
    benchmark.extra_info["workers"] = f"{WORKERS} processes, 1 thread each"


@pytest.fixture(scope="module")
def n_paths(request):
    return SMOKE_PATHS if request.config.getoption("benchmark_disable") else PATHS


@pytest.fixture(scope="module")
def paths(n_paths):
    points = np.random.default_rng(19).uniform(0.0, 10.0, (n_paths * POINTS, 3))
    return points, np.arange(n_paths + 1) * POINTS


@pytest.fixture(scope="module")
def client():
    with (
        distributed.LocalCluster(
            n_workers=WORKERS,
            threads_per_worker=1,
            processes=True,
            dashboard_address=None,
            env={"HERMITE_NUM_THREADS": "1"},
        ) as cluster,
        distributed.Client(cluster) as client,
    ):
        # every worker imports hermite and loads (or compiles) the kernels before any timing
        small = hermite.SplineBatch(
            list(np.random.default_rng(0).uniform(0.0, 10.0, (8, POINTS, 3)))
        )
        sharding.evenly_spaced_on(client, small, n=50)
        sharding.ShardedTable(client, small).evenly_spaced(n=50)
        yield client


def _one_thread():
    os.environ["HERMITE_NUM_THREADS"] = "1"


def _half(points, offsets):
    """One plain process's half of the job: its paths' batch, tables and resampled points."""
    return hermite.BatchTable(hermite.SplineBatch(points, offsets)).evenly_spaced(n=50)


@pytest.fixture(scope="module")
def pool():
    context = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(WORKERS, mp_context=context, initializer=_one_thread) as pool:
        small = np.random.default_rng(0).uniform(0.0, 10.0, (8 * POINTS, 3))
        list(pool.map(_half, [small] * WORKERS, [np.arange(9) * POINTS] * WORKERS))  # warm-up
        yield pool


def in_two_processes(pool, points, offsets):
    middle = (len(offsets) - 1) // 2
    cut = offsets[middle]
    parts = pool.map(
        _half, [points[:cut], points[cut:]], [offsets[: middle + 1], offsets[middle:] - cut]
    )
    return hermite.batch.RaggedPoints.concatenate(list(parts))


@pytest.mark.parametrize("way", ["baseline-one-process", "two-plain-processes", "dask-2-workers"])
def test_build_and_evenly_spaced(benchmark, paths, n_paths, client, pool, way):
    _label(benchmark, f"{n_paths} paths of {POINTS} points: certified build + evenly_spaced(n=50)")
    points, offsets = paths
    if way == "baseline-one-process":

        def run():
            return hermite.BatchTable(hermite.SplineBatch(points, offsets)).evenly_spaced(n=50)
    elif way == "two-plain-processes":

        def run():
            return in_two_processes(pool, points, offsets)
    else:

        def run():
            return sharding.evenly_spaced_on(client, hermite.SplineBatch(points, offsets), n=50)

    run()  # warm-up
    result = benchmark.pedantic(run, rounds=5, iterations=1)
    assert result.values.shape == (n_paths * 50, 3)
    if way != "baseline-one-process":
        reference = hermite.BatchTable(hermite.SplineBatch(points, offsets)).evenly_spaced(n=50)
        assert np.array_equal(result.values, reference.values)


@pytest.mark.parametrize("way", ["baseline-one-process", "dask-2-workers"])
def test_evenly_spaced_on_built_tables(benchmark, paths, n_paths, client, way):
    _label(benchmark, f"{n_paths} paths of {POINTS} points: evenly_spaced(n=50), tables built")
    batch = hermite.SplineBatch(*paths)
    if way == "baseline-one-process":
        tables = hermite.BatchTable(batch)
    else:
        tables = sharding.ShardedTable(client, batch)
        assert tables.parts == WORKERS

    def run():
        return tables.evenly_spaced(n=50)

    run()  # warm-up
    result = benchmark.pedantic(run, rounds=5, iterations=1)
    assert result.values.shape == (n_paths * 50, 3)
