"""Batches of paths (hermite.batch): equal to the one-path API, bit for bit, on ragged sets."""

from __future__ import annotations

import pickle

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import hermite._threads
import hermite.batch
import twins
from hermite import ArcLengthTable, BatchTable, SplineBatch, catmull_rom
from hermite import _batch_kernels as kernels
from hermite import _batch_reference as reference
from hermite.batch import PaddedPoints, RaggedPoints

IMPLEMENTATIONS = twins.implementations(
    [kernels], reference,
    ["build_tables", "evaluate", "group_by_path", "param_grouped", "sample_grouped",
     "sample_sorted"],
)  # fmt: skip
implementation = twins.fixture(IMPLEMENTATIONS)


@st.composite
def ragged_paths(draw: st.DrawFn, max_paths: int = 6) -> list[np.ndarray]:
    """Paths of 2 to 7 points, among them 2-point, repeated-point and zero-length ones."""
    dim = draw(st.integers(1, 3))
    paths = []
    for _ in range(draw(st.integers(1, max_paths))):
        n = draw(st.integers(2, 7))
        kind = draw(st.sampled_from(["random", "random", "repeated", "zero-length"]))
        seed = draw(st.integers(0, 2**32 - 1))
        points = np.random.default_rng(seed).uniform(-5.0, 5.0, size=(n, dim))
        if kind == "repeated":
            points[draw(st.integers(1, n - 1))] = points[draw(st.integers(0, n - 2))]
        elif kind == "zero-length":
            points[:] = points[0]
        paths.append(points)
    return paths


def one_by_one(paths, **options):
    return [catmull_rom(p, **options) for p in paths]


OPTIONS = st.fixed_dictionaries(
    {
        "alpha": st.sampled_from([0.0, 0.5, 1.0, 0.3]),
        "tension": st.sampled_from([0.0, 0.25]),
        "closed": st.booleans(),
    }
)


@settings(max_examples=25)
@given(ragged_paths(), OPTIONS, st.sampled_from([None, 5]), st.integers(0, 2**32 - 1))
def test_batch_queries_equal_one_path_queries_bit_for_bit(paths, options, samples, seed):
    batch = SplineBatch(paths, **options)
    kind = {} if samples is None else {"samples_per_segment": samples}
    table = BatchTable(batch, **kind)
    tables = [ArcLengthTable(s, **kind) for s in one_by_one(paths, **options)]
    for i, one in enumerate(tables):
        assert np.array_equal(table.table(i)._buffer, one._buffer)
        assert table.lengths[i] == one.length
    rng = np.random.default_rng(seed)
    path_index = rng.integers(0, len(paths), size=40)
    d = rng.uniform(-1.0, 1.2, size=40) * table.lengths[path_index]
    d[::7] = table.lengths[path_index[::7]]  # the ends exactly
    for nu in (0, 1, 2):
        got = table.sample_by_distance(path_index, d, nu=nu)
        expected = [
            tables[p].sample_by_distance(float(x), nu=nu)
            for p, x in zip(path_index, d, strict=True)
        ]
        assert np.array_equal(got, np.array(expected))
    expected_u = [tables[p].param_at(float(x)) for p, x in zip(path_index, d, strict=True)]
    assert np.array_equal(table.param_at(path_index, d), np.array(expected_u))
    for n in (1, 2, 9):
        ragged = table.evenly_spaced(n=n, nu=n % 2)
        for i, one in enumerate(tables):
            assert np.array_equal(ragged.path(i), one.evenly_spaced(n=n, nu=n % 2))
    spacing = float(table.lengths.max()) / 6.0 or 1.0
    padded = table.evenly_spaced(spacing=spacing, padded=True)
    for i, one in enumerate(tables):
        assert np.array_equal(padded.values[i, padded.mask[i]], one.evenly_spaced(spacing=spacing))
        assert np.isnan(padded.values[i, ~padded.mask[i]]).all()


@settings(max_examples=20)
@given(ragged_paths(), OPTIONS, st.integers(0, 2**32 - 1))
def test_batch_evaluation_equals_the_splines(paths, options, seed):
    batch = SplineBatch(paths, **options)
    splines = one_by_one(paths, **options)
    rng = np.random.default_rng(seed)
    path_index = rng.integers(0, len(paths), size=30)
    u = rng.uniform(0.0, 1.0, size=30) * np.array([splines[p].n_segments for p in path_index])
    u[::5] = [splines[p].n_segments for p in path_index[::5]]  # the last knots exactly
    for i, spline in enumerate(splines):
        assert batch.spline(i) == spline
    for nu in range(4):
        expected = [splines[p](x, nu=nu) for p, x in zip(path_index, u, strict=True)]
        assert np.array_equal(batch(path_index, u, nu=nu), np.array(expected))


def test_end_conditions_per_path():
    rng = np.random.default_rng(3)
    paths = [rng.normal(size=(n, 2)) for n in (2, 3, 6)]
    given_tangents = rng.normal(size=(3, 2, 2))
    clamped = SplineBatch(paths, end="clamped", end_tangents=given_tangents)
    natural = SplineBatch(paths, end="natural")
    for i, path in enumerate(paths):
        assert clamped.spline(i) == catmull_rom(path, end="clamped", end_tangents=given_tangents[i])
        assert natural.spline(i) == catmull_rom(path, end="natural")
    assert SplineBatch.concatenate(clamped.split(2)) == clamped


def test_points_with_offsets_equal_a_list_and_arrays_are_not_modified():
    rng = np.random.default_rng(4)
    points = rng.normal(size=(9, 3))
    offsets = np.array([0, 2, 6, 9])
    before = points.copy()
    from_offsets = SplineBatch(points, offsets)
    from_list = SplineBatch([points[0:2], points[2:6], points[6:9]])
    assert from_offsets == from_list
    assert np.array_equal(points, before)
    assert not from_offsets.points.flags.writeable
    assert from_offsets.path_points(1).tolist() == points[2:6].tolist()


def test_queries_broadcast_and_keep_shapes():
    table = BatchTable(SplineBatch([[[0.0, 0.0], [4.0, 0.0]], [[0.0, 0.0], [0.0, 2.0]]]))
    assert table.sample_by_distance(1, [[1.0, 2.0, 3.0]]).shape == (1, 3, 2)
    np.testing.assert_allclose(table.param_at([0, 1], 1.0), [0.25, 0.5], rtol=1e-9)
    assert table.sample_by_distance(0, 1.0).shape == (2,)
    assert table.batch([0, 1], 0.5).shape == (2, 2)


def test_split_and_concatenate_keep_every_path():
    rng = np.random.default_rng(5)
    batch = SplineBatch([rng.normal(size=(n, 3)) for n in rng.integers(2, 9, size=11)])
    for parts in (1, 2, 3, 11, 20):
        shards = batch.split(parts)
        assert len(shards) == min(parts, 11)
        assert SplineBatch.concatenate(shards) == batch
        for shard in shards:  # sliced out of the batch: as if built from the shard's points
            built = SplineBatch(np.array(shard.points), np.array(shard.offsets))
            assert built == shard
            for name in ("segment_offsets", "segment_tangents", "coefficients", "_ends"):
                assert np.array_equal(getattr(built, name), getattr(shard, name)), name
            assert not shard.coefficients.flags.writeable
    ragged = BatchTable(batch, samples_per_segment=4).evenly_spaced(n=5)
    joined = RaggedPoints.concatenate(
        [BatchTable(s, samples_per_segment=4).evenly_spaced(n=5) for s in batch.split(3)]
    )
    assert np.array_equal(joined.values, ragged.values)
    assert np.array_equal(joined.offsets, ragged.offsets)


def test_pickles_are_compact_and_equal():
    rng = np.random.default_rng(6)
    batch = SplineBatch(rng.normal(size=(12 * 200, 3)), np.arange(201) * 12, alpha=1.0)
    data = pickle.dumps(batch)
    # the points' own bytes (12 * 3 * 8 = 288 per path) and their offsets (8), plus a constant
    assert len(data) <= 200 * (288 + 8) + 1000
    assert pickle.loads(data) == batch
    table = BatchTable(batch, samples_per_segment=3)
    copy = pickle.loads(pickle.dumps(table))
    assert np.array_equal(copy._buffer, table._buffer)
    assert copy.samples_per_segment == 3


def test_memory_per_path_is_the_one_path_tables():
    rng = np.random.default_rng(7)
    paths = [rng.normal(size=(12, 3)) for _ in range(50)]
    table = BatchTable(SplineBatch(paths))
    one_path = sum(ArcLengthTable(catmull_rom(p))._buffer.nbytes for p in paths)
    assert table._buffer.nbytes == one_path
    # plus per path: its start, length and max error, and three stats per segment
    assert table.nbytes == one_path + 50 * 8 * 3 + 8 + 50 * 11 * 3 * 8


def test_max_errors_agree_with_the_one_path_tables():
    rng = np.random.default_rng(8)
    paths = [rng.normal(size=(n, 2)) for n in (2, 30, 140)]
    table = BatchTable(SplineBatch(paths), tolerance=1e-9)
    expected = [ArcLengthTable(catmull_rom(p), tolerance=1e-9).max_error for p in paths]
    np.testing.assert_allclose(table.max_errors, expected, rtol=1e-15, atol=0.0)
    with pytest.raises(ValueError, match="`max_errors` needs certified tables"):
        _ = BatchTable(SplineBatch(paths), samples_per_segment=2).max_errors


def test_out_of_range_error_names_the_path():
    table = BatchTable(SplineBatch([[[0.0], [1.0]], [[0.0], [2.0]]]), out_of_range="error")
    with pytest.raises(ValueError, match=r"on open path 1 .* got 2\.5 at index \(1,\)"):
        table.sample_by_distance([0, 1], [0.5, 2.5])
    with pytest.raises(ValueError, match="out_of_range='error'"):  # the one-path table's policy
        table.table(1).sample_by_distance(2.5)
    with pytest.raises(ValueError, match=r"`d` must be finite, got nan at index \(0,\)"):
        table.param_at(0, [np.nan])
    assert np.array_equal(table.param_at([1], [2.5], out_of_range="clamp"), [1.0])


def test_kernels_agree_with_their_reference(implementation):
    rng = np.random.default_rng(9)
    batch = SplineBatch([rng.normal(size=(n, 2)) for n in (2, 4, 3)])
    coefficients, offsets = batch.coefficients, batch.segment_offsets
    buffer, starts, _ = implementation.build_tables(coefficients, offsets, 4, 0.0, False)
    expected, expected_starts, _ = reference.build_tables(coefficients, offsets, 4, 0.0, False)
    assert np.array_equal(starts, expected_starts)
    np.testing.assert_allclose(buffer, expected, rtol=1e-14, atol=1e-14)
    buffer.flags.writeable = starts.flags.writeable = False
    path_index = np.array([2, 0, 2, 1, 0])
    order, query_offsets = implementation.group_by_path(path_index, 3)
    assert order.tolist() == [1, 4, 3, 0, 2]
    assert query_offsets.tolist() == [0, 2, 3, 5]
    d = np.array([0.1, 0.3, 0.2, 0.5, 9.0])
    out, out_reference = np.empty((5, 2)), np.empty((5, 2))
    assert implementation.sample_grouped(buffer, starts, query_offsets, d, 1, True, out) == -1
    reference.sample_grouped(buffer, starts, query_offsets, d, 1, True, out_reference)
    np.testing.assert_allclose(out, out_reference, rtol=1e-13, atol=1e-13)
    u, u_reference = np.empty(5), np.empty(5)
    implementation.param_grouped(buffer, starts, query_offsets, d, True, u)
    reference.param_grouped(buffer, starts, query_offsets, d, True, u_reference)
    np.testing.assert_allclose(u, u_reference, rtol=1e-13, atol=1e-13)
    assert implementation.param_grouped(buffer, starts, query_offsets, d, False, u) == 4
    sorted_d = np.array([0.0, 0.1, 0.2, 0.3, 0.5])
    implementation.sample_sorted(buffer, starts, query_offsets, sorted_d, 0, out)
    reference.sample_sorted(buffer, starts, query_offsets, sorted_d, 0, out_reference)
    np.testing.assert_allclose(out, out_reference, rtol=1e-13, atol=1e-13)
    ends = np.ascontiguousarray(batch._ends)
    values = implementation.evaluate(coefficients, ends, offsets, path_index,
                                     np.array([0.5, 1.0, 2.0, 1.5, 0.0]), 1, False)  # fmt: skip
    expected_values = reference.evaluate(coefficients, ends, offsets, path_index,
                                         np.array([0.5, 1.0, 2.0, 1.5, 0.0]), 1, False)  # fmt: skip
    np.testing.assert_allclose(values, expected_values, rtol=1e-14, atol=1e-14)


def test_padded_points_and_ragged_points_agree():
    table = BatchTable(SplineBatch([[[0.0], [1.0]], [[0.0], [3.0]]]), samples_per_segment=1)
    ragged = table.evenly_spaced(spacing=1.0)
    padded = table.evenly_spaced(spacing=1.0, padded=True)
    assert isinstance(padded, PaddedPoints)
    assert ragged.offsets.tolist() == [0, 2, 6]
    assert padded.mask.tolist() == [[True, True, False, False], [True] * 4]
    assert np.array_equal(padded.values[padded.mask], ragged.values)


def test_implementations_are_what_they_say():
    twins.check_implementations(IMPLEMENTATIONS, reference)


def test_threads_split_paths_and_change_no_answer(monkeypatch):
    rng = np.random.default_rng(10)
    paths = [rng.normal(size=(n, 2)) for n in rng.integers(2, 9, size=40)]
    batch = SplineBatch(paths)
    path_index = rng.integers(0, 40, size=500)
    d = rng.uniform(-1.0, 5.0, size=500)
    one_thread = BatchTable(batch)
    expected = (one_thread._buffer, one_thread.sample_by_distance(path_index, d),
                one_thread.evenly_spaced(n=20).values)  # fmt: skip
    monkeypatch.setattr(hermite.batch, "_CHUNK_SEGMENTS", 10)
    monkeypatch.setattr(hermite.batch, "_CHUNK_QUERIES", 10)
    monkeypatch.setattr(hermite._threads, "workers", lambda: 3)
    assert len(hermite.batch._path_ranges(batch.segment_offsets, 10)) == 3
    threaded = BatchTable(batch)
    assert np.array_equal(threaded._buffer, expected[0])
    assert np.array_equal(threaded._starts, one_thread._starts)
    assert np.array_equal(threaded._stats, one_thread._stats)
    assert np.array_equal(threaded.sample_by_distance(path_index, d), expected[1])
    assert np.array_equal(threaded.evenly_spaced(n=20).values, expected[2])
    strict = BatchTable(batch, out_of_range="error")
    first = int(np.flatnonzero((d < 0) | (d > strict.lengths[path_index]))[0])
    with pytest.raises(ValueError, match=rf"at index \({first},\)"):  # the caller's first
        strict.sample_by_distance(path_index, d)


def test_sizes_count_the_arrays():
    import sys

    batch = SplineBatch([np.zeros((12, 3)) + k for k in range(10)])
    table = BatchTable(batch)
    assert sys.getsizeof(batch) >= batch.nbytes > 10 * 12 * 3 * 8
    assert sys.getsizeof(table) >= table.nbytes + batch.nbytes


def test_sharded_evenly_spaced_pads_like_the_batch():
    from hermite.distributed import SerialClient, ShardedTable

    batch = SplineBatch([[[0.0], [1.0]], [[0.0], [3.0]], [[0.0], [0.5], [2.0]]])
    expected = BatchTable(batch).evenly_spaced(spacing=0.5, padded=True)
    padded = ShardedTable(SerialClient(), batch, parts=2).evenly_spaced(spacing=0.5, padded=True)
    assert np.array_equal(padded.mask, expected.mask)
    assert np.array_equal(padded.values, expected.values, equal_nan=True)
