"""Closest points: against dense sampling with local refinement, the NumPy twin, and symmetry."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.optimize import minimize_scalar

from hermite import ArcLengthTable, HermiteSpline, catmull_rom
from hermite import _closest_kernels as kernels
from hermite.closest import bounding_boxes, closest_parameter


def brute_force(spline, point, low=0.0, high=None, samples=64):
    """Parameter of the nearest point: dense samples, then bounded refinement of the best ones.

    Independent of the library's root finding: it only evaluates the spline.
    """
    high = spline.n_segments if high is None else high
    u = np.linspace(low, high, max(2, int(samples * (high - low))) + 1)
    gaps = np.linalg.norm(
        spline(np.mod(u, spline.n_segments) if spline.closed else u) - point, axis=1
    )
    step = u[1] - u[0]
    best_u, best = u[np.argmin(gaps)], gaps.min()
    for k in np.argsort(gaps)[:6]:
        a, b = max(low, u[k] - step), min(high, u[k] + step)

        def squared(x):
            x = x % spline.n_segments if spline.closed else x
            return float(np.sum((spline(x) - point) ** 2))

        found = minimize_scalar(squared, bounds=(a, b), method="bounded", options={"xatol": 1e-13})
        x = newton_polish(spline, point, found.x, a, b)
        if np.sqrt(squared(x)) < best:
            best_u, best = x, np.sqrt(squared(x))
    return (best_u % spline.n_segments if spline.closed else best_u), best


def newton_polish(spline, point, x, a, b):
    """Newton steps on (P - X) . P' = 0: a flat minimum pins u down only to ~1e-8 by value."""
    for _ in range(8):
        wrapped = x % spline.n_segments if spline.closed else x
        gap, first, second = (spline(wrapped, nu=k) for k in range(3))
        gap = gap - point
        slope = first @ first + gap @ second
        if slope <= 0.0:
            break
        x = min(max(x - (gap @ first) / slope, a), b)
    return x


def random_curve(rng, dim, closed, n=8):
    return catmull_rom(rng.normal(size=(n, dim)) * 3.0, alpha=rng.uniform(0, 1), closed=closed)


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("closed", [False, True])
def test_nearest_point_matches_dense_sampling(dim, closed):
    rng = np.random.default_rng(10 * dim + closed)
    for _ in range(4):
        spline = random_curve(rng, dim, closed)
        table = ArcLengthTable(spline, tolerance=1e-12)
        points = rng.normal(size=(40, dim)) * 4.0
        u = closest_parameter(spline, points)
        d = table.closest_distance(points)
        found = np.linalg.norm(spline(u) - points, axis=1)
        for point, u_q, d_q, gap in zip(points, u, d, found, strict=True):
            u_ref, gap_ref = brute_force(spline, point)
            # never farther than the refined sampling (which can only overestimate)
            assert gap <= gap_ref + 1e-12 * (1.0 + gap_ref)
            # and the same place along the curve, unless another place is as near
            if abs(u_q - u_ref) > 1e-6:
                assert gap == pytest.approx(gap_ref, abs=1e-9)
            else:
                d_ref = float(table.distance_at(u_ref))
                assert abs(d_q - d_ref) <= 1e-9 * table.length


def test_pruned_search_equals_every_segment_solved():
    rng = np.random.default_rng(3)
    spline = catmull_rom(rng.normal(size=(300, 3)).cumsum(axis=0))
    points = spline(rng.uniform(0, 299, 500)) + rng.normal(size=(500, 3))
    u = closest_parameter(spline, points)
    chain, roots = np.empty((6, 6)), np.empty((2, 6))
    for point, u_q in zip(points[:60], u[:60], strict=True):
        every = [
            kernels.segment_nearest(spline.coefficients, k, point, 0.0, 1.0, chain, roots)
            for k in range(spline.n_segments)
        ]
        best = min(every)
        assert np.sum((spline(u_q) - point) ** 2) == pytest.approx(best[0], rel=1e-12, abs=1e-24)


def test_equidistant_points_return_either_part_at_the_same_distance():
    # mirror-symmetric in y = 0.5: the line y = 0.5 is equidistant from both legs
    hairpin = catmull_rom([[0.0, 0.0], [4.0, 0.0], [4.0, 1.0], [0.0, 1.0]])
    table = ArcLengthTable(hairpin, tolerance=1e-12)
    points = np.column_stack([np.linspace(0.2, 3.0, 15), np.full(15, 0.5)])
    d = table.closest_distance(points)
    mirrored = np.where(d < table.length / 2, d, table.length - d)
    for point, along in zip(points, mirrored, strict=True):
        _, gap_ref = brute_force(hairpin, point)
        gap = np.linalg.norm(table.sample_by_distance(along) - point)
        assert gap == pytest.approx(gap_ref, abs=1e-9)
        # both candidates are equally near
        other = np.linalg.norm(table.sample_by_distance(table.length - along) - point)
        assert other == pytest.approx(gap, abs=1e-9)


def test_circle_centre_is_equidistant_from_everything():
    angles = np.linspace(0, 2 * np.pi, 16, endpoint=False)
    ring = catmull_rom(np.column_stack([np.cos(angles), np.sin(angles)]), closed=True)
    u = closest_parameter(ring, [0.0, 0.0])
    assert 0.0 <= float(u) <= ring.n_segments
    radius = np.linalg.norm(ring(np.linspace(0, 16, 1601)), axis=1).min()
    assert np.linalg.norm(ring(u)) == pytest.approx(radius, abs=1e-12)


def test_window_across_the_seam_of_a_loop():
    angles = np.linspace(0, 2 * np.pi, 8, endpoint=False)
    ring = ArcLengthTable(
        catmull_rom(np.column_stack([np.cos(angles), np.sin(angles)]), closed=True)
    )
    tangent = ring.sample_by_distance(ring.length - 0.3, nu=1)
    outward = np.array([tangent[1], -tangent[0]])  # the loop runs anticlockwise
    just_before_seam = ring.sample_by_distance(ring.length - 0.3) + 0.2 * outward
    # searching around d = 0.1 with reach 0.5 covers [L - 0.4, L) and [0, 0.6]
    d = float(ring.closest_distance(just_before_seam, near=0.1, window=0.5))
    assert d == pytest.approx(ring.length - 0.3, abs=1e-6)
    # a window that misses it returns its own nearest end
    d = float(ring.closest_distance(just_before_seam, near=1.5, window=0.5))
    assert d == pytest.approx(1.0, abs=1e-9)


def test_near_keeps_to_the_branch_across_a_self_crossing():
    # a figure eight crossing itself at the origin
    s = np.linspace(0, 2 * np.pi, 24, endpoint=False)
    eight = ArcLengthTable(
        catmull_rom(np.column_stack([np.sin(s), np.sin(s) * np.cos(s)]), closed=True)
    )
    # walk along the curve through the crossing, feeding the previous answer back as `near`
    walk = np.linspace(0.0, eight.length, 400, endpoint=False)
    targets = eight.sample_by_distance(walk)
    previous = 0.0
    for target, expected in zip(targets, walk, strict=True):
        found = float(eight.closest_distance(target, near=previous, window=0.5))
        gap = (found - expected + eight.length / 2) % eight.length - eight.length / 2
        assert abs(gap) < 1e-6
        previous = found
    # the global search is free to take the other branch at the crossing: both are at 0
    crossing = np.array([0.0, 0.0])
    either = float(eight.closest_distance(crossing))
    assert np.linalg.norm(eight.sample_by_distance(either)) < 1e-9


@given(
    x=st.floats(-1e3, 1e3),
    y=st.floats(-1e3, 1e3),
    scale=st.sampled_from([1e-200, 1e-9, 1.0, 1e9, 1e200]),
)
def test_extreme_scales_give_the_same_parameter(x, y, scale):
    base = np.array([[0.0, 0.0], [3.0, 1.0], [4.0, 4.0], [1.0, 5.0]])
    point = np.array([x, y]) * 1e-2
    expected = closest_parameter(catmull_rom(base), point)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        scaled = closest_parameter(catmull_rom(base * scale), point * scale)
    assert float(scaled) == pytest.approx(float(expected), abs=1e-9)


def test_shapes_and_inputs():
    spline = catmull_rom([[0.0, 0.0, 0.0], [1.0, 2.0, 0.0], [3.0, 2.0, 1.0]])
    table = ArcLengthTable(spline)
    points = np.random.default_rng(0).normal(size=(2, 3, 3))
    before = points.copy()
    assert table.closest_distance(points).shape == (2, 3)
    assert table.closest_point(points).shape == (2, 3, 3)
    assert table.closest_distance(points[0, 0]).shape == ()
    assert table.closest_distance(np.empty((0, 3))).shape == (0,)
    assert table.closest_distance(points, near=np.zeros((2, 1)), window=0.5).shape == (2, 3)
    np.testing.assert_array_equal(points, before)
    np.testing.assert_array_equal(
        table.closest_point(points), spline(closest_parameter(spline, points))
    )


def test_bad_input_is_refused_by_name():
    spline = catmull_rom([[0.0, 0.0], [1.0, 2.0], [3.0, 2.0]])
    table = ArcLengthTable(spline)
    with pytest.raises(ValueError, match=r"`points` must have shape \(\.\.\., 2\)"):
        table.closest_distance([1.0, 2.0, 3.0])
    with pytest.raises(ValueError, match="`points` must be finite"):
        table.closest_distance([np.nan, 0.0])
    with pytest.raises(TypeError, match="`points` must hold real numbers"):
        table.closest_distance("ab")
    with pytest.raises(ValueError, match="`window` needs `near`"):
        table.closest_distance([0.0, 0.0], window=1.0)
    with pytest.raises(ValueError, match="`window` must be positive"):
        table.closest_distance([0.0, 0.0], near=0.0, window=0.0)
    with pytest.raises(ValueError, match="`near` must be finite"):
        table.closest_distance([0.0, 0.0], near=np.inf)
    with pytest.raises(ValueError, match=r"`ranges` must have shape \(\.\.\., 2\)"):
        closest_parameter(spline, [0.0, 0.0], ranges=[1.0, 2.0, 3.0])
    with pytest.raises(ValueError, match="`ranges` must have low <= high"):
        closest_parameter(spline, [0.0, 0.0], ranges=[1.0, 0.5])
    with pytest.raises(ValueError, match="`ranges` of shape"):
        closest_parameter(spline, [[0.0, 0.0]] * 3, ranges=[[0.0, 1.0]] * 2)
    loop = catmull_rom([[0.0, 0.0], [1.0, 2.0], [3.0, 2.0]], closed=True)
    with pytest.raises(ValueError, match="`ranges` must span at most one lap"):
        closest_parameter(loop, [0.0, 0.0], ranges=[0.0, 3.5])
    with pytest.raises(TypeError, match="`spline` must be a HermiteSpline"):
        closest_parameter(table, [0.0, 0.0])


def test_ranges_search_only_their_stretch_of_the_parameter():
    line = catmull_rom([[0.0, 0.0], [2.0, 0.0], [4.0, 0.0], [6.0, 0.0]], alpha=0.0)  # x = 2u
    points = np.array([[1.0, 3.0], [5.0, -1.0], [9.0, 0.0]])
    ranges = np.array([[1.5, 2.0], [0.0, 0.75], [-4.0, 1.0]])  # the last clipped to [0, 1]
    ranges_copy = ranges.copy()
    np.testing.assert_allclose(
        closest_parameter(line, points, ranges=ranges), [1.5, 0.75, 1.0], rtol=0, atol=1e-12
    )
    np.testing.assert_array_equal(ranges, ranges_copy)
    # positional, as ArcLengthTable passes them, and broadcast against the points
    np.testing.assert_array_equal(
        closest_parameter(line, points, ranges), closest_parameter(line, points, ranges=ranges)
    )
    np.testing.assert_allclose(
        closest_parameter(line, points, [0.5, 1.0]), [0.5, 1.0, 1.0], rtol=0, atol=1e-12
    )
    # on a loop a range may run past n_segments, wrapping round (here the loop's first point)
    loop = catmull_rom([[0.0, 0.0], [4.0, 0.0], [4.0, 4.0], [0.0, 4.0]], closed=True)
    u = float(closest_parameter(loop, [-1.0, -1.0], ranges=[3.5, 4.5]))
    assert u == pytest.approx(0.0, abs=1e-9) or u == pytest.approx(4.0, abs=1e-9)


def test_windows_keyword_is_deprecated_for_ranges():
    spline = catmull_rom([[0.0, 0.0], [2.0, 0.0], [4.0, 0.0]])
    points = [[1.0, 3.0], [3.5, -1.0]]
    with pytest.warns(DeprecationWarning, match=r"windows=\.\.\..*ranges=\.\.\.") as caught:
        old = closest_parameter(spline, points, windows=[1.0, 2.0])
    assert caught[0].filename == __file__
    np.testing.assert_array_equal(old, closest_parameter(spline, points, ranges=[1.0, 2.0]))
    with pytest.raises(TypeError, match="got `ranges` and the deprecated `windows`"):
        closest_parameter(spline, points, [0.0, 1.0], windows=[1.0, 2.0])


def test_bounding_boxes_hold_their_segments_and_children():
    rng = np.random.default_rng(8)
    spline = HermiteSpline(rng.normal(size=(37, 3)), rng.normal(size=(37, 3)) * 3)
    boxes, starts = bounding_boxes(spline)
    assert bounding_boxes(spline)[0] is boxes  # built once
    assert not boxes.flags.writeable
    u = np.linspace(0, 36, 36 * 200 + 1)
    curve = spline(u)
    segment = np.minimum(u.astype(int), 35)
    assert np.all(curve >= boxes[segment, 0] - 1e-12)
    assert np.all(curve <= boxes[segment, 1] + 1e-12)
    for level in range(1, len(starts) - 1):
        children = boxes[starts[level - 1] : starts[level]]
        parents = boxes[starts[level] : starts[level + 1]]
        for i, parent in enumerate(parents):
            kids = children[2 * i : 2 * i + 2]
            assert np.all(parent[0] <= kids[:, 0])
            assert np.all(parent[1] >= kids[:, 1])
    assert starts[-1] - starts[-2] == 1  # one root


@pytest.mark.parametrize("closed", [False, True])
def test_one_point_gives_what_one_query_gives_elsewhere(closed):
    """A 0-d float64 array, as param_at and distance_at give for one query (issue 17)."""
    table = ArcLengthTable(catmull_rom([[0.0, 0.0], [4.0, 0.0], [4.0, 3.0], [0.0, 4.0]],
                                       closed=closed))  # fmt: skip
    point = [3.0, 1.0]
    for near in (None, 2.0, 2, np.float64(2.0), np.array(2.0)):
        options = {} if near is None else {"near": near, "window": 3.0}
        one = table.closest_distance(point, **options)
        batch = table.closest_distance([point, point], **options)
        for found, elsewhere in ((one, table.param_at(2.0)), (one, table.distance_at(0.5))):
            assert type(found) is type(elsewhere) is np.ndarray
            assert (found.shape, found.dtype) == (elsewhere.shape, elsewhere.dtype) == ((), float)
        assert float(one) == batch[0] == batch[1]
        assert table.closest_point(point, **options).shape == (2,)
    # and it is the nearest point: as near as dense sampling finds
    _, gap = brute_force(table.spline, np.array(point))
    assert np.linalg.norm(table.closest_point(point) - point) == pytest.approx(gap, abs=1e-12)


@pytest.mark.parametrize("closed", [False, True])
def test_a_large_batch_near_distances_is_split_without_changing_an_answer(closed):
    """Over 1024 points go to threads in chunks (rows of point and window start); every
    answer is the one the same point gets alone in a small batch, bit for bit."""
    rng = np.random.default_rng(31 + closed)
    table = ArcLengthTable(catmull_rom(rng.normal(size=(40, 3)).cumsum(axis=0), closed=closed))
    count = 2500
    d = rng.uniform(0.0, table.length, count)
    points = table.sample_by_distance(d) + rng.normal(scale=0.5, size=(count, 3))
    for near in (d + rng.normal(scale=2.0, size=count), float(d[0])):
        starts = np.broadcast_to(near, count)
        found = table.closest_distance(points, near=near, window=4.0)
        where = table.closest_point(points, near=near, window=4.0)
        alone_d, alone_p = [], []
        for k in range(0, count, 100):
            chunk, start = points[k : k + 100], starts[k : k + 100]
            alone_d.append(table.closest_distance(chunk, near=start, window=4.0))
            alone_p.append(table.closest_point(chunk, near=start, window=4.0))
        np.testing.assert_array_equal(found, np.concatenate(alone_d))
        np.testing.assert_array_equal(where, np.concatenate(alone_p))
