"""Catmull-Rom tangents of a batch of paths, equal bit for bit to ``catmull_rom`` path by path."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import example, given
from hypothesis import strategies as st

from hermite import catmull_rom
from hermite._batch_tangents import batch_coefficients

END_CONDITIONS = ("extrapolate", "natural", "clamped")
alphas = st.sampled_from([0.0, 0.5, 1.0]) | st.floats(min_value=0.0, max_value=1.0)
tensions = st.sampled_from([0.0, 0.5, 1.0, -0.75]) | st.floats(min_value=-2.0, max_value=2.0)
# small integers repeat (consecutive points, whole paths of one point); floats do not
coordinates = st.integers(-3, 3).map(float) | st.floats(
    min_value=-1e3, max_value=1e3, allow_nan=False, allow_subnormal=False
)


def batch_of(paths):
    """Concatenated points and offsets of a list of (n_i, dim) arrays."""
    offsets = np.concatenate([[0], np.cumsum([len(path) for path in paths])]).astype(np.int64)
    return np.ascontiguousarray(np.concatenate(paths), dtype=np.float64), offsets


def one_by_one(paths, alpha, tension, closed, end, end_tangents):
    """The concatenated ``segment_tangents`` and ``coefficients`` of ``catmull_rom`` per path."""
    splines = [
        catmull_rom(
            path,
            alpha=alpha,
            tension=tension,
            closed=closed,
            end=None if closed else end,
            end_tangents=None if closed or end_tangents is None else end_tangents[i],
        )
        for i, path in enumerate(paths)
    ]
    return (
        np.concatenate([spline.segment_tangents for spline in splines]),
        np.concatenate([spline.coefficients for spline in splines]),
        np.concatenate([[0], np.cumsum([spline.n_segments for spline in splines])]),
    )


def assert_bitwise_equal(actual, expected):
    assert actual.shape == expected.shape
    assert actual.dtype == expected.dtype == np.float64
    assert np.array_equal(actual, expected)
    # bit for bit, so that a zero's sign counts too
    assert np.array_equal(actual.view(np.uint64), expected.view(np.uint64))


def check_against_one_by_one(paths, alpha, tension, closed, end, end_tangents=None):
    points, offsets = batch_of(paths)
    tangents, coefficients, segment_offsets = batch_coefficients(
        points, offsets, alpha, tension, closed, "closed" if closed else end, end_tangents
    )
    expected_tangents, expected_coefficients, expected_offsets = one_by_one(
        paths, alpha, tension, closed, end, end_tangents
    )
    assert segment_offsets.dtype == np.int64
    assert np.array_equal(segment_offsets, expected_offsets)
    assert_bitwise_equal(tangents, expected_tangents)
    assert_bitwise_equal(coefficients, expected_coefficients)


@st.composite
def ragged_batches(draw):
    """Paths of 2-7 points in one dimension, with repeats and paths of one repeated point."""
    dim = draw(st.integers(1, 3))
    paths = []
    for _ in range(draw(st.integers(1, 6))):
        n = draw(st.integers(2, 7))
        kind = draw(st.sampled_from(["free", "repeats", "one point"]))
        if kind == "one point":
            point = draw(st.lists(coordinates, min_size=dim, max_size=dim))
            paths.append(np.array([point] * n, dtype=np.float64))
            continue
        rows = draw(st.lists(st.lists(coordinates, min_size=dim, max_size=dim), min_size=n,
                             max_size=n))  # fmt: skip
        path = np.array(rows, dtype=np.float64)
        if kind == "repeats":  # copy some points onto their successors
            for i in draw(st.lists(st.integers(0, n - 2), max_size=n)):
                path[i + 1] = path[i]
        paths.append(path)
    return paths, dim


@given(
    batch=ragged_batches(),
    alpha=alphas,
    tension=tensions,
    closed=st.booleans(),
    end=st.sampled_from(END_CONDITIONS),
    data=st.data(),
)
@example(  # a path of two equal points between ordinary ones, natural ends
    batch=([np.array([[0.0], [1.0], [3.0]]), np.array([[2.0], [2.0]]), np.array([[0.0], [1.0]])],
           1),
    alpha=0.5, tension=0.0, closed=False, end="natural", data=None,
)  # fmt: skip
def test_batch_equals_catmull_rom_path_by_path(batch, alpha, tension, closed, end, data):
    paths, dim = batch
    end_tangents = None
    if end == "clamped" and not closed:
        count = len(paths) * 2 * dim
        values = (
            np.arange(count) - 1.5
            if data is None
            else data.draw(st.lists(coordinates, min_size=count, max_size=count))
        )
        end_tangents = np.array(values, dtype=np.float64).reshape(len(paths), 2, dim)
    check_against_one_by_one(paths, alpha, tension, closed, end, end_tangents)


@pytest.mark.parametrize("closed", [False, True])
@pytest.mark.parametrize("end", END_CONDITIONS)
@pytest.mark.parametrize("alpha", [0.0, 0.5, 1.0, 0.3])
def test_many_random_paths(alpha, end, closed):
    """200 paths of 2-12 points in 3D, some with repeats: longer buffers than hypothesis draws."""
    rng = np.random.default_rng(7)
    paths = []
    for n in rng.integers(2, 13, size=200):
        path = rng.normal(size=(n, 3)) * 10.0 ** rng.integers(-3, 4)
        repeat = rng.random(n) < 0.2
        for i in np.flatnonzero(repeat[1:]):
            path[i + 1] = path[i]
        paths.append(path)
    paths[5] = np.ones((4, 3))  # one point repeated
    end_tangents = rng.normal(size=(len(paths), 2, 3)) if end == "clamped" else None
    check_against_one_by_one(paths, alpha, 0.25, closed, end, end_tangents)


def test_example_values():
    """Two open paths, uniform: the classic (P[i+1] - P[i-1]) / 2 with phantom end points."""
    paths = [np.array([[0.0, 0.0], [2.0, 0.0]]), np.array([[0.0, 0.0], [2.0, 2.0], [4.0, 0.0]])]
    points, offsets = batch_of(paths)
    tangents, coefficients, segments = batch_coefficients(
        points, offsets, 0.0, 0.0, False, "extrapolate", None
    )
    assert segments.tolist() == [0, 1, 3]
    assert tangents.tolist() == [
        [[2.0, 0.0], [2.0, 0.0]],
        [[2.0, 2.0], [2.0, 0.0]],
        [[2.0, 0.0], [2.0, -2.0]],
    ]
    assert coefficients[0].tolist() == [[0.0, 0.0], [2.0, 0.0], [0.0, 0.0], [0.0, 0.0]]


def test_repeated_points_are_dropped_with_alpha_only():
    """[a, a, b], natural ends: alpha 0.5 keeps two points (the straight line), alpha 0 three."""
    paths = [np.array([[0.0], [0.0], [3.0]])]
    points, offsets = batch_of(paths)
    tangents, _, _ = batch_coefficients(points, offsets, 0.5, 0.0, False, "natural", None)
    assert tangents[:, :, 0].tolist() == [[0.0, 0.0], [3.0, 3.0]]
    tangents, _, _ = batch_coefficients(points, offsets, 0.0, 0.0, False, "natural", None)
    assert tangents[:, :, 0].tolist() != [[0.0, 0.0], [3.0, 3.0]]
    check_against_one_by_one(paths, 0.0, 0.0, False, "natural")
    check_against_one_by_one(paths, 0.5, 0.0, False, "natural")


@pytest.mark.parametrize("alpha", [0.0, 0.5])
def test_one_point_paths_clamped(alpha):
    """A path of one repeated point: zero tangents with alpha > 0, the given ends with alpha 0."""
    paths = [np.array([[1.0, 1.0], [1.0, 1.0], [1.0, 1.0]]), np.array([[0.0, 0.0], [1.0, 0.0]])]
    ends = np.array([[[5.0, 6.0], [7.0, 8.0]], [[1.0, 0.0], [1.0, 0.0]]])
    points, offsets = batch_of(paths)
    tangents, _, _ = batch_coefficients(points, offsets, alpha, 0.0, False, "clamped", ends)
    start, stop = tangents[0, 0], tangents[1, 1]
    assert (start.tolist(), stop.tolist()) == (
        ([0.0, 0.0], [0.0, 0.0]) if alpha else ([5.0, 6.0], [7.0, 8.0])
    )
    check_against_one_by_one(paths, alpha, 0.0, False, "clamped", ends)


def test_loop_whose_last_point_is_its_first():
    """The closing segment of a loop is a point: its tangents are zero, the rest wrap round."""
    paths = [
        np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 0.0]]),
        np.array([[0.0, 0.0], [1.0, 0.0]]),
    ]
    for alpha in (0.0, 0.5, 1.0):
        check_against_one_by_one(paths, alpha, 0.0, True, "closed")
    points, offsets = batch_of(paths)
    tangents, _, segments = batch_coefficients(points, offsets, 0.5, 0.0, True, "closed", None)
    assert segments.tolist() == [0, 4, 6]
    assert not tangents[3].any()


def test_empty_batch():
    tangents, coefficients, segments = batch_coefficients(
        np.empty((0, 2)), np.zeros(1, np.int64), 0.5, 0.0, False, "extrapolate", None
    )
    assert (tangents.shape, coefficients.shape, segments.tolist()) == ((0, 2, 2), (0, 4, 2), [0])


def good_path():
    return np.array([[0.0], [1.0], [3.0]])


def raises_path_by_path(paths, **options):
    """The message ``catmull_rom`` raises on the first failing path."""
    for path in paths:
        try:
            catmull_rom(path, **options)
        except ValueError as error:
            return str(error)
    pytest.fail("catmull_rom raised nothing")


def batch_call(paths, alpha, tension=0.0, closed=False, end="extrapolate"):
    points, offsets = batch_of(paths)
    return batch_coefficients(points, offsets, alpha, tension, closed, end, None)


def test_knot_spacing_overflow_names_the_path():
    tiny = np.array([[0.0, 0.0], [5e-324, 0.0], [1.0, 0.0]])
    paths = [good_path().repeat(2, axis=1), tiny]
    assert "too close together" in raises_path_by_path(paths, alpha=1.0)
    with pytest.raises(
        ValueError,
        match=r"`points` of path 1 are too close together for alpha=1\.0: a chord of 5e-324 "
        r"beside one of 1\.0 gives knot spacings whose ratio overflows float64",
    ):
        batch_call(paths, 1.0)


def test_tangent_overflow_names_the_path():
    paths = [good_path(), good_path(), np.array([[0.0], [1e308], [-1e308]])]
    assert "give tangents that overflow" in raises_path_by_path(paths, alpha=0.0)
    with pytest.raises(
        ValueError,
        match=r"`points` and `tension` of path 2 give tangents that overflow float64: scale",
    ):
        batch_call(paths, 0.0)
    # with alpha > 0 the knot spacing is checked first, and is fine here
    with pytest.raises(ValueError, match=r"`points` and `tension` of path 2 give tangents"):
        batch_call(paths, 0.5)


def test_huge_tension_names_the_first_path():
    with pytest.raises(ValueError, match=r"`points` and `tension` of path 0 give tangents"):
        batch_call([good_path(), good_path()], 0.5, tension=-1e308)


def test_coefficient_overflow_names_the_path():
    paths = [good_path(), np.array([[1e308], [1.5e308]])]
    assert "cubic coefficients overflow" in raises_path_by_path(paths, alpha=0.0)
    with pytest.raises(
        ValueError,
        match=r"`points` and the tangents of path 1 are too large: the cubic coefficients "
        r"overflow float64 \(largest magnitude 1\.5e\+308\); scale the curve down",
    ):
        batch_call(paths, 0.0)


def test_the_first_failing_path_is_named():
    """Path 1's coefficients overflow before path 2's tangents do, as path by path."""
    paths = [good_path(), np.array([[1e308], [1.5e308]]), np.array([[0.0], [1e308], [-1e308]])]
    assert "cubic coefficients" in raises_path_by_path(paths, alpha=0.0)
    with pytest.raises(ValueError, match=r"`points` and the tangents of path 1 are too large"):
        batch_call(paths, 0.0)
    paths[1], paths[2] = paths[2], paths[1]
    with pytest.raises(ValueError, match=r"`points` and `tension` of path 1 give tangents"):
        batch_call(paths, 0.0)


@pytest.mark.parametrize(
    ("end", "end_tangents"),
    [("open", None), ("clamped", None), ("natural", np.zeros((1, 2, 1)))],
)
def test_end_condition_is_checked(end, end_tangents):
    points, offsets = batch_of([good_path()])
    with pytest.raises(ValueError, match=r"`end` must be 'extrapolate', 'natural' or 'clamped'"):
        batch_coefficients(points, offsets, 0.5, 0.0, False, end, end_tangents)
    batch_coefficients(points, offsets, 0.5, 0.0, True, end, end_tangents)  # a loop has no ends
