"""Editable paths: local rebuilds equal full rebuilds, and stay local."""

from __future__ import annotations

from unittest import mock

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hermite import ArcLengthTable, _arclength_build, _chunks, catmull_rom
from hermite._table_layout import unpack
from hermite.edit import EditablePath

EPS = np.finfo(float).eps


def assert_equals_full_rebuild(path, options, table_options):
    spline = catmull_rom(path.points, **options)
    np.testing.assert_array_equal(path.spline.coefficients, spline.coefficients)
    np.testing.assert_array_equal(path.spline.segment_tangents, spline.segment_tangents)
    assert path.spline == spline
    table = ArcLengthTable(spline, **table_options)
    length = table.length
    assert path.table.length == pytest.approx(length, rel=1e-15, abs=1e-300)
    ours, theirs = unpack(path.table._buffer), unpack(table._buffer)
    # the same intervals (nodes after the edit are shifted by whole segments, which can round
    # differently from computing i + t afresh: an ulp) and the same inverses, exactly
    assert ours[1].shape == theirs[1].shape
    n = spline.n_segments
    np.testing.assert_allclose(ours[1], theirs[1], rtol=0, atol=2 * EPS * n)
    np.testing.assert_array_equal(ours[3], theirs[3])
    np.testing.assert_allclose(ours[2], theirs[2], rtol=0, atol=8 * EPS * length)
    np.testing.assert_allclose(
        path.table.segment_lengths, table.segment_lengths, rtol=0, atol=8 * EPS * length
    )
    d = np.linspace(0.0, length, 97)
    np.testing.assert_allclose(
        path.table.sample_by_distance(d),
        table.sample_by_distance(d),
        rtol=0,
        atol=1e-13 * max(1.0, length),
    )
    gap = path.table.param_at(d) - table.param_at(d)
    if spline.closed:  # d = length may land on the loop's end in one table, its start in the other
        n = spline.n_segments
        gap = (gap + n / 2) % n - n / 2
    np.testing.assert_allclose(gap, 0.0, rtol=0, atol=1e-12)
    # unit tangents inside (at an end that stops, as repeated points do, the direction is
    # ill-conditioned: an ulp of distance turns it by ~1e-12)
    np.testing.assert_allclose(
        path.table.sample_by_distance(d[1:-1], nu=1),
        table.sample_by_distance(d[1:-1], nu=1),
        rtol=0,
        atol=1e-9,
    )
    if table_options.get("samples_per_segment") is None:
        assert path.table.max_error == pytest.approx(table.max_error, rel=1e-12)


def random_edit(rng, path):
    n = len(path.points)
    closed = path.closed
    point = rng.normal(size=path.points.shape[1]).round(1)
    kind = rng.integers(3)
    if kind == 2 and n - 1 >= (3 if closed else 2):
        return path.remove(int(rng.integers(-n, n)))
    if kind == 1:
        return path.insert(int(rng.integers(0, n + 1)), point)
    return path.move(int(rng.integers(-n, n)), point)


@pytest.mark.parametrize("seed", range(12))
def test_edits_equal_full_rebuilds(seed):
    rng = np.random.default_rng(seed)
    closed = bool(seed % 2)
    n = int(rng.integers(4, 14))
    points = rng.normal(size=(n, int(rng.integers(2, 4)))).round(1)
    if seed % 3 == 0:  # repeated points: the knot spacing skips them
        points[3] = points[2]
    options = {
        "alpha": [0.0, 0.5, 1.0][seed % 3],
        "tension": 0.25 if seed % 4 == 1 else 0.0,
        "closed": closed,
        "end": None if closed else ["extrapolate", "natural"][seed % 2 == 0],
    }
    table_options = {"samples_per_segment": 12} if seed % 5 == 4 else {}
    path = EditablePath(points, **options, **table_options)
    for _ in range(8):
        path = random_edit(rng, path)
        assert_equals_full_rebuild(path, options, table_options)


def test_clamped_ends_and_a_long_chain_of_edits():
    rng = np.random.default_rng(99)
    options = {"end": "clamped", "end_tangents": [[1.0, 0.0], [0.0, 1.0]], "alpha": 0.5}
    path = EditablePath(rng.normal(size=(30, 2)), **options)
    for _ in range(60):
        path = random_edit(rng, path)
    assert_equals_full_rebuild(path, options, {})


def test_a_uniform_interior_move_recomputes_four_segments():
    points = np.column_stack([np.arange(20.0), np.sin(np.arange(20.0))])
    path = EditablePath(points, alpha=0.0)
    assert path.changed_segments == range(19)
    moved = path.move(10, [10.0, 3.0])
    assert moved.changed_segments == range(8, 12)
    inserted = path.insert(10, [9.5, 2.0])
    assert inserted.changed_segments == range(8, 12)
    removed = path.remove(10)
    assert removed.changed_segments == range(8, 11)
    # at an end the range stops at the first segment
    assert path.move(1, [1.0, 2.0]).changed_segments == range(0, 3)


def test_repeated_points_widen_the_rebuild_as_far_as_tangents_change():
    points = np.column_stack([np.arange(20.0), np.cos(np.arange(20.0))])
    points[11] = points[10]
    path = EditablePath(points, alpha=0.5)
    moved = path.move(9, [9.0, 2.0])
    assert moved.changed_segments.start <= 7
    assert moved.changed_segments.stop >= 12
    assert_equals_full_rebuild(moved, {"alpha": 0.5}, {})


def test_the_original_path_is_untouched():
    points = np.random.default_rng(1).normal(size=(8, 3))
    before = points.copy()
    path = EditablePath(points)
    spline, table = path.spline, path.table
    coefficients = spline.coefficients.copy()
    path.move(3, [0.0, 0.0, 0.0])
    np.testing.assert_array_equal(points, before)
    np.testing.assert_array_equal(path.points, before)
    assert path.spline is spline
    assert path.table is table
    np.testing.assert_array_equal(spline.coefficients, coefficients)


def test_bad_edits_are_refused_by_name():
    path = EditablePath([[0.0, 0.0], [1.0, 0.0], [2.0, 1.0]])
    with pytest.raises(TypeError, match="`index` must be an integer"):
        path.move(1.5, [0.0, 0.0])
    with pytest.raises(ValueError, match=r"`index` must be in \[-3, 3\)"):
        path.move(3, [0.0, 0.0])
    with pytest.raises(ValueError, match=r"`point` must have shape \(2,\)"):
        path.insert(0, [0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="`point` must be finite"):
        path.move(0, [np.nan, 0.0])
    with pytest.raises(ValueError, match="removing a point would leave too few"):
        path.remove(0).remove(0)


# -- the path's own queries, on chunks, against a rebuilt table -------------------------------


def assert_queries_equal_rebuild(path, options, table_options):
    """Every query the path answers itself, against a table built from scratch."""
    spline = catmull_rom(path.points, **options)
    table = ArcLengthTable(spline, **table_options)
    length, n = table.length, spline.n_segments
    assert (path.n_points, path.n_segments, path.closed) == (len(spline.points), n, spline.closed)
    assert path.length == pytest.approx(length, rel=0, abs=8 * EPS * length)
    d = np.concatenate([np.linspace(0.0, length, 41), [-1.0, length + 1.0, 2.5 * length]])
    scale = max(1.0, length)
    np.testing.assert_allclose(path.sample_by_distance(d), table.sample_by_distance(d),
                               rtol=0, atol=1e-13 * scale)  # fmt: skip
    inside = d[1:40]  # unit tangents where the direction is well defined (see above)
    tangents = table.sample_by_distance(inside, nu=1)
    np.testing.assert_allclose(path.sample_by_distance(inside, nu=1), tangents, rtol=0, atol=1e-9)
    # parameters: the gap times the speed there is a distance (a stopped point, as repeated
    # points make, turns an ulp of distance into a large step in u)
    ours, theirs = path.param_at(d), table.param_at(d)
    gap = ours - theirs
    if spline.closed:
        gap = (gap + n / 2) % n - n / 2
    speed = np.linalg.norm(spline(theirs, nu=1), axis=-1)
    np.testing.assert_allclose(gap * speed, 0.0, rtol=0, atol=1e-12 * scale)
    u = np.linspace(0.0, n, 23)
    gap = path.distance_at(u) - table.distance_at(u)
    if spline.closed:
        gap = (gap + length / 2) % length - length / 2 if length > 0 else gap
    np.testing.assert_allclose(gap, 0.0, rtol=0, atol=8 * EPS * scale)
    places, tangents = path.sample_by_distance(d, nu=(0, 1))
    np.testing.assert_array_equal(places, path.sample_by_distance(d))
    np.testing.assert_array_equal(tangents, path.sample_by_distance(d, nu=1))
    grid = d[:40].reshape(2, 4, 5)  # any shape in, that shape out
    assert path.sample_by_distance(grid).shape == (2, 4, 5, spline.dim)
    assert path.param_at(grid).shape == (2, 4, 5)
    assert path.sample_by_distance(float(d[7])).shape == (spline.dim,)
    assert path.distance_at(-1e-300).shape == ()  # a scalar in, a 0-d array out
    assert float(path.distance_at(-1e-300)) == 0.0  # clamped, or wrapped to the loop's start


def chunked(points, size, **options):
    with mock.patch.object(_chunks, "CHUNK_SEGMENTS", size):
        return EditablePath(points, **options)


@settings(max_examples=25)
@given(
    n=st.integers(2, 12),
    closed=st.booleans(),
    repeats=st.booleans(),
    size=st.integers(2, 5),
    chord=st.booleans(),
    seed=st.integers(0, 2**16),
)
def test_random_edits_answer_as_a_rebuild_does(n, closed, repeats, size, chord, seed):
    rng = np.random.default_rng(seed)
    points = rng.normal(size=(n, 2)).round(1)
    if repeats and n >= 3:  # repeated points: the knot spacing skips them
        points[1] = points[2]
    options = {"alpha": 0.5, "closed": closed}
    # a loose certified tolerance keeps the JIT-off run short; both sides use the same one
    table_options = {"samples_per_segment": 3} if chord else {"tolerance": 1e-6}
    path = chunked(points, size, **options, **table_options)
    for _ in range(4):
        before = (path.points.copy(), path.length, path.changed_segments)
        edited = random_edit(rng, path)
        np.testing.assert_array_equal(path.points, before[0])  # the old path is unchanged
        assert (path.length, path.changed_segments) == before[1:]
        path = edited
        assert_queries_equal_rebuild(path, options, table_options)
    assert_equals_full_rebuild(path, options, table_options)


@pytest.mark.parametrize("closed", [False, True])
def test_two_point_paths_edit_and_answer(closed):
    path = EditablePath([[0.0, 0.0], [3.0, 4.0]], closed=closed)
    for edited in (path.move(1, [6.0, 8.0]), path.insert(1, [1.0, 1.0]),
                   path.insert(2, [5.0, 4.0]).remove(0)):  # fmt: skip
        assert_queries_equal_rebuild(edited, {"closed": closed}, {})
        assert_equals_full_rebuild(edited, {"closed": closed}, {})


def test_queries_refuse_bad_arguments_by_name():
    path = EditablePath([[0.0, 0.0], [1.0, 0.0], [2.0, 1.0]])
    with pytest.raises(ValueError, match=r"`d` must lie in \[0, "):
        path.sample_by_distance([0.5, 9.0], out_of_range="error")
    with pytest.raises(ValueError, match="`d` must be finite"):
        path.param_at([0.0, np.nan])
    with pytest.raises(ValueError, match="`u` must lie in"):
        path.distance_at(3.0, out_of_range="error")
    with pytest.raises(ValueError, match="`nu`"):
        path.sample_by_distance(0.0, nu=3)
    with pytest.raises(ValueError, match="`out_of_range`"):
        path.param_at(0.0, out_of_range="wrap")
    assert float(path.param_at(-1.0)) == 0.0  # clamped by default


def test_lazy_spline_and_table_are_built_once_and_read_only():
    path = chunked(np.random.default_rng(5).normal(size=(12, 3)), 3).move(4, [0.0, 0.0, 0.0])
    assert (path._spline, path._table, path._points) == (None, None, None)  # nothing built yet
    assert path.spline is path.spline
    assert path.table is path.table
    assert not path.points.flags.writeable
    assert "n_points=12" in repr(path)


@pytest.mark.parametrize("repeat", [False, True])
def test_edits_at_a_loops_seam_stay_local(repeat):
    t = np.linspace(0.0, 2.0 * np.pi, 40, endpoint=False)
    points = np.column_stack([np.cos(t), np.sin(t), 0.1 * np.sin(3 * t)]).round(3)
    if repeat:  # a repeated point across the seam: the span widens round it
        points[-1] = points[0]
    path = chunked(points, 4, closed=True, tolerance=1e-8)
    options, table_options = {"closed": True}, {"tolerance": 1e-8}
    edits = [path.move(0, [1.2, 0.0, 0.0]), path.move(-1, [1.0, -0.3, 0.0]),
             path.insert(0, [1.1, -0.1, 0.0]), path.insert(40, [1.1, -0.1, 0.0]),
             path.remove(0), path.remove(39), path.remove(1), path.move(1, [0.9, 0.2, 0.1]),
             path.insert(1, [1.0, 0.05, 0.0])]  # fmt: skip
    for j, edited in enumerate(edits):
        changed = edited.changed_segments
        assert len(changed) <= 5
        assert changed.start < 0 or changed.stop > edited.n_segments  # round the seam
        old = {id(c) for c in path._chunks.chunks}
        assert sum(id(c) not in old for c in edited._chunks.chunks) <= 3
        assert_queries_equal_rebuild(edited, options, table_options)
        if j % 4 == 0:  # the lazy table too (a full build: slow with the JIT off)
            assert_equals_full_rebuild(edited, options, table_options)
    # segments 38 and 39 (ending at and leaving knot 39, whose next distinct neighbour moved),
    # then 0 and 1
    assert path.move(0, [1.2, 0.0, 0.0]).changed_segments == range(-2, 2)


def test_the_lazy_table_joins_the_chunks_intervals_without_measuring(monkeypatch):
    points = np.random.default_rng(8).uniform(0, 10, (40, 3))
    path = EditablePath(points, alpha=0.0).move(20, [5.0, 5.0, 5.0])
    rebuilt = ArcLengthTable(catmull_rom(path.points, alpha=0.0))

    def measured(*args):
        raise AssertionError("the table measured segments again")

    monkeypatch.setattr(_arclength_build, "build_segments", measured)
    table = path.table
    ours, theirs = unpack(table._buffer), unpack(rebuilt._buffer)
    np.testing.assert_array_equal(ours.u_nodes, theirs.u_nodes)
    np.testing.assert_array_equal(ours.inverse, theirs.inverse)
    np.testing.assert_allclose(ours.s_nodes, theirs.s_nodes, rtol=1e-15, atol=0)
    assert table.max_error == pytest.approx(rebuilt.max_error, rel=1e-12)
