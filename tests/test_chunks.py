"""Chunked storage of editable paths: chunks equal the whole table, edits share and stay local."""

from __future__ import annotations

import pickle
from unittest import mock

import numpy as np
import pytest

from hermite import _chunks, catmull_rom
from hermite._arclength_build import build_segments
from hermite._table_layout import unpack
from hermite.arclength import ArcLengthTable
from hermite.edit import EditablePath

EPS = np.finfo(float).eps


def chunked(points, size, **options):
    """An EditablePath of ``points`` kept in chunks of about ``size`` segments."""
    with mock.patch.object(_chunks, "CHUNK_SEGMENTS", size):
        return EditablePath(points, **options)


def wavy(n, dim=3):
    t = np.arange(n, dtype=float)
    columns = [t, np.sin(t / 3.0), np.cos(t / 5.0)][:dim]
    return np.column_stack(columns)


@pytest.mark.parametrize("samples", [None, 3])
def test_chunk_intervals_are_the_whole_tables_shifted(samples):
    # each segment is measured alone, so a chunk's intervals are the whole table's for its
    # segments: the same inverses bit for bit, the nodes shifted by the chunk's start
    spline = catmull_rom(wavy(22))
    path = chunked(wavy(22), 5, samples_per_segment=samples)
    store = path._chunks
    assert [c.n_segments for c in store.chunks] == [5, 5, 5, 6]  # no short last chunk
    u_all, s_all, inverse_all, _ = build_segments(spline.coefficients, samples,
                                                  None if samples else 1e-10)  # fmt: skip
    whole = ArcLengthTable(spline, samples_per_segment=samples)
    firsts = unpack(whole._buffer).segment_first.astype(int)
    for chunk, start, offset in zip(store.chunks, store.starts, store.offsets, strict=False):
        views = unpack(chunk.buffer)
        head, tail = firsts[start], firsts[start + chunk.n_segments]
        np.testing.assert_array_equal(views.inverse, inverse_all[head:tail])
        stop = start + chunk.n_segments
        np.testing.assert_array_equal(views.coefficients, spline.coefficients[start:stop])
        np.testing.assert_allclose(views.u_nodes + start, u_all[head : tail + 1], rtol=0,
                                   atol=2 * EPS * spline.n_segments)  # fmt: skip
        np.testing.assert_allclose(views.s_nodes + offset, s_all[head : tail + 1], rtol=0,
                                   atol=8 * EPS * whole.length)  # fmt: skip
    assert store.length == pytest.approx(whole.length, rel=4 * EPS)


def test_join_then_split_gives_the_pieces_back():
    spline = catmull_rom(wavy(13))
    c = spline.coefficients
    whole = _chunks.measure(c, spline.points[:-1], spline.segment_tangents, None, 1e-10)
    parts = [_chunks.measure(c[a:b], spline.points[a:b], spline.segment_tangents[a:b], None,
                             1e-10) for a, b in [(0, 4), (4, 8), (8, 12)]]  # fmt: skip
    joined = _chunks.join(parts)
    np.testing.assert_array_equal(joined.inverse, whole.inverse)
    np.testing.assert_array_equal(joined.coefficients, whole.coefficients)
    np.testing.assert_allclose(joined.u_nodes, whole.u_nodes, rtol=0, atol=24 * EPS)
    np.testing.assert_allclose(joined.s_nodes, whole.s_nodes, rtol=0,
                               atol=8 * EPS * whole.s_nodes[-1])  # fmt: skip
    for back, part in zip(_chunks.split(joined, 4), parts, strict=True):
        np.testing.assert_array_equal(back.inverse, part.inverse)
        np.testing.assert_array_equal(back.u_nodes, part.u_nodes)
        np.testing.assert_allclose(back.s_nodes, part.s_nodes, rtol=0,
                                   atol=8 * EPS * whole.s_nodes[-1])  # fmt: skip
        assert back.s_nodes[0] == 0.0
        assert back.u_nodes[0] == 0.0


@pytest.mark.parametrize("closed", [False, True])
def test_an_edit_shares_every_untouched_chunk(closed):
    path = chunked(wavy(40), 4, closed=closed)
    before = path._chunks
    moved = path.move(21, [21.0, 2.0, 0.0])
    after = moved._chunks
    shared = {id(c) for c in before.chunks} & {id(c) for c in after.chunks}
    new = [c for c in after.chunks if id(c) not in shared]
    assert len(new) <= 2
    assert len(shared) >= len(before.chunks) - 2
    # the chunks before the edit are the same objects, and so are their starting distances
    k = after.chunk_of(moved.changed_segments.start)
    assert all(a is b for a, b in zip(before.chunks[:k], after.chunks[:k], strict=True))
    np.testing.assert_array_equal(after.offsets[: k + 1], before.offsets[: k + 1])
    d = np.linspace(0.0, float(after.offsets[k]), 17)
    np.testing.assert_array_equal(moved.sample_by_distance(d), path.sample_by_distance(d))
    # the old path's chunks and arrays are unchanged and read-only
    assert before is path._chunks
    assert all(not c.buffer.flags.writeable and not c.points.flags.writeable
               for c in after.chunks)  # fmt: skip
    with pytest.raises(ValueError, match="read-only"):
        after.chunks[0].buffer[0] = 1.0


def test_an_edits_work_does_not_grow_with_the_path():
    # chord tables (cheap with the JIT off): what an edit copies is one or two chunks and an
    # O(n / chunk) list of references, whatever n
    copied = {}
    for n in (100, 1000):
        path = chunked(wavy(n + 1), 8, samples_per_segment=2)
        moved = path.move(n // 2, [n / 2, 3.0, 0.0])
        old = {id(c) for c in path._chunks.chunks}
        fresh = [c for c in moved._chunks.chunks if id(c) not in old]
        copied[n] = (len(fresh), sum(c.nbytes for c in fresh), max(c.n_segments for c in fresh))
        assert len(moved._chunks.chunks) == len(path._chunks.chunks) <= n // 8 + 1
    assert copied[100][0] == copied[1000][0] <= 2
    assert copied[100][2] <= 16  # the chunks stay short
    assert copied[1000][2] <= 16
    assert copied[1000][1] <= 2 * 16 * 400  # two chunks of 16 segments at most, 400 B each


def test_chunks_split_when_long_and_merge_when_short():
    path = chunked(wavy(20), 4, samples_per_segment=2)
    for k in range(12):  # a chunk grows by inserts in one place: it splits
        path = path.insert(9, [8.5, 0.1 * k, 0.0])
        assert max(path._chunks.counts) <= 6
    for _ in range(18):  # and shrinks by removals: it joins a neighbour
        path = path.remove(5)
        counts = path._chunks.counts
        assert counts.sum() == path.n_segments
        assert len(counts) == 1 or min(counts) >= 2
    rebuilt = ArcLengthTable(catmull_rom(path.points), samples_per_segment=2)
    assert path.length == pytest.approx(rebuilt.length, rel=1e-14)


def test_chunks_pickle_to_equal_read_only_chunks():
    path = chunked(wavy(12), 3, closed=True).move(5, [5.0, 1.0, 1.0])
    copy = pickle.loads(pickle.dumps(path._chunks, protocol=0))
    assert len(copy.chunks) == len(path._chunks.chunks)
    for a, b in zip(copy.chunks, path._chunks.chunks, strict=True):
        np.testing.assert_array_equal(a.buffer, b.buffer)
        assert not a.buffer.flags.writeable
    np.testing.assert_array_equal(copy.offsets, path._chunks.offsets)
