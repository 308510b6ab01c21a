"""A batch sharded over Dask workers equals the one-process batch, bit for bit.

The tested example of ``docs/guides/dask.rst``: a ``LocalCluster`` of two worker processes (one
per module, started by the ``client`` fixture), the batch split in shards, each shard's table
built and queried on a worker, the answers gathered in the caller's order. The same code runs
against a scheduler's address (``distributed.Client("tcp://host:8786")``). Without dask the
cluster tests skip; the rest runs the same code in this process through ``SerialClient``.
"""

from __future__ import annotations

import pickle
import subprocess
import sys

import numpy as np
import pytest

from hermite import BatchTable, SplineBatch
from hermite import distributed as sharding

# ``pickle.dumps(batch)`` holds the points and offsets (``points.nbytes + offsets.nbytes``) and
# a constant: the class's reference, the options and pickle's framing (350 to 500 bytes here).
# A pickle of a whole table would be about ten times the points.
PICKLE_CONSTANT = 1024


def ragged_paths(rng, n_paths, dim=3, max_points=8):
    """Random paths of 2 to ``max_points`` points, one of zero length and one of one segment.

    Few and short: under ``NUMBA_DISABLE_JIT=1`` a certified build costs about 15 ms a segment.
    """
    counts = rng.integers(2, max_points + 1, n_paths)
    paths = [rng.uniform(-5.0, 5.0, (count, dim)) for count in counts]
    paths[1] = np.repeat(paths[1][:1], 3, axis=0)  # three equal points: zero length
    paths[2] = paths[2][:2]  # a single segment
    return paths


@pytest.fixture(scope="module", params=[False, True], ids=["open", "closed"])
def batch(request):
    return SplineBatch(ragged_paths(np.random.default_rng(19), 12), closed=request.param)


@pytest.fixture(scope="module")
def reference(batch):
    return BatchTable(batch)


@pytest.fixture(scope="module")
def client():
    distributed = pytest.importorskip("distributed")
    with (
        distributed.LocalCluster(
            n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
        ) as cluster,
        distributed.Client(cluster) as client,
    ):
        yield client


@pytest.fixture(scope="module", params=["serial", "cluster"])
def tables(request, batch):
    """The batch's tables in shards: three in this process, or one on each of two workers."""
    if request.param == "serial":
        return sharding.ShardedTable(sharding.SerialClient(), batch, parts=3)
    return sharding.ShardedTable(request.getfixturevalue("client"), batch)


def random_queries(rng, lengths, shape):
    """Random path indices of ``shape`` and distances from -0.1 to 1.1 of each path's length."""
    index = rng.integers(0, lengths.size, shape)
    d = rng.uniform(-0.1, 1.1, shape) * lengths[index]
    return index, d


def assert_ragged_equal(ours, theirs):
    np.testing.assert_array_equal(ours.offsets, theirs.offsets)
    assert np.array_equal(ours.values, theirs.values)


def test_the_tested_example_evenly_spaced_on_two_workers(client, batch, reference):
    points = sharding.evenly_spaced_on(client, batch, n=50)
    assert_ragged_equal(points, reference.evenly_spaced(n=50))


def test_the_tested_example_sample_on_two_workers(client, batch, reference):
    index, d = random_queries(np.random.default_rng(7), reference.lengths, (9, 13))
    ours = sharding.sample_on(client, batch, index, d, nu=1)
    assert ours.shape == (9, 13, 3)
    assert np.array_equal(ours, reference.sample_by_distance(index, d, nu=1))


def test_the_shards_cover_the_batch_in_order(tables, batch, reference, request):
    assert tables.parts == {"serial": 3, "cluster": 2}[request.node.callspec.params["tables"]]
    assert len(tables) == tables.n_paths == len(batch)
    assert tables.dim == 3
    assert tables.path_offsets[0] == 0
    assert tables.path_offsets[-1] == len(batch)
    assert np.all(np.diff(tables.path_offsets) > 0)
    assert np.array_equal(tables.lengths, reference.lengths)


@pytest.mark.parametrize("nu", [0, 1, 2])
def test_evenly_spaced_equals_one_process(tables, reference, nu):
    assert_ragged_equal(tables.evenly_spaced(n=17, nu=nu), reference.evenly_spaced(n=17, nu=nu))
    points = tables.evenly_spaced(spacing=0.75, nu=nu)
    assert_ragged_equal(points, reference.evenly_spaced(spacing=0.75, nu=nu))
    assert np.unique(np.diff(points.offsets)).size > 1  # ragged: the counts differ by path


@pytest.mark.parametrize("shape", [(), (1,), (300,), (4, 0), (6, 7)])
def test_queries_are_routed_and_come_back_in_order(tables, reference, shape):
    index, d = random_queries(
        np.random.default_rng(len(shape) + sum(shape)), reference.lengths, shape
    )
    for nu in [0, 2]:
        ours = tables.sample_by_distance(index, d, nu=nu)
        assert ours.shape == (*shape, 3)
        assert np.array_equal(ours, reference.sample_by_distance(index, d, nu=nu))
    assert np.array_equal(tables.param_at(index, d), reference.param_at(index, d))
    # a scalar path index broadcast against the distances, every query on the last shard
    last = len(reference) - 1
    ours = tables.sample_by_distance(last, d, out_of_range="clamp")
    assert np.array_equal(ours, reference.sample_by_distance(last, d))


def test_an_error_on_a_worker_is_raised_here(tables, batch, reference):
    beyond = [0.0, reference.lengths[5] + 1.0]
    if batch.closed:  # a loop wraps: no distance is outside
        ours = tables.param_at([0, 5], beyond, out_of_range="error")
        assert np.array_equal(ours, reference.param_at([0, 5], beyond, out_of_range="error"))
    else:
        with pytest.raises(ValueError, match="out_of_range='error'") as expected:
            reference.param_at([[0, 5, 5]], [[0.0, -1.0, 0.5]], out_of_range="error")
        for query in [tables.param_at, tables.sample_by_distance]:
            with pytest.raises(ValueError, match="out_of_range='error'") as raised:
                query([[0, 5, 5]], [[0.0, -1.0, 0.5]], out_of_range="error")
            assert str(raised.value) == str(expected.value)  # the caller's path and position
    with pytest.raises(ValueError, match="`nu` must be"):
        tables.sample_by_distance(0, 0.0, nu=3)
    with pytest.raises(ValueError, match="`d` must be finite") as expected:
        reference.param_at([1, 2], [0.0, np.nan])
    with pytest.raises(ValueError, match="`d` must be finite") as raised:
        tables.param_at([1, 2], [0.0, np.nan])
    assert str(raised.value) == str(expected.value)


def test_a_bad_option_raises_at_construction_as_the_table_would(client, batch):
    with pytest.raises(ValueError, match="tolerance") as expected:
        BatchTable(batch, tolerance=-1.0)
    for runner in [sharding.SerialClient(), client]:
        with pytest.raises(ValueError, match="tolerance") as raised:
            sharding.ShardedTable(runner, batch, tolerance=-1.0)
        assert str(raised.value) == str(expected.value)


def test_the_tables_live_on_both_workers(client, batch):
    tables = sharding.ShardedTable(client, batch)
    holders = client.who_has(tables.futures)
    assert len({worker for workers in holders.values() for worker in workers}) == 2


def test_the_cluster_counts_a_table_by_its_bytes(client, batch, reference):
    # Dask's scheduler places a task by the bytes of its inputs: a table it counted as a few
    # bytes would be copied to where a query was scattered, and rebuilt there
    tables = sharding.ShardedTable(client, batch, parts=1)
    (size,) = client.nbytes([future.key for future in tables.futures], summary=False).values()
    assert size >= reference.nbytes


def test_more_parts_than_paths_gives_one_path_a_shard():
    batch = SplineBatch(ragged_paths(np.random.default_rng(5), 4))
    tables = sharding.ShardedTable(sharding.SerialClient(), batch, parts=40)
    assert tables.parts == len(batch.split(40)) <= 4
    assert np.all(np.diff(tables.path_offsets) > 0)
    assert_ragged_equal(tables.evenly_spaced(n=3), BatchTable(batch).evenly_spaced(n=3))


def test_the_serial_client_runs_tasks_at_once_in_order():
    client = sharding.SerialClient()
    futures = client.map(divmod, client.scatter([7, 9], hash=False), [2, 4])
    assert [future.result() for future in futures] == [(3, 1), (2, 1)]
    assert client.gather(futures) == [(3, 1), (2, 1)]
    assert client.nthreads() == {"serial": 1}
    batch = SplineBatch([[[0.0], [1.0]], [[0.0], [2.0]]])
    assert repr(sharding.ShardedTable(client, batch)) == "ShardedTable(n_paths=2, dim=1, parts=1)"


def test_the_shards_are_the_batch_split_and_join_back(batch):
    tables = sharding.ShardedTable(sharding.SerialClient(), batch, parts=3)
    shards = batch.split(3)
    np.testing.assert_array_equal(tables.path_offsets, np.cumsum([0, *map(len, shards)]))
    joined = SplineBatch.concatenate(shards)
    assert np.array_equal(joined.points, batch.points)
    assert np.array_equal(joined.offsets, batch.offsets)


def test_a_pickled_batch_is_its_points_and_offsets_plus_a_constant():
    # 12-point 3D paths: 288 bytes of points and 8 of offsets per path
    rng = np.random.default_rng(0)
    for n_paths in [10, 1000]:
        batch = SplineBatch(rng.uniform(0.0, 10.0, (n_paths, 12, 3)).tolist())
        own = batch.points.nbytes + batch.offsets.nbytes
        for obj in [batch, BatchTable(batch, samples_per_segment=8)]:
            size = len(pickle.dumps(obj, protocol=pickle.HIGHEST_PROTOCOL))
            assert own <= size <= own + PICKLE_CONSTANT, (type(obj).__name__, n_paths, size)
        copy = pickle.loads(pickle.dumps(batch))
        assert np.array_equal(copy.coefficients, batch.coefficients)


def test_the_core_and_this_module_never_import_dask():
    script = (
        "import sys\n"
        "import hermite, hermite.batch, hermite.distributed\n"
        "from hermite.distributed import SerialClient, evenly_spaced_on\n"
        "batch = hermite.SplineBatch([[[0.0], [1.0]], [[0.0], [2.0]]])\n"
        "assert evenly_spaced_on(SerialClient(), batch, n=2).values.shape == (4, 1)\n"
        "loaded = [m for m in sys.modules if m.split('.')[0] in ('dask', 'distributed')]\n"
        "assert not loaded, loaded\n"
    )
    subprocess.run([sys.executable, "-c", script], check=True, timeout=120)
