"""One out-of-range vocabulary on tables and frames, the moved frame conveniences, the accessors.

The spline's own ``out_of_range`` is tested in test_spline.py; here: ``ArcLengthTable.distance_at``
and ``FrameTable`` follow the same keyword as the table's distance queries, the deprecated table
methods still answer exactly as the functions that replace them, and the public accessors that
replaced private reach-ins behave as documented.
"""

from __future__ import annotations

import gc
import weakref

import numpy as np
import pytest

import hermite
from hermite import (
    ArcLengthTable,
    FrameTable,
    HermiteSpline,
    catmull_rom,
    frame_table,
    orientation_by_distance,
    transform_by_distance,
)

POINTS_3D = [[0.0, 0.0, 0.0], [2.0, 1.0, 0.5], [3.0, 3.0, 1.0], [5.0, 3.5, 0.0]]


def table3d(**options):
    return ArcLengthTable(catmull_rom(POINTS_3D), **options)


# -- distance_at follows the table's policy ------------------------------------------------------


def test_distance_at_clamps_by_default_like_the_distance_queries():
    table = table3d()
    n = table.spline.n_segments
    u = np.array([-2.0, -0.0, 0.5, n + 0.0, n + 3.5])
    expected = table.distance_at(np.clip(u, 0.0, n))
    np.testing.assert_array_equal(table.distance_at(u), expected)
    assert expected[0] == 0.0
    assert expected[-1] == table.length
    # the same policy as the other direction: param_at clamps distances to the same ends
    np.testing.assert_array_equal(table.param_at([-1.0, table.length + 1.0]), [0.0, n])


def test_distance_at_error_policy_refuses_and_names_u():
    table = table3d(out_of_range="error")
    n = table.spline.n_segments
    with pytest.raises(ValueError, match=r"`u` must lie in \[0, 3\]"):
        table.distance_at([0.5, n + 0.25])
    with pytest.raises(ValueError, match="`u`"):
        table3d().distance_at(-1e-300, out_of_range="error")
    # the override works both ways
    assert float(table.distance_at(n + 1.0, out_of_range="clamp")) == table.length
    np.testing.assert_array_equal(table.distance_at([0.0, n]), [0.0, table.length])


def test_distance_at_wraps_on_closed_curves_whatever_the_policy():
    table = ArcLengthTable(catmull_rom(POINTS_3D, closed=True), out_of_range="error")
    n = table.spline.n_segments
    np.testing.assert_array_equal(table.distance_at([0.5 + n]), table.distance_at([0.5]))


# -- frames take the same keyword ----------------------------------------------------------------


@pytest.mark.parametrize("mode", ["rotation_minimizing", "up_vector"])
def test_frames_clamp_by_default_and_refuse_with_error(mode):
    table = table3d()
    frames = FrameTable(table, mode=mode)
    length = table.length
    outside = np.array([-1.0, length + 2.0])
    np.testing.assert_array_equal(
        frames.orientation_by_distance(outside), frames.orientation_by_distance([0.0, length])
    )
    strict = FrameTable(table, mode=mode, out_of_range="error")
    for query in (strict.orientation_by_distance, strict.frames_by_distance):
        with pytest.raises(ValueError, match=r"`d` must lie in \[0, .*out_of_range='error'"):
            query(outside)
        with pytest.raises(ValueError, match="`d`"):
            query(length + 1e-9)  # the scalar path too
    with pytest.raises(ValueError, match="`d`"):
        strict.transform_by_distance([0.5, -0.5])
    with pytest.raises(ValueError, match="`d`"):
        frames.orientation_by_distance(-1.0, out_of_range="error")
    # inside the curve the policy changes nothing, and the override relaxes it
    d = np.linspace(0.0, length, 7)
    np.testing.assert_array_equal(
        strict.orientation_by_distance(d), frames.orientation_by_distance(d)
    )
    np.testing.assert_array_equal(
        strict.orientation_by_distance(outside, out_of_range="clamp"),
        frames.orientation_by_distance(outside),
    )
    position, _ = strict.transform_by_distance(length)
    np.testing.assert_array_equal(position, table.sample_by_distance(length))


def test_frames_policy_is_validated_and_pickled():
    table = table3d()
    with pytest.raises(ValueError, match="`out_of_range`"):
        FrameTable(table, out_of_range="wrap")
    with pytest.raises(ValueError, match="`out_of_range`"):
        FrameTable(table).orientation_by_distance(1.0, out_of_range="extrapolate")
    import pickle

    copy = pickle.loads(pickle.dumps(FrameTable(table, out_of_range="error")))
    with pytest.raises(ValueError, match="`d`"):
        copy.orientation_by_distance(-1.0)


def test_closed_frames_wrap_whatever_the_policy():
    table = ArcLengthTable(catmull_rom(POINTS_3D, closed=True))
    frames = FrameTable(table, out_of_range="error")
    np.testing.assert_array_equal(
        frames.orientation_by_distance([0.5 + table.length]),
        frames.orientation_by_distance([0.5]),
    )


def test_the_functions_pass_the_policy_on():
    table = table3d()
    with pytest.raises(ValueError, match="`d`"):
        orientation_by_distance(table, -1.0, out_of_range="error")
    with pytest.raises(ValueError, match="`d`"):
        transform_by_distance(table, [table.length * 2], out_of_range="error")


# -- the frame conveniences moved to the frames layer --------------------------------------------


def test_deprecated_table_methods_warn_and_answer_as_the_functions():
    table = table3d()
    d = np.linspace(-1.0, table.length + 1.0, 9)
    with pytest.warns(DeprecationWarning, match=r"hermite\.frame_table\(table"):
        old = table.frames(mode="frenet")
    assert old is frame_table(table, mode="frenet")
    with pytest.warns(DeprecationWarning, match=r"hermite\.orientation_by_distance\(table"):
        old_q = table.orientation_by_distance(d, up=(0.0, 1.0, 0.0))
    np.testing.assert_array_equal(old_q, orientation_by_distance(table, d, up=(0.0, 1.0, 0.0)))
    with pytest.warns(DeprecationWarning, match=r"hermite\.transform_by_distance\(table"):
        old_p, old_t = table.transform_by_distance(d)
    new_p, new_t = transform_by_distance(table, d)
    np.testing.assert_array_equal(old_p, new_p)
    np.testing.assert_array_equal(old_t, new_t)


def test_the_arclength_module_knows_nothing_of_frames():
    import hermite.arclength

    assert "frames" not in vars(hermite.arclength)
    deprecated = {"frames", "orientation_by_distance", "transform_by_distance"}
    members = set(vars(hermite.arclength.ArcLengthTable)) - deprecated
    assert not any("frame" in name.lower() or "orientation" in name for name in members)
    # the deprecated methods come from the package's compatibility module, until 0.3
    assert ArcLengthTable.frames.__module__ == "hermite._compat"


def test_positional_options_warn_and_mean_the_same():
    spline = catmull_rom(POINTS_3D)
    with pytest.warns(DeprecationWarning, match="samples_per_segment, tolerance"):
        old = ArcLengthTable(spline, None, 1e-8)
    assert old == ArcLengthTable(spline, tolerance=1e-8)
    with pytest.warns(DeprecationWarning, match="by position"):
        old_frames = FrameTable(old, "up_vector")
    assert old_frames.mode == "up_vector"
    with pytest.raises(TypeError, match="`tolerance` by position and by keyword"):
        ArcLengthTable(spline, None, 1e-8, tolerance=1e-8)
    with pytest.raises(TypeError, match="options by position, more than its 3"):
        ArcLengthTable(spline, None, 1e-8, "clamp", "extra")


# -- accessors instead of private reach-ins ------------------------------------------------------


def test_derived_values_are_built_once_on_a_twin():
    spline = catmull_rom(POINTS_3D)
    calls = []

    def build(twin):
        calls.append(twin)
        return twin.n_segments

    assert spline.derived("count", build) == spline.derived("count", build) == 3
    assert len(calls) == 1
    twin = calls[0]
    assert twin == spline
    assert twin is not spline
    # a table's derived value: its twin equals the table and shares its buffer
    table = ArcLengthTable(spline)
    kept = table.derived("self", lambda t: t)
    assert kept == table
    assert kept is not table
    np.testing.assert_array_equal(kept.interval_distances, table.interval_distances)


def test_derived_values_do_not_keep_their_owner_alive():
    table = table3d()
    frame_table(table)
    ref = weakref.ref(table)
    del table
    gc.collect(0)  # no cycle: freed by reference counting, before any full collection
    assert ref() is None


def test_interval_distances_and_node_distances_are_read_only_views():
    table = table3d()
    edges = table.interval_distances
    assert edges.shape == (table.n_intervals + 1,)
    assert edges[0] == 0.0
    assert edges[-1] == table.length
    assert np.all(np.diff(edges) >= 0.0)
    with pytest.raises(ValueError, match="read-only"):
        edges[0] = 1.0
    nodes = FrameTable(table, mode="up_vector").node_distances
    assert nodes[0] == 0.0
    assert nodes[-1] == table.length
    assert np.all(np.diff(nodes) > 0.0)
    with pytest.raises(ValueError, match="read-only"):
        nodes[0] = 1.0
    assert FrameTable(table).node_distances.size == 0


def test_with_segments_equals_a_rebuild_and_checks_its_arguments():
    points = np.array([*POINTS_3D, [6.0, 1.0, 0.0], [8.0, 0.0, 1.0], [9.0, 2.0, 2.0]])
    spline = catmull_rom(points)
    table = ArcLengthTable(spline)
    moved = points.copy()
    moved[3] = [3.5, 2.0, 1.5]
    rebuilt = catmull_rom(moved)
    changed = np.flatnonzero(np.any(rebuilt.coefficients != spline.coefficients, axis=(1, 2)))
    first, stop = int(changed[0]), int(changed[-1]) + 1
    assert (first, stop) == (1, 5)  # a Catmull-Rom tangent depends on the neighbours
    edited = spline.with_segments(moved, first, stop, rebuilt.segment_tangents[first:stop])
    np.testing.assert_array_equal(edited.coefficients, rebuilt.coefficients)
    remeasured = table.with_segments(edited, first, stop)
    assert abs(remeasured.length - ArcLengthTable(rebuilt).length) <= 1e-12 * remeasured.length
    with pytest.raises(ValueError, match="`first` and `stop`"):
        spline.with_segments(moved, 2, 1, rebuilt.segment_tangents[1:2])
    with pytest.raises(ValueError, match="`tangents` must have shape"):
        spline.with_segments(moved, first, stop, rebuilt.segment_tangents[first : stop + 1])
    with pytest.raises(ValueError, match="`first` and `stop`"):
        table.with_segments(edited, 0, 9)
    with pytest.raises(TypeError, match="`spline`"):
        table.with_segments(catmull_rom(moved, closed=True), first, stop)
    with pytest.raises(ValueError, match="`spline`"):
        table.with_segments(HermiteSpline([[0.0], [1.0]], [[1.0], [1.0]]), 0, 0)


def test_the_package_exports_the_frame_functions():
    for name in ("frame_table", "orientation_by_distance", "transform_by_distance"):
        assert name in hermite.__all__
        assert getattr(hermite, name).__module__ == "hermite.orientation"


def test_read_only_attributes_refuse_assignment_by_name():
    spline = catmull_rom(POINTS_3D)
    table = ArcLengthTable(spline)
    for owner, name in ((spline, "points"), (table, "length"), (table, "samples_per_segment")):
        with pytest.raises(AttributeError, match=f"`{name}` is read-only"):
            setattr(owner, name, None)
    assert table.samples_per_segment is None
    assert ArcLengthTable(spline, samples_per_segment=4).samples_per_segment == 4
    assert type(spline).points.__doc__.startswith("Read-only")
