"""Splines keyed by knots: against scipy's own evaluation, quadrature and closed forms (issue 15).

scipy's ``CubicHermiteSpline`` is the independent reference for evaluation: it builds its own
power coefficients in ``x - x_i`` from the same points and slopes. Tolerances (1e-12) are
relative to the size of the terms summed at each point: the coefficients' magnitudes times the
powers of the offset in the piece, plus, for a derivative of order ``nu``, the lower
coefficients over ``h^(nu - k)`` (hermite builds a piece from its ends, so a cubic term that
cancels to zero, as in a quadratic, is zero only to that rounding). That is what rounding can
be relative to when neighbouring widths differ by a factor of a million.
"""

from __future__ import annotations

import itertools
import math
import pickle

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy import integrate
from scipy import interpolate as si

from hermite import (
    ArcLengthTable,
    EditablePath,
    Follower,
    FrameTable,
    HermiteSpline,
    catmull_rom,
    keyframes,
)
from hermite._knots import x_from_u
from hermite.closest import closest_parameter

RTOL = 1e-12


def term_scale(reference: si.PPoly, x: np.ndarray, nu: int) -> np.ndarray:
    """Sum of |terms| of the ``nu``-th derivative of ``reference``'s piece at each ``x``."""
    c = np.abs(reference.c)  # (k + 1, m, ...) descending powers, k <= 3
    c = c.reshape(c.shape[0], c.shape[1], -1)
    c = np.concatenate([np.zeros((4 - c.shape[0], *c.shape[1:])), c])
    breaks = reference.x
    piece = np.clip(np.searchsorted(breaks, x, side="right") - 1, 0, len(breaks) - 2)
    offset = np.abs(x - breaks[piece])[:, np.newaxis]
    width = np.diff(breaks)[piece][:, np.newaxis]
    total = np.zeros((x.size, c.shape[2]))
    for k in range(nu, 4):  # power k of (x - x_i), descending index 3 - k
        factor = math.factorial(k) / math.factorial(k - nu)
        total += factor * c[3 - k, piece] * offset ** (k - nu)
    # hermite builds the higher coefficients from the piece's ends (values and slopes), so
    # their rounding is relative to the lower ones carried to this order: |c_k| / h^(nu - k)
    for k in range(nu):
        total += math.factorial(nu) * c[3 - k, piece] / width ** (nu - k)
    return total.max(axis=1) + np.finfo(float).tiny


def assert_matches_scipy(spline, reference, x, nu):
    ours = spline(x, nu).reshape(x.size, -1)
    theirs = np.asarray(reference(x, nu)).reshape(x.size, -1)
    scale = term_scale(reference, x, nu)[:, np.newaxis]
    worst = float(np.max(np.abs(ours - theirs) / scale))
    assert worst <= RTOL, (nu, worst)


def uneven_knots(draw_widths) -> np.ndarray:
    return np.concatenate([[0.0], np.cumsum(draw_widths)])


widths = st.lists(st.sampled_from([1e-6, 1e-3, 0.1, 1.0, 7.0, 1e3]), min_size=1, max_size=7).map(
    np.array
)


@given(
    widths=widths,
    dim=st.integers(1, 3),
    start=st.floats(-1e3, 1e3),
    seed=st.integers(0, 2**16),
)
def test_equals_scipy_cubic_hermite_spline_open_and_extrapolated(widths, dim, start, seed):
    """Values and derivatives 1-3 inside, at every knot and a little outside, 1-3 D, with
    neighbouring widths up to a million times apart."""
    rng = np.random.default_rng(seed)
    knots = start + uneven_knots(widths)
    n = knots.size
    points, slopes = rng.normal(size=(n, dim)), rng.normal(size=(n, dim))
    spline = HermiteSpline(points, slopes, knots=knots, out_of_range="extrapolate")
    reference = si.CubicHermiteSpline(knots, points, slopes, extrapolate=True)
    inside = knots[0] + (knots[-1] - knots[0]) * rng.uniform(size=40)
    within = knots[:-1, None] + np.diff(knots)[:, None] * rng.uniform(size=(n - 1, 5))
    span = knots[-1] - knots[0]
    outside = np.array([knots[0] - 0.3 * span, knots[-1] + 0.2 * span])
    x = np.concatenate([inside, within.ravel(), knots, outside])
    for nu in range(4):
        assert_matches_scipy(spline, reference, x, nu)


@given(widths=widths, dim=st.integers(1, 3), seed=st.integers(0, 2**16))
def test_equals_scipy_on_a_loop(widths, dim, seed):
    """Closed: the last knot ends the period; x wraps, laps away included.

    Within the period every order agrees to 1e-12. Laps away, hermite and scipy wrap ``x``
    each with its own rounding (an ulp of the lap), which may put a value within that of a
    knot on either side of it, where the second and third derivatives jump: there values and
    slopes are compared, to 1e-12 plus the next derivative times that rounding.
    """
    rng = np.random.default_rng(seed)
    knots = uneven_knots(np.concatenate([widths, [1.0]]))
    n = knots.size - 1
    points, slopes = rng.normal(size=(n, dim)), rng.normal(size=(n, dim))
    spline = HermiteSpline(points, slopes, knots=knots, closed=True)
    reference = si.CubicHermiteSpline(
        knots, np.vstack([points, points[:1]]), np.vstack([slopes, slopes[:1]]),
        extrapolate="periodic",
    )  # fmt: skip
    period = knots[-1] - knots[0]
    inside = np.concatenate([knots[0] + period * rng.uniform(0.0, 1.0, 60), knots[:-1]])
    for nu in range(4):
        assert_matches_scipy(spline, reference, inside, nu)
    laps = knots[0] + period * rng.uniform(-3.0, 4.0, 60)
    rounding = 4.0 * np.spacing(np.abs(laps) + period)
    ends = np.concatenate([np.nextafter(knots[1:], -np.inf), knots[:-1]])  # each piece's ends
    for nu in (0, 1):
        ours = spline(laps, nu).reshape(laps.size, -1)
        theirs = np.asarray(reference(laps, nu)).reshape(laps.size, -1)
        # the largest next derivative anywhere: its terms grow with the offset in the piece
        steepest = term_scale(reference, ends, nu + 1).max()
        bound = RTOL * term_scale(reference, laps, nu) + steepest * rounding
        assert np.all(np.abs(ours - theirs).max(axis=1) <= bound)


def test_points_and_slopes_exactly_at_the_knots():
    rng = np.random.default_rng(1)
    knots = np.array([-2.0, -1.999999, 0.5, 40.0])
    points, slopes = rng.normal(size=(4, 2)), rng.normal(size=(4, 2))
    spline = HermiteSpline(points, slopes, knots=knots)
    np.testing.assert_array_equal(spline(knots), points)
    # the first derivative at a knot is its slope, to the rounding of h * m / h
    np.testing.assert_allclose(spline(knots, nu=1), slopes, rtol=4e-16, atol=0)
    assert spline.knots is not None
    np.testing.assert_array_equal(spline.knots, knots)
    np.testing.assert_array_equal(spline.segment_tangents[:, 0], slopes[:-1])


def test_out_of_range_modes_use_the_knots():
    spline = HermiteSpline([[0.0], [1.0], [3.0]], [[2.0], [2.0], [1.0]], knots=[1.0, 1.5, 3.0])
    with pytest.raises(ValueError, match=r"\[1\.0, 3\.0\] \(the knots\)"):
        spline(0.5)
    np.testing.assert_array_equal(spline([0.0, 9.0], out_of_range="clamp"), [[0.0], [3.0]])
    np.testing.assert_array_equal(spline([0.0, 9.0], nu=1, out_of_range="clamp"), [[2.0], [1.0]])
    # extrapolation continues the end cubics: here the first one's, a line's slope 2 at x = 1
    line = HermiteSpline([[0.0], [1.0]], [[2.0], [2.0]], knots=[1.0, 1.5])
    np.testing.assert_allclose(line([0.0, 2.0], out_of_range="extrapolate"), [[-2.0], [2.0]])


def test_without_knots_nothing_changes():
    spline = catmull_rom([[0.0, 0.0], [1.0, 2.0], [3.0, 2.0]])
    assert spline.knots is None
    assert repr(spline) == "HermiteSpline(n_points=3, dim=2, n_segments=2, closed=False)"
    # unit knots give the same curve and the same derivatives as u
    keyed = HermiteSpline(spline.points, spline.segment_tangents, knots=[0.0, 1.0, 2.0])
    u = np.linspace(0.0, 2.0, 41)
    for nu in range(4):
        np.testing.assert_allclose(keyed(u, nu), spline(u, nu), rtol=0, atol=1e-14)


def test_value_semantics_with_knots():
    a = HermiteSpline([[0.0], [1.0]], [[1.0], [1.0]], knots=[0.0, 2.0])
    b = HermiteSpline([[0.0], [1.0]], [[1.0], [1.0]], knots=[0.0, 2.0])
    c = HermiteSpline([[0.0], [1.0]], [[1.0], [1.0]], knots=[0.0, 3.0])
    plain = HermiteSpline([[0.0], [1.0]], [[1.0], [1.0]])
    assert a == b
    assert hash(a) == hash(b)
    assert a != c
    assert a != plain
    assert plain != a
    again = pickle.loads(pickle.dumps(a))
    assert again == a
    assert again.knots is not None
    assert "knots=[0.0 .. 2.0]" in repr(a)


# -- Catmull-Rom on knots, and keyframes ------------------------------------------------------


@pytest.mark.parametrize("closed", [False, True])
@pytest.mark.parametrize(("spacing", "alpha"), [("uniform", 0.0), ("centripetal", 0.5),
                                                ("chordal", 1.0)])  # fmt: skip
def test_spacings_give_the_alpha_curves_keyed_by_their_knots(spacing, alpha, closed):
    """knots="centripetal" is the alpha=0.5 curve, its parameter the knot value instead of u."""
    points = np.random.default_rng(3).normal(size=(7, 3))
    keyed = catmull_rom(points, knots=spacing, closed=closed)
    plain = catmull_rom(points, alpha=alpha, closed=closed)
    chords = np.linalg.norm(np.diff(np.vstack([points, points[:1]]) if closed else points,
                                    axis=0), axis=1)  # fmt: skip
    np.testing.assert_allclose(np.diff(keyed.knots), chords**alpha, rtol=1e-15)
    u = np.linspace(0.0, plain.n_segments, 701)
    x = x_from_u(keyed.knots, u)
    np.testing.assert_allclose(keyed(x), plain(u), rtol=0, atol=1e-14)


def test_catmull_rom_on_time_stamps_uses_barry_goldman_tangents():
    """At an inner point: (dt1 v0 + dt0 v1) / (dt0 + dt1), v the secant slopes (dP/dx)."""
    points = np.array([[0.0, 0.0], [1.0, 2.0], [4.0, 2.0], [5.0, 0.0]])
    times = np.array([0.0, 0.5, 2.5, 3.0])
    spline = catmull_rom(points, knots=times)
    dt = np.diff(times)
    v = np.diff(points, axis=0) / dt[:, None]
    for i in (1, 2):
        expected = (dt[i] * v[i - 1] + dt[i - 1] * v[i]) / (dt[i - 1] + dt[i])
        np.testing.assert_allclose(spline(times[i], nu=1), expected, rtol=1e-14)
    np.testing.assert_array_equal(spline(times), points)


def test_end_conditions_on_knots():
    points = np.array([[0.0], [1.0], [3.0], [2.0]])
    times = np.array([0.0, 0.2, 1.0, 3.0])
    natural = catmull_rom(points, knots=times, end="natural")
    np.testing.assert_allclose(natural(times[[0, -1]], nu=2), 0.0, atol=1e-13)
    clamped = catmull_rom(points, knots=times, end="clamped", end_tangents=[[5.0], [-1.0]])
    np.testing.assert_allclose(clamped(times[[0, -1]], nu=1), [[5.0], [-1.0]], rtol=1e-15)


def test_knots_and_a_non_default_alpha_are_refused():
    with pytest.raises(ValueError, match="give `knots` or `alpha`"):
        catmull_rom([[0.0], [1.0]], alpha=1.0, knots="chordal")
    with pytest.raises(ValueError, match="coincide"):
        catmull_rom([[0.0], [1.0], [1.0]], knots="chordal")


def test_keyframes_pass_through_their_keys_at_their_times_and_hold_outside():
    times = [0.0, 0.4, 1.0, 2.5]
    positions = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.5], [1.0, 1.0, 0.5], [0.0, 2.0, 0.0]])
    path = keyframes(times, positions)
    np.testing.assert_array_equal(path(times), positions)
    np.testing.assert_array_equal(path([-1.0, 9.0]), positions[[0, -1]])
    # the velocity is a time derivative: a finite difference in time agrees
    h = 1e-6
    np.testing.assert_allclose(path(0.7, nu=1), (path(0.7 + h) - path(0.7 - h)) / (2 * h),
                               rtol=1e-7)  # fmt: skip
    loop = keyframes([0.0, 1.0, 2.0, 4.0], positions[:3], closed=True)
    np.testing.assert_allclose(loop(4.0 + 1.0), loop(1.0), atol=1e-15)


# -- the layers above take and give x ------------------------------------------------------


def keyed_curve(closed=False):
    rng = np.random.default_rng(8)
    points = rng.normal(size=(6, 3))
    times = np.concatenate(
        [[0.0], np.cumsum([0.001, 2.0, 0.5, 3.0, 1.0, 0.7][: 6 if closed else 5])]
    )
    return catmull_rom(points, knots=times, closed=closed)


def quad_length(spline, low, high):
    """Arc length from x = low to high by quad of |dP/dx|, piece by piece (independent)."""
    knots = spline.knots
    edges = np.unique(np.concatenate([[low, high], knots[(knots > low) & (knots < high)]]))
    total = 0.0
    for a, b in itertools.pairwise(edges):
        value, _ = integrate.quad(
            lambda x, a=a, b=b: float(np.linalg.norm(spline(np.clip(x, a, b), nu=1))),
            a, b, epsabs=0, epsrel=1e-13, limit=200,
        )  # fmt: skip
        total += value
    return total


@pytest.mark.parametrize("closed", [False, True])
def test_arc_length_of_a_keyed_spline_against_quad_and_param_at_gives_x(closed):
    spline = keyed_curve(closed)
    table = ArcLengthTable(spline, tolerance=1e-10)
    first, last = spline.knots[0], spline.knots[-1]
    assert table.length == pytest.approx(quad_length(spline, first, last), rel=1e-10)
    d = np.linspace(0.0, table.length, 9)
    x = table.param_at(d)
    assert x[0] == first
    # the length's end is the curve's end, or on a loop its start again
    assert x[-1] == pytest.approx(first if closed else last, rel=1e-14)
    assert np.all((x >= first) & (x <= last))
    for target, at in zip(d[1:-1], x[1:-1], strict=True):
        assert quad_length(spline, first, at) == pytest.approx(target, abs=1e-10 * table.length)
    measured = table.distance_at(x)
    if closed:  # the loop's end is its start: distance 0
        measured[-1] += table.length
    np.testing.assert_allclose(measured, d, rtol=0, atol=2e-10 * table.length)
    # positions by distance are the curve's at the x found
    np.testing.assert_allclose(table.sample_by_distance(d), spline(x), atol=1e-9)


def test_closest_parameter_gives_x_and_takes_ranges_in_x():
    spline = keyed_curve()
    x = np.array([0.0005, 0.8, 2.2, 4.1])
    found = closest_parameter(spline, spline(x))
    np.testing.assert_allclose(found, x, rtol=1e-9, atol=1e-12)
    # a range of x that excludes the true place gives the range's nearer end
    ranged = closest_parameter(spline, spline(4.1), ranges=[0.0, 2.0])
    assert 0.0 <= float(ranged) <= 2.0


def test_frames_and_followers_run_on_a_keyed_spline_as_on_the_same_curve():
    """Both work by distance: the keyed curve and its u twin (the same cubics) agree exactly."""
    turn = np.linspace(0.0, 2.5, 6)  # a gentle helix keyed unevenly: frames cheap without JIT
    helix = np.column_stack([np.cos(turn), np.sin(turn), 0.3 * turn])
    keyed = catmull_rom(helix, knots=np.cumsum([0.0, 0.5, 2.0, 0.3, 1.0, 0.8]))
    widths = np.diff(keyed.knots)[:, np.newaxis, np.newaxis]
    twin = HermiteSpline(keyed.points, keyed.segment_tangents * widths)
    np.testing.assert_array_equal(twin.coefficients, keyed.coefficients)
    a, b = ArcLengthTable(keyed), ArcLengthTable(twin)
    assert a.length == b.length
    d = np.linspace(0.0, a.length, 7)
    np.testing.assert_array_equal(a.sample_by_distance(d), b.sample_by_distance(d))
    fa, fb = FrameTable(a), FrameTable(b)
    for ours, theirs in zip(fa.transform_by_distance(d), fb.transform_by_distance(d), strict=True):
        np.testing.assert_array_equal(ours, theirs)
    follower, twin_follower = Follower(a, speed=2.0), Follower(b, speed=2.0)
    for _ in range(50):
        follower.step(0.1)
        twin_follower.step(0.1)
    assert follower.distance == twin_follower.distance
    np.testing.assert_array_equal(follower.pose().position, twin_follower.pose().position)


# -- scipy both ways ------------------------------------------------------------------------


def scipy_cubics():
    rng = np.random.default_rng(11)
    x = np.cumsum(rng.uniform(0.1, 2.0, 8))
    y, m = rng.normal(size=(8, 3)), rng.normal(size=(8, 3))
    loop = np.vstack([y[:-1], y[:1]])
    return {
        "CubicHermiteSpline": si.CubicHermiteSpline(x, y, m),
        "CubicSpline": si.CubicSpline(x, y),
        "CubicSpline-periodic": si.CubicSpline(x, loop, bc_type="periodic"),
        "Akima1DInterpolator": si.Akima1DInterpolator(x, y),
        "PchipInterpolator-1d": si.PchipInterpolator(x, y[:, 0]),
        "PPoly-quadratic": si.PPoly.from_spline(si.make_interp_spline(x, y[:, 0], k=2)),
        "BPoly": si.BPoly.from_derivatives(x, np.column_stack([y[:, 0], m[:, 0]])),
    }


@pytest.mark.parametrize("name", list(scipy_cubics()))
def test_from_scipy_equals_scipy_and_round_trips(name):
    reference = scipy_cubics()[name]
    spline = HermiteSpline.from_scipy(reference)
    as_ppoly = reference if isinstance(reference, si.PPoly) else si.PPoly.from_bernstein_basis(
        reference
    )  # fmt: skip
    kept = np.diff(as_ppoly.x) > 0.0  # scipy's pieces of no width (repeated breakpoints)
    as_ppoly = si.PPoly(as_ppoly.c[:, kept], as_ppoly.x[np.concatenate([[True], kept])],
                        extrapolate=as_ppoly.extrapolate)  # fmt: skip
    breaks = as_ppoly.x
    x = np.concatenate([np.linspace(breaks[0], breaks[-1], 401), breaks])
    for nu in range(4):
        assert_matches_scipy(spline, as_ppoly, x, nu)
    assert spline.closed == (name == "CubicSpline-periodic")
    back = spline.to_ppoly()
    np.testing.assert_array_equal(back.x, breaks)
    for nu in range(4):
        assert_matches_scipy(HermiteSpline.from_scipy(back), as_ppoly, x, nu)
        theirs = np.asarray(as_ppoly(x, nu)).reshape(x.size, -1)
        ours = np.asarray(back(x, nu)).reshape(x.size, -1)
        scale = term_scale(as_ppoly, x, nu)[:, None]
        assert np.all(np.abs(ours - theirs) <= RTOL * scale)


def test_from_scipy_refuses_what_it_cannot_hold():
    x = np.array([0.0, 1.0, 2.0])
    with pytest.raises(ValueError, match="degree 4"):
        HermiteSpline.from_scipy(si.PPoly(np.ones((5, 2)), x))
    with pytest.raises(ValueError, match="continuous"):
        HermiteSpline.from_scipy(si.PPoly(np.array([[0.0, 0.0], [0.0, 0.0], [0.0, 0.0],
                                                    [0.0, 1.0]]), x))  # fmt: skip
    with pytest.raises(TypeError, match="PPoly or BPoly"):
        HermiteSpline.from_scipy(si.interp1d(x, x))
    with pytest.raises(ValueError, match="scalar or vector valued"):
        HermiteSpline.from_scipy(si.CubicSpline(x, np.ones((3, 2, 2))))


# -- editable paths keyed by knots ----------------------------------------------------------


@pytest.mark.parametrize("closed", [False, True])
@pytest.mark.parametrize("keys", ["explicit", "chordal"])
def test_edits_of_a_keyed_path_equal_a_rebuild(keys, closed):
    rng = np.random.default_rng(21 + closed)
    points = rng.normal(size=(12, 3)).cumsum(axis=0)
    times = np.cumsum(rng.uniform(0.2, 2.0, 13 if closed else 12))
    knots = times if keys == "explicit" else "chordal"
    path = EditablePath(points, knots=knots, closed=closed)
    moved = path.move(5, points[5] + 0.7)
    if keys == "explicit":
        added = path.insert(3, [0.0, 0.0, 0.0], knot=0.5 * (times[2] + times[3]))
        dropped = path.remove(7)
        expected_knots = [times, np.insert(times, 3, 0.5 * (times[2] + times[3])),
                          np.delete(times, 7)]  # fmt: skip
    else:
        added, dropped = path.insert(3, [0.0, 0.0, 0.0]), path.remove(7)
        expected_knots = ["chordal"] * 3
    for edited, knots_after in zip((moved, added, dropped), expected_knots, strict=True):
        rebuilt = catmull_rom(edited.points, knots=knots_after, closed=closed)
        assert edited.spline == rebuilt
        table = ArcLengthTable(rebuilt)
        assert edited.table.length == pytest.approx(table.length, rel=1e-13)
        # a loop's end is its start: the two lengths, equal to rounding, would put the last
        # distance on either side of the seam, so a loop's distances stop short of it
        d = np.linspace(0.0, table.length, 33, endpoint=not closed)
        np.testing.assert_allclose(edited.table.param_at(d), table.param_at(d), rtol=0,
                                   atol=1e-9 * (rebuilt.knots[-1] - rebuilt.knots[0]))  # fmt: skip
        assert len(edited.changed_segments) < rebuilt.n_segments or closed


def test_editing_keyed_paths_asks_for_knots_where_they_are_explicit():
    times = [0.0, 1.0, 2.0, 4.0]
    path = EditablePath([[0.0, 0.0], [1.0, 0.0], [2.0, 1.0], [3.0, 0.0]], knots=times)
    with pytest.raises(ValueError, match="`knot` is the new point's knot"):
        path.insert(1, [0.5, 0.5])
    with pytest.raises(ValueError, match="cannot key"):
        path.insert(1, [0.5, 0.5], knot=3.0)  # not between its neighbours
    plain = EditablePath([[0.0, 0.0], [1.0, 0.0], [2.0, 1.0]])
    with pytest.raises(ValueError, match="`knot` is the new point's knot"):
        plain.insert(1, [0.5, 0.5], knot=0.5)
