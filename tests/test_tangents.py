"""Catmull-Rom and Kochanek-Bartels tangents, checked from first principles."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from hermite import HermiteSpline, catmull_rom, kochanek_bartels
from strategies import (
    float_arrays,
    polyline_self_intersects,
    separated_points,
)

alphas = st.sampled_from([0.0, 0.5, 1.0]) | st.floats(min_value=0.0, max_value=1.0)
parameters = st.floats(min_value=-1.0, max_value=1.0, allow_subnormal=False)


def scale_of(points):
    return max(1.0, float(np.abs(points).max()))


def neighbours(points, closed):
    """(a, b) per point: arriving and leaving chords; open ends use the phantom points
    P[-1] = 2 P[0] - P[1] and P[n] = 2 P[n-1] - P[n-2]."""
    n = points.shape[0]
    if closed:
        previous = points[np.arange(n) - 1]
        following = points[(np.arange(n) + 1) % n]
    else:
        previous = np.vstack([2 * points[0] - points[1], points[:-1]])
        following = np.vstack([points[1:], 2 * points[-1] - points[-2]])
    return points - previous, following - points


def end_derivative(coefficients):
    """Derivative at t = 1 of each segment's cubic: c1 + 2 c2 + 3 c3."""
    return coefficients[:, 1] + 2 * coefficients[:, 2] + 3 * coefficients[:, 3]


def barry_goldman(p, knots, t):
    """The Barry-Goldman pyramid on P0..P3 with knots t0..t3, evaluated at t in [t1, t2]."""
    t = np.asarray(t, dtype=np.float64)[:, None]
    t0, t1, t2, t3 = knots

    def lerp(pa, pb, ta, tb):
        return (tb - t) / (tb - ta) * pa + (t - ta) / (tb - ta) * pb

    a1 = lerp(p[0], p[1], t0, t1)
    a2 = lerp(p[1], p[2], t1, t2)
    a3 = lerp(p[2], p[3], t2, t3)
    b1 = (t2 - t) / (t2 - t0) * a1 + (t - t0) / (t2 - t0) * a2
    b2 = (t3 - t) / (t3 - t1) * a2 + (t - t1) / (t3 - t1) * a3
    return (t2 - t) / (t2 - t1) * b1 + (t - t1) / (t2 - t1) * b2


def global_knots(sequence, alpha):
    """t_0 = 0, t_{i+1} = t_i + |P_{i+1} - P_i|^alpha along ``sequence``."""
    chords = np.linalg.norm(np.diff(sequence, axis=0), axis=1)
    return np.concatenate([[0.0], np.cumsum(chords**alpha)])


def check_against_pyramid(spline, extended, alpha, segments, tol):
    """``extended`` is the point sequence with one neighbour before segment 0's start, so
    spline segment i uses extended[i : i + 4] and knots[i : i + 4]."""
    knots = global_knots(extended, alpha)
    s = np.linspace(0.0, 1.0, 11)
    for i in segments:
        local = knots[i : i + 4]
        t = local[1] + s * (local[2] - local[1])
        expected = barry_goldman(extended[i : i + 4], local, t)
        np.testing.assert_allclose(spline(i + s), expected, rtol=0, atol=tol)


# -- uniform Catmull-Rom ---------------------------------------------------------------------


@given(st.booleans(), st.data())
def test_uniform_tangents_are_half_the_neighbour_chord(closed, data):
    points = data.draw(separated_points(min_points=3, closed=closed))
    spline = catmull_rom(points, alpha=0.0, closed=closed)
    n = points.shape[0]
    tol = 1e-13 * scale_of(points)
    knots = range(n) if closed else range(1, n - 1)
    for i in knots:
        expected = (points[(i + 1) % n] - points[i - 1]) / 2
        # Outgoing at P_i (start of segment i) and incoming at P_i (end of segment i - 1).
        np.testing.assert_allclose(spline.segment_tangents[i % n, 0], expected, atol=tol)
        np.testing.assert_allclose(spline.segment_tangents[i - 1, 1], expected, atol=tol)
        np.testing.assert_allclose(spline(float(i), nu=1), expected, atol=tol)
    if closed:  # tangent at P0 wraps: (P1 - P[-1]) / 2, and the seam is C1
        np.testing.assert_allclose(
            spline.segment_tangents[0, 0], (points[1] - points[-1]) / 2, atol=tol
        )
        last = spline.coefficients[-1]
        np.testing.assert_allclose(last.sum(axis=0), points[0], atol=tol)
        np.testing.assert_allclose(end_derivative(last[None])[0], spline(0.0, nu=1), atol=tol)
    else:  # phantom ends: P1 - P0 and P[n-1] - P[n-2]
        np.testing.assert_allclose(spline.segment_tangents[0, 0], points[1] - points[0], atol=tol)
        np.testing.assert_allclose(
            spline.segment_tangents[-1, 1], points[-1] - points[-2], atol=tol
        )


def test_uniform_by_hand():
    points = np.array([[0.0, 0.0], [1.0, 2.0], [3.0, 2.0], [4.0, 0.0]])
    spline = catmull_rom(points, alpha=0.0)
    # Interior: (P2 - P0)/2 = (1.5, 1), (P3 - P1)/2 = (1.5, -1); ends: P1 - P0, P3 - P2.
    expected = [[[1.0, 2.0], [1.5, 1.0]], [[1.5, 1.0], [1.5, -1.0]], [[1.5, -1.0], [1.0, -2.0]]]
    np.testing.assert_allclose(spline.segment_tangents, expected, atol=1e-15)
    # Middle segment at t = 1/2: (P1 + P2)/2 + (T1 - T2)/8 = (2, 2) + (0, 2)/8.
    np.testing.assert_allclose(spline(1.5), [2.0, 2.25], atol=1e-15)


@given(st.booleans(), alphas, st.floats(min_value=-1.0, max_value=1.0), st.data())
def test_tension_scales_tangents(closed, alpha, tension, data):
    points = data.draw(separated_points(closed=closed))
    plain = catmull_rom(points, alpha=alpha, closed=closed)
    tense = catmull_rom(points, alpha=alpha, tension=tension, closed=closed)
    tol = 1e-13 * scale_of(points) * 4
    np.testing.assert_allclose(
        tense.segment_tangents, (1 - tension) * plain.segment_tangents, rtol=0, atol=tol
    )
    np.testing.assert_array_equal(tense.points, points)


def test_full_tension_gives_zero_tangents():
    points = np.array([[0.0, 0.0], [1.0, 2.0], [3.0, 2.0]])
    spline = catmull_rom(points, alpha=0.0, tension=1.0)
    np.testing.assert_array_equal(spline.segment_tangents, np.zeros((2, 2, 2)))


# -- end conditions --------------------------------------------------------------------------


@given(alphas, st.floats(min_value=-1.0, max_value=1.0), st.data())
def test_extrapolate_end_uses_phantom_points(alpha, tension, data):
    points = data.draw(separated_points(min_points=3))
    spline = catmull_rom(points, alpha=alpha, tension=tension)
    default = catmull_rom(points, alpha=alpha, tension=tension, end="extrapolate")
    np.testing.assert_array_equal(spline.segment_tangents, default.segment_tangents)
    # The phantom knot spacing equals the first chord's, so the blend of the two equal
    # slopes is P1 - P0 on the unit parameter, for every alpha.
    tol = 1e-13 * scale_of(points) * 4
    np.testing.assert_allclose(
        spline.segment_tangents[0, 0], (1 - tension) * (points[1] - points[0]), atol=tol
    )
    np.testing.assert_allclose(
        spline.segment_tangents[-1, 1], (1 - tension) * (points[-1] - points[-2]), atol=tol
    )
    # Without tension, whole end segments agree with the pyramid run over the phantom points.
    plain = catmull_rom(points, alpha=alpha)
    extended = np.vstack([2 * points[0] - points[1], points, 2 * points[-1] - points[-2]])
    check_against_pyramid(plain, extended, alpha, range(plain.n_segments), 1e-10)


@given(alphas, st.floats(min_value=0.0, max_value=0.9), st.data())
def test_natural_end_has_zero_second_derivative(alpha, tension, data):
    points = data.draw(separated_points())
    spline = catmull_rom(points, alpha=alpha, tension=tension, end="natural")
    # P''(0) = 2 c2 and P''(1) = 2 c2 + 6 c3, combinations of inputs with weights <= 18.
    tol = 1e-12 * scale_of(points) * 18
    np.testing.assert_allclose(spline(0.0, nu=2), 0.0, atol=tol)
    np.testing.assert_allclose(spline(float(spline.n_segments), nu=2), 0.0, atol=tol)
    # Only the two end tangents differ from the default ends.
    default = catmull_rom(points, alpha=alpha, tension=tension)
    got, ref = spline.segment_tangents.copy(), default.segment_tangents.copy()
    got[0, 0] = ref[0, 0] = got[-1, 1] = ref[-1, 1] = 0.0
    np.testing.assert_array_equal(got, ref)


def test_natural_two_points_is_the_straight_line():
    points = np.array([[1.0, 2.0, 3.0], [4.0, 0.0, -1.0]])
    spline = catmull_rom(points, end="natural")
    s = np.linspace(0, 1, 9)
    np.testing.assert_allclose(spline(s), points[0] + s[:, None] * (points[1] - points[0]))
    np.testing.assert_allclose(spline(s, nu=2), 0.0, atol=1e-14)


@given(alphas, st.data())
def test_clamped_end_uses_given_tangents_exactly(alpha, data):
    points = data.draw(separated_points())
    dim = points.shape[1]
    end_tangents = data.draw(float_arrays((2, dim)))
    spline = catmull_rom(points, alpha=alpha, tension=0.3, end="clamped", end_tangents=end_tangents)
    np.testing.assert_array_equal(spline.segment_tangents[0, 0], end_tangents[0])
    np.testing.assert_array_equal(spline.segment_tangents[-1, 1], end_tangents[1])
    np.testing.assert_array_equal(spline(0.0, nu=1), end_tangents[0])
    tol = 1e-12 * max(scale_of(points), float(np.abs(end_tangents).max()))
    np.testing.assert_allclose(
        spline(float(spline.n_segments), nu=1), end_tangents[1], rtol=0, atol=tol
    )


# -- non-uniform Catmull-Rom: Barry-Goldman ----------------------------------------------------


@given(alphas, st.data())
def test_open_interior_segments_match_barry_goldman(alpha, data):
    points = data.draw(separated_points(min_points=4))
    spline = catmull_rom(points, alpha=alpha)
    n = points.shape[0]
    # Segment i uses P[i-1..i+2]; extended starts at P[0], so segment i is extended[i-1 : i+3].
    knots = global_knots(points, alpha)
    s = np.linspace(0.0, 1.0, 11)
    for i in range(1, n - 2):
        local = knots[i - 1 : i + 3]
        t = local[1] + s * (local[2] - local[1])
        expected = barry_goldman(points[i - 1 : i + 3], local, t)
        np.testing.assert_allclose(spline(i + s), expected, rtol=0, atol=1e-10)


@given(alphas, st.data())
def test_closed_segments_match_barry_goldman(alpha, data):
    points = data.draw(separated_points(min_points=3, closed=True))
    spline = catmull_rom(points, alpha=alpha, closed=True)
    n = points.shape[0]
    extended = points[np.arange(-1, n + 2) % n]  # P[-1], P[0], ..., P[n-1], P[0], P[1]
    check_against_pyramid(spline, extended, alpha, range(n), 1e-10)


@pytest.mark.parametrize("alpha", [0.5, 1.0])
def test_barry_goldman_by_hand_example(alpha):
    points = np.array([[0.0, 0.0], [3.0, 4.0], [3.0, 5.0], [7.0, 5.0]])
    spline = catmull_rom(points, alpha=alpha)
    knots = global_knots(points, alpha)  # chords 5, 1, 4
    np.testing.assert_allclose(np.diff(knots), np.array([5.0, 1.0, 4.0]) ** alpha)
    s = np.linspace(0, 1, 21)
    t = knots[1] + s * (knots[2] - knots[1])
    np.testing.assert_allclose(spline(1 + s), barry_goldman(points, knots, t), atol=1e-12)


@given(st.booleans(), alphas, st.data())
def test_geometric_c1_at_interior_knots(closed, alpha, data):
    points = data.draw(separated_points(min_points=3, closed=closed))
    spline = catmull_rom(points, alpha=alpha, closed=closed)
    n = points.shape[0]
    left = end_derivative(spline.coefficients)  # derivative arriving at the end of segment i
    knots = range(n) if closed else range(1, n - 1)
    for k in knots:
        arriving, leaving = left[k - 1], spline(float(k), nu=1)
        size = min(np.linalg.norm(arriving), np.linalg.norm(leaving))
        if size < 1e-3:  # direction undefined (a reversal, e.g. P[k+1] = P[k-1])
            continue
        np.testing.assert_allclose(
            arriving / np.linalg.norm(arriving), leaving / np.linalg.norm(leaving), atol=1e-9
        )


# -- cusps and self-intersections ------------------------------------------------------------

# A short middle chord between two long ones: the classic case where uniform Catmull-Rom
# overshoots into a loop.
CUSP_POINTS = np.array([[0.0, 0.0], [1.0, 1.0], [1.1, 1.0], [2.0, 0.0]])


def test_uniform_loops_but_centripetal_does_not():
    s = np.linspace(0.0, 1.0, 601)
    uniform = catmull_rom(CUSP_POINTS, alpha=0.0)
    middle = uniform(1.0 + s)
    assert polyline_self_intersects(middle)  # the uniform middle segment loops

    centripetal = catmull_rom(CUSP_POINTS, alpha=0.5)
    assert not polyline_self_intersects(centripetal(np.linspace(0.0, 3.0, 1501)))
    dense = np.linspace(0.0, 3.0, 30001)
    speed = np.linalg.norm(centripetal(dense, nu=1), axis=1)
    # A cusp forces |P'| = 0 somewhere; sampled every 1e-4 it would show |P'| <= 1e-4 max|P''|,
    # which is far below a quarter of the shortest chord (0.025).
    assert speed.min() > 0.25 * 0.1
    assert (np.abs(centripetal(dense, nu=2)).max() * 1e-4) < 0.01


def test_self_intersection_detector():
    crossing = np.array([[0.0, 0.0], [1.0, 1.0], [1.0, 0.0], [0.0, 1.0]])  # a "Z" that crosses
    assert polyline_self_intersects(crossing)
    arc = np.stack([np.cos(np.linspace(0, 3, 50)), np.sin(np.linspace(0, 3, 50))], axis=1)
    assert not polyline_self_intersects(arc)
    loop = np.stack([np.cos(np.linspace(0, 7, 80)), np.sin(np.linspace(0, 7, 80))], axis=1)
    assert polyline_self_intersects(loop)


# -- degenerate inputs -----------------------------------------------------------------------


REPEATED_OPEN = [
    np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 0.0], [2.0, 1.0], [3.0, 0.0]]),
    np.array([[0.0, 0.0], [0.0, 0.0], [1.0, 1.0], [2.0, 0.0]]),
    np.array([[0.0, 0.0], [1.0, 1.0], [2.0, 0.0], [2.0, 0.0]]),
    np.array([[0.0, 0.0], [1.0, 1.0], [1.0, 1.0], [1.0, 1.0], [2.0, 0.0], [3.0, 2.0]]),
]
REPEATED_CLOSED = [
    np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 0.0], [1.0, 1.0]]),
    np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 0.0]]),
    np.array([[0.0, 0.0], [0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [0.0, 1.0]]),
]


def dedupe(points, closed):
    """Drop consecutive repeats (and a closing repeat of the first point when closed).

    Returns the kept points and, for each original segment, the de-duplicated segment index or
    -1 for a degenerate one."""
    n = points.shape[0]
    n_segments = n if closed else n - 1
    kept = [0]
    mapping = []
    for i in range(n_segments):
        j = (i + 1) % n
        if np.array_equal(points[i], points[j]):
            mapping.append(-1)
        else:
            mapping.append(len(kept) - 1)
            kept.append(j)
    if closed:
        kept = kept[:-1]  # the last kept index wraps back to the first point
    return points[kept], mapping


@pytest.mark.parametrize("alpha", [0.5, 1.0])
@pytest.mark.parametrize(
    ("points", "closed"),
    [(p, False) for p in REPEATED_OPEN] + [(p, True) for p in REPEATED_CLOSED],
)
def test_repeated_points(points, closed, alpha):
    spline = catmull_rom(points, alpha=alpha, closed=closed)
    s = np.linspace(0.0, 1.0, 9)
    u = np.linspace(0.0, spline.n_segments, 8 * spline.n_segments + 1)
    for nu in range(4):
        assert np.isfinite(spline(u, nu=nu)).all()
    assert np.isfinite(spline.coefficients).all()
    unique, mapping = dedupe(points, closed)
    reference = catmull_rom(unique, alpha=alpha, closed=closed)
    for i, k in enumerate(mapping):
        if k < 0:  # the repeated-point segment is a single point
            np.testing.assert_array_equal(spline(i + s), np.broadcast_to(points[i], (9, 2)))
            np.testing.assert_array_equal(spline(i + s[:-1], nu=1), np.zeros((8, 2)))
        else:  # the rest is the spline on the de-duplicated points
            np.testing.assert_allclose(spline(i + s), reference(k + s), rtol=0, atol=1e-12)
            # Derivatives on [i, i + 1): at u = i + 1 the next segment takes over.
            np.testing.assert_allclose(
                spline(i + s[:-1], nu=1), reference(k + s[:-1], nu=1), rtol=0, atol=1e-12
            )
            np.testing.assert_allclose(
                spline.segment_tangents[i], reference.segment_tangents[k], rtol=0, atol=1e-12
            )


@pytest.mark.parametrize("closed", [False, True])
def test_repeated_points_uniform_keeps_the_classic_formula(closed):
    points = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 0.0], [2.0, 1.0], [3.0, 0.0]])
    spline = catmull_rom(points, alpha=0.0, closed=closed)
    assert np.isfinite(spline.coefficients).all()
    n = points.shape[0]
    for i in range(1, n - 1):
        expected = (points[i + 1] - points[i - 1]) / 2
        np.testing.assert_allclose(spline.segment_tangents[i, 0], expected, atol=1e-15)


@pytest.mark.parametrize("alpha", [0.0, 0.5, 1.0])
@pytest.mark.parametrize("closed", [False, True])
def test_collinear_points_stay_on_the_line(alpha, closed):
    direction = np.array([1.0, 2.0, -2.0]) / 3.0
    offsets = np.array([0.0, 1.0, 3.0, 2.5, 6.0])  # including a reversal
    points = np.array([1.0, -1.0, 0.5]) + offsets[:, None] * direction
    spline = catmull_rom(points, alpha=alpha, closed=closed)
    values = spline(np.linspace(0, spline.n_segments, 201)) - points[0]
    along = values @ direction
    residual = values - along[:, None] * direction
    np.testing.assert_allclose(residual, 0.0, atol=1e-13)


@pytest.mark.parametrize("alpha", [0.0, 0.5, 1.0])
@pytest.mark.parametrize("end", ["extrapolate", "natural"])
def test_two_points_open_is_a_straight_segment(alpha, end):
    points = np.array([[1.0, -2.0], [4.0, 2.0]])
    spline = catmull_rom(points, alpha=alpha, end=end)
    assert spline.n_segments == 1
    s = np.linspace(0, 1, 11)
    np.testing.assert_allclose(spline(s), points[0] + s[:, None] * (points[1] - points[0]))
    np.testing.assert_allclose(spline(s, nu=1), np.broadcast_to(points[1] - points[0], (11, 2)))


@pytest.mark.parametrize("alpha", [0.0, 0.5, 1.0])
def test_two_points_closed(alpha):
    points = np.array([[1.0, -2.0], [4.0, 2.0]])
    spline = catmull_rom(points, alpha=alpha, closed=True)
    assert spline.n_segments == 2
    u = np.linspace(0, 2, 41)
    assert np.isfinite(spline(u)).all()
    np.testing.assert_array_equal(spline(0.0), points[0])
    np.testing.assert_array_equal(spline(1.0), points[1])
    # Both neighbours of each point are the other point, so the tangents (P[i+1] - P[i-1])/2
    # (and their non-uniform blend) vanish: there and back along the chord.
    np.testing.assert_allclose(spline.segment_tangents, 0.0, atol=1e-15)
    np.testing.assert_allclose(spline(2.0 - 1e-9), points[0], atol=1e-8)


@pytest.mark.parametrize("alpha", [0.0, 0.5, 1.0])
@pytest.mark.parametrize("closed", [False, True])
@pytest.mark.parametrize("n", [2, 5])
def test_all_points_equal_give_a_constant(alpha, closed, n):
    points = np.tile([[2.0, -1.0, 0.5]], (n, 1))
    spline = catmull_rom(points, alpha=alpha, closed=closed)
    u = np.linspace(0, spline.n_segments, 17)
    np.testing.assert_array_equal(spline(u), np.broadcast_to(points[0], (17, 3)))
    for nu in (1, 2, 3):
        np.testing.assert_array_equal(spline(u, nu=nu), 0.0)


def test_integer_points_and_inputs_untouched():
    points = np.array([[0, 0], [2, 1], [3, 3], [5, 3]])
    copy = points.copy()
    spline = catmull_rom(points)
    assert spline.points.dtype == np.float64
    np.testing.assert_array_equal(points, copy)
    end_tangents = np.array([[1.0, 0.0], [0.0, 1.0]])
    end_copy = end_tangents.copy()
    kochanek_bartels(points, end="clamped", end_tangents=end_tangents, tension=np.zeros(4))
    catmull_rom(points, end="clamped", end_tangents=end_tangents)
    np.testing.assert_array_equal(end_tangents, end_copy)
    np.testing.assert_array_equal(points, copy)


@pytest.mark.parametrize("mode", ["error", "clamp", "extrapolate"])
def test_out_of_range_is_passed_through(mode):
    points = np.array([[0.0, 0.0], [1.0, 1.0], [2.0, 0.0]])
    for build in (catmull_rom, kochanek_bartels):
        spline = build(points, out_of_range=mode)
        assert isinstance(spline, HermiteSpline)
        assert spline.out_of_range == mode
        assert spline == HermiteSpline(points, spline.segment_tangents, out_of_range=mode)
    with pytest.raises(ValueError, match="`u`"):
        catmull_rom(points)(2.5)
    assert catmull_rom(points).out_of_range == kochanek_bartels(points).out_of_range == "error"
    with pytest.raises(ValueError, match="`out_of_range` must be one of"):
        catmull_rom(points, out_of_range="wrap")
    with pytest.raises(ValueError, match="`out_of_range` must be one of"):
        kochanek_bartels(points, out_of_range=True)


# -- validation ------------------------------------------------------------------------------

POINTS = np.array([[0.0, 0.0], [1.0, 1.0], [2.0, 0.0]])


@pytest.mark.parametrize(
    ("alpha", "error"),
    [(-0.1, ValueError), (1.5, ValueError), (np.nan, ValueError), (np.inf, ValueError),
     (True, TypeError), ("0.5", TypeError), (None, TypeError)],
)  # fmt: skip
def test_bad_alpha(alpha, error):
    with pytest.raises(error, match="`alpha`"):
        catmull_rom(POINTS, alpha=alpha)


@pytest.mark.parametrize(("tension", "error"), [(np.nan, ValueError), ("x", TypeError)])
def test_bad_catmull_rom_tension(tension, error):
    with pytest.raises(error, match="`tension`"):
        catmull_rom(POINTS, tension=tension)


@pytest.mark.parametrize("function", [catmull_rom, kochanek_bartels])
@pytest.mark.parametrize(
    ("kwargs", "name"),
    [({"end": "periodic"}, "`end`"),
     ({"end": "Natural"}, "`end`"),
     ({"end": 3}, "`end`"),
     ({"end": "clamped"}, "`end_tangents`"),
     ({"end": "clamped", "end_tangents": np.zeros(2)}, "`end_tangents`"),
     ({"end": "clamped", "end_tangents": np.zeros((2, 3))}, "`end_tangents`"),
     ({"end": "clamped", "end_tangents": np.zeros((3, 2))}, "`end_tangents`"),
     ({"end": "clamped", "end_tangents": [[0.0, np.nan], [0.0, 0.0]]}, "`end_tangents`"),
     ({"end_tangents": np.zeros((2, 2))}, "`end_tangents`"),
     ({"end": "natural", "end_tangents": np.zeros((2, 2))}, "`end_tangents`"),
     ({"end": "extrapolate", "end_tangents": np.zeros((2, 2))}, "`end_tangents`"),
     ({"end": "natural", "closed": True}, "`end`"),
     ({"end": "extrapolate", "closed": True}, "`end`"),
     ({"end_tangents": np.zeros((2, 2)), "closed": True}, "`end_tangents`")],
)  # fmt: skip
def test_bad_end_conditions(function, kwargs, name):
    with pytest.raises(ValueError, match=name):
        function(POINTS, **kwargs)


@pytest.mark.parametrize("function", [catmull_rom, kochanek_bartels])
@pytest.mark.parametrize(
    ("points", "error"),
    [([[0.0, 0.0]], ValueError), ([], ValueError), ([0.0, 1.0, 2.0], ValueError),
     ([[0.0, 0.0], [np.nan, 0.0]], ValueError), ([[0.0, 0.0], [np.inf, 0.0]], ValueError),
     ([["a", "b"], ["c", "d"]], TypeError), (np.zeros((3, 2), dtype=complex), TypeError)],
)  # fmt: skip
@pytest.mark.parametrize("closed", [False, True])
def test_bad_points(function, points, error, closed):
    with pytest.raises(error, match="`points`"):
        function(points, closed=closed)


# -- Kochanek-Bartels ------------------------------------------------------------------------


def kb_expected(points, tension, continuity, bias, closed):
    """Per-segment tangents from the TCB formulas, written out per point."""
    n = points.shape[0]
    a, b = neighbours(points, closed)
    t = np.broadcast_to(np.asarray(tension, dtype=float), (n,))[:, None]
    c = np.broadcast_to(np.asarray(continuity, dtype=float), (n,))[:, None]
    bb = np.broadcast_to(np.asarray(bias, dtype=float), (n,))[:, None]
    outgoing = (1 - t) * (1 + bb) * (1 + c) / 2 * a + (1 - t) * (1 - bb) * (1 - c) / 2 * b
    incoming = (1 - t) * (1 + bb) * (1 - c) / 2 * a + (1 - t) * (1 - bb) * (1 + c) / 2 * b
    n_segments = n if closed else n - 1
    rows = [[outgoing[i], incoming[(i + 1) % n]] for i in range(n_segments)]
    return np.array(rows)


@given(st.booleans(), st.data())
def test_kb_zero_parameters_is_uniform_catmull_rom(closed, data):
    points = data.draw(separated_points(closed=closed))
    kb = kochanek_bartels(points, closed=closed)
    cr = catmull_rom(points, alpha=0.0, closed=closed)
    tol = 1e-13 * scale_of(points)
    np.testing.assert_allclose(kb.segment_tangents, cr.segment_tangents, rtol=0, atol=tol)
    u = np.linspace(0, kb.n_segments, 4 * kb.n_segments + 1)
    np.testing.assert_allclose(kb(u), cr(u), rtol=0, atol=tol * 4)
    if not closed:
        for end, extra in (("natural", {}), ("clamped", {"end_tangents": points[:2] * 0.5})):
            kb_end = kochanek_bartels(points, end=end, **extra)
            cr_end = catmull_rom(points, alpha=0.0, end=end, **extra)
            np.testing.assert_allclose(
                kb_end.segment_tangents, cr_end.segment_tangents, rtol=0, atol=tol * 4
            )


@given(st.booleans(), st.booleans(), st.data())
def test_kb_formulas(closed, per_point, data):
    points = data.draw(separated_points(closed=closed))
    n = points.shape[0]
    if per_point:
        tcb = [np.array(data.draw(st.lists(parameters, min_size=n, max_size=n))) for _ in "tcb"]
    else:
        tcb = [data.draw(parameters) for _ in "tcb"]
    spline = kochanek_bartels(points, tension=tcb[0], continuity=tcb[1], bias=tcb[2], closed=closed)
    expected = kb_expected(points, *tcb, closed)
    # Weights are at most 2 * 2 * 2 / 2 = 4 on chords of size <= 2 * scale.
    tol = 1e-13 * scale_of(points) * 16
    np.testing.assert_allclose(spline.segment_tangents, expected, rtol=0, atol=tol)
    # Evaluated: start derivative of segment i is the outgoing tangent at P_i exactly.
    for i in range(spline.n_segments):
        np.testing.assert_array_equal(spline(float(i), nu=1), spline.segment_tangents[i, 0])


def test_kb_by_hand_with_bias():
    points = np.array([[0.0, 0.0], [2.0, 2.0], [4.0, 0.0]])
    spline = kochanek_bartels(points, bias=[0.0, 0.5, 0.0])
    # At P1: a = (2, 2), b = (2, -2); outgoing = 1.5/2 a + 0.5/2 b = (2, 1) = incoming.
    np.testing.assert_allclose(spline.segment_tangents[0, 1], [2.0, 1.0])
    np.testing.assert_allclose(spline.segment_tangents[1, 0], [2.0, 1.0])


@given(st.booleans(), st.data())
def test_kb_continuity_minus_one_makes_corners(closed, data):
    points = data.draw(separated_points(min_points=3, closed=closed))
    spline = kochanek_bartels(points, continuity=-1.0, closed=closed)
    n = points.shape[0]
    tol = 1e-13 * scale_of(points) * 4
    # Each side follows its own chord: outgoing = b, incoming = a, so every segment has
    # T0 = T1 = P1 - P0 and is the straight line between its points (a polygon).
    s = np.linspace(0, 1, 9)
    for i in range(spline.n_segments):
        p0, p1 = points[i], points[(i + 1) % n]
        np.testing.assert_allclose(spline(i + s), p0 + s[:, None] * (p1 - p0), atol=tol)
    knots = range(n) if closed else range(1, n - 1)
    left = end_derivative(spline.coefficients)
    for k in knots:
        np.testing.assert_allclose(left[k - 1], points[k] - points[k - 1], atol=tol)
        np.testing.assert_allclose(
            spline(float(k), nu=1), points[(k + 1) % n] - points[k], atol=tol
        )


@given(st.data())
def test_kb_natural_and_clamped_ends(data):
    points = data.draw(separated_points(min_points=3))
    dim = points.shape[1]
    tcb = {name: data.draw(parameters) for name in ("tension", "continuity", "bias")}
    natural = kochanek_bartels(points, end="natural", **tcb)
    tol = 1e-12 * scale_of(points) * 18 * 4
    np.testing.assert_allclose(natural(0.0, nu=2), 0.0, atol=tol)
    np.testing.assert_allclose(natural(float(natural.n_segments), nu=2), 0.0, atol=tol)
    given_tangents = data.draw(float_arrays((2, dim)))
    clamped = kochanek_bartels(points, end="clamped", end_tangents=given_tangents, **tcb)
    np.testing.assert_array_equal(clamped.segment_tangents[0, 0], given_tangents[0])
    np.testing.assert_array_equal(clamped.segment_tangents[-1, 1], given_tangents[1])


@pytest.mark.parametrize("name", ["tension", "continuity", "bias"])
@pytest.mark.parametrize(
    ("value", "error"),
    [(np.zeros(2), ValueError), (np.zeros(4), ValueError), (np.zeros((3, 1)), ValueError),
     (np.zeros((1, 3)), ValueError), ([0.0, np.nan, 0.0], ValueError), (np.inf, ValueError),
     ("0", TypeError), ([0j, 0j, 0j], TypeError)],
)  # fmt: skip
def test_kb_bad_per_point_parameters(name, value, error):
    with pytest.raises(error, match=f"`{name}`"):
        kochanek_bartels(POINTS, **{name: value})


# -- deprecated spellings (until hermite 0.3) ------------------------------------------------

DEPRECATED_POINTS = np.array([[0.0, 0.0], [1.0, 2.0], [3.0, 1.0], [4.0, 4.0]])


@pytest.mark.parametrize("build", [catmull_rom, kochanek_bartels])
@pytest.mark.parametrize(("flag", "mode"), [(True, "extrapolate"), (False, "error")])
def test_extrapolate_keyword_is_deprecated(build, flag, mode):
    name = build.__name__
    with pytest.warns(DeprecationWarning, match=rf"{name}\(extrapolate={flag}\)") as caught:
        old = build(DEPRECATED_POINTS, extrapolate=flag)
    assert caught[0].filename == __file__  # the warning points at the caller's line
    new = build(DEPRECATED_POINTS, out_of_range=mode)
    assert old == new
    np.testing.assert_array_equal(old.coefficients, new.coefficients)
    with pytest.raises(TypeError, match="got `out_of_range` and the deprecated `extrapolate`"):
        build(DEPRECATED_POINTS, out_of_range=mode, extrapolate=flag)


def test_catmull_rom_options_by_position_are_deprecated():
    given = (0.0, 0.25, False, "clamped", [[1.0, 0.0], [0.0, 1.0]])
    names = ("alpha", "tension", "closed", "end", "end_tangents")
    new = catmull_rom(DEPRECATED_POINTS, **dict(zip(names, given, strict=True)))
    with pytest.warns(DeprecationWarning, match="passing alpha to catmull_rom by position"):
        assert catmull_rom(DEPRECATED_POINTS, 0.0) == catmull_rom(DEPRECATED_POINTS, alpha=0.0)
    with pytest.warns(
        DeprecationWarning,
        match="passing alpha, tension, closed, end, end_tangents to catmull_rom by position",
    ):
        old = catmull_rom(DEPRECATED_POINTS, *given)
    assert old == new
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        extrapolating = catmull_rom(DEPRECATED_POINTS, *given, True)
    assert {w.category for w in caught} == {DeprecationWarning}
    assert len(caught) == 2  # the positions, and extrapolate= itself
    assert extrapolating == catmull_rom(
        DEPRECATED_POINTS, **dict(zip(names, given, strict=True)), out_of_range="extrapolate"
    )


def test_kochanek_bartels_options_by_position_are_deprecated():
    given = (0.5, [0.0, -1.0, 0.0, 0.0], 0.25, True)
    names = ("tension", "continuity", "bias", "closed")
    with pytest.warns(
        DeprecationWarning,
        match="passing tension, continuity, bias, closed to kochanek_bartels by position",
    ):
        old = kochanek_bartels(DEPRECATED_POINTS, *given)
    assert old == kochanek_bartels(DEPRECATED_POINTS, **dict(zip(names, given, strict=True)))
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        clamped = kochanek_bartels(
            DEPRECATED_POINTS, 0.0, 0.0, 0.0, False, "clamped", [[1.0, 0.0], [0.0, 1.0]], False
        )
    assert {w.category for w in caught} == {DeprecationWarning}
    assert clamped == kochanek_bartels(
        DEPRECATED_POINTS, end="clamped", end_tangents=[[1.0, 0.0], [0.0, 1.0]]
    )
